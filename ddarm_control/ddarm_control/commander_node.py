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

import numpy as np
from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from rosgraph_msgs.msg import Clock as ClockMsg
from sensor_msgs.msg import JointState
from std_msgs.msg import Bool, Float64

from ddarm_description import load_arm
from ddarm_description import topics as T
from ddarm_description.ros_node import LATCHED as LATCHED_QOS
from ddarm_description.ros_node import QOS, ThrottledErrors, run_node, stamp_ns, to_stamp
from ddarm_description.ros_node import STAMPED_INPUT as STAMPED_INPUT_QOS
from ddarm_description.ros_parameters import declare, on_change

from .commander import CommanderParameters, build_profile, build_torque_profile
from .profiles import Profile

READY_POLL_S = 0.05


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
        self._tick_ns: int | None = None        # the clock's step, once two ticks have been seen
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
            self._tick_ns = None
        elif self._last_clock_ns >= 0 and t > self._last_clock_ns:
            self._tick_ns = t - self._last_clock_ns
        self._last_clock_ns = t
        if self._reference is None:
            self._pending_ticks.append(t)       # answered as soon as the first joint state is in
            return
        self._tick(t)
        if self._tick_ns is not None:
            # the next tick's references too, before its joint states exist: the servos find them
            # waiting, so the commander is off the lockstep's critical path (it knows its profile)
            self._tick(t + self._tick_ns)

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
