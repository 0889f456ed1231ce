"""The perturbation predictions (issue 14 item 6): what the design model says a payload and a motor
swap do to the base's stiffness and bandwidth, checked against the model's own closed forms."""
import math

import numpy as np
import pytest
import yaml

from ddarm_control.params import Mode
from ddarm_description import load_arm
from ddarm_description.paths import config_dir
from ddarm_tools.experiments import perturbations as P

ARM = "mit_3dof_identified"
Q_BANDWIDTH = np.radians([0.0, 90.0, -10.0])
Q_STIFFNESS = np.radians([0.0, 60.0, -28.96])


def _set(tmp_path, perturbation, base=None):
    base = base or yaml.safe_load((config_dir() / f"{ARM}.yaml").read_text())
    path = tmp_path / f"{perturbation.name}.yaml"
    path.write_text(yaml.safe_dump(P.perturbed_set(base, perturbation)))
    return load_arm(path), load_arm(path, payload_kg=perturbation.payload_kg)


def _with_friction(tmp_path, friction_nm):
    """The identified set with joint 2's dry friction replaced (0: none), as a mapping and an arm."""
    base = yaml.safe_load((config_dir() / f"{ARM}.yaml").read_text())
    base["joints"]["joint2"]["coulomb_friction_nm"] = friction_nm
    base["name"] = f"{ARM}_friction_{friction_nm:g}".replace(".", "p")
    path = tmp_path / f"{base['name']}.yaml"
    path.write_text(yaml.safe_dump(base))
    return base, load_arm(path)


def test_the_swapped_set_has_the_motors_swapped_and_nothing_else(tmp_path):
    swapped, _ = _set(tmp_path, P.PERTURBATIONS[1])
    ideal = load_arm(ARM)
    assert [j.motor for j in swapped.params.joints] == ["bl25", "bl35", "bl25"]
    assert [j.motor for j in ideal.params.joints] == ["bl35", "bl25", "bl25"]
    assert swapped.params.servo_design == ideal.params.servo_design and not swapped.params.provenance


def test_a_payload_the_servo_does_not_know_leaves_the_predicted_stiffness(tmp_path):
    servo_arm, plant_arm = _set(tmp_path, P.PERTURBATIONS[0])
    assert plant_arm.inertia_matrix(Q_STIFFNESS)[0, 0] > servo_arm.inertia_matrix(Q_STIFFNESS)[0, 0] + 1.0
    ref = load_arm(ARM)
    assert P.predicted_stiffness_n_per_mm(servo_arm, Q_STIFFNESS, 0.75, 300.0) == pytest.approx(
        P.predicted_stiffness_n_per_mm(ref, Q_STIFFNESS, 0.75, 300.0), rel=1e-12)


def test_a_load_beyond_the_drive_gives_no_stiffness(tmp_path):
    """300 N at 0.75 m is 225 Nm: the bl35 holds it (about 614 Nm at its clamp), the bl25 on the
    swapped base does not (about 209 Nm): the model predicts that the hold gives way."""
    swapped, _ = _set(tmp_path, P.PERTURBATIONS[1])
    ref = load_arm(ARM)
    assert P.predicted_stiffness_n_per_mm(ref, Q_STIFFNESS, 0.75, 300.0) > 250.0
    assert P.predicted_stiffness_n_per_mm(swapped, Q_STIFFNESS, 0.75, 300.0) == 0.0
    assert P.predicted_stiffness_n_per_mm(swapped, Q_STIFFNESS, 0.75, 200.0) > 250.0


def test_the_torque_limited_bandwidth_falls_as_one_over_the_root_of_the_inertia(tmp_path):
    """At 90° span the identified base is torque-limited in the model (the linear PV point is higher),
    so a payload scales the prediction by sqrt(J/J') exactly (to the root finder's 1e-9)."""
    servo_arm, plant_arm = _set(tmp_path, P.PERTURBATIONS[0])
    ref = load_arm(ARM)
    before = P.predicted_bandwidth_hz(ref, ref, Q_BANDWIDTH, 0.785)
    after = P.predicted_bandwidth_hz(servo_arm, plant_arm, Q_BANDWIDTH, 0.785)
    j0, j1 = (a.inertia_matrix(Q_BANDWIDTH)[0, 0] for a in (ref, plant_arm))
    assert after == pytest.approx(before * math.sqrt(j0 / j1), rel=1e-9)
    # a small amplitude is not torque-limited: the linear point (3.06 Hz), 9.6 % above the 90° one
    assert P.predicted_bandwidth_hz(ref, ref, Q_BANDWIDTH, 0.01) > 1.05 * before


Q_JOINT3_BANDWIDTH = np.radians([0.0, 80.0, -10.0])


def _swing_torque_nm(arm, q, joint, amplitude_rad, frequency_hz):
    """J (A/√2) ω²: the torque a sine needs where the output swings A/√2, at the -3 dB point."""
    index = arm.joint_names.index(joint)
    return arm.inertia_matrix(q)[index, index] * amplitude_rad / math.sqrt(2.0) * (2.0 * math.pi * frequency_hz) ** 2


def test_the_torque_limited_point_is_where_the_output_swing_needs_the_drives_torque():
    """At the -3 dB point the output swings A/√2, not A: the base's torque-limited point at 90° span
    is where J (A/√2) ω² equals the drive's torque at its clamp (a closed form: 1e-12)."""
    ref = load_arm(ARM)
    f = P.predicted_bandwidth_hz(ref, ref, Q_BANDWIDTH, 0.785)
    servo = P._servo(ref, "joint1")
    servo.set_configuration(Q_BANDWIDTH)
    assert _swing_torque_nm(ref, Q_BANDWIDTH, "joint1", 0.785, f) == pytest.approx(P._torque_max_nm(servo), rel=1e-12)


def test_the_seed_checks_inertia_bound_and_the_torque_limited_prediction_are_one_relation():
    """The report's inertia bound (seed_checks) at the bandwidth this model predicts for the base's
    torque-limited chirp is the base's own inertia: both read the -3 dB point as the bandwidth
    analysis does (|H| = 1/√2), to the root finder's 1e-9 (10^(-3/20) in one of them was 0.06 % apart)."""
    from ddarm_tools.analysis.frequency import HALF_POWER_DB, HALF_POWER_GAIN
    from ddarm_tools.experiments import seed_checks

    ref = load_arm(ARM)
    f = P.predicted_bandwidth_hz(ref, ref, Q_BANDWIDTH, 0.785)
    servo = P._servo(ref, "joint1")
    servo.set_configuration(Q_BANDWIDTH)
    j = ref.inertia_matrix(Q_BANDWIDTH)[0, 0]
    bound = seed_checks.inertia_bound("joint1", "bl35", P._torque_max_nm(servo), f, 0.785, j)
    assert bound.max_inertia_kg_m2 == pytest.approx(j, rel=1e-9)
    assert 20 * math.log10(HALF_POWER_GAIN) == pytest.approx(HALF_POWER_DB, abs=1e-12)


def test_past_the_linear_error_the_braking_curve_takes_joint_3_to_its_torque_limit():
    """Joint 3 (h33 = 0.76 kg m²) has torque to spare at its linear -3 dB point, but a 90° chirp's
    error there exceeds e_lin = τ_max / K_p, where the PV law's braking curve takes over (measured:
    3.48 Hz, and 2.91 Hz with the braking curve patched out): the model predicts the torque-limited
    point, above the linear one; a 0.05 rad chirp stays on the linear point, the same as the base's
    (the gains are normalised by the inertia), to the root finder's 1e-9."""
    ref = load_arm(ARM)
    linear = P.predicted_bandwidth_hz(ref, ref, Q_JOINT3_BANDWIDTH, 0.05, "joint3")
    large = P.predicted_bandwidth_hz(ref, ref, Q_JOINT3_BANDWIDTH, 0.785, "joint3")
    assert linear == pytest.approx(P.predicted_bandwidth_hz(ref, ref, Q_BANDWIDTH, 0.05), rel=1e-9)
    assert large > 1.1 * linear
    servo = P._servo(ref, "joint3")
    servo.set_configuration(Q_JOINT3_BANDWIDTH)
    assert _swing_torque_nm(ref, Q_JOINT3_BANDWIDTH, "joint3", 0.785, large) == pytest.approx(
        P._torque_max_nm(servo), rel=1e-12)


def test_a_bandwidth_prediction_for_an_unknown_joint_names_the_joints():
    ref = load_arm(ARM)
    with pytest.raises(ValueError, match="joint must be one of joint1, joint2, joint3; got 'joint4'"):
        P.predicted_bandwidth_hz(ref, ref, Q_BANDWIDTH, 0.785, "joint4")


def test_a_fed_forward_reference_velocity_raises_the_linear_bandwidth(tmp_path):
    """The linear PV point with the zero K_v s (the rule's law) against position and velocity fed back
    (the identified set's): at ζ = 0.5 without the lag, ω_-3dB/ω_n = 1.82 against 1.27 (ratio 1.43);
    the lag lowers both. Checked: the fed-forward point is at least 1.3 times the other, and the
    identified set's small-amplitude point is the plain second-order-with-lag's (the root finder's 1e-9)."""
    data = yaml.safe_load((config_dir() / f"{ARM}.yaml").read_text())
    for design in data["servo_design"].values():
        design["pv_velocity_feedforward"] = True
    (tmp_path / "fed.yaml").write_text(yaml.safe_dump(data))
    fed, identified = load_arm(tmp_path / "fed.yaml"), load_arm(ARM)
    f_fed = P.predicted_bandwidth_hz(fed, fed, Q_BANDWIDTH, 0.001)
    f_feedback = P.predicted_bandwidth_hz(identified, identified, Q_BANDWIDTH, 0.001)
    assert f_fed > 1.3 * f_feedback
    servo = P._servo(identified, "joint1")
    servo.set_configuration(Q_BANDWIDTH)
    kp, kv, _ = servo.torque_gains_nm(Mode.POSITION)
    j, tau = identified.inertia_matrix(Q_BANDWIDTH)[0, 0], servo.tau_s
    w = 2.0 * math.pi * f_feedback
    assert abs(kp / j / tau / ((1j * w) ** 3 + (1j * w) ** 2 / tau + kv / j / tau * 1j * w + kp / j / tau)) == (
        pytest.approx(1.0 / math.sqrt(2.0), rel=1e-9))


def test_perturb_refuses_an_unknown_set(capsys):
    assert P.main(["--arm", "mit_4dof", "--out", "/nonexistent/never"]) == 1
    assert "unknown arm 'mit_4dof'" in capsys.readouterr().err


Q_COUPLING = np.radians([0.0, 90.0, -5.0])


def test_the_coupling_prediction_follows_the_passive_joints_velocity_loop(tmp_path):
    """|q2/q3| = |G23| ω / √((J22 ω)² + K_v²): nothing on the balanced ideal arm; on the identified
    one |G23| ω / K_v far below the loop's crossover and |G23| / J22 far above it (1e-6), about
    where joint 3 holds its gravity load (the PV law's static error); a 5 kg tip payload the servo
    does not know sags joint 3 more, adds m l2 l6 cos(α3 − α2) to G23 and m l2² to J22 (the plant's
    G), and leaves the servo's K_v. Without friction the amplitude drops out."""
    from ddarm_control.params import Mode
    base, ref = _with_friction(tmp_path, 0.0)
    ideal = load_arm("mit_3dof")
    assert P.predicted_coupling_ratio(ideal, ideal, Q_COUPLING, 2, 1, 0.5, 0.1) < 1e-12
    g = ref.inertia_matrix(Q_COUPLING)
    servo = P._servo(ref, "joint2")
    servo.set_configuration(Q_COUPLING)
    kv = servo.torque_gains_nm(Mode.POSITION)[1]
    held = P.held_configuration(ref, ref, Q_COUPLING, 2)
    servo3 = P._servo(ref, "joint3")
    servo3.set_configuration(held)
    # joint 3 holds its gravity load with the PV law's static error, and nothing else moves
    assert Q_COUPLING[2] - held[2] == pytest.approx(
        ref.gravity_torque(held)[2] / servo3.torque_gains_nm(Mode.POSITION)[0], rel=1e-9)
    assert held[2] < Q_COUPLING[2] and np.array_equal(held[:2], Q_COUPLING[:2])
    g = ref.inertia_matrix(held)
    servo.set_configuration(held)
    kv = servo.torque_gains_nm(Mode.POSITION)[1]
    assert P.predicted_coupling_ratio(ref, ref, Q_COUPLING, 2, 1, 1e-4, 0.1) == pytest.approx(
        abs(g[1, 2]) * 2 * math.pi * 1e-4 / kv, rel=1e-6)
    assert P.predicted_coupling_ratio(ref, ref, Q_COUPLING, 2, 1, 1e5, 0.1) == pytest.approx(
        abs(g[1, 2]) / g[1, 1], rel=1e-6)
    assert P.predicted_coupling_ratio(ref, ref, Q_COUPLING, 2, 1, 0.5, 0.01) == pytest.approx(
        P.predicted_coupling_ratio(ref, ref, Q_COUPLING, 2, 1, 0.5, 0.1), rel=1e-12)
    servo_arm, plant_arm = _set(tmp_path, P.PERTURBATIONS[0], base)
    sagged = P.held_configuration(servo_arm, plant_arm, Q_COUPLING, 2)
    assert sagged[2] < held[2] - math.radians(5.0)       # the payload's 29 Nm more on the same K_p
    g0, gp = ref.inertia_matrix(sagged), plant_arm.inertia_matrix(sagged)
    l2, l6 = (ref.params.role(r).length_m for r in ("upper_arm", "forearm"))
    assert gp[1, 2] - g0[1, 2] == pytest.approx(5.0 * l2 * l6 * math.cos(sagged[2] - sagged[1]), abs=1e-9)
    assert gp[1, 1] - g0[1, 1] == pytest.approx(5.0 * l2 ** 2, abs=1e-9)
    servo.set_configuration(sagged)
    kv = servo.torque_gains_nm(Mode.POSITION)[1]
    w = 2 * math.pi * 5.0
    assert P.predicted_coupling_ratio(servo_arm, plant_arm, Q_COUPLING, 2, 1, 5.0, 0.1) == pytest.approx(
        abs(gp[1, 2]) * w / math.hypot(gp[1, 1] * w, kv), rel=1e-9)


def test_dry_friction_on_the_passive_joint_holds_it_still_below_its_describing_functions_torque(tmp_path):
    """With dry friction F on joint 2, the model takes its describing function (a damping 4F/(π u)
    at the velocity amplitude u). Checked against an independent solution: the fixed point of
    X = T / |−J22 ω² + i ω (K_v + 4F/(π ω X))| by bisection on X, to 1e-9. Friction lowers the
    0.5 Hz ratio and barely the 5 Hz one (the coupling torque there is 100 times larger); a joint
    whose coupling torque T = |G23| A ω² is at most 4F/π is held still; the amplitude must be a
    positive finite angle."""
    from ddarm_control.params import Mode
    _, free = _with_friction(tmp_path, 0.0)
    _, rough = _with_friction(tmp_path, 0.0183)
    held = P.held_configuration(rough, rough, Q_COUPLING, 2)
    g = rough.inertia_matrix(held)
    servo = P._servo(rough, "joint2")
    servo.set_configuration(held)
    kv = servo.torque_gains_nm(Mode.POSITION)[1]

    def fixed_point(frequency_hz, amplitude, friction):
        w = 2 * math.pi * frequency_hz
        torque = abs(g[1, 2]) * amplitude * w * w

        def excess(x):                       # the response a swing x asks for, minus x
            damping = kv + 4 * friction / (math.pi * w * x)
            return torque / abs(complex(-g[1, 1] * w * w, w * damping)) - x
        lo, hi = 1e-15, torque / abs(complex(-g[1, 1] * w * w, w * kv))
        for _ in range(200):
            mid = 0.5 * (lo + hi)
            lo, hi = (mid, hi) if excess(mid) > 0 else (lo, mid)
        return 0.5 * (lo + hi) / amplitude
    for frequency in (0.5, 5.0):
        assert P.predicted_coupling_ratio(rough, rough, Q_COUPLING, 2, 1, frequency, 0.1) == pytest.approx(
            fixed_point(frequency, 0.1, 0.0183), rel=1e-9)
    low = P.predicted_coupling_ratio(rough, rough, Q_COUPLING, 2, 1, 0.5, 0.1) / \
        P.predicted_coupling_ratio(free, free, Q_COUPLING, 2, 1, 0.5, 0.1)
    high = P.predicted_coupling_ratio(rough, rough, Q_COUPLING, 2, 1, 5.0, 0.1) / \
        P.predicted_coupling_ratio(free, free, Q_COUPLING, 2, 1, 5.0, 0.1)
    assert low < 0.8 and 0.99 < high < 1.0
    w = 2 * math.pi * 0.5
    stuck = 4 * 0.0183 / math.pi / (abs(g[1, 2]) * w * w)        # the amplitude whose T is 4F/π
    assert P.predicted_coupling_ratio(rough, rough, Q_COUPLING, 2, 1, 0.5, 0.999 * stuck) == 0.0
    assert P.predicted_coupling_ratio(rough, rough, Q_COUPLING, 2, 1, 0.5, 1.01 * stuck) > 0.0
    for bad in (0.0, -0.1, math.nan, math.inf):
        with pytest.raises(ValueError, match="positive finite angle"):
            P.predicted_coupling_ratio(rough, rough, Q_COUPLING, 2, 1, 0.5, bad)


def test_coupling_rows_are_compared_as_read_and_as_the_true_coupling(tmp_path, monkeypatch):
    """A coupling row is Table 7-II's reading (resolver counts), the design model predicts the true
    coupling: perturb reports the ratio of both. A fake runner answers every experiment with a row
    and, for the coupling runs, a true coupling 3 dB below it on the unperturbed arm and 1 dB below
    on the perturbed ones: the row's ratio and the true one differ by those 2 dB."""
    from types import SimpleNamespace

    from ddarm_tools.experiments import runner

    def fake_run(experiment, out_root, short=False, composed=False):
        perturbed = str(experiment.sim["arm"]).endswith(".yaml")
        row = P.EXPERIMENTS[experiment.name]
        value = (-40.0 if perturbed else -46.0) if P._is_db(row) else (2.0 if perturbed else 2.5)
        truth = value - (1.0 if perturbed else 3.0)
        run_dir = tmp_path / f"{experiment.name}-{len(list(tmp_path.iterdir()))}"
        run_dir.mkdir()
        return SimpleNamespace(rows={row: value}, run_dir=run_dir,
                               metrics={"analyses": {"coupling_truth": {"passive": {
                                   "joint2": {"fundamental_ratio_db": truth}}}}})
    monkeypatch.setattr(runner, "run_experiment", fake_run)
    results = P.run("mit_3dof_identified", tmp_path, short=True, composed=False, log=lambda _line: None)
    for r in results:
        if P._is_db(r["row"]):
            assert r["measured_ratio"] == pytest.approx(10 ** (6.0 / 20))
            assert r["true_ratio"] == pytest.approx(10 ** (8.0 / 20))
        else:
            assert "true_ratio" not in r
    assert "true coupling's ratio" in P.markdown(results, "mit_3dof_identified")
