"""``ddarm_control servo_node``: one joint's servo as a ROS 2 node (docs/INTERFACES.md, CONTROL.md §7).

The node is an adapter around ``JointServo``: it collects the inputs of each lockstep tick by stamp,
calls ``step`` once per tick and answers with a current command stamped like the joint state it
answers. Tick t_k is answered when the joint state, the phase currents, the commander's references
(``reference_source: commander``), the commander's torque demand (torque and open-loop modes with
``torque_source: commander``) and the torque estimate (torque mode) stamped t_k are all in;
inputs of different ticks are never mixed. An input that has not arrived for more than
``stale_periods`` periods is no longer waited for (its last value is used, an error is logged),
so a dead commander or estimator cannot stall the graph; a torque servo without estimates holds.
Joint states missing for more than ``stale_periods`` periods of ``/clock`` put the joint in hold:
the servo then answers the tick of the clock itself.
"""
from __future__ import annotations

import math
import re
import sys
import time
from dataclasses import dataclass, fields

import numpy as np
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from rclpy.parameter import Parameter
from rosgraph_msgs.msg import Clock as ClockMsg
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64

from ddarm_description import load_arm
from ddarm_description.parameters import declared
from ddarm_description.ros_parameters import declare, on_change

from .laws import JointServo
from .params import Mode, ServoParameters
from .ros_common import QOS, STAMPED_INPUT_QOS, ThrottledErrors, default_namespace, run, stamp_ns, to_stamp

REFERENCE_SOURCES = ("commander", "topic")
TORQUE_SOURCES = ("topic", "commander")
_DEMAND_MODES = (Mode.TORQUE, Mode.OPEN_LOOP)
READY_POLL_S = 0.05
"""Wall period of the start-up check that every input topic has a matched publisher."""
WATCH_PERIOD_S = 1.0
"""Wall period of the check that the simulator still talks (and of the status while it does not)."""


@dataclass(frozen=True)
class ServoNodeParameters(ServoParameters):
    """The servo's parameters plus the node's own (all declared ROS parameters)."""
    reference_source: str = declared("commander", "", "position reference: /ddarm/commander/references "
                                                      "(waited for by stamp) or the user topic "
                                                      "/ddarm/<joint>/reference", choices=REFERENCE_SOURCES)
    torque_source: str = declared("topic", "", "torque demand of the torque and open_loop modes: the user topic "
                                               "/ddarm/<joint>/torque_reference, or "
                                               "/ddarm/commander/torque_references (waited for by stamp)",
                                  choices=TORQUE_SOURCES)
    status_period_s: float = declared(0.1, "s", "period of servo_status, simulated time", 0.001, 10.0)
    simulator_timeout_s: float = declared(2.0, "s", "wall time without /clock or joint states after which the "
                                                    "servo logs that it waits for the simulator and reports it "
                                                    "in servo_status once a second", 0.0, 3600.0,
                                          minimum_open=True)
    schedule_step_rad: float = declared(0.01, "rad", "re-evaluate the gain schedule G_ii(q) when a joint has "
                                                     "moved this far since the last evaluation (it costs about "
                                                     "half a period in Python; G_ii changes < 0.5 % per 0.01 "
                                                     "rad on the MIT arm)", 0.0, 1.0)

    def core(self) -> ServoParameters:
        return ServoParameters(**{f.name: getattr(self, f.name) for f in fields(ServoParameters)})


def current_amplitude_a(phase_currents: list[float]) -> float:
    """Phase-current amplitude from the three measured phases: sqrt(2/3 Σ (i_p − ī)²).

    For balanced sinusoidal phases Σ i_p² = 3/2 I². The mean ī (zero-sequence part) is removed
    first: it carries the common part of the isolation offsets, which would otherwise read as a
    current at zero request. What is left of the offsets (their differences, a few tens of mA on
    these sensors) biases the amplitude slightly; the acceleration estimate's low-frequency tach
    path absorbs a constant bias (CONTROL.md §7)."""
    mean = sum(phase_currents) / 3.0
    return math.sqrt(2.0 / 3.0 * sum((i - mean) ** 2 for i in phase_currents))


class ServoNode(Node):
    def __init__(self, **node_kwargs):
        super().__init__("servo", **node_kwargs)
        self.params = declare(self, ServoNodeParameters)
        p = self.params
        self.arm = load_arm(p.arm)
        self.servo = JointServo(p.core(), self.arm)
        self.joint = p.joint
        self.errors = ThrottledErrors(self)
        self._period_ns = round(p.period_s * 1e9)

        self._start_session()
        self._command_a = 0.0
        self._modelled_current_a = 0.0   # the request through the current loop's lag: the drive's current
        self._last_out = None
        self._topic_reference: float | None = None
        self._torque_demand_nm = 0.0
        self._names_cache: dict[tuple[str, ...], tuple[int, list[int]] | None] = {}
        self._scheduled_q: np.ndarray | None = None     # configuration of the last gain schedule
        self.answered = 0
        self._heard_wall: float | None = None   # monotonic time of the simulator's last message
        self._simulator_silent = False

        j = self.joint
        self.sub_joint_states = self.create_subscription(JointState, "/ddarm/joint_states", self._on_joint_states, QOS)
        self.sub_currents = self.create_subscription(JointState, f"/ddarm/{j}/phase_currents",
                                                     self._on_phase_currents, QOS)
        self.sub_references = self.create_subscription(JointState, "/ddarm/commander/references",
                                                       self._on_references, STAMPED_INPUT_QOS)
        self.sub_estimates = self.create_subscription(JointState, "/ddarm/torque_estimates",
                                                      self._on_torque_estimates, STAMPED_INPUT_QOS)
        self.create_subscription(Float64, f"/ddarm/{j}/reference", self._on_reference_topic, QOS)
        self.create_subscription(Float64, f"/ddarm/{j}/torque_reference", self._on_torque_reference, QOS)
        self.sub_demands = self.create_subscription(JointState, "/ddarm/commander/torque_references",
                                                    self._on_torque_references, STAMPED_INPUT_QOS)
        self.create_subscription(ClockMsg, "/clock", self._on_clock, QOS)
        self.pub_state = self.create_publisher(JointState, f"/ddarm/{j}/servo_state", QOS)
        self.pub_status = self.create_publisher(DiagnosticArray, f"/ddarm/{j}/servo_status", QOS)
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

    def _start_session(self) -> None:
        """The tick state of one simulation run: at start, and again when simulated time goes back
        (``/ddarm/sim/reset``, a restarted simulator), so the new run's ticks are answered."""
        # per-stamp input buffers (ns -> value); the newest unanswered joint-state tick is answered
        self._joint_states: dict[int, tuple[float, float, np.ndarray]] = {}
        self._currents: dict[int, float] = {}
        self._references: dict[int, tuple[float, float, float]] = {}
        self._torques: dict[int, float] = {}
        self._demands: dict[int, float] = {}
        self._last_seen = {"phase_currents": None, "commander references": None, "torque estimates": None,
                           "commander torque references": None}
        self._latest_current_a = 0.0
        self._latest_reference: tuple[float, float, float] | None = None
        self._latest_torque_nm = 0.0
        self._measurement: tuple[int, float, float, np.ndarray] | None = None   # last joint state
        self._first_stamp: int | None = None
        self._newest_state_ns = -1              # newest joint-state stamp received, answered or not
        self._answered_ns = -1
        self._sample_ns: int | None = None      # stamp of the last computed sample (decimation)
        self._clock_ns = -1
        self._next_status_ns = 0

    def _heard_simulator(self, stamp_ns: int, newest_ns: int) -> None:
        """Every message of the simulator: notes it is alive, and starts over when time went back."""
        self._heard_wall = time.monotonic()
        if self._simulator_silent:
            self._simulator_silent = False
            self.get_logger().info(f"{self.joint}: the simulator is back (t = {stamp_ns * 1e-9:.3f} s)")
        if stamp_ns < newest_ns:
            self.get_logger().warning(f"{self.joint}: simulated time went back from {newest_ns * 1e-9:.3f} s to "
                                      f"{stamp_ns * 1e-9:.3f} s (simulator reset or restarted); starting over")
            self._start_session()
            self.servo.restart_clock()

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

    # ---------------------------------------------------------------- start-up
    def _check_ready(self) -> None:
        missing = [s.topic_name for s in (self.sub_joint_states, self.sub_currents)
                   if s.get_publisher_count() == 0]
        if self.params.reference_source == "commander" and self.sub_references.get_publisher_count() == 0:
            missing.append(self.sub_references.topic_name)
        if self.params.torque_source == "commander" and self.sub_demands.get_publisher_count() == 0:
            missing.append(self.sub_demands.topic_name)
        if self.servo.mode is Mode.TORQUE and self.sub_estimates.get_publisher_count() == 0:
            missing.append(self.sub_estimates.topic_name)
        if missing:
            return
        self._ready_timer.cancel()
        self.destroy_timer(self._ready_timer)
        self.pub_stamped = self.create_publisher(JointState, f"/ddarm/{self.joint}/current_command/stamped", QOS)
        self.pub_float = self.create_publisher(Float64, f"/ddarm/{self.joint}/current_command", QOS)
        self.create_timer(WATCH_PERIOD_S, self._watch_simulator, clock=Clock(clock_type=ClockType.STEADY_TIME))
        self.get_logger().info(f"{self.joint} servo ready")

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
        if new.reference_source == "topic" and self.params.reference_source != "topic":
            # continue from the reference in use, so switching the source is not a step
            self._topic_reference = self._latest_reference[0] if self._latest_reference else None
        self._period_ns = round(new.period_s * 1e9)
        self.params = new
        return None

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
        self._heard_simulator(k, self._newest_state_ns)
        idx = self._index(msg.name)
        n = len(msg.name)
        valid = idx is not None and len(msg.position) == n and len(msg.velocity) == n
        self._newest_state_ns = max(self._newest_state_ns, k)
        if k <= self._answered_ns:
            # its tick was answered from /clock while stale: not answered again, but it is the
            # newest measurement, so the next tick is fresh and answered normally
            if valid:
                i, order = idx
                self._measurement = (k, float(msg.position[i]), float(msg.velocity[i]),
                                     np.array([msg.position[o] for o in order]) if order else np.empty(0))
            return
        if self._first_stamp is None:
            self._first_stamp = k
        if not valid:
            # the tick is still answered (the sim need not time out), from the last good
            # measurement: NaN is not fresh, so the servo holds if this goes on
            self.errors.error("joint_states", f"ignored /ddarm/joint_states stamped {k} ns: needs {self.joint} "
                                              f"in name and one position and velocity per name")
            self._joint_states[k] = (math.nan, math.nan, np.empty(0))
        else:
            i, order = idx
            if not (math.isfinite(msg.position[i]) and math.isfinite(msg.velocity[i])):
                self.errors.error("joint_states non-finite", f"{self.joint}: non-finite joint state stamped {k} "
                                                             f"ns ({msg.position[i]}, {msg.velocity[i]}); using the "
                                                             f"last good one")
            q = np.array([msg.position[o] for o in order]) if order else np.empty(0)
            self._joint_states[k] = (float(msg.position[i]), float(msg.velocity[i]), q)
        self._try_answer()

    def _on_phase_currents(self, msg: JointState) -> None:
        k = stamp_ns(msg.header.stamp)
        if len(msg.effort) != 3 or not all(math.isfinite(v) for v in msg.effort):
            self.errors.error("phase_currents", f"ignored {self.sub_currents.topic_name} stamped {k} ns: needs "
                                                f"three finite phase currents in effort, got {list(msg.effort)}; "
                                                f"using the last good amplitude")
            self._currents[k] = self._latest_current_a     # the tick's input came, unusable
        else:
            self._currents[k] = current_amplitude_a(list(msg.effort))
        self._try_answer()

    def _on_references(self, msg: JointState) -> None:
        k = stamp_ns(msg.header.stamp)
        idx = self._index(msg.name)
        n = len(msg.name)
        if idx is None or len(msg.position) != n or len(msg.velocity) != n or len(msg.effort) != n:
            self.errors.error("references", f"ignored /ddarm/commander/references stamped {k} ns: needs "
                                            f"{self.joint} in name and position, velocity, effort per name; "
                                            f"keeping the last good reference")
            self._references[k] = self._latest_reference
        else:
            i = idx[0]
            self._references[k] = (float(msg.position[i]), float(msg.velocity[i]), float(msg.effort[i]))
        self._try_answer()

    def _on_torque_estimates(self, msg: JointState) -> None:
        self._take_joint_torque(msg, "torque_estimates", "/ddarm/torque_estimates", self._torques,
                                self._latest_torque_nm)

    def _on_torque_references(self, msg: JointState) -> None:
        self._take_joint_torque(msg, "torque_references", "/ddarm/commander/torque_references", self._demands,
                                self._torque_demand_nm)

    def _take_joint_torque(self, msg: JointState, kind: str, topic: str, buffer: dict, kept_nm: float) -> None:
        """This joint's torque (Nm, ``effort``) of a stamped JointState into ``buffer``; a malformed or
        non-finite one is logged and replaced by ``kept_nm``, so its tick is still answered."""
        k = stamp_ns(msg.header.stamp)
        idx = self._index(msg.name)
        if idx is None or len(msg.effort) != len(msg.name) or not math.isfinite(msg.effort[idx[0]]):
            self.errors.error(kind, f"ignored {topic} stamped {k} ns: needs {self.joint} in name and one finite "
                                    f"effort (Nm) per name; keeping {kept_nm:g} Nm")
            buffer[k] = kept_nm
        else:
            buffer[k] = float(msg.effort[idx[0]])
        self._try_answer()

    def _on_reference_topic(self, msg: Float64) -> None:
        value = float(msg.data)
        reason = self.servo.reference_problem(value)
        if reason:
            self.errors.error("reference", f"refused /ddarm/{self.joint}/reference: {reason}; keeping "
                                           f"{self._topic_reference!r} rad", throttle=False)
            return
        if self.params.reference_source != "topic":
            self.get_logger().warning(
                f"/ddarm/{self.joint}/reference {value:g} rad stored, but not used while reference_source is "
                f"{self.params.reference_source!r}: for a move publish the goal /ddarm/{self.joint}/goal "
                f"(std_msgs/Float64, rad) to the commander, or steer this servo directly after `ros2 param set "
                f"{self.get_fully_qualified_name()} reference_source topic`")
        self._topic_reference = value

    def _on_torque_reference(self, msg: Float64) -> None:
        value = float(msg.data)
        if self.params.torque_source != "topic":
            self.get_logger().warning(f"/ddarm/{self.joint}/torque_reference {value:g} Nm ignored: torque_source "
                                      f"is {self.params.torque_source!r}")
            return
        if not math.isfinite(value):
            self.errors.error("torque_reference", f"refused /ddarm/{self.joint}/torque_reference {value!r} Nm: "
                                                  f"must be finite; keeping {self._torque_demand_nm:g} Nm",
                              throttle=False)
            return
        self._torque_demand_nm = value

    def _on_clock(self, msg: ClockMsg) -> None:
        t = stamp_ns(msg.clock)
        self._heard_simulator(t, self._clock_ns)
        self._clock_ns = t
        if t >= self._next_status_ns:
            self._next_status_ns = t + round(self.params.status_period_s * 1e9)
            self._publish_status(t)
        if self._measurement is None or t <= self._answered_ns:
            return
        # stale when no joint state arrived, not when the ticks wait for another input (a joint
        # state buffered behind a late demand is not answered yet, but it is there)
        if t - self._newest_state_ns > (self.params.stale_periods + 0.5) * self._period_ns:
            # joint states stopped: answer the clock's tick from the old measurement; the servo
            # sees the stamp did not advance, declares the joint stale and holds
            m = self._measurement
            self._answer(t, m[0], m[1], m[2], m[3], self._latest_current_a, self._latest_reference,
                         self._latest_torque_nm)

    # ---------------------------------------------------------------- lockstep
    def _input(self, name: str, buffer: dict, k: int, latest):
        """(ready, value) of one input for tick k: its stamped value, or — when nothing of it has
        arrived for more than stale_periods periods — the latest value, logged as missing."""
        if k in buffer:
            self._last_seen[name] = k
            return True, buffer[k]
        last = self._last_seen[name]
        since = k - (last if last is not None else self._first_stamp)
        if since <= self.params.stale_periods * self._period_ns:
            return False, None
        self.errors.error(name, f"{self.joint}: no {name} stamped {k} ns (none for {since / 1e6:g} ms); "
                                f"answering with the last one")
        return True, latest

    def _try_answer(self) -> None:
        if not self._joint_states:
            return
        if self.pub_stamped is None:
            # not ready: nothing can be answered yet, keep only the newest tick
            newest = max(self._joint_states)
            self._joint_states = {newest: self._joint_states[newest]}
            return
        k = max(self._joint_states)
        ok, current = self._input("phase_currents", self._currents, k, self._latest_current_a)
        if not ok:
            return
        reference = self._latest_reference
        if self.params.reference_source == "commander":
            # references that stopped (a commander gone) leave the joint at the last reference
            # position, at rest: its velocity and acceleration would drive it on
            held = None if reference is None else (reference[0], 0.0, 0.0)
            ok, reference = self._input("commander references", self._references, k, held)
            if not ok:
                return
        demand = self._torque_demand_nm
        if self.servo.mode in _DEMAND_MODES and self.params.torque_source == "commander":
            ok, demand = self._input("commander torque references", self._demands, k, self._torque_demand_nm)
            if not ok:
                return
        torque = self._latest_torque_nm
        if self.servo.mode is Mode.TORQUE:
            ok, torque = self._input("torque estimates", self._torques, k, None)
            if not ok:
                return
            if torque is None:
                self.get_logger().error(f"{self.joint}: torque mode without torque estimates; holding")
                self._set_mode_parameter(Mode.HOLD)
                torque = self._latest_torque_nm
        position, velocity, q = self._joint_states[k]
        self._torque_demand_nm = demand
        self._answer(k, k, position, velocity, q, current, reference, torque)

    def _answer(self, k: int, measured_ns: int, position: float, velocity: float, q: np.ndarray,
                current_a: float, reference, torque_nm: float) -> None:
        """Answer tick k (ns) exactly once, from a measurement stamped ``measured_ns``."""
        self._answered_ns = k
        for buffer in (self._joint_states, self._currents, self._references, self._torques, self._demands):
            for s in [s for s in buffer if s <= k]:
                del buffer[s]
        self._measurement = (measured_ns, position, velocity, q)
        self._latest_current_a = current_a
        self._latest_torque_nm = torque_nm
        if reference is not None:
            self._latest_reference = reference
        if self._sample_ns is None or k - self._sample_ns >= self._period_ns - self._period_ns // 100:
            self._sample(k, measured_ns, position, velocity, q, current_a, reference, torque_nm)
        self._publish(k)

    def _sample(self, k, measured_ns, position, velocity, q, current_a, reference, torque_nm) -> None:
        """One servo period (a new command is computed every period_s; ticks between hold it)."""
        self._sample_ns = k
        if (q.size and self.params.schedule_gains
                and (self._scheduled_q is None
                     or np.max(np.abs(q - self._scheduled_q)) >= self.params.schedule_step_rad)):
            if self.servo.set_configuration(q) is None:
                self._scheduled_q = q
            else:
                self.errors.error("configuration", f"{self.joint}: joint states {q.tolist()} outside the limits; "
                                                   f"gain schedule kept")
        if self.params.reference_source == "topic":
            if self._topic_reference is None:
                self._topic_reference = position          # no reference yet: hold where it is
            r, rd, rdd = self._topic_reference, 0.0, 0.0
        elif reference is not None:
            r, rd, rdd = reference
        else:
            r, rd, rdd = position, 0.0, 0.0
        # the phase currents give the magnitude, the sign comes from the current loop's model: the
        # drive's current lags the request by the loop's time constant (2.2 ms), so signing with
        # the last request itself is wrong around every zero crossing, a switching error inside the
        # acceleration loop that sustains a ~19 Hz limit cycle after large steps (measured: 14 mrad
        # peak to peak on joint 2 after a 0.05 rad PVA step; 0.02 mrad with the model's sign)
        signed_current = math.copysign(current_a, self._modelled_current_a)
        out = self.servo.step(k * 1e-9, position, velocity, signed_current, torque_nm, r, rd,
                              self._torque_demand_nm, reference_acceleration=rdd,
                              measurement_stamp=measured_ns * 1e-9)
        if out.reference_rejected:
            # throttled per kind of refusal (the reason without its numbers), not per value
            kind = "reference_rejected " + re.sub(r"[-+.\de]+\b", "#", out.reference_rejected)
            self.errors.error(kind, f"{self.joint}: refused reference at {k} ns: "
                                                    f"{out.reference_rejected}; keeping the last good one")
        if self._last_out is not None and out.mode is not self._last_out.mode:
            self.get_logger().warning(f"{self.joint}: mode {self._last_out.mode.value} -> {out.mode.value}"
                                      + (" (joint state stale)" if out.stale else ""))
            self._set_mode_parameter(out.mode)
        self._command_a = out.current_command_a
        loop = self.servo.loop
        decay = math.exp(-self.params.period_s / loop.time_constant_s)
        self._modelled_current_a = decay * self._modelled_current_a + (1.0 - decay) * loop.dc_gain * self._command_a
        self._last_out = out
        self._m_state.position[0] = r if out.mode is not Mode.HOLD else position + out.error
        self._m_state.velocity[0] = out.error
        self._m_state.effort[0] = out.current_command_a

    def _set_mode_parameter(self, mode: Mode) -> None:
        """Keep the ``mode`` parameter equal to the mode in force (a forced hold shows in
        ``ros2 param get``, and setting ``position`` again afterwards is a real change)."""
        if self.servo.mode is not mode:
            self.servo.set_mode(mode)
        if self.params.mode != mode.value:
            self.set_parameters([Parameter("mode", value=mode.value)])

    def _publish(self, k: int) -> None:
        stamp = to_stamp(k)
        m = self._m_stamped
        m.header.stamp = stamp
        m.effort[0] = self._command_a
        self.pub_stamped.publish(m)
        self.pub_float.publish(Float64(data=self._command_a))
        self._m_state.header.stamp = stamp
        self.pub_state.publish(self._m_state)
        self.answered += 1

    def _publish_status(self, t: int, waiting_s: float | None = None) -> None:
        """``waiting_s``: wall seconds the simulator has been silent (None: it talks)."""
        out = self._last_out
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
    ns = default_namespace(sys.argv if args is None else args, "joint", "/ddarm/{}")
    return run(lambda: ServoNode(**({"namespace": ns} if ns else {})), args)


if __name__ == "__main__":
    raise SystemExit(main())
