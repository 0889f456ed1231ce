"""Match messages of several topics by stamp (pure Python, used by the estimator node).

A *set* is complete when every key (``joint_states`` and ``phase_currents``) has delivered
a message with the same stamp; it is then handed out and forgotten, so samples of different ticks
are never mixed. Incomplete sets are dropped (and counted) once ``window`` newer stamps have
started after them, so at most ``window`` sets are ever pending. The age is counted in arrivals
of new stamps rather than in stamp time, because stamps jump back to 0 on a simulator reset and a
paused simulator sends nothing: in both cases a stamp-time rule would keep or drop the wrong sets.
"""
from __future__ import annotations

from collections import OrderedDict
from collections.abc import Hashable, Iterable
from typing import Any


class StampMatcher:
    """Pending sets keyed by stamp (int ns), in order of their first message."""

    def __init__(self, keys: Iterable[Hashable], window: int):
        self.keys = tuple(keys)
        if not self.keys or len(set(self.keys)) != len(self.keys):
            raise ValueError(f"keys must be non-empty and distinct, got {self.keys}")
        if window < 1:
            raise ValueError(f"window must be >= 1, got {window}")
        self.window = window
        # stamp -> (sequence number of the stamp's first message, {key: value}), oldest first
        self._pending: OrderedDict[int, tuple[int, dict[Hashable, Any]]] = OrderedDict()
        self._sequence = 0
        self.matched = 0
        self.dropped = 0
        """Incomplete sets pushed out of the window (a stamp that never matched)."""
        self.duplicates = 0
        """Second message of one key for a pending stamp (ignored: the first one is kept)."""

    @property
    def pending(self) -> int:
        return len(self._pending)

    def add(self, key: Hashable, stamp_ns: int, value: Any) -> dict[Hashable, Any] | None:
        """Store one message; returns the complete set {key: value} when this message completes it."""
        if key not in self.keys:
            raise KeyError(f"unknown key {key!r}")
        entry = self._pending.get(stamp_ns)
        if entry is None:
            self._sequence += 1
            entry = self._pending[stamp_ns] = (self._sequence, {})
            while next(iter(self._pending.values()))[0] <= self._sequence - self.window:
                self._pending.popitem(last=False)
                self.dropped += 1
        slots = entry[1]
        if key in slots:
            self.duplicates += 1
            return None
        slots[key] = value
        if len(slots) < len(self.keys):
            return None
        del self._pending[stamp_ns]
        self.matched += 1
        return slots
