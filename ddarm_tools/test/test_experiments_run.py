"""CI's end-to-end short forms: the graph up (sim, servos, commander, recorder as processes),
recorded, stopped, analysed; metrics checked against physical claims with stated tolerances."""
import json
from dataclasses import replace

import numpy as np
import pytest

from ddarm_description.testing import held_domain
from ddarm_tools.analysis.bagio import read_bag
from ddarm_tools.experiments.definition import load_experiment
from ddarm_tools.experiments.runner import run_experiment

pytestmark = pytest.mark.integration


@pytest.fixture
def env():
    with held_domain() as (_, environment):
        yield environment


def _static_error_rad(arm_name: str, mode: str, joint2_rad: float) -> float:
    """Reference minus position at rest: joint 2's gravity load over the law's K_p (arm model)."""
    from ddarm_control.laws import JointServo
    from ddarm_control.params import Mode, ServoParameters
    from ddarm_description import load_arm
    arm = load_arm(arm_name)
    q = np.radians([0.0, 90.0, -10.0])
    q[1] = joint2_rad
    servo = JointServo(ServoParameters(arm=arm_name, joint="joint2"), arm)
    servo.set_configuration(q)
    return float(arm.gravity_torque(q)[1] / servo.torque_gains_nm(Mode(mode))[0])


def _ticks(result):
    return round(result.metrics["duration_s"] * 1000)


@pytest.mark.parametrize("name", ["step_pv", "step_pva"])
def test_step_short_forms(env, tmp_path, name):
    """Both laws reach and hold a 0.05 rad step (PVA once sustained a 19 Hz limit cycle here, its
    current sign taken from the raw request: it never settled into the band)."""
    result = run_experiment(load_experiment(name), tmp_path, short=True, env=env)
    counts = result.metrics["recorded_messages"]["topics"]
    # the simulator starts only once the recorder listens to its topics: every tick is in the bag
    assert counts["/clock"]["messages"] == _ticks(result)
    assert counts["/ddarm/joint_states"]["messages"] == _ticks(result)
    # the simulator starts only once the recorder reports a matched reader for every publisher in the
    # graph (/ddarm/recorder/subscriptions): the servos' commands are in the bag from tick 0 too
    # (before, a servo's writer once matched the recorder late under load: 510 of 900 ticks)
    stamps = read_bag(result.bag, ["/ddarm/joint2/current_command/stamped"])[
        "/ddarm/joint2/current_command/stamped"].time_s
    ticks = np.rint(stamps * 1000).astype(int)
    np.testing.assert_array_equal(ticks, np.arange(_ticks(result)))
    step = result.metrics["analyses"]["step"]
    # the joint reaches the 0.05 rad step less the static error of the law against the joint's gravity
    # load, G/K_p (1.9 mrad for PV on the identified arm, whose PV loop is 7× slower than the rule;
    # < 0.1 mrad for PVA): final value within 2 % of the change of that, settled in the record
    offset = _static_error_rad(result.metrics["arm"], "position" if name == "step_pv" else "position_accel",
                               step["initial_value"] + 0.05)
    assert abs(step["final_value"] - step["initial_value"] - (0.05 - offset)) < 0.02 * 0.05, offset
    assert step["settling_time_s"] is not None and 0.005 < step["delay_time_s"] < 0.2
    assert (result.run_dir / "report.md").exists() and (result.run_dir / "step" / "step_response.png").exists()


def test_coupling_short_form_ideal_at_the_resolver_floor_identified_at_the_thesis_and_unbalanced_worse(env, tmp_path):
    """Table 7-II's 95° motor 2 -> motor 1 row at 5 Hz, joint 2 passive in its velocity loop, read
    as the thesis did (peak to peak of the resolver angles). The ideal arm is decoupled: its true
    coupling (sine fit on the ground truth) is below -60 dB, under one 16-bit count (96 µrad) of
    the 0.08 rad drive, so the row reads the resolver's floor: at least one count peak to peak
    (-64.4 dB of the 0.16 rad swing) and far below the thesis's -31 dB. The identified arm (its
    forearm fitted across its axis to this row and the 0.5 Hz one) within the ±6 dB acceptance of
    -31 dB; the unbalanced arm (g6 = 0.08 m along the axis, m4 != m5) at least 10 dB above the floor."""
    experiment = load_experiment("coupling_m2m1_95_5hz")
    ideal = run_experiment(replace(experiment, sim={**experiment.sim, "arm": "mit_3dof"}), tmp_path, short=True,
                           env=env)
    identified = run_experiment(experiment, tmp_path, short=True, env=env)
    unbalanced = run_experiment(load_experiment("coupling_m2m1_95_5hz_unbalanced"), tmp_path, short=True, env=env)
    i, d = (r.rows["yt.t72.m2m1.95.5hz"] for r in (ideal, identified))
    u = unbalanced.rows["yt.t72.m2m1.95.5hz.unbalanced"]
    one_count_db = 20 * np.log10(2 * np.pi / 2 ** 16 / 0.16)
    assert one_count_db - 0.5 <= i < -50.0 and abs(d - (-31.0)) <= 6.0 and u > i + 10.0, (i, d, u)
    truth = ideal.metrics["analyses"]["coupling_truth"]["passive"]["joint2"]["fundamental_ratio_db"]
    assert truth < -60.0, truth
    assert json.loads((identified.run_dir / "metrics.json").read_text())["rows"]


def test_torque_step_short_form(env, tmp_path):
    """The torque loop end to end (fixture-locked joint 2, the estimator in the loop, the demand
    stamped by the commander): the estimate reaches the 40 Nm step and settles. Overshoot < 50 %:
    with every KCL-residual sample taken as a fault the estimate froze through the bridges' rail
    transient and the step overshot by 113 %; the PI design gives about 16 %."""
    result = run_experiment(load_experiment("torque_step"), tmp_path, short=True, env=env)
    step = result.metrics["analyses"]["step"]
    # 2 % of the change: the settling band, and the estimate's calibration error is < 1 % here
    assert abs(step["final_value"] - step["initial_value"] - 40.0) < 0.02 * 40.0
    assert step["settling_time_s"] is not None and 0.0 < step["delay_time_s"] < 0.02
    assert step["overshoot_pct"] < 50.0
    servo_log = (result.run_dir / "logs" / "servo_joint2.log").read_text()
    assert "holding" not in servo_log and "-> hold" not in servo_log, "the servo stayed in torque mode"
    assert "not subscribed" not in (result.run_dir / "logs" / "sim.log").read_text()


@pytest.mark.parametrize("reluctance_nm_per_a2", [None, 0.0921])
def test_torque_calibration_short_form(env, tmp_path, reluctance_nm_per_a2):
    """The estimator calibrated from a bag of the ROS graph: the fixture turns every joint slowly
    while the open-loop servos pass the commander's torque staircase (6 s: 30 deg of joints 2 and 3,
    75 deg of joint 1). `calibrate` recovers the simulated motors: the catalogue's ripple
    harmonics to 0.1 percentage point (the fixture-grid run recovers them to 0.01), kt the same
    both ways to 0.1 % once the even term is fitted beside it, that term to 2 % of the motor's
    K_t/I_max (0.005 Nm/A² on bl25: a 1 % error in kt± at the staircase's 6 A), the sim's
    commutation offset (0) to 1 deg el, and the fitted estimate stays within ±2 % of the delivered
    torque (our estimator target). On the shipped set (no even term) and on it with bl25's
    reluctance term at the size fig. 7-7's CCW row asks for (docs/IDENTIFICATION.md: a kt± fit
    alone then leaves the estimate 4.5 % off); the CW/CCW slopes then differ by the term."""
    import yaml

    from ddarm_description import load_arm
    from ddarm_description.params import resolve_arm_path
    from ddarm_tools.experiments.definition import arm_name
    experiment = load_experiment("torque_calibration")
    arm_ref = arm_name(experiment)
    if reluctance_nm_per_a2 is not None:
        data = yaml.safe_load(resolve_arm_path(arm_ref).read_text())
        data["name"] = "with_reluctance"
        data.setdefault("catalogue_overrides", {}).setdefault("motors", {}).setdefault("bl25", {})[
            "reluctance_torque_nm_per_a2"] = reluctance_nm_per_a2
        arm_ref = str(tmp_path / "with_reluctance.yaml")
        (tmp_path / "with_reluctance.yaml").write_text(yaml.safe_dump(data))
        experiment = replace(experiment, sim={**experiment.sim, "arm": arm_ref})
    result = run_experiment(experiment, tmp_path, short=True, env=env)
    joints = result.metrics["analyses"]["calibrate"]["joints"]
    arm = load_arm(arm_ref)               # the simulated set's ripple (identified: fitted)
    for j in arm.params.joints:
        m = joints[j.name]
        motor = arm.catalogue.motor(j.motor)
        for h in motor.torque_ripple:
            assert m["ripple_pct"][str(h.per_revolution)] == pytest.approx(100 * h.amplitude, abs=0.1), j.name
        assert m["kt_positive_nm_per_a"] == pytest.approx(m["kt_negative_nm_per_a"], rel=1e-3)
        assert m["even_torque_nm_per_a2"] == pytest.approx(
            motor.reluctance_torque_nm_per_a2, abs=0.02 * motor.kt_nm_per_a / motor.instantaneous_current_a)
        assert abs(m["commutation_offset_deg_el"]) < 1.0 and m["phase_order"] == -1
        assert m["after_max_error_pct"] < 2.0
    assert (result.run_dir / "calibrate" / "calibration.yaml").exists()
    assert set(result.rows) == {"yt.cal.cw", "yt.cal.ccw"}
    ratio = result.rows["yt.cal.ccw"] / result.rows["yt.cal.cw"]
    # fig. 7-7's joint is bl25: symmetric to the regression's noise without the term, and about the
    # thesis's 1.166 with it (1.162 in the full-length run: docs/IDENTIFICATION.md)
    if reluctance_nm_per_a2 is None:
        assert ratio == pytest.approx(1.0, abs=0.005)
    else:
        assert 1.12 < ratio < 1.21


def test_step_short_form_composed_in_one_process(env, tmp_path):
    """The runner's --composed: every node in one process (composed_graph), the same lockstep and
    the same bag: every tick recorded, the step row the same as the separate processes give."""
    separate = run_experiment(load_experiment("step_pva"), tmp_path, short=True, env=env)
    composed = run_experiment(load_experiment("step_pva"), tmp_path, short=True, env=env, composed=True)
    counts = composed.metrics["recorded_messages"]["topics"]
    assert counts["/clock"]["messages"] == _ticks(composed)
    assert counts["/ddarm/joint2/current_command/stamped"]["messages"] == _ticks(composed)
    # lockstep: the same inputs give the same messages, however the nodes are hosted
    assert composed.rows == separate.rows
    assert (composed.run_dir / "logs" / "graph.log").exists()


ECHO = """
import json, signal, sys, rclpy
from rclpy.experimental import EventsExecutor
from rclpy.qos import QoSProfile
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState
rclpy.init()
node = rclpy.create_node("external_echo")
stamps = []
node.create_subscription(Clock, "/clock", lambda m: None, QoSProfile(depth=100))
node.create_subscription(JointState, "/ddarm/joint_states",
                         lambda m: stamps.append(m.header.stamp.sec * 10**9 + m.header.stamp.nanosec),
                         QoSProfile(depth=100))
executor = EventsExecutor()
executor.add_node(node)
stop = []
signal.signal(signal.SIGTERM, lambda *_: stop.append(1))
while not stop:
    executor.spin_once(timeout_sec=0.05)
json.dump(stamps, open(sys.argv[1], "w"))
"""


def test_composed_with_a_reader_in_another_process_gives_the_same_rows_and_bag(env, tmp_path):
    """A `ros2 topic echo` of the joint states while the composed graph runs: that topic goes
    through DDS for every reader (ddarm_tools.ros_intra_process), the others stay in the process; the
    lockstep, the bag (every tick once) and the rows are as without it, and the outside reader gets
    each tick it hears once, in order."""
    import subprocess
    import sys
    from dataclasses import replace

    from ddarm_description import topics as T
    experiment = load_experiment("step_pva")
    # tick 0 waits for the echo as for the commander (a state listener): discovery of the outside
    # process may take longer than the short run
    watched = replace(experiment, sim={**experiment.sim, "startup_state_listeners": [T.COMMANDER_NODE,
                                                                                     "/external_echo"]})
    echo = subprocess.Popen([sys.executable, "-c", ECHO, str(tmp_path / "echo.json")], env=env)
    try:
        composed = run_experiment(watched, tmp_path, short=True, env=env, composed=True)
    finally:
        echo.terminate()
        echo.wait(30)
    alone = run_experiment(load_experiment("step_pva"), tmp_path, short=True, env=env, composed=True)
    assert composed.rows == alone.rows
    counts = composed.metrics["recorded_messages"]["topics"]
    assert counts["/ddarm/joint_states"]["messages"] == counts["/clock"]["messages"] == _ticks(composed)
    stamps = json.loads((tmp_path / "echo.json").read_text())
    assert len(stamps) > _ticks(composed) // 2 and stamps == sorted(set(stamps))
