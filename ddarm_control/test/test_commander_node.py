"""The commander node as its own process, clocked by FakeSim: references stamped per /clock tick,
equal to the profiles of profiles.py; goals from topics; bad goals and parameters refused."""
from __future__ import annotations

import math

import numpy as np
import pytest
from control_graph_kit import FakeSim, RosSide, commander_process, reserved_domain
from sensor_msgs.msg import JointState
from std_msgs.msg import Bool, Float64

from ddarm_control.profiles import MinimumJerkMove, SineProfile, cartesian_target
from ddarm_description.ros_node import LATCHED as LATCHED_QOS
from ddarm_description.ros_node import QOS, stamp_ns

pytestmark = pytest.mark.integration
DOMAIN = reserved_domain()
NODE = "/ddarm/commander"
TICK = 1e-3


@pytest.fixture
def graph():
    g = RosSide(DOMAIN)
    yield g
    g.close()


@pytest.fixture
def commander(tmp_path):
    procs = []

    def start(**params):
        p = commander_process(tmp_path, DOMAIN, **params)
        procs.append(p)
        return p
    yield start
    for p in procs:
        assert p.stop() == 0, p.text()      # SIGINT ends it cleanly, every run


def commander_sim(graph):
    # Lockstep on the commander. Its first reference can be missing: it creates its publisher when
    # its readers have matched our writers, but our /clock writer may match its reader a moment
    # later, so tick 0 never reaches it (a late match of our references reader is covered: they are
    # transient local). Tick 0 gets a short timeout, and ``ticks_ok`` lets only that one be missing.
    return FakeSim(graph, [], await_references=True, timeout_s=0.5)


def ticks_ok(sim, n):
    got = sorted(sim.received_references)
    return got in ([k * 1_000_000 for k in range(n)], [k * 1_000_000 for k in range(1, n)])


def refs(sim, k):
    m = sim.received_references[k * 1_000_000]
    return np.array(m.position), np.array(m.velocity), np.array(m.effort)


def test_sine_starts_immediately_and_matches_the_profile(graph, commander):
    sim = commander_sim(graph)
    commander(profile="sine", start="immediate", amplitude="[0.0, 0.05, 0.0]", frequency_hz=2.0, duration_s=0.1)
    sim.wait_ready()
    sim.step(150)
    assert ticks_ok(sim, 150), "one reference per tick"
    expected = SineProfile(sim.q0, [0.0, 0.05, 0.0], 2.0, 0.1)
    # the profile starts on the first tick the commander handles: tick 0, or tick 1 when the
    # first tick fell into its discovery (see commander_sim)
    k0 = 0 if not np.array_equal(refs(sim, 2)[0], expected.sample(TICK)[0]) else 1
    for k in (2, 13, 60, 99, 149):
        got = refs(sim, k)
        want = expected.sample((k - k0) * TICK)
        for g, w in zip(got, want):
            np.testing.assert_allclose(g, w, atol=1e-12)   # same arithmetic: exact to rounding


def test_simulated_time_going_back_starts_the_references_over(graph, commander):
    """After /ddarm/sim/reset the commander answers the new run's ticks (it used to wait for
    stamps later than the old run's last one) and starts its profile again from the measurement."""
    sim = commander_sim(graph)
    p = commander(profile="sine", start="immediate", amplitude="[0.0, 0.05, 0.0]", frequency_hz=2.0, duration_s=1.0)
    sim.wait_ready()
    sim.step(60)
    sim.restart()
    sim.received_references.clear()
    sim.step(40)
    # every tick of the new run has its reference (the old run's last lookahead, tick 60, may be there too)
    assert sorted(k for k in sim.received_references if k < 40_000_000) == [k * 1_000_000 for k in range(40)]
    assert "simulated time went back from 0.059 s to 0.000 s" in p.text()
    expected = SineProfile(sim.q0, [0.0, 0.05, 0.0], 2.0, 1.0)
    for k in (0, 17, 39):
        np.testing.assert_allclose(refs(sim, k)[0], expected.sample(k * TICK)[0], atol=1e-12)


def test_a_late_reader_gets_the_references_it_missed(graph, commander):
    """The references are transient local (STAMPED_INPUT_QOS): a servo whose reader matches the
    commander's writer only after some ticks (discovery under load) still receives every reference
    it waits for, from the writer's history (keep-last 100), instead of waiting for a lost stamp."""
    from ddarm_description.ros_node import STAMPED_INPUT as STAMPED_INPUT_QOS
    sim = commander_sim(graph)
    commander(profile="hold", start="immediate")
    sim.wait_ready()
    sim.step(60)
    late = {}
    graph.node.create_subscription(JointState, "/ddarm/commander/references",
                                   lambda m: late.__setitem__(stamp_ns(m.header.stamp), m), STAMPED_INPUT_QOS)
    graph.spin_until(lambda: len(late) >= len(sim.received_references), 10.0)
    assert sorted(late) == sorted(sim.received_references) and len(late) >= 59


def test_goal_topics_start_minimum_jerk_moves_and_report_done(graph, commander):
    sim = commander_sim(graph)
    p = commander(max_velocity="[1.0, 1.0, 1.0]", max_acceleration="[10.0, 10.0, 10.0]")
    done = []
    graph.node.create_subscription(Bool, "/ddarm/commander/done", lambda m: done.append(m.data), LATCHED_QOS)
    progress = []
    graph.node.create_subscription(Float64, "/ddarm/commander/progress", lambda m: progress.append(m.data), QOS)
    goal = graph.node.create_publisher(Float64, "/ddarm/joint2/goal", QOS)
    sim.wait_ready()
    sim.step(10)
    np.testing.assert_array_equal(refs(sim, 9)[0], sim.q0)    # holds the measured configuration
    assert graph.spin_until(lambda: goal.get_subscription_count() > 0, 30.0)
    goal.publish(Float64(data=float(sim.q0[1] + 0.1)))
    assert p.wait_for_log("goal ", 10.0)
    sim.step(400)
    starts = [k for k in range(10, 410) if not np.array_equal(refs(sim, k)[0], sim.q0)]
    k0 = starts[0] - 1                    # the move's t = 0 sample equals the start point
    move = MinimumJerkMove(sim.q0, sim.q0 + [0.0, 0.1, 0.0], 1.0, 10.0)
    for k in range(k0, 410, 37):
        for g, w in zip(refs(sim, k), move.sample((k - k0) * TICK)):
            np.testing.assert_allclose(g, w, atol=1e-12)
    assert k0 + move.duration_s / TICK < 410, "the move ended inside the run"
    assert graph.spin_until(lambda: done and done[-1] is True, 5.0)
    assert False in done, "done went false while moving"
    assert progress and max(progress) == 1.0 and min(progress) < 1.0


def test_bad_goals_are_logged_and_the_references_go_on(graph, commander):
    sim = commander_sim(graph)
    p = commander()
    goal = graph.node.create_publisher(JointState, "/ddarm/commander/goal", QOS)
    jgoal = graph.node.create_publisher(Float64, "/ddarm/joint3/goal", QOS)
    sim.wait_ready()
    sim.step(5)
    assert graph.spin_until(lambda: goal.get_subscription_count() and jgoal.get_subscription_count(), 30.0)
    goal.publish(JointState(name=["elbow"], position=[0.1]))
    goal.publish(JointState(name=["joint1", "joint2"], position=[0.1]))
    jgoal.publish(Float64(data=math.nan))
    jgoal.publish(Float64(data=50.0))
    assert p.wait_for_log("50.0", 10.0)
    ok, reason = graph.set_parameter(NODE, "reference_file", "/nonexistent.csv")
    assert ok, "a file is only read when the file profile is chosen"
    ok, reason = graph.set_parameter(NODE, "profile", "file")
    assert not ok and "cannot read" in reason
    ok, reason = graph.set_parameter(NODE, "max_velocity", [1.0, -1.0, 1.0])
    assert not ok and "max_velocity" in reason
    sim.step(20)
    log = p.text()
    assert "refused goal: unknown joints ['elbow']" in log
    assert "refused goal: needs joint names and one position per name" in log
    assert log.count("is not a finite configuration inside the joint limits") == 2
    assert ticks_ok(sim, 25)
    np.testing.assert_array_equal(refs(sim, 24)[0], sim.q0)


def test_file_playback_and_cartesian_target(graph, commander, tmp_path):
    sim = commander_sim(graph)
    q0 = sim.q0
    rows = [q0 + [0.0, 0.01, 0.0], q0 + [0.0, -0.01, 0.02]]
    path = tmp_path / "ref.csv"
    path.write_text("# App. C reference file, rad\n"
                    + "\n".join(",".join(repr(float(v)) for v in r) for r in rows) + "\n")
    commander(profile="file", start="immediate", reference_file=str(path), dwell_s=0.01, loops=2)
    sim.wait_ready()
    sim.step(60)
    # rows held 10 ms each, the file played twice, then the last row is held; the playback starts
    # on tick 0, or tick 1 when the first tick fell into the commander's discovery (commander_sim)
    k0 = next(k for k in range(1, 60) if np.array_equal(refs(sim, k)[0], rows[1])) - 10
    assert k0 in (0, 1)
    for k, row in ((1, 0), (9, 0), (10, 1), (19, 1), (20, 0), (35, 1), (58, 1)):
        np.testing.assert_array_equal(refs(sim, k0 + k)[0], rows[row])
    tip = sim.arm.tip_position(q0 + [0.1, 0.05, -0.05])
    assert graph.set_parameter(NODE, "tip_target", tip.tolist()) == (True, "")
    assert graph.set_parameter(NODE, "profile", "cartesian") == (True, "")
    sim.step(1500)
    goal = cartesian_target(sim.arm, tip, rows[1])
    np.testing.assert_allclose(refs(sim, 1559)[0], goal, atol=1e-12)
    np.testing.assert_allclose(sim.arm.tip_position(refs(sim, 1559)[0]), tip, atol=1e-9)


def test_torque_demands_are_stamped_per_tick_and_follow_their_profiles(graph, commander):
    """torque_profile: a step on the profile's clock, then a logarithmic chirp, each sample equal to
    the core profile at the tick's time; bad torque parameters are refused with the reason."""
    from ddarm_control.profiles import ChirpProfile, DelayedStep
    sim = commander_sim(graph)
    torque = {}
    graph.node.create_subscription(JointState, "/ddarm/commander/torque_references",
                                   lambda m: torque.__setitem__(stamp_ns(m.header.stamp), np.array(m.effort)), QOS)
    p = commander(profile="hold", start="immediate", torque_profile="step", torque_offset="[0.0, -5.0, 0.0]",
                  torque_amplitude="[0.0, 40.0, 0.0]", torque_step_delay_s=0.03)
    sim.wait_ready()
    sim.step(60)
    # the sim waits for the references only: the last torque demand may still be on its way
    graph.spin_until(lambda: len(torque) >= len(sim.received_references), 5.0)
    assert sorted(torque) == sorted(sim.received_references), "one torque demand per reference tick"
    k0 = min(torque) // 1_000_000                  # the profiles start on the first tick handled
    step = DelayedStep([0.0, -5.0, 0.0], [0.0, 35.0, 0.0], 0.03)
    for k in range(k0, 60):
        np.testing.assert_array_equal(torque[k * 1_000_000], step.sample((k - k0) * TICK).position)
    assert "hold, torque step started" in p.text()

    for name, value, word in (("torque_amplitude", [0.0, math.nan, 0.0], "torque_amplitude"),
                              ("torque_offset", [0.0, 1.0], "torque_offset"),
                              ("torque_profile", "ramp", "torque_profile"),
                              ("chirp_sweep", "cubic", "chirp_sweep")):
        ok, reason = graph.set_parameter(NODE, name, value)
        assert not ok and word in reason, (name, reason)
    for name, value in (("chirp_sweep", "logarithmic"), ("f0_hz", 1.0), ("f1_hz", 100.0), ("duration_s", 0.05),
                        ("torque_profile", "chirp")):
        assert graph.set_parameter(NODE, name, value) == (True, "")
    torque.clear()
    sim.step(80)
    # the last change restarted the profiles at one of the new ticks: find it from the samples
    chirp = ChirpProfile([0.0, -5.0, 0.0], [0.0, 40.0, 0.0], 1.0, 100.0, 0.05, "logarithmic")
    ks = sorted(k // 1_000_000 for k in torque)
    start = next(k for k in ks if np.allclose(torque[k * 1_000_000], chirp.sample(0.0).position, atol=1e-12)
                 and np.allclose(torque[(k + 5) * 1_000_000], chirp.sample(5 * TICK).position, atol=1e-12))
    for k in range(start, ks[-1] + 1):
        np.testing.assert_allclose(torque[k * 1_000_000], chirp.sample((k - start) * TICK).position, atol=1e-12)

    # the calibration staircase: zero, then ascending holds in each direction
    from ddarm_control.profiles import StaircaseProfile
    for name, value in (("torque_levels", 0), ("torque_hold_s", 0.0)):
        ok, reason = graph.set_parameter(NODE, name, value)
        assert not ok and name in reason, (name, reason)
    for name, value in (("torque_levels", 2), ("torque_hold_s", 0.005), ("duration_s", 0.06),
                        ("torque_profile", "staircase")):
        assert graph.set_parameter(NODE, name, value) == (True, "")
    torque.clear()
    sim.step(80)
    stairs = StaircaseProfile([0.0, -5.0, 0.0], [0.0, 40.0, 0.0], 2, 0.005, 0.06)
    ks = sorted(k // 1_000_000 for k in torque)
    start = next(k for k in ks if all(np.array_equal(torque[(k + i) * 1_000_000], stairs.sample(i * TICK).position)
                                      for i in range(0, 30, 5)))
    for k in range(start, ks[-1] + 1):
        np.testing.assert_array_equal(torque[k * 1_000_000], stairs.sample((k - start) * TICK).position)
    assert {float(torque[k * 1_000_000][1]) for k in range(start, start + 30)} == {-5.0, 15.0, 35.0, -25.0, -45.0}
