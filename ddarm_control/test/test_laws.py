"""Servo laws on the single-joint plant, parameter validation, input checks, modes."""
import math
from pathlib import Path

import numpy as np
import pytest

from ddarm_control.design import CurrentLoop, closed_loop_polynomial, pv_gains, pva_gains
from ddarm_control.laws import JointServo
from ddarm_control.params import Mode, ServoParameters, parameter_specs, parameter_table_markdown
from ddarm_control.plant import SensorOptions, SingleJointPlant, run_closed_loop, step_response
from ddarm_description import load_arm

ARM = load_arm("mit_3dof")
DOC = Path(__file__).resolve().parents[2] / "docs" / "CONTROL.md"
# Linear-regime step: below e_lin = τ_clamp/K_p of the PVA law (≈0.8 mrad on joint2), 5 counts of
# the resolver, so the resolver is not quantised here (the figures would be count artefacts);
# tach ripple and noise are on.
LINEAR_STEP_RAD = 5.0e-4
TACH_ONLY = SensorOptions(quantise_resolver=False, tach_ripple=True, noise=True)


def servo(joint="joint2", **changes) -> JointServo:
    return JointServo(ServoParameters(joint=joint).with_changes(**changes), ARM)


# ---------------------------------------------------------------- design rule
@pytest.mark.parametrize("joint", ARM.joint_names)
def test_design_places_the_stated_poles(joint):
    s = servo(joint)
    tau = s.tau_s
    assert tau == pytest.approx(CurrentLoop.from_drive(s.drive).time_constant_s + 0.5e-3)
    pva = np.roots(closed_loop_polynomial(pva_gains(tau, 1.0), tau))
    np.testing.assert_allclose(pva.real, -1.0 / tau, rtol=1e-4)       # triple root: ~1e-5 spread
    pv = np.sort_complex(np.roots(closed_loop_polynomial(pv_gains(tau), tau)))
    np.testing.assert_allclose(np.abs(pv), 1.0 / (2.0 * tau), rtol=1e-9)
    pair = pv[np.abs(pv.imag) > 0]
    assert -pair[0].real / abs(pair[0]) == pytest.approx(0.5)


def test_gain_schedule_follows_base_inertia():
    s = servo("joint1")
    kp_nominal = s.torque_gains_nm(Mode.POSITION_ACCEL)[0]
    q = ARM.nominal_configuration().copy()
    q[1], q[2] = math.radians(35.0), math.radians(-20.0)      # arm stretched out: larger h11
    assert s.set_configuration(q) is None
    ratio = ARM.inertia_matrix(q)[0, 0] / ARM.inertia_matrix(ARM.nominal_configuration())[0, 0]
    assert ratio > 1.2
    assert s.torque_gains_nm(Mode.POSITION_ACCEL)[0] == pytest.approx(kp_nominal * ratio)
    unscheduled = servo("joint1", schedule_gains=False)
    unscheduled.set_configuration(q)
    assert unscheduled.torque_gains_nm(Mode.POSITION_ACCEL)[0] == pytest.approx(kp_nominal)
    assert s.set_configuration([0.0, math.nan, 0.0]) is not None


# ---------------------------------------------------------------- PV vs PVA (thesis fig. 7-5)
@pytest.mark.parametrize("joint", ARM.joint_names)
def test_pva_is_faster_and_better_damped_than_pv(joint):
    pv, _ = step_response(joint, Mode.POSITION, LINEAR_STEP_RAD, sensors=TACH_ONLY)
    pva, trace = step_response(joint, Mode.POSITION_ACCEL, LINEAR_STEP_RAD, sensors=TACH_ONLY)
    # Design model: delay 4.28 τ vs 2.68 τ (ratio 0.63), overshoot 8.1 % vs 0, settling 13.3 τ vs
    # 7.5 τ. Margins: delay is read on the 1 ms sample grid (±1 ms of ~12 ms), noise moves
    # overshoot by < 1 point.
    assert pva.delay_s <= 0.75 * pv.delay_s
    assert pv.overshoot_fraction >= 0.05
    assert pva.overshoot_fraction <= pv.overshoot_fraction - 0.04
    assert pva.settling_s <= 0.75 * pv.settling_s
    assert not trace.saturated.any()


def test_large_step_with_full_sensors_settles():
    # 0.2 rad: far beyond the linear regime (current clamp, bus-limited current slew); the braking
    # curve must stop the joint without a limit cycle. Band 2 % = 42 resolver counts.
    for mode in (Mode.POSITION, Mode.POSITION_ACCEL):
        m, trace = step_response("joint2", mode, 0.2, duration_s=0.4)
        assert trace.saturated.any()
        assert m.overshoot_fraction < 0.05
        assert m.settling_s < 0.2


# ---------------------------------------------------------------- bumpless switching
def _switch_run(bumpless_time_s: float):
    s = servo("joint2", mode="position", bumpless_time_s=bumpless_time_s)
    q0 = ARM.nominal_configuration()[1]
    plant = SingleJointPlant(s.drive, s.inertia_kg_m2, angle_rad=q0, sensors=TACH_ONLY,
                             rng=np.random.default_rng(3))
    amp, f = 0.002, 2.0           # in the linear regime of both laws
    w = 2 * math.pi * f
    ref = lambda t: (q0 + amp * math.sin(w * t), amp * w * math.cos(w * t), -amp * w * w * math.sin(w * t))
    t_switch = 0.3
    trace = run_closed_loop(s, plant, 0.6, ref, [(t_switch, Mode.POSITION_ACCEL), (0.45, Mode.POSITION)])
    return trace, int(round(t_switch / 1e-3))


def test_mode_switch_during_motion_is_bumpless():
    trace, k = _switch_run(0.05)
    di = np.abs(np.diff(trace.current_command_a))
    before = di[k - 50:k - 1].max()
    # Bound: the sample-to-sample change at either switch is at most twice the largest change of
    # the 50 ms before (the transfer offset removes the law difference; what remains is one period
    # of the new law's own evolution).
    bound = 2.0 * before
    assert di[k - 1:k + 1].max() <= bound
    assert di[449:451].max() <= bound
    # without the transfer the same switch is a spike above the bound (the test can fail)
    raw, _ = _switch_run(0.0)
    assert np.abs(np.diff(raw.current_command_a))[k - 1:k + 1].max() > bound


def test_passive_is_zero_and_hold_keeps_position():
    s = servo("joint2", mode="passive")
    out = s.step(0.0, 1.0, 0.0, 0.0, 0.0, 1.2, 0.0, 0.0)
    assert out.current_command_a == 0.0 and out.mode is Mode.PASSIVE
    assert s.set_mode("hold") is None
    out = s.step(0.001, 1.01, 0.0, 0.0, 0.0, 1.2, 0.0, 0.0)      # hold captures 1.01, ignores 1.2
    assert out.mode is Mode.HOLD and out.error == 0.0
    out = s.step(0.002, 1.0, 0.0, 0.0, 0.0, 1.2, 0.0, 0.0)
    assert out.error == pytest.approx(0.01)
    assert s.set_mode("bogus") is not None


def test_passive_gravity_compensation_outputs_only_the_gravity_current():
    """An unservoed joint held up like a counterbalance: tau_g(q)/(kt g) at its measured angle,
    independent of the reference and of the position error (no feedback)."""
    s = servo("joint2", mode="passive", passive_gravity_compensation=True)
    q = s.nominal_configuration.copy()
    t = 0.0
    for angle in (1.2, 1.6, 2.0):
        q[s.index] = angle
        expected = s.arm.gravity_torque(q)[s.index] * s.loop.amps_per_nm
        for reference in (angle, angle + 0.3):
            t += 1e-3                   # a measurement counts only when its time advances
            out = s.step(t, angle, 0.0, 0.0, 0.0, reference, 0.0, 0.0)
            assert out.current_command_a == pytest.approx(expected, rel=1e-12) and out.error == 0.0
    assert abs(expected) > 0.5          # 26 Nm cos(2.0 rad) on joint 2: not trivially zero


def test_passive_velocity_loop_damps_without_holding_a_position():
    """passive_velocity_loop: the PV law's velocity loop alone, -K_v q̇ at the scheduled inertia,
    whatever the position or reference; zero at rest. On the plant, a joint pushed to 0.5 rad/s
    comes to rest (20 time constants J/K_v) where it coasted to, not back at the reference: the
    travel is v0 J/K_v for an ideal loop, here within 1.0-1.6 times that (the current loop's DC
    gain of 0.91 and its back-emf droop weaken the drag, the 1 ms hold delays it)."""
    s = servo("joint2", mode="passive", passive_velocity_loop=True)
    kv = s.torque_gains_nm(Mode.POSITION)[1]
    out = s.step(0.001, 1.3, 0.2, 0.0, 0.0, 1.6, 0.0, 0.0)
    assert out.current_command_a == pytest.approx(-kv * 0.2 * s.loop.amps_per_nm, rel=1e-12)
    assert s.step(0.002, 1.0, 0.0, 0.0, 0.0, 1.6, 0.0, 0.0).current_command_a == 0.0
    s = servo("joint2", mode="passive", passive_velocity_loop=True)
    plant = SingleJointPlant(s.drive, s.inertia_kg_m2, angle_rad=1.5,
                             sensors=SensorOptions(quantise_resolver=False, tach_ripple=False, noise=False))
    plant.velocity_rad_s = 0.5
    tau = s.inertia_kg_m2 / kv
    trace = run_closed_loop(s, plant, 20 * tau, lambda t: (1.5, 0.0, 0.0))
    assert abs(plant.velocity_rad_s) < 1e-4
    assert 1.0 <= (trace.angle_rad[-1] - 1.5) / (0.5 * tau) <= 1.6


def test_torque_mode_tracks_the_estimate():
    s = servo("joint2", mode="torque")
    plant = SingleJointPlant(s.drive, s.inertia_kg_m2, angle_rad=1.5, sensors=TACH_ONLY,
                             load_torque=lambda _th: 0.0)
    demand, est = 40.0, []
    for k in range(300):
        pos, vel, cur, torque = plant.measure()
        out = s.step(k * 1e-3, pos, vel, cur, torque, 1.5, 0.0, demand)
        est.append(plant.motor_torque_nm)
        plant.advance(out.current_command_a, 1e-3)
    # the PI removes the proportional current loop's 9 % droop and the back-emf loss; 0.5 %:
    # current noise (13 mA rms ≈ 0.1 Nm) and the moving rotor's back-emf
    assert est[-1] == pytest.approx(demand, rel=5e-3)


def test_open_loop_passes_the_demand_on_without_feedback():
    """Open loop (drive identification): the command is the demand's current (1/(k_t × the current
    loop's DC gain) A per Nm, so the drive's torque equals the demand at DC) at once, without feedback
    (the measured torque is ignored) and without a bumpless offset after a switch from PVA."""
    s = servo("joint2", mode="position_accel")
    for k in range(20):
        s.step(k * 1e-3, 1.0, 0.0, 2.0, 0.0, 1.05, 0.0, 0.0)         # a large PVA output
    assert s.set_mode("open_loop") is None
    for k, demand in enumerate((10.0, -25.0, 0.0)):
        out = s.step((20 + k) * 1e-3, 1.0, 3.0, 1.0, 99.0, 7.0, 0.0, demand)   # off-range position: unused
        assert out.reference_rejected is None and out.mode is Mode.OPEN_LOOP
        assert out.current_command_a == pytest.approx(demand * s.loop.amps_per_nm, rel=1e-12)
    out = s.step(0.1, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 1e6)
    assert out.saturated and out.current_command_a == pytest.approx(s.current_limit_a)
    out = s.step(0.101, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, math.nan)      # a NaN demand: the last good one
    assert out.reference_rejected and out.current_command_a == pytest.approx(s.current_limit_a)


# ---------------------------------------------------------------- input checks
@pytest.mark.parametrize("bad", [math.nan, math.inf, -math.inf, 3.0, 0.1])
def test_bad_reference_is_refused_and_last_good_kept(bad):
    s = servo("joint2", mode="position")
    s.step(0.0, 1.0, 0.0, 0.0, 0.0, 1.1, 0.0, 0.0)
    out = s.step(0.001, 1.0, 0.0, 0.0, 0.0, bad, 0.0, 0.0)       # joint2 range is 20°..160°
    assert out.reference_rejected
    assert out.error == pytest.approx(0.1)
    assert math.isfinite(out.current_command_a)


def test_stale_joint_state_puts_the_joint_in_hold():
    s = servo("joint2", mode="position", stale_periods=5)
    for k in range(3):
        out = s.step(k * 1e-3, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, measurement_stamp=k * 1e-3)
    assert out.mode is Mode.POSITION and not out.stale
    for k in range(3, 8):            # stamp frozen at 2 ms: 5 periods old at 7 ms, not beyond
        out = s.step(k * 1e-3, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, measurement_stamp=2e-3)
    assert out.mode is Mode.POSITION
    out = s.step(8e-3, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, measurement_stamp=2e-3)
    assert out.mode is Mode.HOLD and out.stale
    assert s.set_mode("position") is not None                    # refused while stale
    out = s.step(9e-3, math.nan, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0)   # a NaN sample is not an update
    assert out.stale
    out = s.step(10e-3, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, measurement_stamp=10e-3)
    assert not out.stale and out.mode is Mode.HOLD               # latched until commanded
    assert s.set_mode("position") is None


def test_current_command_is_clamped_at_the_motor_limit():
    s = servo("joint2", mode="position_accel", bumpless_time_s=0.0)
    out = s.step(0.0, 1.0, -50.0, 0.0, 0.0, 1.0, 0.0, 0.0)
    assert out.saturated
    assert abs(out.current_command_a) == pytest.approx(s.drive.motor.instantaneous_current_a)


# ---------------------------------------------------------------- App. C law
def test_app_c_law_uses_counts_clamp_and_gain():
    s = servo("joint2", mode="position", position_law="app_c", bumpless_time_s=0.0,
              kv_scale=0.0, appc_gain_max_ratio=3.0)
    lsb = 2 * math.pi / 65536
    amps_per_count = s.amps_per_dac_count
    kp = s.torque_gains_nm(Mode.POSITION)[0]
    nominal = kp * lsb * s.loop.amps_per_nm / amps_per_count       # D/A counts per error count
    base = 20000 * lsb                                             # on a count boundary
    # 8 counts below the low limit (16): minimum gain; the output is a whole number of D/A counts
    out = s.step(0.0, base + 0.5 * lsb, 0.0, 0.0, 0.0, base + 8.5 * lsb, 0.0, 0.0)
    assert out.current_command_a == pytest.approx(round(nominal * 8) * amps_per_count)
    assert not out.saturated
    # between the limits the gain is linear in |e|: at 136 counts, ratio 1 + 2·(120/240) = 2
    s2 = servo("joint2", mode="position", position_law="app_c", bumpless_time_s=0.0,
               kv_scale=0.0, kp_scale=0.01, appc_gain_max_ratio=3.0)
    nominal2 = s2.torque_gains_nm(Mode.POSITION)[0] * lsb * s2.loop.amps_per_nm / amps_per_count
    out = s2.step(0.0, base + 0.5 * lsb, 0.0, 0.0, 0.0, base + 136.5 * lsb, 0.0, 0.0)
    assert out.current_command_a == pytest.approx(round(nominal2 * 2.0 * 136) * amps_per_count)
    # a large error: the D/A clamps at ±2047 counts and the direction follows reference − position
    out = s.step(0.001, base, 0.0, 0.0, 0.0, base - 5000 * lsb, 0.0, 0.0)
    assert out.saturated
    assert out.current_command_a == pytest.approx(-2047 * amps_per_count)


# ---------------------------------------------------------------- parameters
@pytest.mark.parametrize("change, word", [({"kp_scale": -1.0}, "kp_scale"), ({"period_s": 0.0}, "period_s"),
                                          ({"mode": "fly"}, "mode"),
                                          ({"stale_periods": 2.5}, "integer"),
                                          ({"appc_error_low_counts": 300}, "exceed"),
                                          ({"pva_pole_ratio": 0.2}, "pva_pole_ratio")])
def test_bad_parameters_are_refused_with_a_reason(change, word):
    p = ServoParameters().with_changes(**change)
    reason = p.validate()
    assert reason and word in reason
    with pytest.raises(ValueError, match=word):
        JointServo(p, ARM)
    s = servo()
    assert word in s.set_parameters(p.with_changes(joint="joint2"))


def test_every_parameter_is_declared_and_documented():
    for spec in parameter_specs():
        assert spec.description and spec.check(spec.default) is None, spec.name
    assert parameter_table_markdown() in DOC.read_text(), "regenerate the table in docs/CONTROL.md"


def test_the_node_parameter_tables_are_documented():
    from ddarm_control.commander import CommanderParameters
    from ddarm_control.params import ServoNodeParameters
    from ddarm_description.parameters import parameter_table_markdown as table
    text = DOC.read_text()
    assert table(ServoNodeParameters, ServoParameters) in text, "regenerate the servo node table in docs/CONTROL.md"
    assert table(CommanderParameters) in text, "regenerate the commander table in docs/CONTROL.md"


# ---------------------------------------------------------------- an arm set's fitted design factors
def _fitted_arm(tmp_path, **factors) -> Path:
    import yaml

    from ddarm_description.paths import config_dir
    data = yaml.safe_load((config_dir() / "mit_3dof.yaml").read_text())
    data["servo_design"] = {"joint2": factors}
    path = tmp_path / "fitted.yaml"
    path.write_text(yaml.safe_dump(data))
    return path


def _design_delay_s(gains, tau_s: float) -> float:
    """50 % delay of the design loop's step (module docstring of ddarm_control.design)."""
    import scipy.signal
    poly = closed_loop_polynomial(gains, tau_s)
    t = np.linspace(0.0, 0.2, 200001)
    _, y = scipy.signal.step(([poly[3]], poly), T=t)
    return float(t[np.argmax(y >= 0.5)])


def test_pv_speed_factor_slows_the_pv_loop_as_the_design_model_says(tmp_path):
    """The PV rule on the lag τ/s with the plant's own lag τ: the design model gives 11.5 ms at the
    rule and 22.1 ms at s = 0.5 on joint 2. ±1.5 ms: the delay is read on the 1 ms sample grid,
    plus the half period of the hold that the design lag lumps in."""
    arm = _fitted_arm(tmp_path, pv_speed_factor=0.5)
    rule, _ = step_response("joint2", Mode.POSITION, LINEAR_STEP_RAD, sensors=TACH_ONLY)
    slow, _ = step_response("joint2", Mode.POSITION, LINEAR_STEP_RAD, sensors=TACH_ONLY, arm_name=str(arm))
    tau = servo("joint2").tau_s
    assert rule.delay_s == pytest.approx(_design_delay_s(pv_gains(tau), tau), abs=1.5e-3)
    assert slow.delay_s == pytest.approx(_design_delay_s(pv_gains(tau / 0.5), tau), abs=1.5e-3)
    assert slow.delay_s >= 1.7 * rule.delay_s
    # the other joints keep the rule
    assert servo("joint3").torque_gains_nm(Mode.POSITION) == JointServo(
        ServoParameters(arm=str(arm), joint="joint3"), load_arm(arm)).torque_gains_nm(Mode.POSITION)


def test_a_pv_law_without_velocity_feedforward_feeds_back_position_and_velocity_only(tmp_path):
    """``pv_velocity_feedforward: false`` (the thesis's "position and velocity are fed back"): the PV
    law's answer does not depend on the reference's velocity, where the rule's moves by K_v ṙ (to
    1e-9: the same arithmetic; rates small enough that the rule's answer stays inside the current
    clamp); the PVA law keeps its feedforward."""
    arm = load_arm(_fitted_arm(tmp_path, pv_velocity_feedforward=False))
    answers = {}
    for name, a in (("rule", ARM), ("feedback", arm)):
        for mode in (Mode.POSITION, Mode.POSITION_ACCEL):
            for rdot in (0.0, 0.01):
                s = JointServo(ServoParameters(arm=str(a.params.source), joint="joint2", mode=mode.value,
                                               bumpless_time_s=0.0), a)
                out = s.step(0.0, 1.5, 0.005, 0.0, 0.0, 1.5, rdot, 0.0)
                answers[name, mode, rdot] = out.current_command_a / s.loop.amps_per_nm
                kv = s.torque_gains_nm(mode)[1]
            answers[name, mode, "kv"] = kv
    for mode in (Mode.POSITION, Mode.POSITION_ACCEL):
        rule_shift = answers["rule", mode, 0.01] - answers["rule", mode, 0.0]
        assert rule_shift == pytest.approx(0.01 * answers["rule", mode, "kv"], rel=1e-9)
    assert answers["feedback", Mode.POSITION, 0.01] == answers["feedback", Mode.POSITION, 0.0]
    assert answers["feedback", Mode.POSITION, 0.0] == pytest.approx(answers["rule", Mode.POSITION, 0.0], rel=1e-12)
    assert answers["feedback", Mode.POSITION_ACCEL, 0.01] - answers["feedback", Mode.POSITION_ACCEL, 0.0] == (
        pytest.approx(0.01 * answers["feedback", Mode.POSITION_ACCEL, "kv"], rel=1e-9))


def test_pva_and_torque_factors_multiply_the_servos_own_parameters(tmp_path):
    arm = load_arm(_fitted_arm(tmp_path, pva_pole_ratio_factor=1.5, torque_loop_gain_factor=0.2))
    fitted = JointServo(ServoParameters(arm=str(arm.params.source), joint="joint2", pva_pole_ratio=0.8), arm)
    rule = servo("joint2", pva_pole_ratio=1.2)                    # 0.8 × 1.5: the same triple pole
    np.testing.assert_allclose(fitted.torque_gains_nm(Mode.POSITION_ACCEL),
                               rule.torque_gains_nm(Mode.POSITION_ACCEL), rtol=1e-12)
    assert fitted.torque_loop_gain == pytest.approx(0.2 * 0.5)


def test_a_pole_ratio_below_a_third_after_the_fitted_factor_is_refused(tmp_path):
    arm = load_arm(_fitted_arm(tmp_path, pva_pole_ratio_factor=0.5))
    with pytest.raises(ValueError, match="below 1/3"):
        JointServo(ServoParameters(arm=str(arm.params.source), joint="joint2", pva_pole_ratio=0.6), arm)
    s = JointServo(ServoParameters(arm=str(arm.params.source), joint="joint2"), arm)
    before = s.torque_gains_nm(Mode.POSITION_ACCEL)
    assert "below 1/3" in s.set_parameters(s.params.with_changes(pva_pole_ratio=0.5))
    assert s.torque_gains_nm(Mode.POSITION_ACCEL) == before


def test_torque_loop_without_feedforward_acts_through_its_pi_alone(tmp_path):
    """With ``torque_feedforward: false`` the first answer to a 10 Nm step is the PI's K·e (0.5 × 10
    Nm, not 10 + 0.5 × 10: both inside the current clamp), and the integral still brings the
    estimate to the demand (0.5 %: as test_torque_mode_tracks_the_estimate)."""
    import yaml

    from ddarm_description.paths import config_dir
    data = yaml.safe_load((config_dir() / "mit_3dof.yaml").read_text())
    data["servo_design"] = {"joint2": {"torque_feedforward": False}}
    (tmp_path / "pi.yaml").write_text(yaml.safe_dump(data))
    arm = load_arm(tmp_path / "pi.yaml")
    answers = {}
    for name, a in (("rule", ARM), ("pi", arm)):
        s = JointServo(ServoParameters(arm=str(a.params.source), joint="joint2", mode="torque"), a)
        plant = SingleJointPlant(s.drive, s.inertia_kg_m2, angle_rad=1.5, sensors=TACH_ONLY,
                                 load_torque=lambda _th: 0.0)
        first, est = None, []
        for k in range(600):
            pos, vel, cur, torque = plant.measure()
            out = s.step(k * 1e-3, pos, vel, cur, torque, 1.5, 0.0, 10.0)
            first = out.current_command_a if first is None else first
            est.append(plant.motor_torque_nm)
            plant.advance(out.current_command_a, 1e-3)
        answers[name] = (first / s.loop.amps_per_nm, est)
    assert answers["rule"][0] == pytest.approx(10.0 + 0.5 * 10.0, rel=0.02)
    assert answers["pi"][0] == pytest.approx(0.5 * 10.0, rel=0.02)
    assert answers["pi"][1][-1] == pytest.approx(10.0, rel=5e-3)
    assert answers["pi"][1][5] < 0.9 * answers["rule"][1][5]       # slower: the point of the law


def test_the_integral_time_factor_sets_the_torque_pis_integral_time(tmp_path):
    """Without feedforward the PI's answer at tick k is K (e_k + Σ_{i<k} e_i T / T_i): with the
    factor 0.4 the integral part of the second answer is 1/0.4 times the rule's (to 1e-9: the same
    arithmetic), the first answer (K e, no integral yet) is unchanged, and the step's 50 % delay is
    shorter (the faster integral is the point of the factor)."""
    answers = {}
    for factor in (1.0, 0.4):
        arm = load_arm(_fitted_arm(tmp_path, torque_feedforward=False, torque_integral_time_factor=factor))
        s = JointServo(ServoParameters(arm=str(arm.params.source), joint="joint2", mode="torque"), arm)
        assert s.torque_integral_time_s == pytest.approx(factor * s.tau_s, rel=1e-12)
        plant = SingleJointPlant(s.drive, s.inertia_kg_m2, angle_rad=1.5, sensors=TACH_ONLY,
                                 load_torque=lambda _th: 0.0)
        outputs, estimates = [], []
        for k in range(300):
            pos, vel, cur, torque = plant.measure()
            outputs.append(s.step(k * 1e-3, pos, vel, cur, torque, 1.5, 0.0, 10.0).current_command_a
                           / s.loop.amps_per_nm)
            estimates.append(torque)
            plant.advance(outputs[-1] * s.loop.amps_per_nm, 1e-3)
        k_gain = s.torque_loop_gain
        integral_2nd = outputs[1] - k_gain * (10.0 - estimates[1])
        answers[factor] = (outputs[0], integral_2nd, int(np.argmax(np.array(estimates) >= 5.0)))
    assert answers[0.4][0] == pytest.approx(answers[1.0][0], rel=1e-12)
    assert answers[0.4][1] == pytest.approx(answers[1.0][1] / 0.4, rel=1e-9)
    assert answers[0.4][2] < answers[1.0][2]


@pytest.mark.parametrize("bad", ["fast", float("nan"), float("inf"), 0.0, 1000.0])
def test_a_bad_integral_time_factor_is_refused_naming_its_key(tmp_path, bad):
    from ddarm_description.params import ParameterError
    with pytest.raises(ParameterError, match="torque_integral_time_factor"):
        load_arm(_fitted_arm(tmp_path, torque_integral_time_factor=bad))
