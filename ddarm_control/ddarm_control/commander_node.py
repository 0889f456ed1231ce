"""``ddarm_control commander_node``: per-joint references from the profiles of ``profiles.py``,
published on every ``/clock`` tick stamped with it (docs/INTERFACES.md, CONTROL.md §8).

Before anything starts the references hold the configuration measured at the first joint state.
Every profile starts from the *current reference* (not the measurement), so consecutive moves join
without a jump and the references do not depend on sensor noise. ``start: immediate`` begins the
profile at the first tick and again whenever a parameter is changed; ``start: goal`` begins it when
a goal arrives (``/ddarm/commander/goal`` or ``/ddarm/<joint>/goal``): the goal's positions replace
``target`` for that run (joints not named keep the current reference).

With ``torque_profile`` set, a torque demand per joint (Nm) is published too, on
``/ddarm/commander/torque_references`` stamped with the same tick: a step, sine or chirp on the
position profile's clock (it starts when the position profile starts and shows its start value
before that). It is what servos in torque or open-loop mode with ``torque_source: commander``
wait for by stamp, as position servos wait for the references.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from ddarm_description.parameters import declared
from ddarm_description.ros_node import LATCHED as LATCHED_QOS
from ddarm_description.ros_node import QOS, ThrottledErrors, run_node, stamp_ns, to_stamp
from ddarm_description.ros_node import STAMPED_INPUT as STAMPED_INPUT_QOS
from ddarm_description.ros_parameters import declare, on_change
from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from rosgraph_msgs.msg import Clock as ClockMsg
from sensor_msgs.msg import JointState
from std_msgs.msg import Bool, Float64

from ddarm_description import ArmModel, load_arm
from ddarm_description import topics as T

from .profiles import (
    CHIRP_SWEEPS,
    ChirpProfile,
    DelayedStep,
    FilePlayback,
    MinimumJerkMove,
    Profile,
    ProfileError,
    SineProfile,
    StaircaseProfile,
    StepProfile,
    TrapezoidalMove,
    cartesian_move,
    load_reference_csv,
)

PROFILES = ("hold", "step", "sine", "chirp", "trapezoidal", "minimum_jerk", "file", "cartesian")
TORQUE_PROFILES = ("none", "step", "sine", "chirp", "staircase")
MAX_TORQUE_NM = 1000.0
NO_FILE = "none"
READY_POLL_S = 0.05
_TWO_PI = 2.0 * math.pi


@dataclass(frozen=True)
class CommanderParameters:
    arm: str = declared("mit_3dof", "", "ddarm_description parameter set (name or YAML path)", read_only=True)
    profile: str = declared("minimum_jerk", "", "reference profile", choices=PROFILES)
    start: str = declared("goal", "", "immediate: the profile begins at the first tick and again on every "
                                      "parameter change; goal: it begins when a goal arrives",
                          choices=("immediate", "goal"))
    target: tuple[float, ...] = declared((), "rad", "step, trapezoidal and minimum-jerk goal, sine and chirp "
                                                    "centre, one per joint (empty: the current reference)",
                                         -_TWO_PI, _TWO_PI)
    amplitude: tuple[float, ...] = declared((0.0, 0.0, 0.0), "rad", "sine and chirp amplitude per joint",
                                            0.0, math.pi, length=3)
    frequency_hz: float = declared(1.0, "Hz", "sine frequency", 0.0, 500.0, minimum_open=True)
    f0_hz: float = declared(0.5, "Hz", "chirp start frequency", 0.0, 500.0, minimum_open=True)
    f1_hz: float = declared(20.0, "Hz", "chirp end frequency", 0.0, 500.0, minimum_open=True)
    duration_s: float = declared(5.0, "s", "sine and chirp duration (position and torque), and torque "
                                           "staircase duration", 0.0, 1.0e5, minimum_open=True)
    chirp_sweep: str = declared("linear", "", "how the chirps (position and torque) sweep f0 → f1: linear in "
                                              "time, or logarithmic (equal time per decade)", choices=CHIRP_SWEEPS)
    move_duration_s: float = declared(0.0, "s", "minimum-jerk: shortest duration (0: as fast as the limits "
                                                "allow)", 0.0, 1.0e5)
    max_velocity: tuple[float, ...] = declared((1.0, 1.0, 1.0), "rad/s", "trapezoidal, minimum-jerk and "
                                               "Cartesian moves: speed limit per joint", 0.0, 100.0,
                                               minimum_open=True, length=3)
    max_acceleration: tuple[float, ...] = declared((10.0, 10.0, 10.0), "rad/s²", "trapezoidal, minimum-jerk "
                                                   "and Cartesian moves: acceleration limit per joint", 0.0,
                                                   1.0e4, minimum_open=True, length=3)
    reference_file: str = declared(NO_FILE, "", f"file: App. C reference CSV, rad, one column per joint "
                                                f"({NO_FILE!r}: no file)")
    dwell_s: float = declared(0.5, "s", "file: time each row is held (App. C TS)", 0.0, 1.0e4, minimum_open=True)
    loops: int = declared(1, "", "file: times the file is played (App. C LOOPS)", 1, 1_000_000)
    tip_target: tuple[float, ...] = declared((0.5, 0.0, 0.3), "m", "cartesian: tip target, world frame",
                                             -10.0, 10.0, length=3)
    progress_period_s: float = declared(0.1, "s", "period of /ddarm/commander/progress, simulated time",
                                        0.001, 10.0)
    torque_profile: str = declared("none", "", "torque demand published on /ddarm/commander/torque_references "
                                               "(for servos with torque_source commander in torque or open_loop "
                                               "mode), on the profile's clock; none: not published",
                                   choices=TORQUE_PROFILES)
    torque_offset: tuple[float, ...] = declared((0.0, 0.0, 0.0), "Nm", "torque demand before the step, and the "
                                                "torque sine and chirp centre, per joint", -MAX_TORQUE_NM,
                                                MAX_TORQUE_NM, length=3)
    torque_amplitude: tuple[float, ...] = declared((0.0, 0.0, 0.0), "Nm", "torque step change, or torque sine "
                                                   "and chirp amplitude, per joint", -MAX_TORQUE_NM,
                                                   MAX_TORQUE_NM, length=3)
    torque_step_delay_s: float = declared(0.2, "s", "torque step: time from the profile's start to the step "
                                                    "(the record before it gives the initial value)", 0.0, 1.0e5)
    torque_levels: int = declared(5, "", "torque staircase: levels per direction (0, 1/L ... 1, 0, -1/L "
                                         "... -1 of torque_amplitude above torque_offset)", 1, 1000)
    torque_hold_s: float = declared(0.025, "s", "torque staircase: time each level is held", 0.0, 1.0e4,
                                    minimum_open=True)

    def validate(self) -> str | None:
        if self.target and len(self.target) != 3:
            return f"target needs one value per joint (3) or none, got {len(self.target)}"
        if self.profile == "file" and self.reference_file == NO_FILE:
            return "profile file needs reference_file"
        return None


def build_profile(p: CommanderParameters, arm: ArmModel, start_q: np.ndarray,
                  goal: np.ndarray | None = None) -> Profile:
    """The profile ``p`` describes, starting from the reference ``start_q``; ``goal`` replaces
    ``target``. Raises ProfileError (a ValueError) with the reason when it cannot be built or would
    leave the joint ranges."""
    target = goal if goal is not None else (np.array(p.target) if p.target else start_q.copy())
    if p.profile in ("step", "trapezoidal", "minimum_jerk", "sine", "chirp") and not arm.within_limits(target):
        raise ProfileError(f"target {target.tolist()} rad is outside the joint limits")
    if p.profile == "hold":
        return StepProfile(start_q)
    if p.profile == "step":
        return StepProfile(target)
    if p.profile in ("sine", "chirp"):
        amplitude = np.array(p.amplitude)
        for q in (target - amplitude, target + amplitude):
            if not np.all((arm.lower <= q) & (q <= arm.upper)):
                raise ProfileError(f"centre {target.tolist()} ± amplitude {amplitude.tolist()} rad leaves the "
                                   f"joint ranges")
        if p.profile == "sine":
            return SineProfile(target, amplitude, p.frequency_hz, p.duration_s)
        return ChirpProfile(target, amplitude, p.f0_hz, p.f1_hz, p.duration_s, p.chirp_sweep)
    if p.profile == "trapezoidal":
        return TrapezoidalMove(start_q, target, p.max_velocity, p.max_acceleration)
    if p.profile == "minimum_jerk":
        return MinimumJerkMove(start_q, target, p.max_velocity, p.max_acceleration,
                               p.move_duration_s if p.move_duration_s > 0.0 else None)
    if p.profile == "file":
        return FilePlayback(load_reference_csv(p.reference_file, arm.n, arm), p.dwell_s, p.loops)
    return cartesian_move(arm, p.tip_target, start_q, p.max_velocity, p.max_acceleration)


def build_torque_profile(p: CommanderParameters) -> Profile | None:
    """The torque demand (Nm per joint, in the samples' ``position``) that ``p`` describes, or None."""
    offset, amplitude = np.array(p.torque_offset), np.array(p.torque_amplitude)
    if p.torque_profile == "none":
        return None
    if p.torque_profile == "step":
        return DelayedStep(offset, offset + amplitude, p.torque_step_delay_s)
    if p.torque_profile == "sine":
        return SineProfile(offset, amplitude, p.frequency_hz, p.duration_s)
    if p.torque_profile == "staircase":
        return StaircaseProfile(offset, amplitude, p.torque_levels, p.torque_hold_s, p.duration_s)
    return ChirpProfile(offset, amplitude, p.f0_hz, p.f1_hz, p.duration_s, p.chirp_sweep)


class CommanderNode(Node):
    def __init__(self, **node_kwargs):
        super().__init__("commander", namespace=T.NAMESPACE, **node_kwargs)
        self.params = declare(self, CommanderParameters)
        self.arm = load_arm(self.params.arm)
        self.joints = list(self.arm.joint_names)
        self.errors = ThrottledErrors(self)
        self._reference: np.ndarray | None = None   # current reference position, rad
        self._profile: Profile | None = None
        self._torque_profile = build_torque_profile(self.params)
        self._torque_started = False
        self._t0_ns = 0
        self._pending_start = self.params.start == "immediate"
        self._goal: np.ndarray | None = None
        self._pending_ticks: list[int] = []
        self._last_tick = -1
        self._last_clock_ns = -1
        self._next_progress_ns = 0
        self._done: bool | None = None
        self.published = 0

        self.sub_clock = self.create_subscription(ClockMsg, T.CLOCK.name, self._on_clock, QOS)
        self.sub_joint_states = self.create_subscription(JointState, T.JOINT_STATES.name,
                                                         self._on_joint_states, QOS)
        self.create_subscription(JointState, T.COMMANDER_GOAL.name, self._on_goal, QOS)
        for j in self.joints:
            self.create_subscription(Float64, T.JOINT_GOAL.name_for(j), lambda m, j=j: self._on_joint_goal(j, m), QOS)
        self.pub_progress = self.create_publisher(Float64, T.COMMANDER_PROGRESS.name, QOS)
        self.pub_done = self.create_publisher(Bool, T.COMMANDER_DONE.name, LATCHED_QOS)
        # The references publisher appears once the simulator's /clock and joint states are
        # matched (the first tick needs both): servos that
        # follow the commander wait for it before they answer the simulator (lockstep start).
        self.pub_references = self.pub_torque = None
        self._ready_timer = self.create_timer(READY_POLL_S, self._check_ready,
                                              clock=Clock(clock_type=ClockType.STEADY_TIME))
        self._m = JointState(name=self.joints)
        self._m_torque = JointState(name=self.joints)
        on_change(self, lambda: self.params, self._apply)
        self.get_logger().info(f"commander: profile {self.params.profile}, start {self.params.start}; "
                               f"waiting for /clock")

    def _check_ready(self) -> None:
        if self.sub_clock.get_publisher_count() == 0 or self.sub_joint_states.get_publisher_count() == 0:
            return
        self._ready_timer.cancel()
        self.destroy_timer(self._ready_timer)
        self.pub_references = self.create_publisher(JointState, T.COMMANDER_REFERENCES.name, STAMPED_INPUT_QOS)
        self.pub_torque = self.create_publisher(JointState, T.COMMANDER_TORQUE_REFERENCES.name,
                                          STAMPED_INPUT_QOS)
        self.get_logger().info("commander ready")

    # ---------------------------------------------------------------- parameters
    def _apply(self, new: CommanderParameters) -> str | None:
        try:
            torque_profile = build_torque_profile(new)
        except ValueError as exc:
            return str(exc)
        if self._reference is not None:
            try:      # refuse now what could not run later
                build_profile(new, self.arm, self._reference)
            except ValueError as exc:
                return str(exc)
        self.params = new
        # the new torque demand holds its start value until the profiles (re)start
        self._torque_profile, self._torque_started = torque_profile, False
        if new.start == "immediate":
            self._pending_start = True
        return None

    # ---------------------------------------------------------------- goals
    def _on_goal(self, msg: JointState) -> None:
        names = list(msg.name)
        if len(msg.position) != len(names) or not names:
            self._refuse_goal(f"refused goal: needs joint names and one position per name, got names "
                                      f"{names} and {len(msg.position)} positions")
            return
        self._take_goal(dict(zip(names, (float(v) for v in msg.position))))

    def _refuse_goal(self, text: str) -> None:
        # goals are typed by a user: every refusal is logged, none is throttled
        self.errors.error("goal", text, throttle=False)

    def _on_joint_goal(self, joint: str, msg: Float64) -> None:
        self._take_goal({joint: float(msg.data)})

    def _take_goal(self, goal: dict[str, float]) -> None:
        unknown = [n for n in goal if n not in self.joints]
        if unknown:
            self._refuse_goal(f"refused goal: unknown joints {unknown} (known: {self.joints})")
            return
        if self._reference is None:
            self._refuse_goal("refused goal: no joint state received yet (is the simulator running?)")
            return
        base = self._goal if self._goal is not None else self._reference
        q = base.copy()
        for n, v in goal.items():
            q[self.joints.index(n)] = v
        if not self.arm.within_limits(q):
            self._refuse_goal(f"refused goal {goal}: {q.tolist()} rad is not a finite configuration "
                                      f"inside the joint limits")
            return
        try:
            build_profile(self.params, self.arm, self._reference, q)
        except ValueError as exc:
            self._refuse_goal(f"refused goal {goal}: {exc}")
            return
        self.get_logger().info(f"goal {q.tolist()} rad ({self.params.profile})")
        self._goal = q
        self._pending_start = True

    # ---------------------------------------------------------------- ticks
    def _on_joint_states(self, msg: JointState) -> None:
        if self._reference is not None:
            return
        names = list(msg.name)
        if not all(j in names for j in self.joints) or len(msg.position) != len(names):
            self.errors.error("joint_states", "ignored /ddarm/joint_states: needs every joint's position")
            return
        q = np.array([msg.position[names.index(j)] for j in self.joints])
        if not np.all(np.isfinite(q)):
            self.errors.error("joint_states", f"ignored /ddarm/joint_states with non-finite positions {q.tolist()}")
            return
        self._reference = q
        self.get_logger().info(f"holding the measured configuration {q.tolist()} rad")
        for t in self._pending_ticks:
            self._tick(t)
        self._pending_ticks.clear()

    def _on_clock(self, msg: ClockMsg) -> None:
        t = stamp_ns(msg.clock)
        if t < self._last_clock_ns:
            # /ddarm/sim/reset or a restarted simulator: the arm is back at its start, so the
            # references start over from the configuration measured next, as at start-up
            self.get_logger().warning(f"simulated time went back from {self._last_clock_ns * 1e-9:.3f} s to "
                                      f"{t * 1e-9:.3f} s (simulator reset or restarted); holding the measured "
                                      f"configuration again")
            self._reference, self._profile, self._last_tick = None, None, -1
            self._pending_start = self.params.start == "immediate"
            self._torque_started = False
        self._last_clock_ns = t
        if self._reference is None:
            self._pending_ticks.append(t)       # answered as soon as the first joint state is in
            return
        self._tick(t)

    def _tick(self, t: int) -> None:
        if t <= self._last_tick or self.pub_references is None:
            return
        self._last_tick = t
        if self._pending_start:
            self._pending_start = False
            self._start(t)
        m = self._m
        m.header.stamp = to_stamp(t)
        if self._profile is None:
            z = [0.0] * len(self.joints)
            m.position, m.velocity, m.effort = self._reference.tolist(), z, z
        else:
            s = self._profile.sample((t - self._t0_ns) * 1e-9)
            self._reference = s.position.copy()
            m.position, m.velocity, m.effort = s.position.tolist(), s.velocity.tolist(), s.acceleration.tolist()
        self.pub_references.publish(m)
        self.published += 1
        if self._torque_profile is not None:
            tm = self._m_torque
            tm.header.stamp = m.header.stamp
            elapsed = (t - self._t0_ns) * 1e-9 if self._torque_started else 0.0
            tm.effort = self._torque_profile.sample(elapsed).position.tolist()
            self.pub_torque.publish(tm)
        self._status(t)

    def _start(self, t: int) -> None:
        if self.params.start == "goal" and self._goal is None:
            return
        try:
            profile = build_profile(self.params, self.arm, self._reference, self._goal)
        except ValueError as exc:           # e.g. the reference file changed on disk
            self.errors.error("profile", f"cannot start {self.params.profile}: {exc}; holding")
            return
        finally:
            self._goal = None
        self._profile, self._t0_ns = profile, t
        self._torque_started = True
        torque = "" if self._torque_profile is None else f", torque {self.params.torque_profile}"
        self.get_logger().info(f"{self.params.profile}{torque} started at {t * 1e-9:.3f} s "
                               f"({self._duration_s():.3f} s long)")

    def _duration_s(self) -> float:
        """The running profiles' length: position profile and torque demand together."""
        durations = [p.duration_s for p in (self._profile, self._torque_profile) if p is not None]
        return max(durations, default=0.0)

    def _status(self, t: int) -> None:
        elapsed = (t - self._t0_ns) * 1e-9
        done = self._profile is None or elapsed >= self._duration_s()
        if done != self._done:
            self._done = done
            self.pub_done.publish(Bool(data=done))
            if done and self._profile is not None:
                self.get_logger().info(f"{self.params.profile} done at {t * 1e-9:.3f} s")
        if t >= self._next_progress_ns:
            self._next_progress_ns = t + round(self.params.progress_period_s * 1e9)
            length = self._duration_s()
            progress = 1.0 if self._profile is None or length <= 0.0 else min(1.0, max(0.0, elapsed / length))
            self.pub_progress.publish(Float64(data=progress))


def main(args=None) -> int:
    return run_node(CommanderNode, args, logger_name="ddarm.commander")


if __name__ == "__main__":
    raise SystemExit(main())
