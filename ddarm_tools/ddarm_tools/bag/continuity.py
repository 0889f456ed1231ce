"""Stamp continuity of recorded topics, from the serialized bytes (no deserialisation).

A ddarm topic stamped per tick (or every n-th tick) carries its simulation time in its first
field: ``header.stamp`` of JointState and DiagnosticArray, ``clock`` of Clock. Both are
``builtin_interfaces/Time`` (int32 sec, uint32 nanosec) right after the 4-byte CDR encapsulation
header. A topic's period is the first positive step between its stamps; a later step of m periods
means m − 1 messages of that topic are not in the bag: lost on the way, or never published (a
servo that skips the ticks it answers from ``/clock`` while its joint states are stale). The
recorder counts both kinds as gaps and DDS's own message-lost events separately (RECORDER.md).
"""
from __future__ import annotations

import struct
from dataclasses import dataclass

STAMPED_TYPES = frozenset({"sensor_msgs/msg/JointState", "diagnostic_msgs/msg/DiagnosticArray",
                           "rosgraph_msgs/msg/Clock"})
"""Types whose first field is a ``builtin_interfaces/Time`` (of the ones ddarm publishes)."""
_LE, _BE = struct.Struct("<iI"), struct.Struct(">iI")
_ENCAPSULATION_BYTES = 4
_TOLERANCE = 0.5
"""A step counts as m periods when within half a period of m periods (stamps are whole ticks)."""


def stamp_ns(data: bytes) -> int | None:
    """The leading Time of a CDR message of a ``STAMPED_TYPES`` type, ns; None when too short."""
    if len(data) < _ENCAPSULATION_BYTES + 8:
        return None
    # representation identifier 0x0001 / 0x0003: little-endian CDR / PL_CDR; 0x0000 / 0x0002: big-endian
    layout = _LE if data[1] & 1 else _BE
    sec, nanosec = layout.unpack_from(data, _ENCAPSULATION_BYTES)
    return sec * 1_000_000_000 + nanosec


@dataclass
class StampContinuity:
    """Gaps in one topic's stamps. ``observe`` every message's stamp in arrival order."""
    period_ns: int | None = None
    last_ns: int | None = None
    missing: int = 0
    gaps: int = 0
    restarts: int = 0
    """Times the stamps went back (a simulator reset): the period is learnt again."""

    def observe(self, stamp: int) -> None:
        last, self.last_ns = self.last_ns, stamp
        if last is None:
            return
        step = stamp - last
        if step <= 0:
            if step < 0:
                self.restarts += 1
                self.period_ns = None
            return
        if self.period_ns is None or step < self.period_ns - _TOLERANCE * self.period_ns:
            self.period_ns = step if self.period_ns is None else min(self.period_ns, step)
            return
        periods = round(step / self.period_ns)
        if periods > 1:
            self.gaps += 1
            self.missing += periods - 1


def per_tick_losses(continuity: dict[str, StampContinuity], per_tick: set[str],
                    clock_topic: str) -> tuple[dict[str, int], dict[str, dict[str, int]]]:
    """(messages missing per per-tick topic, gaps per topic) of a recording, from each topic's
    stamps: the gaps inside its record, plus the ticks between its last stamp and ``clock_topic``'s
    last (a topic that fell silent before the clock did). Only the topics in ``per_tick`` count
    (the registry's, ``Topic.per_tick``): a diagnostic on a timer has no fixed step to miss, even
    when two of its stamps happen to be one tick apart. A topic stamped ahead of the clock (the
    commander's references, a tick ahead) is not behind it."""
    clock = continuity.get(clock_topic)
    tick_ns = clock.period_ns if clock is not None else None
    tracked = {t: c for t, c in sorted(continuity.items()) if t in per_tick}
    gaps = {t: {"missing": c.missing, "gaps": c.gaps} for t, c in tracked.items() if c.missing}
    if tick_ns is None or clock.last_ns is None:
        return {t: c.missing for t, c in tracked.items() if c.missing}, gaps
    lost = {t: c.missing + max(0, (clock.last_ns - c.last_ns) // tick_ns) if c.last_ns is not None else c.missing
            for t, c in tracked.items()}
    return {t: n for t, n in lost.items() if n}, gaps
