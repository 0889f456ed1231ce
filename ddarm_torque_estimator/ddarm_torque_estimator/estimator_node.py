"""`ddarm_torque_estimator estimator_node`: joint torque from the phase currents, every tick.

Node ``/ddarm/estimator`` (docs/INTERFACES.md). Subscribes ``/ddarm/joint_states`` (resolver angle)
and ``/ddarm/phase_currents`` (every joint's raw ADC counts in ``position``, by name), matches them by
stamp (``matcher.StampMatcher``: a tick is estimated only when both have delivered that stamp),
runs the core (``estimator.TorqueEstimator``) and publishes ``/ddarm/<joint>/torque_estimate``
(Float64) and ``/ddarm/torque_estimates`` (JointState, stamp = the phase currents' stamp), plus
``/ddarm/estimator/status`` (DiagnosticArray) every ``status_period_s``.

Policies:
- Calibration: ``calibration_file`` is loaded at start-up; a missing or malformed file, a joint
  missing from it, or a motor that is not the joint's refuses the start (exit 2) unless
  ``allow_uncalibrated`` (then the catalogue calibration is used and the status says UNCALIBRATED).
  A changed ``calibration_file`` is loaded at once; a bad one is refused and the node keeps its
  current calibration.
- Faults (non-finite input, KCL residual above threshold, saturated ADC): the joint's last good
  estimate is published again (0 Nm before the first good one), never NaN; the status flags the
  joint as holding and counts the faults.
- Malformed messages (wrong array lengths, joints missing) are dropped, logged and counted;
  an incomplete stamp set is dropped and counted once ``match_window`` newer stamps have arrived.

Runs on the EventsExecutor driven by ``spin_once(timeout)``; its ``spin()`` ignores SIGINT in
rclpy 7.1.6 (docs/RUNTIME_NOTES.md §3).
"""
from __future__ import annotations

import logging
import os
import sys
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64

from ddarm_description import load_arm
from ddarm_description import topics as T
from ddarm_description.ros_node import MatchReport, StartupError, ThrottledErrors, run_node
from ddarm_description.ros_parameters import declare, on_change

from .estimator import (
    FAULT_NONFINITE,
    FAULT_RESIDUAL,
    FAULT_SATURATED,
    Calibration,
    CalibrationError,
    ResidualPersistence,
    TorqueEstimator,
    load_calibrations,
    uncalibrated,
)
from .matcher import StampMatcher
from .parameters import EstimatorParameters

NODE_NAME = "estimator"
NAMESPACE = T.NAMESPACE
PACKAGE = "ddarm_torque_estimator"
SPIN_TIMEOUT_S = 0.1
JOINT_STATES_KEY = "joint_states"
PHASE_CURRENTS_KEY = "phase_currents"
FAULT_NAMES = ((FAULT_NONFINITE, "nonfinite"), (FAULT_RESIDUAL, "residual"), (FAULT_SATURATED, "saturated"))


def resolve_calibration_path(name: str) -> Path:
    """A bare file name is a shipped calibration (share/<package>/config); any path is used as given."""
    if os.sep in name:
        return Path(name)
    from ament_index_python.packages import PackageNotFoundError, get_package_share_directory

    try:
        return Path(get_package_share_directory(PACKAGE)) / "config" / name
    except PackageNotFoundError:
        return Path(name)


@dataclass
class _Joint:
    """Per-joint estimator state."""
    name: str
    calibration: Calibration
    """As in force (the node's residual-threshold override applied)."""
    calibrated: bool
    last_good_nm: float = 0.0
    holding: bool = False
    held_in_a_row: int = 0
    faults: dict[str, int] | None = None
    period_faults: int = 0
    last_residual_a: float = 0.0
    period_max_residual_a: float = 0.0
    persistence: ResidualPersistence | None = None
    publisher: Any = None


class NameIndex:
    """Where each wanted name sits in a message's ``name`` list (None: one is missing), kept for the
    last list seen: every tick's message carries the same names."""

    def __init__(self, wanted) -> None:
        self.wanted = tuple(wanted)
        self._names: tuple[str, ...] | None = None
        self._index: list[int] | None = None

    def __call__(self, names) -> list[int] | None:
        names = tuple(names)
        if names != self._names:
            self._names = names
            self._index = [names.index(n) for n in self.wanted] if set(self.wanted) <= set(names) else None
        return self._index


class EstimatorNode(Node):
    """Stamp matching, estimation and publication; see the module docstring for the policies."""

    def __init__(self, **kwargs: Any):
        super().__init__(NODE_NAME, namespace=NAMESPACE, **kwargs)
        try:
            self.params = declare(self, EstimatorParameters)
            arm = load_arm(self.params.arm)
            self._motors, self._sensors = arm.joint_motors(self.params.joints), arm.catalogue.sensors
        except ValueError as exc:
            raise StartupError(str(exc)) from None
        # The core logs every non-finite sample; at 1 kHz the node's throttled log replaces that.
        logging.getLogger("ddarm_torque_estimator.estimator").setLevel(logging.CRITICAL)
        p = self.params
        # as loaded, before the residual-threshold override (re-applied on every parameter change)
        self._loaded, self._calibration_note = self._load(p)
        self._joints = {j: _Joint(j, self._in_force(self._loaded[j][0], p), self._loaded[j][1],
                                  faults={name: 0 for _, name in FAULT_NAMES},
                                  persistence=ResidualPersistence(p.residual_persistence_samples))
                       for j in p.joints}
        self._estimator = self._stack(p)
        on_change(self, lambda: self.params, self._apply)

        def qos_with(durability: DurabilityPolicy) -> QoSProfile:
            return QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=p.qos_depth,
                              reliability=ReliabilityPolicy.RELIABLE, durability=durability)
        qos = qos_with(DurabilityPolicy.VOLATILE)
        self._matcher = StampMatcher((JOINT_STATES_KEY, PHASE_CURRENTS_KEY), p.match_window)
        self._joint_index = NameIndex(p.joints)
        self._phase_index = NameIndex([n for j in p.joints for n in T.phase_names(j)])
        self._malformed = 0
        self._published = 0
        self._period = {"malformed": 0, "dropped": 0, "busy_s": 0.0, "max_s": 0.0, "count": 0}
        self._next_monitor_ns = 0
        self.errors = ThrottledErrors(self)
        for joint in self._joints.values():
            joint.publisher = self.create_publisher(Float64, T.TORQUE_ESTIMATE.name_for(joint.name), qos)
        # transient local: a torque servo waits for every stamp, so one whose reader matches a moment
        # late gets the first estimates from the history (docs/INTERFACES.md)
        self._estimates_pub = self.create_publisher(JointState, T.TORQUE_ESTIMATES.name,
                                                    qos_with(DurabilityPolicy.TRANSIENT_LOCAL))
        self._status_pub = self.create_publisher(DiagnosticArray, T.ESTIMATOR_STATUS.name, qos)
        readers = {T.JOINT_STATES.name: self.create_subscription(JointState, T.JOINT_STATES.name,
                                                                 self._on_joint_states, qos),
                   T.PHASE_CURRENTS.name: self.create_subscription(JointState, T.PHASE_CURRENTS.name,
                                                                   self._on_phase_currents, qos)}
        # the simulator's lockstep start waits for these matches, not only for the subscriptions
        self.matches = MatchReport(self, T.ESTIMATOR_SUBSCRIPTIONS.name, lambda: readers)
        self.create_timer(p.status_period_s, self._publish_status)
        state = "calibrated" if all(j.calibrated for j in self._joints.values()) else "UNCALIBRATED"
        self.get_logger().info(f"estimating {', '.join(p.joints)} ({state}: {self._calibration_note})")

    # ------------------------------------------------------------------ calibration
    def _load(self, p: EstimatorParameters, *, startup: bool = True) -> tuple[dict[str, tuple[Calibration, bool]], str]:
        """{joint: (calibration, calibrated?)} and a note for the status. Raises StartupError when the
        file cannot serve every joint, unless uncalibrated running is allowed at start-up."""
        path = resolve_calibration_path(p.calibration_file)
        problem = None
        try:
            loaded = load_calibrations(path)
            missing = [j for j in p.joints if j not in loaded]
            if missing:
                problem = f"{path}: no calibration for joint {missing} (has {sorted(loaded)})"
            for j in p.joints:
                c = loaded.get(j)
                if c is not None and (c.motor != self._motors[j].name or c.pole_pairs != self._motors[j].pole_pairs):
                    problem = (f"{path}: joint {j} is calibrated for motor {c.motor} ({c.pole_pairs} pole pairs), "
                               f"the arm has {self._motors[j].name} ({self._motors[j].pole_pairs})")
        except CalibrationError as exc:
            loaded, problem = {}, str(exc)
        if problem is None:
            return {j: (loaded[j], True) for j in p.joints}, str(path)
        if not (startup and p.allow_uncalibrated):
            raise StartupError(f"calibration refused: {problem}")
        self.get_logger().error(f"{problem}; running UNCALIBRATED (allow_uncalibrated) where the file does not serve")
        out = {}
        for j in p.joints:
            usable = j in loaded and loaded[j].motor == self._motors[j].name
            out[j] = (loaded[j], True) if usable else (uncalibrated(self._motors[j], self._sensors, j), False)
        return out, problem

    @staticmethod
    def _in_force(cal: Calibration, p: EstimatorParameters) -> Calibration:
        if p.residual_threshold_a > 0.0:
            cal = cal.with_changes(residual_threshold_a=p.residual_threshold_a)
        return cal

    def _stack(self, p: EstimatorParameters) -> TorqueEstimator:
        # every joint of a tick in one call: on three joints numpy's per-call cost is most of an estimate
        return TorqueEstimator([j.calibration for j in self._joints.values()], self._sensors,
                               flow_correction=p.flow_correction, ripple_compensation=p.ripple_compensation)

    def _apply(self, new: EstimatorParameters) -> str | None:
        """A parameter change: reload the file if it changed and rebuild every estimator, or refuse
        with the reason (the node then keeps its current calibration)."""
        if new.calibration_file != self.params.calibration_file:
            try:
                loaded, note = self._load(new, startup=False)
            except StartupError as exc:
                return str(exc)
        else:
            loaded, note = self._loaded, self._calibration_note
        for j, state in self._joints.items():
            cal, ok = loaded[j]
            state.calibration, state.calibrated = self._in_force(cal, new), ok
        self._estimator = self._stack(new)
        self._loaded, self._calibration_note, self.params = loaded, note, new
        self.get_logger().info(f"parameters applied; calibration {note}")
        return None

    # ------------------------------------------------------------------ input
    def _on_joint_states(self, msg: JointState) -> None:
        index = self._joint_index(msg.name)
        if index is None or len(msg.position) != len(msg.name):
            self._malformed_input(T.JOINT_STATES.name, f"names {list(msg.name)} with {len(msg.position)} positions; "
                                  f"need every joint of {list(self.params.joints)} with a position")
            return
        position = msg.position
        self._offer(JOINT_STATES_KEY, msg, [float(position[i]) for i in index])

    def _on_phase_currents(self, msg: JointState) -> None:
        """Every joint's ADC counts of one tick, in one message: each estimated joint's three, by name."""
        index = self._phase_index(msg.name)
        if index is None or len(msg.position) != len(msg.name):
            self._malformed_input(T.PHASE_CURRENTS.name, f"names {list(msg.name)} with {len(msg.position)} ADC "
                                  f"counts in position; need <joint>/phase_a, _b, _c of every joint of "
                                  f"{list(self.params.joints)}, one count each")
            return
        counts = msg.position
        self._offer(PHASE_CURRENTS_KEY, msg, [counts[i] for i in index])

    def _malformed_input(self, topic: str, text: str) -> None:
        self._malformed += 1
        self._period["malformed"] += 1
        self.errors.error(f"malformed {topic}", f"dropped malformed message on {topic}: {text}")

    def _offer(self, key: str, msg: JointState, value: Any) -> None:
        stamp = msg.header.stamp
        before = self._matcher.dropped
        complete = self._matcher.add(key, stamp.sec * 1_000_000_000 + stamp.nanosec, value)
        if self._matcher.dropped != before:
            self._period["dropped"] += self._matcher.dropped - before
            self.errors.error("unmatched", f"dropped {self._matcher.dropped} stamp(s) so far that never matched on "
                            f"both topics (joint_states and the phase currents of {list(self.params.joints)})")
        if complete is not None:
            self._estimate(msg.header.stamp, complete)

    # ------------------------------------------------------------------ estimation
    def _estimate(self, stamp: Any, sample: dict[str, Any]) -> None:
        start = time.perf_counter()
        angles = sample[JOINT_STATES_KEY]
        out = JointState()
        out.header.stamp = stamp
        out.name = list(self.params.joints)
        efforts = []
        stamp_ns = stamp.sec * 1_000_000_000 + stamp.nanosec
        monitor_ns = round(self.params.monitor_period_s * 1e9)
        # the per-joint Float64 duplicates (for ros2 topic echo) are off the tick path: each costs as
        # much as a joint's estimate
        monitor = stamp_ns >= self._next_monitor_ns or stamp_ns < self._next_monitor_ns - monitor_ns
        if monitor:
            self._next_monitor_ns = stamp_ns + monitor_ns
        est = self._estimator.estimate(np.array(sample[PHASE_CURRENTS_KEY], dtype=float).reshape(-1, 3),
                                       np.array(angles, dtype=float))
        faults, residuals, torques = est.fault.tolist(), est.residual_a.tolist(), est.torque_nm.tolist()
        for k, (name, joint) in enumerate(self._joints.items()):
            fault = joint.persistence.confirm(faults[k])
            residual = residuals[k]
            joint.last_residual_a = residual
            joint.period_max_residual_a = max(joint.period_max_residual_a, abs(residual))
            if fault:
                joint.holding = True
                joint.held_in_a_row += 1
                joint.period_faults += 1
                for bit, label in FAULT_NAMES:
                    if fault & bit:
                        joint.faults[label] += 1
                self.errors.error(f"fault {name}", f"{name}: {self._fault_text(fault)} at stamp "
                                f"{stamp.sec}.{stamp.nanosec:09d}; publishing the last good estimate "
                                f"{joint.last_good_nm:.3f} Nm")
            else:
                joint.holding = False
                joint.held_in_a_row = 0
                joint.last_good_nm = torques[k]
            value = joint.last_good_nm
            efforts.append(value)
            if monitor:
                joint.publisher.publish(Float64(data=value))
        out.effort = efforts
        self._estimates_pub.publish(out)
        self._published += 1
        busy = time.perf_counter() - start
        p = self._period
        p["busy_s"] += busy
        p["max_s"] = max(p["max_s"], busy)
        p["count"] += 1

    @staticmethod
    def _fault_text(fault: int) -> str:
        return ", ".join({"nonfinite": "non-finite current or angle", "residual": "KCL residual above threshold",
                          "saturated": "ADC at a rail"}[label] for bit, label in FAULT_NAMES if fault & bit)

    # ------------------------------------------------------------------ status
    def _publish_status(self) -> None:
        msg = DiagnosticArray()
        msg.header.stamp = self.get_clock().now().to_msg()
        p, m = self._period, self._matcher
        calibrated = all(j.calibrated for j in self._joints.values())
        level, text = DiagnosticStatus.OK, "calibrated"
        if not calibrated:
            level, text = DiagnosticStatus.WARN, "UNCALIBRATED: " + self._calibration_note
        if p["dropped"] or p["malformed"]:
            level = DiagnosticStatus.ERROR
            text = (f"{p['dropped']} unmatched stamp(s) dropped, "
                    f"{p['malformed']} malformed message(s) this period; " + text)
        values = {"calibrated": str(calibrated).lower(), "calibration": self._calibration_note,
                  "published": self._published, "matched": m.matched, "unmatched_dropped": m.dropped,
                  "malformed": self._malformed, "duplicates": m.duplicates, "pending": m.pending,
                  "mean_processing_us": f"{1e6 * p['busy_s'] / p['count']:.1f}" if p["count"] else "",
                  "max_processing_us": f"{1e6 * p['max_s']:.1f}" if p["count"] else ""}
        msg.status.append(_status(level, f"{NAMESPACE}/{NODE_NAME}", text, "", values))
        for name, j in self._joints.items():
            c = j.calibration
            jl, jt = DiagnosticStatus.OK, "ok"
            if j.period_faults or not j.calibrated:
                jl, jt = DiagnosticStatus.WARN, f"{j.period_faults} faulty sample(s) this period" if j.period_faults \
                    else "UNCALIBRATED"
            if j.holding:
                jl, jt = DiagnosticStatus.ERROR, f"holding last good estimate for {j.held_in_a_row} sample(s)"
            values = {"calibrated": str(j.calibrated).lower(), "motor": c.motor,
                      "estimate_nm": f"{j.last_good_nm:.4f}", "holding": str(j.holding).lower(),
                      "held_in_a_row": j.held_in_a_row, "kcl_residual_a": f"{j.last_residual_a:.4f}",
                      "max_kcl_residual_a": f"{j.period_max_residual_a:.4f}",
                      "residual_threshold_a": f"{c.residual_threshold_a:.4f}",
                      "residual_transients": str(j.persistence.transients),
                      **{f"faults_{k}": v for k, v in j.faults.items()}}
            msg.status.append(_status(jl, f"{NAMESPACE}/{NODE_NAME}/{name}", jt, name, values))
            j.period_faults = 0
            j.period_max_residual_a = 0.0
        self._period = {"malformed": 0, "dropped": 0, "busy_s": 0.0, "max_s": 0.0, "count": 0}
        self._status_pub.publish(msg)


def _status(level: int, name: str, message: str, hardware_id: str, values: dict[str, Any]) -> DiagnosticStatus:
    return DiagnosticStatus(level=level, name=name, message=message, hardware_id=hardware_id,
                            values=[KeyValue(key=k, value=str(v)) for k, v in values.items()])


def main(args: list[str] | None = None) -> int:
    """Init, spin until SIGINT/SIGTERM, shut down. Exit 2 when the node refuses to start."""
    return run_node(EstimatorNode, args, logger_name=f"{NAMESPACE.strip('/')}.{NODE_NAME}")


if __name__ == "__main__":
    sys.exit(main())
