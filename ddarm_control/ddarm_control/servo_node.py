"""``ddarm_control servo_node``: one joint's servo as a ROS 2 node (docs/INTERFACES.md, CONTROL.md §7).

A thin adapter: callbacks parse the stamped inputs and offer them to the tick assembler
(``ddarm_control.ticks``: which inputs a tick needs, staleness, held values); every complete tick
goes to ``JointServo.tick`` (``ddarm_control.laws``: the law and everything around it); the node
publishes the command stamped like the joint state it answers, the servo state, and the status.
"""
from __future__ import annotations

import math
import re
import sys
import time

import numpy as np
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from rclpy.parameter import Parameter
from rosgraph_msgs.msg import Clock as ClockMsg
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64

from ddarm_description import load_arm
from ddarm_description import topics as T
from ddarm_description.ros_node import ThrottledErrors, default_namespace, qos_profile, run_node, stamp_ns, to_stamp
from ddarm_description.ros_parameters import declare, on_change

from .laws import JointServo
from .params import Mode, ReferenceSource, ServoNodeParameters, TorqueSource
from .ticks import REFERENCES, TORQUE_DEMANDS, TORQUE_ESTIMATES, Measurement, TickAssembler, TickInputs

_DEMAND_MODES = (Mode.TORQUE, Mode.OPEN_LOOP)
READY_POLL_S = 0.05
"""Wall period of the start-up check that every input topic has a matched publisher."""
WATCH_PERIOD_S = 1.0
"""Wall period of the check that the simulator still talks (and of the status while it does not)."""


class ServoNode(Node):
    def __init__(self, **node_kwargs):
        super().__init__("servo", **node_kwargs)
        self.params = declare(self, ServoNodeParameters)
        p = self.params
        self.arm = load_arm(p.arm)
        self.servo = JointServo(p.core(), self.arm)
        self.joint = p.joint
        self.errors = ThrottledErrors(self)
        self.ticks = TickAssembler(round(p.period_s * 1e9), p.stale_periods, self._required())
        self._names_cache: dict[tuple[str, ...], tuple[int, list[int]] | None] = {}
        self._command_a = 0.0
        self._next_status_ns = 0
        self._next_monitor_ns = 0
        self._clock_ns = -1
        self._restarts = 0
        self.answered = 0
        self._heard_wall: float | None = None   # monotonic time of the simulator's last message
        self._simulator_silent = False

        j = self.joint
        inputs = qos_profile(T.STAMPED_INPUT_QOS)
        default = qos_profile(T.DEFAULT_QOS)
        self.sub_joint_states = self.create_subscription(JointState, T.JOINT_STATES.name, self._on_joint_states,
                                                         default)
        self.sub_references = self.create_subscription(JointState, T.COMMANDER_REFERENCES.name,
                                                       self._on_references, inputs)
        # the torque inputs are subscribed only while a tick needs them: every delivery costs each
        # servo CPU on the lockstep path, and a position-mode servo has no use for them
        self._torque_inputs = {TORQUE_ESTIMATES: (T.TORQUE_ESTIMATES.name, self._on_torque_estimates),
                               TORQUE_DEMANDS: (T.COMMANDER_TORQUE_REFERENCES.name, self._on_torque_references)}
        self._torque_subscriptions: dict[str, object] = {}
        self._subscribe_required()
        self.create_subscription(Float64, T.REFERENCE.name_for(j), self._on_reference_topic, default)
        self.create_subscription(Float64, T.TORQUE_REFERENCE.name_for(j), self._on_torque_reference, default)
        self.create_subscription(ClockMsg, T.CLOCK.name, self._on_clock, default)
        self.pub_state = self.create_publisher(JointState, T.SERVO_STATE.name_for(j), default)
        self.pub_status = self.create_publisher(DiagnosticArray, T.SERVO_STATUS.name_for(j), default)
        # The command publishers appear only once every input has a matched publisher: the
        # simulator's lockstep start waits for them, so its tick 0 is not sent before this servo
        # (and, following the commander, the commander) can hear it.
        self.pub_stamped = self.pub_float = None
        self._ready_timer = self.create_timer(READY_POLL_S, self._check_ready,
                                              clock=Clock(clock_type=ClockType.STEADY_TIME))
        self._m_stamped = JointState(name=[j], effort=[0.0])
        self._m_state = JointState(name=[j], position=[0.0], velocity=[0.0], effort=[0.0])
        on_change(self, lambda: self.params, self._apply)
        self.get_logger().info(f"{j} servo: mode {self.servo.mode.value}, period {p.period_s * 1e3:g} ms, "
                               f"references from {p.reference_source}; waiting for the simulator")

    def _required(self) -> frozenset[str]:
        """The inputs a tick waits for, in the current mode and sources."""
        needed = set()
        if self.params.reference_source == ReferenceSource.COMMANDER.value:
            needed.add(REFERENCES)
        if self.servo.mode in _DEMAND_MODES and self.params.torque_source == TorqueSource.COMMANDER.value:
            needed.add(TORQUE_DEMANDS)
        if self.servo.mode is Mode.TORQUE:
            needed.add(TORQUE_ESTIMATES)
        return frozenset(needed)

    def _subscribe_required(self) -> None:
        """The tick assembler waits for, and the node subscribes to, the inputs the configuration needs."""
        required = self._required()
        self.ticks.required = required
        inputs = qos_profile(T.STAMPED_INPUT_QOS)
        for name, (topic, callback) in self._torque_inputs.items():
            wanted = name in required
            if wanted and name not in self._torque_subscriptions:
                self._torque_subscriptions[name] = self.create_subscription(JointState, topic, callback, inputs)
            elif not wanted and name in self._torque_subscriptions:
                self.destroy_subscription(self._torque_subscriptions.pop(name))

    # ---------------------------------------------------------------- start-up and the simulator
    def _check_ready(self) -> None:
        subscriptions = {REFERENCES: self.sub_references, **self._torque_subscriptions}
        if self.sub_joint_states.get_publisher_count() == 0 or any(
                subscriptions[name].get_publisher_count() == 0 for name in self._required()):
            return
        self._ready_timer.cancel()
        self.destroy_timer(self._ready_timer)
        default = qos_profile(T.DEFAULT_QOS)
        self.pub_stamped = self.create_publisher(JointState, T.CURRENT_COMMAND_STAMPED.name_for(self.joint), default)
        self.pub_float = self.create_publisher(Float64, T.CURRENT_COMMAND.name_for(self.joint), default)
        self.create_timer(WATCH_PERIOD_S, self._watch_simulator, clock=Clock(clock_type=ClockType.STEADY_TIME))
        self.ticks.ready = True
        self.get_logger().info(f"{self.joint} servo ready")

    def _heard_simulator(self) -> None:
        self._heard_wall = time.monotonic()
        if self._simulator_silent:
            self._simulator_silent = False
            self.get_logger().info(f"{self.joint}: the simulator is back (t = {self._clock_ns * 1e-9:.3f} s)")

    def _watch_simulator(self) -> None:
        """Wall-clock watch: while the simulator is silent the servo has nothing to answer; it says
        so once, and its status says so every second (there is no simulated time to stamp it with)."""
        if self._heard_wall is None:
            return
        quiet_s = time.monotonic() - self._heard_wall
        if quiet_s < self.params.simulator_timeout_s:
            return
        if not self._simulator_silent:
            self._simulator_silent = True
            self.get_logger().warning(f"{self.joint}: no /clock or joint states for "
                                      f"{self.params.simulator_timeout_s:g} s: the simulator is gone or paused; "
                                      f"waiting for it")
        self._publish_status(self._clock_ns, waiting_s=quiet_s)

    # ---------------------------------------------------------------- parameters
    def _apply(self, new: ServoNodeParameters) -> str | None:
        if (new.arm, new.joint) != (self.params.arm, self.params.joint):
            return "arm and joint cannot change at run time (start a new servo)"
        if new.mode != self.servo.mode.value:
            reason = self.servo.set_mode(new.mode)
            if reason:
                return reason
            self.get_logger().info(f"mode {new.mode}")
        reason = self.servo.set_parameters(new.core())
        if reason:
            return reason
        self.params = new
        self.ticks.period_ns, self.ticks.stale_periods = round(new.period_s * 1e9), new.stale_periods
        self._subscribe_required()
        return None

    @property
    def _monitor_ns(self) -> int:
        return round(self.params.monitor_period_s * 1e9)

    def _set_mode_parameter(self, mode: Mode) -> None:
        """Keep the ``mode`` parameter equal to the mode in force (a forced hold shows in
        ``ros2 param get``, and setting ``position`` again afterwards is a real change)."""
        if self.servo.mode is not mode:
            self.servo.set_mode(mode)
        if self.params.mode != mode.value:
            self.set_parameters([Parameter("mode", value=mode.value)])
        self._subscribe_required()

    # ---------------------------------------------------------------- inputs
    def _index(self, names) -> tuple[int, list[int]] | None:
        """(this joint's index, arm-order indices) in a JointState's names, or None if absent."""
        key = tuple(names)
        if key not in self._names_cache:
            if self.joint not in key:
                self._names_cache[key] = None
            else:
                # the whole arm's vector feeds the gain schedule; without it the schedule is kept
                order = self.arm.joint_names
                full = [key.index(n) for n in order] if all(n in key for n in order) else []
                self._names_cache[key] = (key.index(self.joint), full)
        return self._names_cache[key]

    def _on_joint_states(self, msg: JointState) -> None:
        k = stamp_ns(msg.header.stamp)
        self._heard_simulator()
        idx = self._index(msg.name)
        n = len(msg.name)
        measurement = None
        if idx is None or len(msg.position) != n or len(msg.velocity) != n:
            # the tick is still answered (the sim need not time out), from a NaN measurement: not
            # fresh, so the servo holds if this goes on
            self.errors.error("joint_states", f"ignored {T.JOINT_STATES.name} stamped {k} ns: needs {self.joint} "
                                              f"in name and one position and velocity per name")
        else:
            i, order = idx
            position, velocity = float(msg.position[i]), float(msg.velocity[i])
            current = float(msg.effort[i]) if len(msg.effort) == n else math.nan
            if not (math.isfinite(position) and math.isfinite(velocity)):
                self.errors.error("joint_states non-finite", f"{self.joint}: non-finite joint state stamped {k} "
                                                             f"ns ({position}, {velocity}); using the last good one")
            if not math.isfinite(current):
                self.errors.error("joint_states current", f"{self.joint}: no finite current amplitude (effort, A) in "
                                                          f"{T.JOINT_STATES.name} stamped {k} ns ({len(msg.effort)} "
                                                          f"efforts for {n} names); using the last good one")
            q = np.array([msg.position[o] for o in order]) if order else np.empty(0)
            measurement = Measurement(k, position, velocity, current, q)
        self._answer(self.ticks.joint_state(k, measurement))

    def _on_references(self, msg: JointState) -> None:
        k = stamp_ns(msg.header.stamp)
        idx = self._index(msg.name)
        n = len(msg.name)
        reference = None
        if idx is None or len(msg.position) != n or len(msg.velocity) != n or len(msg.effort) != n:
            self.errors.error("references", f"ignored {T.COMMANDER_REFERENCES.name} stamped {k} ns: needs "
                                            f"{self.joint} in name and position, velocity, effort per name; "
                                            f"keeping the last good reference")
        else:
            i = idx[0]
            reference = (float(msg.position[i]), float(msg.velocity[i]), float(msg.effort[i]))
        self._answer(self.ticks.offer(REFERENCES, k, reference))

    def _on_torque_estimates(self, msg: JointState) -> None:
        self._take_joint_torque(msg, "torque_estimates", T.TORQUE_ESTIMATES.name, TORQUE_ESTIMATES)

    def _on_torque_references(self, msg: JointState) -> None:
        self._take_joint_torque(msg, "torque_references", T.COMMANDER_TORQUE_REFERENCES.name, TORQUE_DEMANDS)

    def _take_joint_torque(self, msg: JointState, kind: str, topic: str, name: str) -> None:
        """This joint's torque (Nm, ``effort``) of a stamped JointState; a malformed or non-finite one
        is logged and its last good value stands in, so its tick is still answered."""
        k = stamp_ns(msg.header.stamp)
        idx = self._index(msg.name)
        value = None
        if idx is None or len(msg.effort) != len(msg.name) or not math.isfinite(msg.effort[idx[0]]):
            self.errors.error(kind, f"ignored {topic} stamped {k} ns: needs {self.joint} in name and one finite "
                                    f"effort (Nm) per name; keeping the last good one")
        else:
            value = float(msg.effort[idx[0]])
        self._answer(self.ticks.offer(name, k, value))

    def _on_reference_topic(self, msg: Float64) -> None:
        value = float(msg.data)
        reason = self.servo.set_topic_reference(value)
        if reason:
            self.errors.error("reference", f"refused {T.REFERENCE.name_for(self.joint)}: {reason}; keeping "
                                           f"{self.servo.topic_reference!r} rad", throttle=False)
        elif self.params.reference_source != ReferenceSource.TOPIC.value:
            self.get_logger().warning(
                f"{T.REFERENCE.name_for(self.joint)} {value:g} rad stored, but not used while reference_source is "
                f"{self.params.reference_source!r}: for a move publish the goal {T.JOINT_GOAL.name_for(self.joint)} "
                f"(std_msgs/Float64, rad) to the commander, or steer this servo directly after `ros2 param set "
                f"{self.get_fully_qualified_name()} reference_source topic`")

    def _on_torque_reference(self, msg: Float64) -> None:
        value = float(msg.data)
        topic = T.TORQUE_REFERENCE.name_for(self.joint)
        if self.params.torque_source != TorqueSource.TOPIC.value:
            self.get_logger().warning(f"{topic} {value:g} Nm ignored: torque_source is {self.params.torque_source!r}")
            return
        if self.servo.set_topic_torque_demand(value):
            self.errors.error("torque_reference", f"refused {topic} {value!r} Nm: must be finite; keeping "
                                                  f"{self.servo.torque_demand_nm:g} Nm", throttle=False)

    def _on_clock(self, msg: ClockMsg) -> None:
        t = stamp_ns(msg.clock)
        self._clock_ns = t
        self._heard_simulator()
        if t >= self._next_status_ns:
            self._next_status_ns = t + round(self.params.status_period_s * 1e9)
            self._publish_status(t)
        self._answer(self.ticks.clock(t))

    # ---------------------------------------------------------------- ticks
    def _answer(self, ticks: list[TickInputs]) -> None:
        if self.ticks.restarts != self._restarts:
            self._restarts = self.ticks.restarts
            self._next_status_ns = 0
            self.servo.restart_clock()
            old, new = self.ticks.went_back
            self.get_logger().warning(f"{self.joint}: simulated time went back from {old * 1e-9:.3f} s to "
                                      f"{new * 1e-9:.3f} s (simulator reset or restarted); starting over")
        for inputs in ticks:
            for name, since_ns in inputs.held:
                self.errors.error(name, f"{self.joint}: no {name} stamped {inputs.stamp_ns} ns (none for "
                                        f"{since_ns / 1e6:g} ms); answering with the last one")
            before = self.servo.last_output
            out = self.servo.tick(inputs)
            if out is not None:
                self._took(out, before)
            self._publish(inputs.stamp_ns)

    def _took(self, out, before) -> None:
        if out.reference_rejected:
            # throttled per kind of refusal (the reason without its numbers), not per value
            kind = "reference_rejected " + re.sub(r"[-+.\de]+\b", "#", out.reference_rejected)
            self.errors.error(kind, f"{self.joint}: refused reference at {self.ticks.answered_ns} ns: "
                                    f"{out.reference_rejected}; keeping the last good one")
        if out.torque_estimate_missing:
            self.get_logger().error(f"{self.joint}: torque mode without torque estimates; holding")
        if before is not None and out.mode is not before.mode:
            self.get_logger().warning(f"{self.joint}: mode {before.mode.value} -> {out.mode.value}"
                                      + (" (joint state stale)" if out.stale else ""))
        if out.mode.value != self.params.mode:
            self._set_mode_parameter(out.mode)
        self._command_a = out.current_command_a
        self._m_state.position[0] = out.reference_rad
        self._m_state.velocity[0] = out.error
        self._m_state.effort[0] = out.current_command_a

    def _publish(self, k: int) -> None:
        stamp = to_stamp(k)
        m = self._m_stamped
        m.header.stamp = stamp
        m.effort[0] = self._command_a
        self.pub_stamped.publish(m)
        self.answered += 1
        # the duplicates for people (ros2 topic echo) are off the tick path: each publication costs
        # about as much as the tick's law
        if k >= self._next_monitor_ns or k < self._next_monitor_ns - self._monitor_ns:
            self._next_monitor_ns = k + self._monitor_ns
            self.pub_float.publish(Float64(data=self._command_a))
            self._m_state.header.stamp = stamp
            self.pub_state.publish(self._m_state)

    def _publish_status(self, t: int, waiting_s: float | None = None) -> None:
        """``waiting_s``: wall seconds the simulator has been silent (None: it talks)."""
        out = self.servo.last_output
        stale = bool(out and out.stale)
        saturated = bool(out and out.saturated)
        level = (DiagnosticStatus.ERROR if stale else
                 DiagnosticStatus.WARN if saturated or self.errors.total or waiting_s is not None
                 else DiagnosticStatus.OK)
        words = [w for w, on in (("stale joint state", stale), ("saturated", saturated)) if on]
        if waiting_s is not None:
            words.insert(0, f"waiting for the simulator (silent for {waiting_s:.0f} s)")
        msg = DiagnosticArray()
        msg.header.stamp = to_stamp(max(t, 0))
        values = [("mode", self.servo.mode.value), ("reference_source", self.params.reference_source),
                  ("error", f"{out.error:.6g}" if out else "nan"), ("saturated", str(saturated)),
                  ("stale", str(stale)), ("current_command_a", f"{self._command_a:.6g}"),
                  ("ticks_answered", str(self.answered))]
        values += [(f"refused_{kind}", str(n)) for kind, n in sorted(self.errors.counts.items())]
        msg.status.append(DiagnosticStatus(level=level, name=f"ddarm/{self.joint}/servo", hardware_id=self.joint,
                                           message=", ".join(words) or self.servo.mode.value,
                                           values=[KeyValue(key=a, value=b) for a, b in values]))
        self.pub_status.publish(msg)


def main(args=None) -> int:
    ns = default_namespace(sys.argv if args is None else args, "joint", T.NAMESPACE + "/{}")
    return run_node(lambda: ServoNode(**({"namespace": ns} if ns else {})), args, logger_name="ddarm.servo")


if __name__ == "__main__":
    raise SystemExit(main())
