"""Stamp matching of the estimator node (pure Python)."""
from __future__ import annotations

import pytest

from ddarm_torque_estimator.matcher import StampMatcher


def test_complete_set_is_returned_once_whatever_the_arrival_order():
    m = StampMatcher(("js", "j2", "j3"), window=5)
    assert m.add("j3", 10, "c3") is None
    assert m.add("js", 10, "a") is None
    assert m.add("j2", 20, "other tick") is None       # another stamp: never mixed in
    assert m.add("j2", 10, "c2") == {"js": "a", "j2": "c2", "j3": "c3"}
    assert m.matched == 1 and m.pending == 1
    # the same stamp again (a simulator reset back to t = 0) is a new set, not a late message
    assert m.add("js", 10, "b") is None and m.pending == 2


def test_unmatched_stamp_is_dropped_after_window_newer_stamps():
    m = StampMatcher(("js", "j2"), window=3)
    m.add("js", 0, "lonely")
    for stamp in (1, 2):
        m.add("js", stamp, "x")
        assert m.add("j2", stamp, "y") is not None
    assert m.dropped == 0 and m.pending == 1            # two newer stamps started: still waiting
    assert m.add("j2", 0, "late but in time") == {"js": "lonely", "j2": "late but in time"}
    m.add("js", 3, "lonely again")
    for stamp in (4, 5, 6):
        m.add("js", stamp, "x")
        m.add("j2", stamp, "y")
    assert m.dropped == 1 and m.pending == 0            # the third newer stamp pushed it out
    assert m.add("j2", 3, "too late") is None and m.pending == 1


def test_pending_is_bounded_by_the_window():
    m = StampMatcher(("js", "j2"), window=4)
    for stamp in range(100):
        m.add("js", stamp, "never completed")
        assert m.pending <= 4
    assert m.dropped == 96


def test_duplicate_keeps_the_first_and_is_counted():
    m = StampMatcher(("js", "j2"), window=4)
    m.add("js", 1, "first")
    m.add("js", 1, "second")
    assert m.duplicates == 1
    assert m.add("j2", 1, "c") == {"js": "first", "j2": "c"}


def test_bad_construction_and_keys():
    with pytest.raises(ValueError):
        StampMatcher((), 3)
    with pytest.raises(ValueError):
        StampMatcher(("a", "a"), 3)
    with pytest.raises(ValueError):
        StampMatcher(("a",), 0)
    with pytest.raises(KeyError):
        StampMatcher(("a",), 3).add("b", 0, None)
