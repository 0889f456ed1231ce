"""The servo's tick assembler: stamped inputs in, one complete set of inputs per lockstep tick out.
Pure Python, no ROS: the node's callbacks only offer what arrived; ``JointServo.tick`` computes
(as ros2_controllers' controllers do: callbacks store, update computes).

Tick t_k is complete when the joint state stamped t_k (which carries the joint's current amplitude)
and every *required* input stamped t_k are in: the commander's references, torque demands and the
estimator's torque estimates when the servo's configuration says so. Inputs of different ticks
are never mixed. The newest complete joint-state tick is the one answered (older unanswered ticks
are dropped with it), each tick at most once. An input absent for more than ``stale_periods``
periods is no longer waited for: its held value stands in (the last reference *position at rest*, the last
torque demand, no estimate) and the tick says so. A joint state without a finite current amplitude
is answered with the last good one.
When the joint states themselves stop, the ``/clock`` tick is answered from the old measurement
(the servo then sees it is not fresh and holds). Stamps going back (a simulator reset or restart)
start everything over.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

REFERENCES = "commander references"
TORQUE_DEMANDS = "commander torque references"
TORQUE_ESTIMATES = "torque estimates"
INPUTS = (REFERENCES, TORQUE_DEMANDS, TORQUE_ESTIMATES)

Reference = tuple[float, float, float]
"""Position (rad), velocity (rad/s) and acceleration (rad/s²) of a reference."""


@dataclass(frozen=True)
class Measurement:
    """One joint state: this joint's resolver angle, tach speed and phase-current amplitude, and the
    whole arm's angles (empty when the message did not name every joint; NaN values when it was
    malformed)."""
    stamp_ns: int
    position_rad: float
    velocity_rad_s: float
    current_amplitude_a: float = float("nan")
    configuration_rad: np.ndarray = field(default_factory=lambda: np.empty(0))


@dataclass(frozen=True)
class TickInputs:
    """Everything one tick is answered from."""
    stamp_ns: int
    measurement: Measurement
    """Its stamp is the tick's, or older when the joint states stopped (answered from /clock)."""
    current_amplitude_a: float
    reference: Reference | None
    """The commander's reference (None: none yet, or the servo does not follow the commander)."""
    torque_demand_nm: float | None
    """The commander's torque demand (None: not taken from the commander)."""
    torque_estimate_nm: float | None
    """The estimate (None: not required, or required and stale: the servo holds)."""
    held: tuple[tuple[str, int], ...] = ()
    """Required inputs answered with their held value: (input, ns since it was last seen)."""


@dataclass
class TickAssembler:
    period_ns: int
    stale_periods: int
    required: frozenset[str] = frozenset()
    ready: bool = False
    """False until the node can publish: only the newest joint state is kept meanwhile."""
    restarts: int = 0
    went_back: tuple[int, int] | None = None
    """(from, to) stamps, ns, of the last time stamps went back."""

    def __post_init__(self) -> None:
        self.restart()

    def restart(self) -> None:
        """Forget every tick: a new simulation run (called on its own when stamps go back)."""
        self._states: dict[int, Measurement | None] = {}
        self._inputs: dict[str, dict[int, object]] = {name: {} for name in INPUTS}
        self._last_seen: dict[str, int | None] = {name: None for name in INPUTS}
        self._last: dict[str, object] = {REFERENCES: None, TORQUE_DEMANDS: None, TORQUE_ESTIMATES: None}
        """The last value of each input a tick used: what a malformed message is replaced by."""
        self._last_current_a = 0.0
        self._first_stamp: int | None = None
        self._newest_state_ns = -1
        self._clock_ns = -1
        self.answered_ns = -1
        self.measurement: Measurement | None = None

    # ------------------------------------------------------------------ inputs
    def _went_back(self, stamp: int, newest: int) -> bool:
        if stamp < newest:
            self.restart()
            self.restarts += 1
            self.went_back = (newest, stamp)
            return True
        return False

    def joint_state(self, stamp: int, measurement: Measurement | None) -> list[TickInputs]:
        """A joint state (None: malformed, so its tick is answered with a NaN measurement and the
        servo holds if that goes on). Returns the ticks now complete."""
        self._went_back(stamp, self._newest_state_ns)
        self._newest_state_ns = max(self._newest_state_ns, stamp)
        if stamp <= self.answered_ns:
            # its tick was answered from /clock while stale: not again, but the next tick is fresh
            if measurement is not None:
                self.measurement = measurement
            return []
        if self._first_stamp is None:
            self._first_stamp = stamp
        self._states[stamp] = measurement
        return self._complete()

    def offer(self, name: str, stamp: int, value: object) -> list[TickInputs]:
        """Input ``name`` for tick ``stamp``; ``value`` None: it came, unusable (its last value counts)."""
        self._inputs[name][stamp] = self._last[name] if value is None else value
        # staleness counts from an input's last arrival, whichever tick is being assembled
        last = self._last_seen[name]
        self._last_seen[name] = stamp if last is None else max(last, stamp)
        return self._complete()

    def _stale_value(self, name: str) -> object:
        """What stands in for an input that stopped: the last reference position at rest (its velocity
        and acceleration would drive the joint on), the last torque demand, no estimate (a torque
        servo without one holds)."""
        last = self._last[name]
        if name == REFERENCES:
            return None if last is None else (last[0], 0.0, 0.0)
        if name == TORQUE_ESTIMATES:
            return None
        return last

    def clock(self, stamp: int) -> list[TickInputs]:
        """``/clock``: answers the tick from the old measurement when joint states stopped."""
        self._went_back(stamp, self._clock_ns)
        self._clock_ns = stamp
        if self.measurement is None or stamp <= self.answered_ns or not self.ready:
            return []
        # stale when no joint state arrived, not when ticks wait for another input (a joint state
        # buffered behind a late demand is not answered yet, but it is there)
        if stamp - self._newest_state_ns > (self.stale_periods + 0.5) * self.period_ns:
            return [self._answer(stamp, self.measurement, self._held_values(stamp, hold_all=True))]
        return []

    # ------------------------------------------------------------------ assembly
    def _value(self, name: str, k: int) -> tuple[bool, object, int | None]:
        """(ready, value, ns since last seen when held) of one input for tick k."""
        if k in self._inputs[name]:
            return True, self._inputs[name][k], None
        last = self._last_seen[name]
        since = k - (last if last is not None else self._first_stamp)
        if since <= self.stale_periods * self.period_ns:
            return False, None, None
        return True, self._stale_value(name), since

    def _held_values(self, k: int, hold_all: bool = False) -> dict[str, tuple[object, int | None]] | None:
        values = {}
        for name in self.required:
            if hold_all:
                values[name] = (self._stale_value(name), None)
                continue
            ok, value, since = self._value(name, k)
            if not ok:
                return None
            values[name] = (value, since)
        return values

    def _complete(self) -> list[TickInputs]:
        if not self._states:
            return []
        k = max(self._states)
        if not self.ready:
            self._states = {k: self._states[k]}
            return []
        values = self._held_values(k)
        if values is None:
            return []
        measurement = self._states[k]
        if measurement is None:
            measurement = Measurement(k, float("nan"), float("nan"))
        return [self._answer(k, measurement, values)]

    def _answer(self, k: int, measurement: Measurement, values: dict[str, tuple[object, int | None]]) -> TickInputs:
        self.answered_ns = k
        for buffer in (self._states, *self._inputs.values()):
            for s in [s for s in buffer if s <= k]:
                del buffer[s]
        if np.isfinite(measurement.position_rad) and np.isfinite(measurement.velocity_rad_s):
            self.measurement = measurement
        elif self.measurement is None or measurement.stamp_ns > self.measurement.stamp_ns:
            self.measurement = measurement
        for name, (value, _) in values.items():
            if value is not None:
                self._last[name] = value
        if math.isfinite(measurement.current_amplitude_a):
            self._last_current_a = measurement.current_amplitude_a
        current = self._last_current_a
        reference = values.get(REFERENCES, (None, None))[0]
        demand = values.get(TORQUE_DEMANDS, (None, None))[0]
        estimate = values.get(TORQUE_ESTIMATES, (None, None))[0]
        held = tuple((name, since) for name, (_, since) in values.items() if since is not None)
        return TickInputs(k, measurement, float(current), reference, demand, estimate, held)
