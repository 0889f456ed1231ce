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
