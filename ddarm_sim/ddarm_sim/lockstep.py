"""Lockstep gate: collect one stamped command per expected joint for the current tick.

Stamps are integer nanoseconds of simulated time, so a command answers tick k only if its stamp
equals t_k exactly. A joint whose servo misses the deadline is *lost*: later ticks stop waiting for
it (the simulator opens its drive's bridge and engages the brake), and it is re-admitted as soon as
any answer of its servo arrives again, late or on time: a restarted servo answers the newest state
it hears, which is usually a tick the simulator has already left, so only "late" can tell that it
is back. From the next tick on the gate waits for it again.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from enum import Enum


class Offer(str, Enum):
    ACCEPTED = "accepted"
    LATE = "late"            # answers an earlier tick: harmless, dropped
    REJOINED = "rejoined"    # a lost joint answers again (late): waited for from the next tick on
    FUTURE = "future"        # stamped ahead of the simulation: a broken client, rejected
    DUPLICATE = "duplicate"  # a second answer to the same tick: the first one stands
    NOT_EXPECTED = "not_expected"


@dataclass
class LockstepGate:
    joints: tuple[str, ...]
    expected: set[str] = field(default_factory=set)
    stamp_ns: int = -1
    commands: dict[str, float] = field(default_factory=dict)
    lost: set[str] = field(default_factory=set)
    _answered: set[str] = field(default_factory=set)

    def __post_init__(self):
        self.commands = {j: 0.0 for j in self.joints}

    def open(self, stamp_ns: int) -> None:
        """Start waiting for the tick stamped ``stamp_ns``."""
        self.stamp_ns = stamp_ns
        self._answered = set()

    def offer(self, joint: str, stamp_ns: int, value: float) -> Offer:
        if joint not in self.expected:
            return Offer.NOT_EXPECTED
        if stamp_ns < self.stamp_ns:
            if joint in self.lost:
                self.lost.discard(joint)
                return Offer.REJOINED
            return Offer.LATE
        if stamp_ns > self.stamp_ns:
            return Offer.FUTURE
        if joint in self._answered:
            return Offer.DUPLICATE
        self._answered.add(joint)
        self.commands[joint] = value
        self.lost.discard(joint)
        return Offer.ACCEPTED

    def waiting_for(self) -> set[str]:
        return self.expected - self.lost - self._answered

    def ready(self) -> bool:
        return not self.waiting_for()

    def give_up(self) -> set[str]:
        """Deadline passed: the missing joints become lost (the caller stops their drives)."""
        missing = self.waiting_for()
        self.lost |= missing
        return missing
