"""The servo node as its own process against FakeSim (lockstep over real DDS), tick by tick."""
from __future__ import annotations

import math
import os
import time

import numpy as np
import pytest
from control_graph_kit import FakeSim, RosSide, reserved_domain, servo_process
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64

from ddarm_control.plant import step_metrics
from ddarm_description.ros_node import QOS

pytestmark = pytest.mark.integration
DOMAIN = reserved_domain()
NODE = "/ddarm/joint2/servo"
J2 = 1          # joint2's index in the arm's joint vector


@pytest.fixture
def graph():
    g = RosSide(DOMAIN)
    yield g
    g.close()


@pytest.fixture
def servo(tmp_path):
    procs = []

    def start(**params):
        p = servo_process(tmp_path, DOMAIN, "joint2", **params)
        procs.append(p)
        return p
    yield start
    for p in procs:
        # every run also checks the clean stop: SIGINT ends the EventsExecutor loop with status 0
        assert p.stop() == 0, p.text()


def refs(fn):
    """Commander references of joint2 from fn(t) -> (r, ṙ, r̈); the other joints hold."""
    def references(t):
        r, rd, rdd = fn(t)
        return np.array([0.0, r, 0.0]), np.array([0.0, rd, 0.0]), np.array([0.0, rdd, 0.0])
    return references


def test_answers_each_tick_once_and_settles_a_step(graph, servo):
    sim = None
    step, t_step = 5.0e-4, 0.02

    def fn(t):
        return sim.q0[J2] + (step if t >= t_step else 0.0), 0.0, 0.0
    sim = FakeSim(graph, ["joint2"], references=refs(fn))
    servo(mode="position_accel", reference_source="commander")
    sim.wait_ready()
    sim.step(150)
    stamps = [a.stamp_ns for a in sim.answers["joint2"]]
    assert stamps == [k * 1_000_000 for k in range(150)], "each tick answered once, stamped like its state"
    assert sim.timeouts == 0
    graph.spin_until(lambda: sim.floats["joint2"] >= 15, 5.0)
    # the Float64 duplicate is for people: every monitor_period_s (10 ms), ticks 0, 10, ... 140
    assert sim.floats["joint2"] == 15, "the Float64 form every monitor_period_s"
    t, a, _ = sim.series("joint2")
    m = step_metrics(t, a, sim.q0[J2], step, t_step)
    # the pure-core figures for this plant (CONTROL.md §2, ideal sensors): settling 21 ms, no
    # overshoot; the node reads |i| from the phases and the sign from its request, which may
    # only move these slightly: 30 ms and 2 % are the margins
    assert m.settling_s <= 0.030 and m.overshoot_fraction < 0.02, m


def test_parameters_are_validated_and_mode_switches(graph, servo):
    sim = FakeSim(graph, ["joint2"])
    servo(mode="position", reference_source="topic")
    sim.wait_ready()
    sim.step(5)
    ok, reason = graph.set_parameter(NODE, "kp_scale", -1.0)
    assert not ok and "kp_scale" in reason and "range" in reason   # ROS range check of the declaration
    ok, reason = graph.set_parameter(NODE, "period_s", 0.0)
    assert not ok and "period_s" in reason
    ok, reason = graph.set_parameter(NODE, "mode", "fly")
    assert not ok and "mode" in reason
    ok, reason = graph.set_parameter(NODE, "joint", "joint1")
    assert not ok and "cannot change" in reason
    assert graph.get_parameter(NODE, "kp_scale") == 1.0
    assert graph.set_parameter(NODE, "kv_scale", 1.2) == (True, "")
    assert graph.set_parameter(NODE, "mode", "position_accel") == (True, "")
    assert graph.get_parameter(NODE, "mode") == "position_accel"
    sim.step(5)
    assert sim.timeouts == 0 and len(sim.answers["joint2"]) == 10


def test_mode_switch_during_motion_is_bumpless(graph, servo):
    sim = None

    def fn(t):      # a 2 Hz sine of 20 mrad: moving, but inside the linear range of both laws
        w = 2 * math.pi * 2.0
        return sim.q0[J2] + 0.02 * math.sin(w * t), 0.02 * w * math.cos(w * t), -0.02 * w * w * math.sin(w * t)
    sim = FakeSim(graph, ["joint2"], references=refs(fn))
    servo(mode="position", reference_source="commander")
    sim.wait_ready()
    sim.step(300)
    for mode in ("position_accel", "position"):
        assert graph.set_parameter(NODE, "mode", mode) == (True, "")
        sim.step(150)
    _, _, c = sim.series("joint2")
    di = np.abs(np.diff(c))
    for switch in (300, 450):
        before = di[switch - 51:switch - 1].max()
        # bound (as the core's test, CONTROL.md §3): the change across the switch is at most twice
        # the largest sample-to-sample change of the 50 ms before it
        assert di[switch - 1] <= 2.0 * before, (switch, di[switch - 1], before)


def test_every_bad_input_is_logged_and_the_servo_keeps_answering(graph, servo):
    bad_ticks = {}

    def fn(t):
        k = round(t * 1000)
        return (math.nan if k == 30 else sim.q0[J2] + (9.0 if k == 31 else 0.0)), 0.0, 0.0
    sim = FakeSim(graph, ["joint2"], references=refs(fn))
    p = servo(mode="position_accel", reference_source="commander")

    def js_hook(k, m):
        if k == 40:
            m.name = ["a", "b", "c"]                # joint2 missing
        if k == 41:
            m.position = [0.0, math.nan, 0.0]       # a non-finite reading
        if k == 42:
            m.effort = [0.0, 2.0]                   # two current amplitudes for three joints
        if k == 43:
            m.effort = [0.0, math.inf, 0.0]         # a non-finite current amplitude (throttled: not logged)
        bad_ticks[k] = True
        return True
    sim.joint_state_hook = js_hook
    sim.wait_ready()
    sim.step(60)
    assert graph.set_parameter(NODE, "reference_source", "topic") == (True, "")
    pub = graph.node.create_publisher(Float64, "/ddarm/joint2/reference", QOS)
    pub_t = graph.node.create_publisher(Float64, "/ddarm/joint2/torque_reference", QOS)
    assert graph.spin_until(lambda: pub.get_subscription_count() and pub_t.get_subscription_count(), 30.0)
    # our writers matching the servo's readers does not mean its readers have matched our writers
    # (a volatile message sent in between is lost): a good reference the servo is seen to use first
    states = []
    graph.node.create_subscription(JointState, "/ddarm/joint2/servo_state", lambda m: states.append(m.position[0]),
                                   QOS)
    good = sim.q0[J2] + 2.0e-4

    def heard() -> bool:
        pub.publish(Float64(data=good))
        sim.step(1)
        return bool(states) and states[-1] == pytest.approx(good, abs=1e-12)
    assert graph.spin_until(heard, 10.0)
    for v in (math.nan, math.inf, -100.0):
        pub.publish(Float64(data=v))
    pub_t.publish(Float64(data=math.inf))
    sim.step(20)
    log = p.text()
    assert "refused reference at 30000000 ns: reference, its derivatives" in log
    assert "refused reference at 31000000 ns: reference 10.5708 rad outside the joint range" in log
    assert "ignored /ddarm/joint_states stamped 40000000 ns" in log
    assert "non-finite joint state stamped 41000000 ns" in log
    assert "no finite current amplitude (effort, A) in /ddarm/joint_states stamped 42000000 ns (2 efforts" in log
    assert log.count("refused /ddarm/joint2/reference") == 3
    assert "refused /ddarm/joint2/torque_reference inf Nm" in log
    # the graph kept running: every tick was answered at once (no lockstep timeout), stamped like its state
    stamps = [a.stamp_ns // 1_000_000 for a in sim.answers["joint2"]]
    assert stamps == list(range(sim.k)) and sim.timeouts == 0
    assert p.proc.poll() is None
    _, a, _ = sim.series("joint2")
    assert abs(a[-1] - sim.q0[J2]) < 1e-3, "the last good reference was kept throughout"


def test_open_loop_follows_the_commander_torque_demand_by_stamp(graph, servo):
    """Open loop with torque_source commander: each tick's command is that tick's demand through
    the current loop's A/Nm, exactly (no feedback, no bumpless offset); a bad demand is logged and
    the last good one kept; demands that stop are not waited for after stale_periods."""
    from ddarm_control.laws import JointServo
    from ddarm_control.params import ServoParameters

    amps_per_nm = JointServo(ServoParameters(joint="joint2")).loop.amps_per_nm

    def demand(k):
        if k >= 60:
            return None                                    # the commander stopped
        value = 0.0 if k < 10 else 20.0 + 0.5 * k
        return [0.0, math.nan if k == 30 else value, 0.0]
    sim = FakeSim(graph, ["joint2"], torque_references=demand)
    p = servo(mode="open_loop", reference_source="topic", torque_source="commander", stale_periods=5)
    sim.wait_ready()
    sim.timeout_s = 0.3
    sim.step(80)
    got = {a.stamp_ns // 1_000_000: a.value for a in sim.answers["joint2"]}
    for k in (0, 9, 10, 29, 31, 59):
        assert got[k] == pytest.approx(demand(k)[1] * amps_per_nm, rel=1e-12), k
    assert got[30] == pytest.approx(got[29], rel=1e-12), "a NaN demand keeps the last good one"
    log = p.text()
    assert "ignored /ddarm/commander/torque_references stamped 30000000 ns" in log
    # ticks 60-64 wait for a demand (the sim times out), from 65 the last one is used, logged
    assert sorted(got) == list(range(60)) + list(range(65, 80)), sorted(got)
    assert got[79] == pytest.approx(got[59], rel=1e-12), "a late input is not a stale joint state: no hold"
    assert "no commander torque references stamped 65000000 ns" in log


def test_stale_joint_states_put_the_joint_in_hold(graph, servo):
    sim = FakeSim(graph, ["joint2"])
    p = servo(mode="position", reference_source="topic", stale_periods=5)
    sim.joint_state_hook = lambda k, m: not 20 <= k < 30     # ten ticks without joint states
    sim.wait_ready()
    sim.timeout_s = 0.3
    sim.step(40)
    answered = [a.stamp_ns // 1_000_000 for a in sim.answers["joint2"]]
    # ticks 20-24 are within 5.5 periods of the last state (19): not answered, the sim times out;
    # from tick 25 (6 periods) on the servo answers the clock's tick, in hold
    assert answered == list(range(20)) + list(range(25, 40)), answered
    assert graph.get_parameter(NODE, "mode") == "hold", "the forced hold shows in the mode parameter"
    assert "mode position -> hold (joint state stale)" in p.text()
    assert graph.set_parameter(NODE, "mode", "position") == (True, ""), "fresh again: servoing is accepted"


def test_a_commander_gone_leaves_the_joint_at_its_last_reference_at_rest(graph, servo):
    """References that stop mid-move (commander killed) are held as the last position with zero
    velocity and acceleration. Before, the last reference's velocity stayed in the law, so the PV
    loop settled where K_p e = K_v ṙ: 2.2 mrad past the last reference for 0.2 rad/s."""
    sim = None
    speed, stop_s = 0.2, 0.1

    def fn(t):
        return sim.q0[J2] + speed * min(t, stop_s), speed, 0.0
    sim = FakeSim(graph, ["joint2"], references=lambda t: refs(fn)(t) if t < stop_s else None, timeout_s=0.3)
    p = servo(mode="position", reference_source="commander", stale_periods=5)
    sim.wait_ready()
    sim.step(600)
    last_reference = sim.q0[J2] + speed * (stop_s - 0.001)
    _, a, _ = sim.series("joint2")
    # the hold settles like the step response (CONTROL.md §2: settling in tens of ms); 0.1 mrad is
    # a twentieth of the old offset and well above the ideal plant's residual motion after 0.5 s
    assert abs(a[-1] - last_reference) < 1.0e-4, (a[-1], last_reference)
    assert "no commander references stamped 105000000 ns" in p.text()
    answered = [x.stamp_ns // 1_000_000 for x in sim.answers["joint2"]]
    assert answered[-1] == 599 and sim.timeouts <= 6, "only the stale_periods wait, then every tick"


def test_torque_mode_without_estimates_falls_back_to_hold(graph, servo):
    """Estimator gone: after stale_periods without estimates the torque servo holds its position
    (a frozen estimate would leave the torque loop integrating a constant error)."""
    sim = FakeSim(graph, ["joint2"], torque_estimates=lambda k: [0.0, 1.0, 0.0] if k < 50 else None, timeout_s=0.3)
    p = servo(mode="torque", reference_source="topic", torque_source="topic", stale_periods=5)
    sim.wait_ready()
    sim.step(250)
    assert graph.get_parameter(NODE, "mode") == "hold"
    assert "torque mode without torque estimates; holding" in p.text()
    _, a, _ = sim.series("joint2")
    # the hold (PVA about the position at entry, tick ~56) keeps the joint within 1 mrad of where
    # it was, and it is at rest (< 10 mrad/s) at the end
    assert np.max(np.abs(a[60:] - a[60])) < 1.0e-3 and abs(a[-1] - a[-2]) < 1.0e-5, "held"


def _cpu_s(pid: int) -> float:
    with open(f"/proc/{pid}/stat") as f:
        fields = f.read().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


def test_a_simulator_gone_leaves_the_servo_waiting_quietly_and_saying_so(graph, servo):
    sim = FakeSim(graph, ["joint2"])
    p = servo(mode="position", reference_source="topic", simulator_timeout_s=1.0)
    statuses = []
    graph.node.create_subscription(DiagnosticArray, "/ddarm/joint2/servo_status", statuses.append, QOS)
    sim.wait_ready()
    sim.step(50)
    graph.spin_until(lambda: False, 1.5)
    cpu_before, wall_before = _cpu_s(p.proc.pid), time.monotonic()
    graph.spin_until(lambda: False, 2.0)
    cpu = (_cpu_s(p.proc.pid) - cpu_before) / (time.monotonic() - wall_before)
    assert cpu < 0.05, f"the servo used {cpu:.0%} of a core while it waited"
    assert "no /clock or joint states for 1 s: the simulator is gone or paused; waiting for it" in p.text()
    waiting = [s.status[0] for s in statuses if s.status[0].message.startswith("waiting for the simulator")]
    assert len(waiting) >= 2 and waiting[-1].level == DiagnosticStatus.WARN, "said once a second in the status"
    sim.step(20)
    assert [a.stamp_ns // 1_000_000 for a in sim.answers["joint2"]] == list(range(70))
    assert "the simulator is back (t = 0.050 s)" in p.text()


def test_simulated_time_going_back_starts_the_servo_over(graph, servo):
    """/ddarm/sim/reset (or a restarted simulator) starts time at 0 again: the servo answers the
    new run's ticks instead of waiting for stamps later than the old run's last one."""
    sim = FakeSim(graph, ["joint2"])
    p = servo(mode="position", reference_source="topic")
    sim.wait_ready()
    sim.step(50)
    sim.restart()
    sim.step(30)
    stamps = [a.stamp_ns // 1_000_000 for a in sim.answers["joint2"]]
    assert stamps == list(range(50)) + list(range(30)) and sim.timeouts == 0
    assert "simulated time went back from 0.049 s to 0.000 s" in p.text()


def test_stops_cleanly_on_sigint(graph, tmp_path):
    p = servo_process(tmp_path, DOMAIN, "joint2")
    assert p.wait_for_log("waiting for the simulator", 30.0)
    assert p.stop(timeout_s=5.0) == 0
