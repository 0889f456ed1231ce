"""sim_node over real DDS: lockstep determinism, timeouts, bad inputs, parameters, real time.

Every process runs on its own ROS_DOMAIN_ID with discovery restricted to localhost."""
import math
import re
import subprocess
import sys
import time
import warnings

import numpy as np
import pytest
import rclpy
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from rcl_interfaces.msg import Parameter as ParameterMsg
from rcl_interfaces.msg import ParameterType, ParameterValue
from rcl_interfaces.srv import SetParameters
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import JointState
from sim_testutil import Domain, responder_command, sim_command, start, stop, wait_exit, wait_for_line
from std_msgs.msg import Float64

pytestmark = pytest.mark.integration
QOS = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE)
LATCHED = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL)


@pytest.fixture
def domain():
    d = Domain()
    yield d
    d.close()


def _lockstep_run(domain, tmp_path, name, ticks=400, joints=("joint1", "joint2", "joint3"), **sim_params):
    out = tmp_path / f"{name}.npy"
    sim = start(sim_command(duration_s=ticks / 1000.0, **sim_params), domain.env(), tmp_path / f"{name}_sim.log")
    responder = start(responder_command(out, joints, duration_ticks=ticks), domain.env(),
                      tmp_path / f"{name}_resp.log")
    assert wait_exit(sim, 120) == 0, (tmp_path / f"{name}_sim.log").read_text()
    wait_exit(responder, 30)
    return np.load(out), (tmp_path / f"{name}_sim.log").read_text()


def test_lockstep_runs_every_tick_and_is_deterministic_under_load(domain, tmp_path):
    """Acceptance: identical message streams for the same seed, idle and with both cores busy."""
    idle, _ = _lockstep_run(domain, tmp_path, "idle")
    stamps = idle[:, 0].astype(np.int64)
    np.testing.assert_array_equal(stamps, np.arange(400) * 1_000_000)     # every tick, in order, once
    burners = [subprocess.Popen([sys.executable, "-c", "while True: pass"]) for _ in range(2)]
    try:
        loaded, _ = _lockstep_run(domain, tmp_path, "loaded")
    finally:
        for b in burners:
            b.kill()
    np.testing.assert_array_equal(idle, loaded)
    moved = np.degrees(idle[-1, 1:4] - idle[0, 1:4])
    assert np.all(np.abs(moved) > 0.5)                                    # the commands did act


def test_joint_states_carry_each_servos_current_amplitude_from_its_phase_currents(domain, tmp_path):
    """``/ddarm/joint_states`` effort is the amplitude of the same tick's measured phase currents
    (``current_amplitude_a`` of that joint's three in ``/ddarm/phase_currents``), bit for bit: the
    servo's current signal needs no phase-current message. The PD responder drives every joint, so
    the amplitudes are not zero."""
    from ddarm_description.motors import current_amplitude_a
    states, _ = _lockstep_run(domain, tmp_path, "amps", ticks=200)
    phases = np.load(tmp_path / "amps_phases.npy")
    by_tick = {(int(r[0]), j): r[1 + 3 * j:4 + 3 * j] for r in phases for j in range(3)}
    checked = 0
    for row in states:
        for j in range(3):
            if (int(row[0]), j) in by_tick:
                assert row[7 + j] == current_amplitude_a(by_tick[(int(row[0]), j)]), (row[0], j)
                checked += 1
    assert checked >= 3 * 190                       # phase currents heard for (nearly) every tick
    assert phases.shape[1] == 10                    # stamp and 9 phases: every joint's in one message
    assert np.all(np.isfinite(states[:, 7:10])) and np.all(states[20:, 7:10].max(axis=0) > 0.1)


def test_turning_fixture_parameter(domain, tmp_path):
    """fixture_velocity_deg_s turns a locked joint at that speed whatever the servo commands (the
    responder's), while the free joints move: 5 deg/s over 299 ticks, to 0.03 deg (a few ticks of
    the fixture's spin-up at 0.005 deg each, and the 16-bit resolver's 0.0055 deg count)."""
    q, _ = _lockstep_run(domain, tmp_path, "turning", ticks=300, locked_joints="[joint2]",
                         fixture_velocity_deg_s="[0.0,5.0,0.0]")
    moved = np.degrees(q[-1, 1:4] - q[0, 1:4])
    assert moved[1] == pytest.approx(5.0 * 0.299, abs=0.03)
    assert abs(moved[0]) > 0.5


def test_passive_windings_parameter_shorts_the_passive_joints(domain, tmp_path):
    """passive_windings: shorted brakes the passive base dynamically: under a 20 Nm external torque
    it settles near its terminal speed (0.36 rad/s for the bl35 drive, test_simulation.py), where
    with open windings the same torque has spun it to about 2 rad/s after 0.5 s."""
    runs = {}
    for windings in ("open", "shorted"):
        q, _ = _lockstep_run(domain, tmp_path, windings, ticks=500, joints=("joint2", "joint3"),
                             expected_joints="[joint2,joint3]", passive_joints="[joint1]",
                             passive_windings=windings, external_torque_nm="[20.0,0.0,0.0]")
        runs[windings] = q[-50:, 4].mean()          # the base's measured (tach) speed, last 50 ms
    assert 0.3 < runs["shorted"] < 0.45, runs
    assert runs["open"] > 1.5, runs


def test_progress_lines_report_the_simulated_time(domain, tmp_path):
    """The experiment runner follows these lines (`progress_period_s` of wall time apart)."""
    _, log = _lockstep_run(domain, tmp_path, "progress", ticks=300, progress_period_s=0.01)
    reported = [float(v) for v in re.findall(r"progress: ([0-9.]+) s of 0.3 s simulated", log)]
    assert reported and reported == sorted(reported) and 0.0 < reported[-1] <= 0.3


def test_other_seed_gives_other_noise(domain, tmp_path):
    a, _ = _lockstep_run(domain, tmp_path, "seed0", ticks=100)
    b, _ = _lockstep_run(domain, tmp_path, "seed1", ticks=100, seed=1)
    assert not np.array_equal(a[:, 4:], b[:, 4:])


def _restarted_servo(tmp_path, domain, ticks):
    """A new servo process for joint 2, once more if the first hears nothing from the simulator: in
    1 of 38 runs of this test (2026-12-24, here and in CI) a servo started right after the kill -9
    received no message in 14.8 s while the others' servo saw every tick; 60 restarts of
    bench/servo_restart_soak.py on one simulator never showed it. Its traffic is the DDS layer's;
    what this test holds the simulator to is what it does once a servo answers."""
    def launch(log):
        return start(responder_command(tmp_path / "reborn.npy", joints=("joint2",), duration_ticks=ticks),
                     domain.env(), tmp_path / log)
    reborn = launch("reborn.log")
    try:
        wait_for_line(tmp_path / "reborn.log", "sim_responder: first state", 15)
    except AssertionError:
        stop(reborn)
        warnings.warn("joint 2's new servo heard nothing from the simulator in 15 s; starting another", stacklevel=2)
        reborn = launch("reborn_again.log")
    return reborn


def test_a_dead_servo_stops_its_drive_and_a_restarted_one_rejoins(domain, tmp_path):
    """Joint 2's servo falls silent at a fixed tick, while the joint still moves (a wall-clock kill
    caught it already at rest on an idle machine, where lockstep outruns real time), then gets
    kill -9: at the first tick after lockstep_timeout_s its bridge opens and
    the brake holds the joint (before, the drive kept the last current and the joint ran off, e.g.
    1.571 -> 2.43 rad in 12 s); /ddarm/sim/status says COMMAND_TIMEOUT and brake engaged. A new
    servo for joint 2 is waited for again and drives the joint on; the others never stopped."""
    sim_log = tmp_path / "sim.log"
    # The simulator runs until stopped, after the new servo has seen servoed_ticks states: its join
    # tick follows lockstep's pace while its process starts (2634-5566 in eleven runs here, after
    # 6500 in a CI run, which a fixed 12 s run then ended before the joint had settled).
    servoed_ticks, settled_after = 8000, 5000
    # 1 s, not 0.3: a CI run lost joints 1 and 3 too in a 303 ms stall of this shared machine
    sim = start(sim_command(lockstep_timeout_s=1.0), domain.env(), sim_log)
    others = start(responder_command(tmp_path / "others.npy", joints=("joint1", "joint3")), domain.env(),
                   tmp_path / "others.log")
    dying = start(responder_command(tmp_path / "dying.npy", joints=("joint2",), answer_limit=150), domain.env(),
                  tmp_path / "dying.log")
    rclpy.init(domain_id=domain.id)
    node = Node("status_listener")
    status = []
    node.create_subscription(DiagnosticArray, "/ddarm/sim/status",
                             lambda m: status.append({s.name: s for s in m.status}), QOS)
    reborn = None
    try:
        wait_for_line(sim_log, "ddarm.sim]: sim running", 60)
        wait_for_line(sim_log, "joint2: no command stamped", 60)
        dying.kill()                                                     # no clean stop: SIGKILL
        end = time.monotonic() + 30
        while time.monotonic() < end and not any(
                "COMMAND_TIMEOUT" in s["ddarm/sim/joint2"].message for s in status):
            rclpy.spin_once(node, timeout_sec=0.1)
        reborn = _restarted_servo(tmp_path, domain, servoed_ticks)
        wait_for_line(sim_log, "joint2: its servo answers tick", 60)
        assert wait_exit(reborn, 300) == 0
    finally:
        node.destroy_node()
        rclpy.shutdown()
        for p in (dying, reborn):
            if p is not None:
                stop(p)
        sim_code = stop(sim, timeout=30)
        stop(others)
    assert sim_code == 0, sim_log.read_text()
    log = sim_log.read_text()
    timed_out = {s["ddarm/sim/joint2"].message: {v.key: v.value for v in s["ddarm/sim/joint2"].values}
                 for s in status if "COMMAND_TIMEOUT" in s["ddarm/sim/joint2"].message}
    assert timed_out and all(v["brake_engaged"] == "True" and v["enabled"] == "False" for v in timed_out.values())
    lost = int(re.search(r"joint2: no command stamped (\d+) ns", log).group(1)) // 1_000_000
    back = int(re.search(r"joint2: its servo answers tick (\d+) ns", log).group(1)) // 1_000_000
    others_seen = np.load(tmp_path / "others.npy")
    np.testing.assert_array_equal(others_seen[:, 0].astype(np.int64), np.arange(len(others_seen)) * 1_000_000,
                                  err_msg="the other joints' servo saw every tick, in order, once")
    q2 = np.degrees(others_seen[:, 2])
    # the brake catches the moving joint and, once its lining's ringing with the arm's inertia has
    # died out (0.3 s), holds it to 0.01° (two resolver counts); before the fix it kept
    # accelerating on the held current
    assert lost + 300 < back and np.ptp(q2[lost + 300:back]) < 0.01, (lost, back, np.ptp(q2[lost + 300:back]))
    # servoed again: the responder's PD (joint 2: about 0.9 Hz, damping ratio about 0.2 on the arm's
    # inertia) takes it to its own rest (4° on, its gravity offset) and holds it; in three runs its
    # ring fell under 0.05° peak to peak (about nine resolver counts) 4.5 s after the join
    servoed_until = int(np.load(tmp_path / "reborn.npy")[-1, 0]) // 1_000_000
    assert back + settled_after + 1000 <= servoed_until, (back, servoed_until)
    rest = q2[back + settled_after:back + settled_after + 1000]
    assert abs(rest[-1] - q2[back]) > 1.0 and np.ptp(rest) < 0.05, (back, q2[back], rest[-1], np.ptp(rest))


def _set_parameter(node, name, value, kind):
    client = node.create_client(SetParameters, "/ddarm/sim/set_parameters")
    assert client.wait_for_service(timeout_sec=20)
    field = {ParameterType.PARAMETER_DOUBLE: "double_value", ParameterType.PARAMETER_DOUBLE_ARRAY: "double_array_value",
             ParameterType.PARAMETER_STRING_ARRAY: "string_array_value",
             ParameterType.PARAMETER_INTEGER: "integer_value"}
    request = SetParameters.Request(parameters=[ParameterMsg(name=name,
                                                             value=ParameterValue(type=kind, **{field[kind]: value}))])
    future = client.call_async(request)
    rclpy.spin_until_future_complete(node, future, timeout_sec=20)
    return future.result().results[0]


def test_bad_inputs_are_rejected_and_the_node_keeps_running(domain, tmp_path):
    """Real-time mode: NaN, absurd, wrong-length and unknown-name commands, a future stamp,
    and invalid parameters — each a logged error, no crash."""
    sim_log = tmp_path / "sim.log"
    sim = start(sim_command(mode="realtime", watchdog_timeout_s=0.3), domain.env(), sim_log)
    rclpy.init(domain_id=domain.id)
    node = Node("tester")
    try:
        wait_for_line(sim_log, "sim running", 60)
        f64 = node.create_publisher(Float64, "/ddarm/joint2/current_command", QOS)
        stamped = node.create_publisher(JointState, "/ddarm/joint2/current_command/stamped", QOS)
        drive = []
        node.create_subscription(JointState, "/ddarm/sim/drive_status", drive.append, QOS)
        end = time.monotonic() + 20
        while (f64.get_subscription_count() == 0 or stamped.get_subscription_count() == 0) and time.monotonic() < end:
            rclpy.spin_once(node, timeout_sec=0.05)
        for value in (math.nan, math.inf, 1e6):
            f64.publish(Float64(data=value))
        stamped.publish(JointState(name=["joint2", "joint3"], effort=[1.0, 2.0]))
        stamped.publish(JointState(name=["joint9"], effort=[1.0]))
        assert not _set_parameter(node, "external_torque_nm", [0.0, 1.0],
                                  ParameterType.PARAMETER_DOUBLE_ARRAY).successful
        bad = _set_parameter(node, "passive_joints", ["joint7"], ParameterType.PARAMETER_STRING_ARRAY)
        assert not bad.successful and "must be one of" in bad.reason
        bad = _set_parameter(node, "speed_factor", -1.0, ParameterType.PARAMETER_DOUBLE)
        assert not bad.successful and "> 0" in bad.reason
        assert not _set_parameter(node, "seed", 5, ParameterType.PARAMETER_INTEGER).successful   # read-only
        good = _set_parameter(node, "external_torque_nm", [0.0, 1.0, 0.0], ParameterType.PARAMETER_DOUBLE_ARRAY)
        assert good.successful
        # the watchdog: joints without commands have their brake engaged (fault bit 8)
        end = time.monotonic() + 10
        while not drive and time.monotonic() < end:
            rclpy.spin_once(node, timeout_sec=0.05)
        assert drive and int(drive[-1].effort[1]) & 8
        assert sim.poll() is None
    finally:
        node.destroy_node()
        rclpy.shutdown()
        assert stop(sim) == 0
    log = sim_log.read_text()
    assert "rejected Float64 current command nan" in log
    assert "with names ['joint2', 'joint3']" in log or "with names ['joint9']" in log
    assert "parameter change refused" in log
    assert "Traceback" not in log


def test_invalid_startup_parameter_is_one_clear_error(domain, tmp_path):
    log = tmp_path / "sim.log"
    proc = start(sim_command(steps_per_tick=0), domain.env(), log)
    assert wait_exit(proc, 60) != 0
    text = log.read_text()
    assert "steps_per_tick" in text and "Traceback" not in text


def test_realtime_mode_paces_to_the_wall_clock(domain, tmp_path):
    sim_log = tmp_path / "sim.log"
    sim = start(sim_command(mode="realtime", speed_factor=0.5), domain.env(), sim_log)
    rclpy.init(domain_id=domain.id)
    node = Node("rtf_listener")
    rtf = []
    node.create_subscription(Float64, "/ddarm/sim/real_time_factor", lambda m: rtf.append(m.data), QOS)
    try:
        end = time.monotonic() + 30
        while len(rtf) < 3 and time.monotonic() < end:
            rclpy.spin_once(node, timeout_sec=0.1)
    finally:
        node.destroy_node()
        rclpy.shutdown()
        assert stop(sim) == 0
    # paced at half speed: the second and third one-second windows are close to 0.5
    assert len(rtf) >= 3 and all(abs(r - 0.5) < 0.05 for r in rtf[1:3]), rtf
    # no servo answered: no tick had its commands in time, and the simulator says so at its stop
    assert re.search(r"real time: 0 of \d+ ticks \(0.00 %\) had every expected servo's command in time",
                     sim_log.read_text())


def test_load_starts_at_the_requested_tick(domain, tmp_path):
    """external_torque_nm acts from load_start_s on: the run equals an unloaded one before it."""
    plain, _ = _lockstep_run(domain, tmp_path, "plain", ticks=300)
    loaded, _ = _lockstep_run(domain, tmp_path, "loaded", ticks=300, load_start_s=0.15,
                              external_torque_nm="[0.0,0.0,30.0]")
    np.testing.assert_array_equal(plain[:151], loaded[:151])   # the tick at 150 ms still integrates unloaded
    assert not np.array_equal(plain[200:], loaded[200:])


JOINTS3 = ("joint1", "joint2", "joint3")
SENSOR_TOPICS = [("/ddarm/joint_states", JointState), ("/ddarm/phase_currents", JointState)]
COMMAND_TOPICS = [(f"/ddarm/{j}/current_command/stamped", JointState) for j in JOINTS3]


def _all_sim_topics():
    from diagnostic_msgs.msg import DiagnosticArray
    from rosgraph_msgs.msg import Clock
    return SENSOR_TOPICS + [("/clock", Clock), ("/ddarm/sim/true_joint_states", JointState),
                            ("/ddarm/sim/drive_status", JointState), ("/ddarm/sim/status", DiagnosticArray),
                            ("/ddarm/sim/real_time_factor", Float64)]


def _start_waits_for(domain, tmp_path, parameter, first, then, report=False):
    """The sim with ``parameter`` naming /ddarm/listener: no tick while the listener subscribes only
    ``first``; once it subscribes ``then`` too, the run starts and the listener gets tick 0. With
    ``report`` the listener also reports its readers' matched publishers as the recorder does
    (/ddarm/listener/subscriptions): zero for every topic at first, the true counts with ``then``."""
    sim = start(sim_command(duration_s=0.05, **{parameter: "[/ddarm/listener]"}), domain.env(), tmp_path / "sim.log")
    responder = start(responder_command(tmp_path / "r.npy", duration_ticks=50), domain.env(), tmp_path / "r.log")
    rclpy.init(domain_id=domain.id)
    observer, listener = Node("observer"), Node("listener", namespace="/ddarm")
    try:
        from rosgraph_msgs.msg import Clock
        clocks, stamps = [], []
        observer.create_subscription(Clock, "/clock", clocks.append, QOS)

        def subscribe(topic, kind):
            return listener.create_subscription(kind, topic, (lambda m: stamps.append(m.header.stamp))
                                                if topic == "/ddarm/joint_states" else (lambda m: None), QOS)
        subscriptions = {}
        for topic, kind in first:
            subscriptions[topic] = subscribe(topic, kind)
        reporter = listener.create_publisher(DiagnosticArray, "/ddarm/listener/subscriptions",
                                             LATCHED) if report else None

        def publish_report(counts):
            status = DiagnosticStatus(name="ddarm/listener", values=[KeyValue(key=t, value=str(n))
                                                                      for t, n in counts.items()])
            reporter.publish(DiagnosticArray(status=[status]))
        if report:
            publish_report({t: 0 for t in subscriptions})
        end = time.monotonic() + 3.0          # servos (the responder) are up within this; the sim must still wait
        while time.monotonic() < end:
            rclpy.spin_once(observer, timeout_sec=0.02)
            rclpy.spin_once(listener, timeout_sec=0.02)
        assert not clocks, f"the simulator ticked before {parameter} were satisfied"
        for topic, kind in then:
            subscriptions[topic] = subscribe(topic, kind)
        reported = None
        end = time.monotonic() + 60.0
        while sim.poll() is None and time.monotonic() < end:
            if report:       # as the recorder: a new report whenever a reader's matches change
                counts = {t: sub.get_publisher_count() for t, sub in subscriptions.items()}
                if counts != reported:
                    publish_report(counts)
                    reported = counts
            rclpy.spin_once(listener, timeout_sec=0.01)
            rclpy.spin_once(observer, timeout_sec=0.0)
        assert stamps and (stamps[0].sec, stamps[0].nanosec) == (0, 0), "the listener got tick 0"
        assert "starting anyway" not in (tmp_path / "sim.log").read_text(), "started by the wait, not its timeout"
    finally:
        for n in (observer, listener):
            n.destroy_node()
        rclpy.shutdown()
        stop(sim)
        stop(responder)


def test_lockstep_start_waits_for_the_sensor_listeners(domain, tmp_path):
    """startup_sensor_listeners: no tick before the named node hears the joint states and every
    phase-current topic, so it gets tick 0 (the estimator must: a torque servo waits for it)."""
    _start_waits_for(domain, tmp_path, "startup_sensor_listeners", SENSOR_TOPICS[:1], SENSOR_TOPICS[1:])


def test_lockstep_start_waits_for_the_state_listeners(domain, tmp_path):
    """startup_state_listeners: no tick before the named node hears /clock and the joint states, so
    it gets tick 0 (the commander must: servos that follow it wait for its reference of each tick;
    a commander that missed tick 0 once left a torque servo waiting until the simulator gave up)."""
    from rosgraph_msgs.msg import Clock
    _start_waits_for(domain, tmp_path, "startup_state_listeners", [("/clock", Clock)], SENSOR_TOPICS[:1])


def test_lockstep_start_waits_for_a_recorder_on_the_servo_commands(domain, tmp_path):
    """startup_listeners: every simulator topic and every /ddarm topic other nodes publish, here
    the servos' stamped commands (a recorder scanning the graph would otherwise record them late)."""
    _start_waits_for(domain, tmp_path, "startup_listeners", _all_sim_topics(), COMMAND_TOPICS)


def test_lockstep_start_waits_for_the_recorders_matched_readers(domain, tmp_path):
    """A startup listener that reports its readers' matches (the recorder does): subscribed to
    everything is not enough while its report says a reader has not matched every publisher (a
    servo's writer once reached the recorder 390 ticks late); tick 0 comes once it has."""
    topics = _all_sim_topics() + COMMAND_TOPICS
    _start_waits_for(domain, tmp_path, "startup_listeners", topics, [], report=True)


def test_lockstep_start_waits_for_the_estimators_matched_readers(domain, tmp_path):
    """A sensor listener that reports its readers' matches (the estimator does): subscribed to the
    joint states and the phase currents is not enough while its report says a reader has not
    matched the simulator's writer (a volatile reader drops what comes before); tick 0 comes once it has."""
    _start_waits_for(domain, tmp_path, "startup_sensor_listeners", SENSOR_TOPICS, [], report=True)
