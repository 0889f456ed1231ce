"""``ddarm_sim sim_node``: the simulated MIT arm as a ROS 2 node (docs/INTERFACES.md).

The node owns simulated time. Lockstep: each tick it publishes /clock and every sensor message
stamped t_k, then spins until a command stamped t_k has arrived from every expected servo (or a
wall-clock deadline passes), then integrates one tick. Real time: it paces ticks to the wall
clock and uses the latest commands. ROS is only the adapter: the physics is ``Simulation``.
"""
from __future__ import annotations

import math
import threading
import time

import numpy as np
import rclpy
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from rclpy.node import Node
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64
from std_srvs.srv import SetBool, Trigger

from ddarm_description import topics as T
from ddarm_description.motors import current_amplitude_a
from ddarm_description.ros_node import LATCHED as LATCHED_QOS
from ddarm_description.ros_node import QOS, StartupError, ThrottledErrors, run_node, stamp_ns, to_stamp
from ddarm_description.ros_parameters import declare, on_change

from .drive import DriveFault
from .lockstep import LockstepGate, Offer
from .parameters import JOINTS, SimNodeParameters
from .simulation import SimConfig, Simulation

FAULT_COMMAND_TIMEOUT = 4
FAULT_WATCHDOG = 8
PROGRESS_PREFIX = "progress: "
"""Start of the periodic progress log line (``progress: 12.300 s of 60 s simulated``)."""


class SimNode(Node):
    def __init__(self):
        super().__init__("sim", namespace=T.NAMESPACE)
        self.params = declare(self, SimNodeParameters)
        p = self.params
        self.sim = Simulation(SimConfig(
            arm=p.arm, seed=p.seed, physics_dt_s=p.physics_dt_s, steps_per_tick=p.steps_per_tick,
            payload_kg=p.payload_kg,
            initial_positions_rad=tuple(math.radians(v) for v in p.initial_positions_deg) or None,
            phase_sequence=p.phase_sequence,
            commutation_offsets_rad=tuple(math.radians(v) for v in p.commutation_offsets_deg)))
        if self.sim.joint_names != JOINTS:
            raise ValueError(f"sim_node drives joints {JOINTS}; arm {p.arm} has {self.sim.joint_names}")
        self.tick_ns = round(self.sim.config.tick_s * 1e9)
        self.gate = LockstepGate(JOINTS)
        self.limits = [p.absurd_command_factor * m.instantaneous_current_a for m in self.sim.motors]
        self.latest = [0.0] * len(JOINTS)
        self.last_command_wall = [None] * len(JOINTS)   # Float64 commands, for the watchdog
        self.faults_extra = [0] * len(JOINTS)
        self.rejected = [0] * len(JOINTS)
        self.timeouts = [0] * len(JOINTS)
        self.enabled = [True] * len(JOINTS)
        self.errors = ThrottledErrors(self)
        self._match_reports: dict[str, dict[str, int]] = {}   # listener report topic -> topic -> publishers
        self._recorded_ns: dict[str, int] = {}   # recorder -> newest /clock it reports written (ns)
        self._recorders_behind: set[str] = set()
        self._tick_wall = np.zeros(1 << 16)      # wall time of each lockstep tick (ring), for the log
        self.finished = False
        self._stop = threading.Event()
        self._realtime_stamps = [-1] * len(JOINTS)     # stamp of each joint's latest stamped command
        self._realtime_ticks = self._realtime_in_time = 0
        self._apply(p)

        self.pub_clock = self.create_publisher(Clock, T.CLOCK.name, QOS)
        self.pub_joints = self.create_publisher(JointState, T.JOINT_STATES.name, QOS)
        self.pub_truth = self.create_publisher(JointState, T.TRUE_JOINT_STATES.name, QOS)
        self.pub_currents = self.create_publisher(JointState, T.PHASE_CURRENTS.name, QOS)
        self.pub_drive = self.create_publisher(JointState, T.DRIVE_STATUS.name, QOS)
        self.pub_status = self.create_publisher(DiagnosticArray, T.SIM_STATUS.name, QOS)
        self.pub_rtf = self.create_publisher(Float64, T.REAL_TIME_FACTOR.name, QOS)
        for i, j in enumerate(JOINTS):
            self.create_subscription(JointState, T.CURRENT_COMMAND_STAMPED.name_for(j),
                                     lambda m, i=i: self._on_stamped(i, m), QOS)
            self.create_subscription(Float64, T.CURRENT_COMMAND.name_for(j), lambda m, i=i: self._on_float(i, m), QOS)
            self.create_service(SetBool, T.JOINT_ENABLE.name_for(j), lambda req, res, i=i: self._on_enable(i, req, res))
            self.create_service(SetBool, T.JOINT_RELEASE_BRAKE.name_for(j),
                                lambda req, res, i=i: self._on_release(i, req, res))
        self.create_service(Trigger, T.SIM_RESET.name_for(), self._on_reset)
        self.create_service(Trigger, T.SIM_RESET_FAULTS.name_for(), self._on_reset_faults)
        on_change(self, lambda: self.params, self._apply)

        self._messages()
        self._rtf_wall, self._rtf_tick = time.monotonic(), 0
        self._progress_wall = time.monotonic()
        self._status_every = max(1, round(1.0 / (p.status_rate_hz * self.sim.config.tick_s)))
        self._diag_every = max(1, round(0.1 / self.sim.config.tick_s))
        self.get_logger().info(f"simulating {p.arm} in {p.mode} mode, tick {self.sim.config.tick_s * 1e3:g} ms, "
                               f"seed {p.seed}; expecting servos for {list(p.expected_joints)}")

    # ---------------------------------------------------------------- parameters
    def _apply(self, new: SimNodeParameters) -> str | None:
        mask = lambda names: [j in names for j in JOINTS]  # noqa: E731
        try:
            self.sim.set_passive(mask(new.passive_joints), shorted=new.passive_windings == "shorted")
            self.sim.set_locked(mask(new.locked_joints), np.radians(new.fixture_velocity_deg_s))
            self._set_load(new, self.sim.time_s >= new.load_start_s)
        except ValueError as exc:
            return str(exc)
        self.gate.expected = set(new.expected_joints)
        self.params = new
        self._status_every = max(1, round(1.0 / (new.status_rate_hz * self.sim.config.tick_s)))
        return None

    def _set_load(self, p: SimNodeParameters, on: bool) -> None:
        self._load_on = on
        self.sim.set_external_torque(p.external_torque_nm if on else (0.0,) * len(JOINTS))
        self.sim.set_tip_force(p.tip_force_n if on else None)

    # ---------------------------------------------------------------- inputs
    def _valid(self, i: int, value: float, source: str) -> bool:
        if math.isfinite(value) and abs(value) <= self.limits[i]:
            return True
        self.rejected[i] += 1
        self.errors.error(f"value{i}", f"{JOINTS[i]}: rejected {source} current command {value!r} A "
                                         f"(must be finite and within ±{self.limits[i]:g} A); keeping "
                                         f"{self.latest[i]:g} A ({self.rejected[i]} rejected so far)")
        return False

    def _on_stamped(self, i: int, msg: JointState) -> None:
        joint = JOINTS[i]
        if list(msg.name) != [joint] or len(msg.effort) != 1:
            self.rejected[i] += 1
            self.errors.error(f"shape{i}", f"{joint}: rejected stamped command with names {list(msg.name)} and "
                                             f"{len(msg.effort)} efforts (need name [{joint}] and one effort)")
            return
        value = float(msg.effort[0])
        if not self._valid(i, value, "stamped"):
            return
        if self.params.mode == "realtime":
            self._take_float(i, value)
            self._realtime_stamps[i] = stamp_ns(msg.header.stamp)
            return
        verdict = self.gate.offer(joint, stamp_ns(msg.header.stamp), value)
        if verdict is Offer.ACCEPTED:
            self.latest[i] = value
            if self.faults_extra[i] & FAULT_COMMAND_TIMEOUT:
                self.faults_extra[i] &= ~FAULT_COMMAND_TIMEOUT
                self._update_enabled()
                self.get_logger().info(f"{joint}: its servo answers tick {self.gate.stamp_ns} ns; drive enabled, "
                                       f"brake released")
        elif verdict is Offer.REJOINED:
            self.get_logger().info(f"{joint}: its servo answers again (tick {stamp_ns(msg.header.stamp)} ns); lockstep "
                                   f"waits for it from tick {self.gate.stamp_ns} ns on")
        elif verdict is Offer.FUTURE:
            self.rejected[i] += 1
            self.errors.error(f"future{i}", f"{joint}: rejected command stamped {stamp_ns(msg.header.stamp)} ns, "
                                              f"ahead of the simulation ({self.gate.stamp_ns} ns)")
        elif verdict is Offer.NOT_EXPECTED:
            self._take_float(i, value)

    def _on_float(self, i: int, msg: Float64) -> None:
        if self._valid(i, float(msg.data), "Float64"):
            self._take_float(i, float(msg.data))

    def _take_float(self, i: int, value: float) -> None:
        self.latest[i] = value
        self.last_command_wall[i] = time.monotonic()
        if self.faults_extra[i] & FAULT_WATCHDOG:
            self.faults_extra[i] &= ~FAULT_WATCHDOG
            self._update_enabled()

    def _on_enable(self, i: int, req: SetBool.Request, res: SetBool.Response) -> SetBool.Response:
        self.enabled[i] = bool(req.data)
        self._update_enabled()
        res.success, res.message = True, f"{JOINTS[i]} drive {'enabled' if req.data else 'disabled (brake on)'}"
        return res

    def _on_release(self, i: int, req: SetBool.Request, res: SetBool.Response) -> SetBool.Response:
        released = self.sim.brake_released.tolist()
        released[i] = bool(req.data)
        self.sim.set_brake_released(released)
        res.success, res.message = True, f"{JOINTS[i]} brake {'released' if req.data else 'applied'} (a running " \
                                         f"drive keeps its brake open; a fault applies it)"
        return res

    def _on_reset(self, req: Trigger.Request, res: Trigger.Response) -> Trigger.Response:
        self.sim.reset()
        self._apply(self.params)
        self.gate.lost.clear()
        self.latest = [0.0] * len(JOINTS)
        res.success, res.message = True, "simulation reset to t = 0"
        return res

    def _on_reset_faults(self, req: Trigger.Request, res: Trigger.Response) -> Trigger.Response:
        self.sim.reset_faults()
        self.faults_extra = [0] * len(JOINTS)
        self.gate.lost.clear()
        self._update_enabled()
        res.success, res.message = True, "faults cleared"
        return res

    def _update_enabled(self) -> None:
        # a drive without a command stream opens its bridge, and its spring-applied brake engages
        stopped = FAULT_WATCHDOG | FAULT_COMMAND_TIMEOUT
        self.sim.set_enabled([e and not (f & stopped) for e, f in zip(self.enabled, self.faults_extra)])

    # ---------------------------------------------------------------- outputs
    def _messages(self) -> None:
        self.m_clock = Clock()
        self.m_joints = JointState(name=list(JOINTS))
        self.m_truth = JointState(name=list(JOINTS))
        self.m_currents = JointState(name=[n for j in JOINTS for n in T.phase_names(j)])
        self.m_drive = JointState(name=list(JOINTS))

    def publish(self, s) -> int:
        stamp_ns = s.tick * self.tick_ns
        stamp = to_stamp(stamp_ns)
        self.m_clock.clock = stamp
        self.pub_clock.publish(self.m_clock)
        m = self.m_joints
        m.header.stamp, m.position, m.velocity = stamp, s.position_rad.tolist(), s.velocity_rad_s.tolist()
        phases = s.phase_currents_a.tolist()
        # each servo's own current signal rides with its joint state: one message a servo waits for
        m.effort = [current_amplitude_a(joint) for joint in phases]
        self.pub_joints.publish(m)
        c = self.m_currents
        c.header.stamp = stamp
        c.position = s.phase_adc_counts.astype(float).ravel().tolist()
        c.effort = [i for joint in phases for i in joint]
        self.pub_currents.publish(c)
        t = self.m_truth
        t.header.stamp, t.position = stamp, s.true_position_rad.tolist()
        t.velocity, t.effort = s.true_velocity_rad_s.tolist(), s.motor_torque_nm.tolist()
        self.pub_truth.publish(t)
        faults = [int(f) | x for f, x in zip(s.faults, self.faults_extra)]
        if s.tick % self._status_every == 0:
            d = self.m_drive
            d.header.stamp, d.position = stamp, s.winding_temperature_c.tolist()
            d.velocity, d.effort = s.derate_factor.tolist(), [float(f) for f in faults]
            self.pub_drive.publish(d)
        if s.tick % self._diag_every == 0:
            self.pub_status.publish(self._diagnostics(s, stamp, faults))
        return stamp_ns

    def _diagnostics(self, s, stamp, faults) -> DiagnosticArray:
        out = DiagnosticArray()
        out.header.stamp = stamp
        for i, joint in enumerate(JOINTS):
            level = DiagnosticStatus.OK if faults[i] == 0 else DiagnosticStatus.ERROR
            names = [f.name for f in DriveFault if f and int(f) & faults[i]]
            if faults[i] & FAULT_COMMAND_TIMEOUT:
                names.append("COMMAND_TIMEOUT")
            if faults[i] & FAULT_WATCHDOG:
                names.append("WATCHDOG")
            out.status.append(DiagnosticStatus(
                level=level, name=f"ddarm/sim/{joint}", hardware_id=joint,
                message=", ".join(names) or ("passive" if self.sim.passive[i] else "ok"),
                values=[KeyValue(key="enabled", value=str(s.enabled[i])),
                        KeyValue(key="brake_engaged", value=str(s.brake_engaged[i])),
                        KeyValue(key="winding_temperature_c", value=f"{s.winding_temperature_c[i]:.2f}"),
                        KeyValue(key="derate_factor", value=f"{s.derate_factor[i]:.3f}"),
                        KeyValue(key="commands_rejected", value=str(self.rejected[i])),
                        KeyValue(key="lockstep_timeouts", value=str(self.timeouts[i]))]))
        out.status.append(DiagnosticStatus(level=DiagnosticStatus.OK, name="ddarm/sim", message=self.params.mode,
                                           values=[KeyValue(key="tick", value=str(s.tick)),
                                                   KeyValue(key="time_s", value=f"{s.time_s:.3f}")]))
        return out

    def _real_time_factor(self) -> None:
        now = time.monotonic()
        if now - self._rtf_wall >= 1.0:
            rtf = (self.sim.tick - self._rtf_tick) * self.sim.config.tick_s / (now - self._rtf_wall)
            self.pub_rtf.publish(Float64(data=rtf))
            self._rtf_wall, self._rtf_tick = now, self.sim.tick

    def _log_progress(self) -> None:
        period = self.params.progress_period_s
        now = time.monotonic()
        if period and now - self._progress_wall >= period:
            self._progress_wall = now
            of = f" of {self.params.duration_s:g} s" if self.params.duration_s else ""
            self.get_logger().info(f"{PROGRESS_PREFIX}{self.sim.time_s:.3f} s{of} simulated")

    # ---------------------------------------------------------------- time
    def wait_for_servos(self, executor) -> None:
        """Lockstep start: wait until every expected joint's command topic has a publisher and
        every node publishing one has a matched subscription to our joint states, so tick 0
        reaches every servo (a state published before discovery completes is lost)."""
        deadline = time.monotonic() + self.params.startup_timeout_s
        while self._running():
            missing, servers = [], set()
            for joint in self.params.expected_joints:
                infos = self.get_publishers_info_by_topic(T.CURRENT_COMMAND_STAMPED.name_for(joint))
                if not infos:
                    missing.append(joint)
                servers |= {(i.node_namespace, i.node_name) for i in infos}
            listeners = {(i.node_namespace, i.node_name)
                         for i in self.get_subscriptions_info_by_topic(T.JOINT_STATES.name)}
            # a recorder must also hear every other node's topic from tick 0 (the servos' commands,
            # the commander's references, the estimates), not only from its next graph scan
            reports = {f"{n}/{t}" for n in self.params.startup_listeners for t in ("subscriptions", "clock")}
            everything = [t for t in self._all_topics() + self._published_graph_topics() if t not in reports]
            absent = [n for n in self.params.startup_listeners
                      if not (self._listens_to(n, everything) and self._has_matched(n, everything))]
            sensors = [self.pub_joints.topic_name, self.pub_currents.topic_name]
            absent += [n for n in self.params.startup_sensor_listeners
                       if not (self._listens_to(n, sensors) and self._has_matched(n, sensors))]
            absent += [n for n in self.params.startup_state_listeners
                       if not self._listens_to(n, [self.pub_clock.topic_name, self.pub_joints.topic_name])]
            if (not missing and not absent and servers <= listeners
                    and self.pub_joints.get_subscription_count() >= len(servers)):
                return
            if time.monotonic() > deadline:
                self.get_logger().error(f"servos or listeners not discovered within "
                                        f"{self.params.startup_timeout_s:g} s (no command publisher for {missing}, "
                                        f"not subscribed: {absent}); starting anyway")
                return
            executor.spin_once(timeout_sec=0.05)

    def _all_topics(self) -> list[str]:
        """Every topic this node publishes on (not rosout, parameter events or its services')."""
        return sorted({pub.topic_name for pub in self.publishers
                       if pub.topic_name == T.CLOCK.name or pub.topic_name.startswith(T.NAMESPACE + "/")})

    def _published_graph_topics(self) -> list[str]:
        """Topics under /ddarm with a publisher somewhere in the graph now."""
        return [name for name, _ in self.get_topic_names_and_types()
                if name.startswith(T.NAMESPACE + "/") and self.count_publishers(name) > 0]

    def _has_matched(self, node: str, topics: list[str]) -> bool:
        """A listener that reports its readers' matches (the recorder and the estimator:
        ``<node>/subscriptions``) has matched every publisher of every topic; one that does not is
        taken at the graph's word."""
        report_topic = f"{node}/subscriptions"
        if not self.get_publishers_info_by_topic(report_topic):
            return True
        if report_topic not in self._match_reports:
            self._match_reports[report_topic] = {}
            self.create_subscription(DiagnosticArray, report_topic,
                                     lambda m, t=report_topic: self._on_match_report(t, m), LATCHED_QOS)
            return False
        matched = self._match_reports[report_topic]
        return all(matched.get(topic, 0) >= self.count_publishers(topic) for topic in topics)

    def _on_match_report(self, topic: str, msg: DiagnosticArray) -> None:
        self._match_reports[topic] = {v.key: int(v.value) for s in msg.status for v in s.values
                                      if v.value.isdigit()}

    def _listens_to(self, node: str, topics: list[str]) -> bool:
        namespace, _, name = node.rpartition("/")
        namespace = namespace or "/"
        return all(any((i.node_namespace, i.node_name) == (namespace, name)
                       for i in self.get_subscriptions_info_by_topic(topic)) for topic in topics)

    def step(self, executor) -> None:
        """One tick in the configured mode."""
        if not self._load_on and self.sim.time_s >= self.params.load_start_s - 1e-12:
            self._set_load(self.params, True)
        if self.params.mode == "lockstep":
            self._lockstep_tick(executor)
        else:
            self._realtime_tick(executor)
        self._real_time_factor()
        self._log_progress()
        if self.params.duration_s and self.sim.time_s >= self.params.duration_s - 1e-12:
            self.finished = True

    def _follow_recorders(self) -> None:
        """Subscribe to the written-clock report of every startup listener that has one."""
        for node in self.params.startup_listeners:
            topic = f"{node}/clock"
            if node not in self._recorded_ns and self.get_publishers_info_by_topic(topic):
                self._recorded_ns[node] = -1
                self.create_subscription(Clock, topic, lambda m, n=node: self._on_recorded(n, m), QOS)

    def _on_recorded(self, node: str, msg: Clock) -> None:
        self._recorded_ns[node] = max(self._recorded_ns[node], stamp_ns(msg.clock))
        if node in self._recorders_behind and self._recorder_lag_ticks(node) <= self.params.recorder_window_ticks:
            self._recorders_behind.discard(node)
            self.get_logger().info(f"{node} caught up; lockstep keeps within {self.params.recorder_window_ticks} "
                                   f"ticks of it again")

    def _recorder_lag_ticks(self, node: str, tick: int | None = None) -> int:
        """Ticks from what ``node`` reports written to ``tick`` (default: the tick about to be published)."""
        tick = self.sim.tick if tick is None else tick
        return (tick * self.tick_ns - self._recorded_ns[node]) // self.tick_ns

    def _wait_for_recorders(self, executor, tick: int | None = None, window: int | None = None) -> None:
        """Back-pressure: no tick more than ``recorder_window_ticks`` ahead of what every recorder has
        written, so no writer's keep-last history (100) can drop a message the recorder has not got
        (a recorder starved of CPU lost thousands otherwise). A recorder behind for longer than
        ``recorder_timeout_s`` is no longer waited for until it catches up (its bag says what it lost)."""
        window = self.params.recorder_window_ticks if window is None else window
        if not self.params.recorder_window_ticks or not self._recorded_ns:
            return
        deadline = None
        for node in self._recorded_ns:
            while (node not in self._recorders_behind and self._recorder_lag_ticks(node, tick) > window
                   and self._running()):
                now = time.monotonic()
                deadline = deadline or now + self.params.recorder_timeout_s
                if now > deadline:
                    self._recorders_behind.add(node)
                    self.get_logger().error(f"{node} is {self._recorder_lag_ticks(node, tick)} ticks behind for "
                                            f"{self.params.recorder_timeout_s:g} s; no longer waiting for it (its "
                                            f"bag may lose messages, counts.json says how many)")
                    break
                executor.spin_once(timeout_sec=0.05)

    def _lockstep_tick(self, executor) -> None:
        started = time.perf_counter()
        self._wait_for_recorders(executor)
        self.gate.open(self.publish(self.sim.sample()))
        deadline = time.monotonic() + self.params.lockstep_timeout_s
        while not self.gate.ready() and self._running():
            remaining = deadline - time.monotonic()
            if remaining <= 0.0:
                lost = sorted(self.gate.give_up())
                for joint in lost:
                    i = JOINTS.index(joint)
                    self.timeouts[i] += 1
                    self.faults_extra[i] |= FAULT_COMMAND_TIMEOUT
                    self.gate.commands[joint] = 0.0
                    self.get_logger().error(f"{joint}: no command stamped {self.gate.stamp_ns} ns within "
                                            f"{self.params.lockstep_timeout_s:g} s; drive disabled, brake engaged, "
                                            f"no longer waiting for it (until its servo answers again)")
                if lost:
                    self._update_enabled()
                break
            executor.spin_once(timeout_sec=min(remaining, 0.05))
        self._apply_watchdog(time.monotonic())
        for i, joint in enumerate(JOINTS):
            if joint in self.gate.expected:
                self.latest[i] = self.gate.commands[joint]
        self.sim.advance(self.latest)
        self._tick_wall[self.sim.tick % len(self._tick_wall)] = time.perf_counter() - started

    def _realtime_tick(self, executor) -> None:
        """Publish tick k at its wall time, give the servos until tick k+1's wall time to answer,
        then integrate with the latest commands; a tick is in time when every expected joint's
        command answers it."""
        stamp = self.publish(self.sim.sample())
        target = self._rt_start + (self.sim.tick + 1) * self.sim.config.tick_s / self.params.speed_factor
        while self._running():
            remaining = target - time.monotonic()
            if remaining <= 0.0:
                break
            executor.spin_once(timeout_sec=remaining)
        executor.spin_once(timeout_sec=0.0)
        expected = [JOINTS.index(j) for j in self.params.expected_joints]
        self._realtime_ticks += 1
        self._realtime_in_time += all(self._realtime_stamps[i] == stamp for i in expected)
        self._apply_watchdog(time.monotonic())
        self.sim.advance(self.latest)

    def _apply_watchdog(self, now: float) -> None:
        """Joints driven by Float64 commands (all of them in real time, the unexpected ones in
        lockstep) get their brake when commands stop; a new command releases it."""
        lockstep = self.params.mode == "lockstep"
        changed = False
        for i, joint in enumerate(JOINTS):
            if (lockstep and joint in self.gate.expected) or self.sim.passive[i]:
                continue
            last = self.last_command_wall[i]
            stale = last is None or now - last > self.params.watchdog_timeout_s
            if stale and not self.faults_extra[i] & FAULT_WATCHDOG:
                self.faults_extra[i] |= FAULT_WATCHDOG
                self.latest[i] = 0.0
                changed = True
                if last is not None:
                    self.get_logger().warning(f"{joint}: no command for {self.params.watchdog_timeout_s:g} s; "
                                              f"drive disabled, brake engaged until the next command")
        if changed:
            self._update_enabled()

    def _running(self) -> bool:
        return rclpy.ok() and not self._stop.is_set()

    def run(self, executor, stop) -> None:
        """The main loop (``ddarm_description.ros_node.run_node``) until ``stop`` or ``duration_s``."""
        self._stop = stop
        if self.params.mode == "lockstep":
            self.wait_for_servos(executor)
            self._follow_recorders()
        self._rt_start = self._progress_wall = time.monotonic()
        self.get_logger().info("sim running")
        while self._running() and not self.finished:
            self.step(executor)
        if self.finished:
            self.get_logger().info(f"reached duration_s = {self.params.duration_s:g} s of simulated time")
            if self.params.mode == "lockstep":
                # the run's last ticks are in every recorder's bag before the simulator says it is done
                self._wait_for_recorders(executor, self.sim.tick - 1, window=0)
        if self.params.mode == "realtime" and self._realtime_ticks:
            share = self._realtime_in_time / self._realtime_ticks
            self.get_logger().info(f"real time: {self._realtime_in_time} of {self._realtime_ticks} ticks "
                                   f"({100 * share:.2f} %) had every expected servo's command in time")
        if self.params.mode == "lockstep" and self.sim.tick > 1:
            walls = self._tick_wall[1:min(self.sim.tick, len(self._tick_wall))] * 1e3
            p50, p90, p99 = np.percentile(walls, [50, 90, 99])
            self.get_logger().info(f"lockstep tick wall time over {len(walls)} ticks: p50 {p50:.3f} ms, "
                                   f"p90 {p90:.3f} ms, p99 {p99:.3f} ms, max {walls.max():.3f} ms")

    def destroy_node(self):
        self.sim.close()
        super().destroy_node()


def _make_node() -> SimNode:
    try:
        return SimNode()
    except ValueError as exc:          # bad start-up parameters: one clear line, not a traceback
        raise StartupError(str(exc)) from None


def main(args=None) -> int:
    return run_node(_make_node, args, logger_name="ddarm.sim",
                    loop=lambda node, executor, stop: node.run(executor, stop))


if __name__ == "__main__":
    raise SystemExit(main())
