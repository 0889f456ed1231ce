"""The estimator node as a process over DDS, fed by the test publisher (estimator_testpub.py)."""
from __future__ import annotations

import math
import signal
import time

import estimator_synthetic as synthetic
import numpy as np
import pytest
import rclpy
import yaml
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from estimator_testpub import MALFORMED_TICKS, UNMATCHED_TICKS
from estimator_testutil import (  # noqa: F401
    JOINTS,
    chains,
    is_nan_tick,
    ros_domain,
    start_node,
    start_publisher,
    tick_sample,
)
from rcl_interfaces.srv import SetParameters
from rclpy.experimental import EventsExecutor
from rclpy.parameter import Parameter
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64

from ddarm_torque_estimator.calibration import CalibrationData, fit_calibration
from ddarm_torque_estimator.estimator import TorqueEstimator, load_calibrations, save_calibrations

pytestmark = pytest.mark.integration
JOINTS_PARAM = "[joint2, joint3]"
SEED = 7
DISCOVERY_TIMEOUT_S = 30.0


@pytest.fixture(scope="module")
def calibration_file(tmp_path_factory):
    """A calibration fitted from a synthetic calibration run of each chain (another seed than the stream)."""
    out = {}
    for k, (joint, chain) in enumerate(chains().items()):
        run = synthetic.calibration_run(chain, np.random.default_rng(100 + k))
        data = CalibrationData(run.rotor_angle_rad, run.adc_counts, run.applied_torque_nm, run.zero_current_adc)
        out[joint] = fit_calibration(data, chain.motor, chain.sensors, joint).calibration
    path = tmp_path_factory.mktemp("cal") / "calibration.yaml"
    save_calibrations(path, out)
    return path


class Listener:
    """The test's own subscriber node (its own context in the test's domain)."""

    def __init__(self, domain_id: int):
        self.ctx = rclpy.Context()
        rclpy.init(context=self.ctx, domain_id=domain_id)
        self.node = rclpy.create_node("estimator_test_listener", context=self.ctx)
        self.executor = EventsExecutor(context=self.ctx)
        self.executor.add_node(self.node)
        self.estimates: list[JointState] = []
        self.per_joint: dict[str, list[float]] = {j: [] for j in JOINTS}
        self.status: list[DiagnosticArray] = []
        self.node.create_subscription(JointState, "/ddarm/torque_estimates", self.estimates.append, 1000)
        for j in JOINTS:
            self.node.create_subscription(Float64, f"/ddarm/{j}/torque_estimate",
                                          lambda m, j=j: self.per_joint[j].append(m.data), 1000)
        self.node.create_subscription(DiagnosticArray, "/ddarm/estimator/status", self.status.append, 100)

    def spin_until(self, predicate, timeout: float, what: str) -> None:
        deadline = time.monotonic() + timeout
        while not predicate():
            if time.monotonic() > deadline:
                raise AssertionError(f"timed out after {timeout} s waiting for {what}")
            self.executor.spin_once(timeout_sec=0.02)

    def wait_for_node(self) -> None:
        self.spin_until(lambda: self.node.count_publishers("/ddarm/torque_estimates") > 0
                        and self.node.count_publishers("/ddarm/estimator/status") > 0, DISCOVERY_TIMEOUT_S,
                        "the estimator node's publishers")
        # our readers seeing its writers does not mean its writers have matched our readers (a volatile
        # estimate published in between is lost, and the test then waits for it forever, as it did
        # on CI): a status received proves its participant has matched this listener's readers, which
        # were announced before the status reader
        seen = len(self.status)
        self.spin_until(lambda: len(self.status) > seen, DISCOVERY_TIMEOUT_S, "a status from the node")

    def last_status(self) -> dict[str, tuple[int, str, dict[str, str]]]:
        return {s.name: (s.level, s.message, {kv.key: kv.value for kv in s.values}) for s in self.status[-1].status}

    def set_parameter(self, name: str, value: str):
        client = self.node.create_client(SetParameters, "/ddarm/estimator/set_parameters")
        self.spin_until(client.service_is_ready, DISCOVERY_TIMEOUT_S, "the parameter service")
        future = client.call_async(SetParameters.Request(
            parameters=[Parameter(name, Parameter.Type.STRING, value).to_parameter_msg()]))
        self.spin_until(future.done, 10.0, "the parameter service's answer")
        return future.result().results[0]

    def close(self) -> None:
        self.executor.shutdown()
        self.node.destroy_node()
        rclpy.shutdown(context=self.ctx)


@pytest.fixture
def listener(ros_domain):
    lst = Listener(ros_domain.domain_id)
    yield lst
    lst.close()


def stamp_tick(msg: JointState) -> int:
    return (msg.header.stamp.sec * 10**9 + msg.header.stamp.nanosec) // 1_000_000


def core_estimates(calibration_path, ticks) -> dict[int, dict[str, float]]:
    """What the node must publish for each tick: the core on the same samples (no holding)."""
    cals = load_calibrations(calibration_path)
    the_chains = chains()
    est = {j: TorqueEstimator(cals[j], the_chains[j].sensors) for j in JOINTS}
    out = {}
    for k in ticks:
        s = tick_sample(k, SEED, the_chains)
        out[k] = {j: float(est[j].estimate(s.adc_counts[j], np.array(s.resolver_rad[j])).torque_nm) for j in JOINTS}
    return out


def _warmup(listener, pub) -> int:
    """The publisher's warm-up ticks (``--warmup``): the measured ticks start after them."""
    listener.spin_until(lambda: "warmup" in pub.output(), DISCOVERY_TIMEOUT_S, "the publisher's warm-up")
    return int(pub.output().split("warmup ")[1].split()[0])


def test_estimates_equal_the_core_and_the_known_torque(ros_domain, listener, calibration_file, tmp_path):
    ticks = 600
    node = start_node(ros_domain, tmp_path / "node.log", calibration_file=calibration_file, joints=JOINTS_PARAM)
    try:
        listener.wait_for_node()
        # warm-up ticks until an estimate comes back: then every reader of the node hears the publisher
        pub = start_publisher(ros_domain, tmp_path / "pub.log", ticks, SEED, "good", warmup=True)
        warmup = _warmup(listener, pub)
        measured = range(warmup, warmup + ticks)
        listener.spin_until(lambda: sum(stamp_tick(m) >= warmup for m in listener.estimates) >= ticks, 60.0,
                            f"{ticks} estimates")
        assert pub.wait(30.0) == 0, pub.output()
        listener.spin_until(lambda: listener.status and int(listener.last_status()["/ddarm/estimator"][2]["published"])
                            >= ticks, 5.0, "a status after the stream")
        # transient local: a reader that matches late (a torque servo under load) still gets the
        # writer's last qos_depth estimates from its history, here every measured tick
        late, published = [], len(listener.estimates)      # the warm-up's estimates are in the history too
        listener.node.create_subscription(JointState, "/ddarm/torque_estimates", late.append, QoSProfile(
            depth=published, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL))
        listener.spin_until(lambda: len(late) >= published, 10.0, "the history of the estimates")
        assert [stamp_tick(m) for m in late][-ticks:] == list(measured)
    finally:
        assert node.stop(signal.SIGINT) == 0, node.output()
    got = {stamp_tick(m): m for m in listener.estimates if stamp_tick(m) >= warmup}
    assert sorted(got) == list(measured), "one estimate per tick, stamped with the tick's stamp"
    expected = core_estimates(calibration_file, measured)
    the_chains = chains()
    worst = 0.0
    for k, msg in got.items():
        assert list(msg.name) == list(JOINTS)
        s = tick_sample(k, SEED, the_chains)
        for i, j in enumerate(JOINTS):
            # the node adds nothing numerically: the core on the same sample, to rounding
            assert msg.effort[i] == pytest.approx(expected[k][j], abs=1e-9)
            worst = max(worst, abs(msg.effort[i] - s.torque_nm[j]))
    # Against the known torque: the synthetic-chain calibration reaches max|err| < 6 % of the mean
    # load (TORQUE_ESTIMATOR.md §3), worst near zero torque where the dead band sits: 3 Nm = 5 % of 60 Nm.
    assert worst < 3.0, f"worst error {worst:.2f} Nm"
    # the Float64 duplicate every monitor_period_s (10 ms of stamps; the stream is 1 kHz), counted from
    # the first estimate (a warm-up tick): ticks first, first + 10, ...
    first = min(stamp_tick(m) for m in listener.estimates)
    for i, j in enumerate(JOINTS):
        ordered = [got[k].effort[i] for k in measured if (k - first) % 10 == 0]
        assert listener.per_joint[j][-len(ordered):] == ordered, f"/ddarm/{j}/torque_estimate: same values in order"
    level, message, values = listener.last_status()["/ddarm/estimator"]
    assert level == DiagnosticStatus.OK and values["calibrated"] == "true", message
    # only a warm-up tick can have reached some of the node's readers and not all (never a measured one)
    assert int(values["unmatched_dropped"]) < warmup and values["malformed"] == "0"


def test_bad_input_is_logged_held_and_never_nan(ros_domain, listener, calibration_file, tmp_path):
    ticks = 400
    lost = set(UNMATCHED_TICKS) | set(MALFORMED_TICKS)
    node = start_node(ros_domain, tmp_path / "node.log", calibration_file=calibration_file, joints=JOINTS_PARAM)
    try:
        listener.wait_for_node()
        pub = start_publisher(ros_domain, tmp_path / "pub.log", ticks, SEED, "bad", warmup=True)
        warmup = _warmup(listener, pub)
        assert warmup < min(lost), "the bad ticks must come after the warm-up"
        listener.spin_until(lambda: sum(stamp_tick(m) >= warmup for m in listener.estimates) >= ticks - len(lost),
                            60.0, "the matched estimates")
        assert pub.wait(30.0) == 0, pub.output()
        warm_estimated = sum(stamp_tick(m) < warmup for m in listener.estimates)

        def counters():
            return listener.status and listener.last_status()["/ddarm/estimator"][2]
        listener.spin_until(lambda: counters() and counters()["published"] == str(ticks - len(lost) + warm_estimated),
                            5.0, "a status after the stream")
        assert node.popen.poll() is None, "the node keeps running"
    finally:
        assert node.stop(signal.SIGINT) == 0, node.output()
    got = {stamp_tick(m): list(m.effort) for m in listener.estimates if stamp_tick(m) >= warmup}
    assert sorted(got) == sorted(set(range(warmup, warmup + ticks)) - lost), \
        "unmatched and malformed ticks are not estimated"
    assert all(math.isfinite(v) for e in got.values() for v in e), "no NaN published"
    expected = core_estimates(calibration_file, sorted(got))
    order = sorted(got)
    nan_ticks = [k for k in order if is_nan_tick(k)]
    assert nan_ticks
    for prev, k in zip(order, order[1:]):
        if is_nan_tick(k):
            assert got[k][0] == got[prev][0], f"tick {k}: joint2 holds the last good value"
        else:
            assert got[k][0] == pytest.approx(expected[k]["joint2"], abs=1e-9)
        assert got[k][1] == pytest.approx(expected[k]["joint3"], abs=1e-9), "joint3 is unaffected"
    values = listener.last_status()["/ddarm/estimator"][2]
    # each half-tick-late phase message leaves two incomplete stamps; a malformed one leaves one
    # (plus the warm-up ticks that reached some of the node's readers and not all)
    assert values["unmatched_dropped"] == str(2 * len(UNMATCHED_TICKS) + len(MALFORMED_TICKS) + warmup - warm_estimated)
    assert values["malformed"] == str(len(MALFORMED_TICKS))
    joint2 = listener.last_status()["/ddarm/estimator/joint2"][2]
    assert joint2["faults_nonfinite"] == str(len(nan_ticks))
    log = node.output()
    for text in ("non-finite current or angle", "never matched", "dropped malformed message"):
        assert text in log, f"{text!r} logged"


def _write_bad(path, source, edit) -> None:
    data = yaml.safe_load(source.read_text())
    edit(data["joints"]["joint2"])
    path.write_text(yaml.safe_dump(data))


BAD_FILES = {
    "missing harmonic field": (lambda j: j["ripple"][0].pop("amplitude"), "joints.joint2.ripple[0].amplitude"),
    "wrong type": (lambda j: j.update(kt_positive_nm_per_a="seven"), "joints.joint2.kt_positive_nm_per_a"),
    "harmonics not a list": (lambda j: j.update(ripple={"per_revolution": 18}), "joints.joint2.ripple"),
}


@pytest.mark.parametrize("case", sorted(BAD_FILES))
def test_malformed_calibration_refuses_to_start(ros_domain, calibration_file, tmp_path, case):
    edit, field = BAD_FILES[case]
    bad = tmp_path / "bad.yaml"
    _write_bad(bad, calibration_file, edit)
    node = start_node(ros_domain, tmp_path / "node.log", calibration_file=bad, joints=JOINTS_PARAM)
    assert node.wait(20.0) == 2
    out = node.output()
    assert "not starting" in out and str(bad) in out and field in out, out


def test_missing_calibration_file_refuses_to_start(ros_domain, tmp_path):
    node = start_node(ros_domain, tmp_path / "node.log", calibration_file=tmp_path / "none.yaml",
                      joints=JOINTS_PARAM)
    assert node.wait(20.0) == 2
    assert "cannot read" in node.output()


def test_uncalibrated_says_so_and_a_bad_reload_is_refused(ros_domain, listener, calibration_file, tmp_path):
    bad = tmp_path / "bad.yaml"
    _write_bad(bad, calibration_file, BAD_FILES["missing harmonic field"][0])
    node = start_node(ros_domain, tmp_path / "node.log", calibration_file=bad, allow_uncalibrated="true",
                      joints=JOINTS_PARAM)
    try:
        listener.wait_for_node()
        listener.spin_until(lambda: listener.status, 10.0, "a status")
        level, message, values = listener.last_status()["/ddarm/estimator"]
        assert level == DiagnosticStatus.WARN and message.startswith("UNCALIBRATED") and values["calibrated"] == "false"
        assert "joints.joint2.ripple[0].amplitude" in message
        pub = start_publisher(ros_domain, tmp_path / "pub.log", 200, SEED, "good", warmup=True)
        warmup = _warmup(listener, pub)
        listener.spin_until(lambda: sum(stamp_tick(m) >= warmup for m in listener.estimates) >= 200, 60.0,
                            "the uncalibrated estimates")
        assert pub.wait(30.0) == 0
        assert all(math.isfinite(v) for m in listener.estimates for v in m.effort)

        result = listener.set_parameter("calibration_file", str(calibration_file))
        assert result.successful, result.reason
        n = len(listener.status)
        listener.spin_until(lambda: len(listener.status) > n + 1, 5.0, "a status after the reload")
        assert listener.last_status()["/ddarm/estimator"][2]["calibrated"] == "true"

        result = listener.set_parameter("calibration_file", str(bad))
        assert not result.successful and "joints.joint2.ripple[0].amplitude" in result.reason
        n = len(listener.status)
        listener.spin_until(lambda: len(listener.status) > n + 1, 5.0, "a status after the refusal")
        level, _, values = listener.last_status()["/ddarm/estimator"]
        assert values["calibrated"] == "true" and values["calibration"] == str(calibration_file)
        assert node.popen.poll() is None
    finally:
        assert node.stop(signal.SIGINT) == 0, node.output()
    assert "running UNCALIBRATED" in node.output() and "parameter change refused" in node.output()


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM])
def test_node_stops_on_signal(ros_domain, listener, calibration_file, tmp_path, sig):
    """The EventsExecutor's spin() would ignore the signal (docs/RUNTIME_NOTES.md §3); the spin_once loop must not."""
    node = start_node(ros_domain, tmp_path / "node.log", calibration_file=calibration_file, joints=JOINTS_PARAM)
    listener.wait_for_node()
    start = time.monotonic()
    assert node.stop(sig, timeout=5.0) == 0
    assert time.monotonic() - start < 5.0


def test_the_node_reports_its_readers_matches_for_the_lockstep_start(ros_domain, listener, calibration_file, tmp_path):
    """/ddarm/estimator/subscriptions (latched, on change): 0 publishers matched for each sensor
    topic while nobody publishes them, then 1 each once the test's writers exist and the node's
    readers have matched them (what the simulator waits for before tick 0, not only the graph's
    view of the subscriptions)."""
    from ddarm_description.ros_node import LATCHED
    reports = []
    listener.node.create_subscription(
        DiagnosticArray, "/ddarm/estimator/subscriptions",
        lambda m: reports.append({kv.key: int(kv.value) for s in m.status for kv in s.values}), LATCHED)
    node = start_node(ros_domain, tmp_path / "node.log", calibration_file=calibration_file, joints=JOINTS_PARAM)
    try:
        listener.spin_until(lambda: reports, DISCOVERY_TIMEOUT_S, "the first match report")
        assert reports[0] == {"/ddarm/joint_states": 0, "/ddarm/phase_currents": 0}
        writers = [listener.node.create_publisher(JointState, t, 10)
                   for t in ("/ddarm/joint_states", "/ddarm/phase_currents")]
        listener.spin_until(lambda: reports[-1] == {"/ddarm/joint_states": 1, "/ddarm/phase_currents": 1},
                            DISCOVERY_TIMEOUT_S, "a report of both readers matched")
        assert all(w.get_subscription_count() == 1 for w in writers)
    finally:
        assert node.stop(signal.SIGINT) == 0, node.output()
