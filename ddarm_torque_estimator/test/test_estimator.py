"""Estimator core: flow correction, phase order/sign, scaling, bad input, calibration files."""
from __future__ import annotations

import logging
import math

import numpy as np
import pytest

from ddarm_description.motors import RippleHarmonic
from ddarm_torque_estimator.estimator import (
    FAULT_NONFINITE,
    FAULT_RESIDUAL,
    FAULT_SATURATED,
    Calibration,
    CalibrationError,
    TorqueEstimator,
    flow_correct,
    load_calibrations,
    save_calibrations,
    uncalibrated,
)


def matched_calibration(chain, **changes) -> Calibration:
    """The calibration that exactly inverts a synthetic chain (truth, not a fit)."""
    base = uncalibrated(chain.motor, chain.sensors, "joint2").with_changes(
        offsets_v=tuple(chain.sensors.isolation_offsets_v),
        gain_corrections=tuple(1.0 / (1.0 + g) for g in chain.sensors.isolation_gain_errors),
        phase_order=chain.phase_sequence, commutation_offset_rad=chain.commutation_offset_rad,
        ripple=tuple(RippleHarmonic(h.per_revolution, h.amplitude, h.phase_rad) for h in chain.motor.torque_ripple))
    return base.with_changes(**changes)


# --- flow correction (A.i) --------------------------------------------------------------------------

def test_flow_correction_sums_to_zero_and_shares_in_proportion_to_magnitude():
    rng = np.random.default_rng(0)
    i = rng.normal(0.0, 5.0, (1000, 3))
    c = flow_correct(i)
    assert np.max(np.abs(c.sum(axis=1))) < 1e-12
    # (A.i) removes F/F* |i_p| from each phase: the removed amount per unit |i_p| is the same.
    per_unit = (i - c) / np.abs(i)
    np.testing.assert_allclose(per_unit, per_unit[:, :1].repeat(3, axis=1), rtol=1e-9, atol=1e-12)


def test_flow_correction_leaves_balanced_currents_unchanged():
    te = np.linspace(0, 2 * math.pi, 97)
    i = 7.0 * np.sin(te[:, None] + np.array([0, 2, 4]) * math.pi / 3)
    np.testing.assert_allclose(flow_correct(i), i, rtol=0, atol=1e-12)


def test_flow_correction_guard_for_all_zero_currents():
    out = flow_correct(np.zeros((4, 3)))
    assert np.isfinite(out).all() and not out.any()


# --- phase order, sign and 3/2 scaling ---------------------------------------------------------------

def app_b_torest(volts: np.ndarray, x_deg: np.ndarray) -> np.ndarray:
    """Transliteration of the App. B listing (offsets already removed), in volts."""
    conv = math.pi / 180.0
    ca = -np.sin((9.0 * x_deg + 60.0) * conv)
    cb = -np.sin((9.0 * x_deg - 60.0) * conv)
    cc = -np.sin((9.0 * x_deg - 180.0) * conv)
    return -1.0 * (volts[:, 0] * ca + volts[:, 1] * cb + volts[:, 2] * cc)


def test_reversed_order_equals_app_b_torest_up_to_kt(motor, sensors):
    rng = np.random.default_rng(1)
    counts = rng.integers(0, 4096, (500, 3)).astype(float)   # arbitrary, not even balanced
    theta = rng.uniform(0, 2 * math.pi, 500)
    cal = uncalibrated(motor, sensors, "joint2")             # order -1, offset 120 deg: App. B
    est = TorqueEstimator(cal, sensors, flow_correction=False, ripple_compensation=False)
    volts = est.volts(counts) - np.asarray(sensors.isolation_offsets_v)
    torest = app_b_torest(volts, np.degrees(theta))
    # App. B keeps volts and folds V->A into CKt; ours: tau = (kt/1.5) * (V/sense) * weights.
    scale = motor.kt_nm_per_a / 1.5 / sensors.current_sense_v_per_a
    np.testing.assert_allclose(est.estimate(counts, theta).torque_nm, scale * torest, rtol=1e-12, atol=1e-9)
    forward = TorqueEstimator(cal.with_changes(phase_order=1), sensors, flow_correction=False,
                              ripple_compensation=False)
    assert np.max(np.abs(forward.estimate(counts, theta).torque_nm - scale * torest)) > 10.0


@pytest.mark.parametrize("sequence", [-1, 1])
def test_torque_matches_independent_motor_model(chain, sensors, sequence):
    """Estimator with the true calibration vs the synthetic motor's own torque formula.

    Dead band and noise are off so the only error left is ADC quantisation: half an LSB per phase
    (2.4 mV = 8 mA at 0.3 V/A) times kt/1.5 times up to 1.5 summed weights, about 0.06 Nm; 0.1 Nm
    plus 0.3 % (gain errors corrected exactly, resolver step negligible) bounds it.
    """
    ch = chain.with_(phase_sequence=sequence, deadband_v=0.0, noise_v_rms=0.0, commutation_offset_rad=-2.1)
    rng = np.random.default_rng(2)
    theta = rng.uniform(0, 2 * math.pi, 2000)
    tau = rng.uniform(-80, 80, 2000)
    currents = ch.phase_currents(tau, theta)
    np.testing.assert_allclose(ch.motor_torque(currents, theta), tau, rtol=1e-12)
    est = TorqueEstimator(matched_calibration(ch), sensors).estimate(ch.adc(currents, rng), ch.resolver(theta))
    assert np.all(np.abs(est.torque_nm - tau) <= 0.1 + 3e-3 * np.abs(tau))
    assert est.healthy.all()
    wrong = TorqueEstimator(matched_calibration(ch, phase_order=-sequence), sensors)
    assert np.max(np.abs(wrong.estimate(ch.adc(currents, rng), ch.resolver(theta)).torque_nm - tau)) > 50.0


def test_three_halves_scaling(motor, sensors):
    """Balanced currents of amplitude I0 in phase with the weights give kt*I0, not 1.5*kt*I0."""
    cal = uncalibrated(motor, sensors, "joint2")
    est = TorqueEstimator(cal, sensors, ripple_compensation=False)
    theta = np.linspace(0, 2 * math.pi, 50)
    te = est.electrical_angle_rad(theta)
    i0 = 4.0
    volts = i0 * sensors.current_sense_v_per_a * np.sin(te[:, None] + np.array([0, 2, 4]) * math.pi / 3)
    counts = (volts + np.asarray(sensors.isolation_offsets_v)) * sensors.adc_counts_per_v + sensors.adc_zero_count
    np.testing.assert_allclose(est.estimate(counts, theta).torque_nm, motor.kt_nm_per_a * i0, rtol=1e-12)


def test_direction_dependent_kt_and_ripple_factor(motor, sensors):
    cal = uncalibrated(motor, sensors, "joint2").with_changes(
        kt_positive_nm_per_a=7.0, kt_negative_nm_per_a=8.0, ripple=(RippleHarmonic(18, 0.1, 0.5),))
    est = TorqueEstimator(cal, sensors)
    theta = np.array([0.3, 0.3])
    te = est.electrical_angle_rad(theta)
    i = np.array([[1.0], [-1.0]]) * np.sin(te[:, None] + np.array([0, 2, 4]) * math.pi / 3)
    counts = (i * sensors.current_sense_v_per_a + np.asarray(cal.offsets_v)) * 204.8 + 2048
    factor = 1.0 + 0.1 * math.cos(18 * 0.3 + 0.5)
    np.testing.assert_allclose(est.estimate(counts, theta).torque_nm, [7.0 * factor, -8.0 * factor], rtol=1e-12)


def test_block_equals_per_sample_and_any_shape(chain, sensors):
    rng = np.random.default_rng(3)
    theta = rng.uniform(0, 2 * math.pi, 24)
    counts = chain.adc(chain.phase_currents(rng.uniform(-60, 60, 24), theta), rng)
    est = TorqueEstimator(matched_calibration(chain), sensors)
    block = est.estimate(counts, theta)
    single = np.array([float(est.estimate(counts[k], theta[k]).torque_nm) for k in range(24)])
    np.testing.assert_array_equal(block.torque_nm, single)
    shaped = est.estimate(counts.reshape(2, 4, 3, 3), theta.reshape(2, 4, 3))
    np.testing.assert_array_equal(shaped.torque_nm.ravel(), block.torque_nm)
    with pytest.raises(ValueError, match="shape"):
        est.estimate(counts, theta[:-1])


def test_a_stacked_estimator_gives_each_joint_its_own_estimators_result_bit_for_bit(chain, sensors):
    """The estimator node's one call a tick for every joint: joints with different calibrations
    (ripple harmonics of different counts, Kt, order, offset, threshold), a non-finite and a
    saturated sample among them, and a block of ticks."""
    rng = np.random.default_rng(6)
    base = matched_calibration(chain)
    calibrations = [
        base.with_changes(joint="joint1"),
        base.with_changes(joint="joint2", ripple=(), kt_negative_nm_per_a=base.kt_negative_nm_per_a * 1.1),
        base.with_changes(joint="joint3", phase_order=-base.phase_order, commutation_offset_rad=0.4,
                          ripple=base.ripple[:1], residual_threshold_a=0.01)]
    singles = [TorqueEstimator(c, sensors) for c in calibrations]
    stacked = TorqueEstimator(calibrations, sensors)
    theta = rng.uniform(0, 2 * math.pi, (50, 3))
    counts = np.stack([chain.adc(chain.phase_currents(rng.uniform(-60, 60, 50), theta[:, j]), rng)
                       for j in range(3)], axis=1)
    counts[7, 1, 2] = np.nan
    counts[9, 2, 0] = 0.0
    block = stacked.estimate(counts, theta)
    for j, single in enumerate(singles):
        own = single.estimate(counts[:, j], theta[:, j])
        for field in ("torque_nm", "currents_a", "residual_a", "fault"):
            np.testing.assert_array_equal(getattr(block, field)[:, j], getattr(own, field), err_msg=field)
    tick = stacked.estimate(counts[3], theta[3])                 # one tick: (3 joints, 3 phases)
    np.testing.assert_array_equal(tick.torque_nm, block.torque_nm[3])
    assert block.fault[7, 1] & FAULT_NONFINITE and block.fault[9, 2] & FAULT_SATURATED
    with pytest.raises(ValueError, match="joints"):
        stacked.estimate(counts[:, :2], theta[:, :2])


# --- bad input and health ------------------------------------------------------------------------------

def test_nan_input_is_flagged_logged_and_never_published(chain, sensors, caplog):
    rng = np.random.default_rng(4)
    theta = rng.uniform(0, 2 * math.pi, 10)
    counts = chain.adc(chain.phase_currents(np.full(10, 30.0), theta), rng)
    clean = TorqueEstimator(matched_calibration(chain), sensors).estimate(counts, theta)
    counts[2, 1] = np.nan
    counts[5, 0] = np.inf
    theta = theta.copy()
    theta[7] = np.nan
    with caplog.at_level(logging.ERROR):
        est = TorqueEstimator(matched_calibration(chain), sensors).estimate(counts, theta)
    assert "3 of 10 samples" in caplog.text
    for a in (est.torque_nm, est.currents_a, est.residual_a):
        assert np.isfinite(a).all()
    bad = np.zeros(10, bool)
    bad[[2, 5, 7]] = True
    assert np.all(est.fault[bad] & FAULT_NONFINITE) and not est.healthy[bad].any()
    assert np.all(est.torque_nm[bad] == 0.0)
    np.testing.assert_array_equal(est.torque_nm[~bad], clean.torque_nm[~bad])
    assert est.healthy[~bad].all()


def test_residual_fault_on_a_broken_channel_and_saturation(chain, sensors):
    rng = np.random.default_rng(5)
    theta = rng.uniform(0, 2 * math.pi, 200)
    counts = chain.adc(chain.phase_currents(np.full(200, 60.0), theta), rng)
    est = TorqueEstimator(matched_calibration(chain), sensors)
    assert est.estimate(counts, theta).healthy.all()
    broken = counts.copy()
    broken[:, 1] = sensors.adc_zero_count          # phase b channel reads 0 V (open input)
    r = est.estimate(broken, theta)
    # The missing phase-b current appears as the residual wherever |i_b| exceeds the threshold.
    i_b = chain.phase_currents(np.full(200, 60.0), theta)[:, 1]
    expect = np.abs(i_b) > 1.2 * est.calibration.residual_threshold_a
    assert expect.sum() > 100 and np.all(r.fault[expect] & FAULT_RESIDUAL)
    rail = counts.copy()
    rail[0, 2] = 4095
    assert est.estimate(rail, theta).fault[0] & FAULT_SATURATED


# --- calibration files ------------------------------------------------------------------------------

def test_uncalibrated_uses_catalogue_values(motor, sensors):
    c = uncalibrated(motor, sensors, "joint3")
    assert c.offsets_v == sensors.isolation_offsets_v
    assert c.kt_positive_nm_per_a == c.kt_negative_nm_per_a == motor.kt_nm_per_a
    assert c.pole_pairs == motor.pole_pairs and c.phase_order == -1 and c.ripple == ()
    assert "assumed" in c.note


def test_yaml_round_trip(chain, tmp_path):
    cal = matched_calibration(chain)
    path = tmp_path / "cal.yaml"
    save_calibrations(path, {"joint2": cal})
    assert load_calibrations(path) == {"joint2": cal}


def _write_modified(tmp_path, chain, edit) -> str:
    import yaml
    path = tmp_path / "cal.yaml"
    save_calibrations(path, {"joint2": matched_calibration(chain)})
    data = yaml.safe_load(path.read_text())
    edit(data["joints"]["joint2"])
    path.write_text(yaml.safe_dump(data))
    return str(path)


@pytest.mark.parametrize("edit, field", [
    (lambda j: j["ripple"][0].pop("phase_rad"), "joints.joint2.ripple[0].phase_rad"),
    (lambda j: j["ripple"][1].update(per_revolution=36.0), "joints.joint2.ripple[1].per_revolution"),
    (lambda j: j.update(ripple={"per_revolution": 18}), "joints.joint2.ripple"),
    (lambda j: j.update(kt_positive_nm_per_a="7.6"), "joints.joint2.kt_positive_nm_per_a"),
    (lambda j: j.update(kt_negative_nm_per_a=float("nan")), "joints.joint2.kt_negative_nm_per_a"),
    (lambda j: j.update(offsets_v=[0.1, 0.2]), "joints.joint2.offsets_v"),
    (lambda j: j["gain_corrections"].__setitem__(2, None), "joints.joint2.gain_corrections[2]"),
    (lambda j: j.update(phase_order=1.0), "joints.joint2.phase_order"),
    (lambda j: j.update(phase_order=0), "joints.joint2.phase_order"),
    (lambda j: j.pop("commutation_offset_rad"), "joints.joint2.commutation_offset_rad"),
    (lambda j: j.update(residual_threshold_a=-1.0), "joints.joint2.residual_threshold_a"),
    (lambda j: j.update(extra=1), "joints.joint2.extra"),
])
def test_bad_calibration_file_names_file_and_field(tmp_path, chain, edit, field):
    path = _write_modified(tmp_path, chain, edit)
    with pytest.raises(CalibrationError) as err:
        load_calibrations(path)
    assert err.value.field == field and err.value.source == path
    assert path in str(err.value)


def test_bad_file_level_errors(tmp_path):
    p = tmp_path / "x.yaml"
    p.write_text("format: other\njoints: {}\n")
    with pytest.raises(CalibrationError, match="format"):
        load_calibrations(p)
    p.write_text("[1, 2")
    with pytest.raises(CalibrationError, match="malformed"):
        load_calibrations(p)
    with pytest.raises(CalibrationError, match="cannot read"):
        load_calibrations(tmp_path / "missing.yaml")


def test_calibration_built_in_code_is_validated(chain):
    with pytest.raises(CalibrationError, match="commutation_offset_rad"):
        matched_calibration(chain, commutation_offset_rad=float("nan"))


def test_residual_fault_is_confirmed_only_when_it_persists():
    from ddarm_torque_estimator.estimator import ResidualPersistence
    p = ResidualPersistence(3)
    # a 2-sample zero-sequence transient passes; other faults are never delayed
    assert [p.confirm(f) for f in (FAULT_RESIDUAL, FAULT_RESIDUAL, 0)] == [0, 0, 0]
    assert p.confirm(FAULT_NONFINITE) == FAULT_NONFINITE
    assert p.confirm(FAULT_RESIDUAL | FAULT_SATURATED) == FAULT_SATURATED
    # a broken channel: the third consecutive sample and every later one is a fault
    got = [p.confirm(FAULT_RESIDUAL) for _ in range(5)]
    assert got == [0, FAULT_RESIDUAL, FAULT_RESIDUAL, FAULT_RESIDUAL, FAULT_RESIDUAL]
    assert p.transients == 4
    assert ResidualPersistence(1).confirm(FAULT_RESIDUAL) == FAULT_RESIDUAL, "1: at once"
    for bad in (0, -1, 2.5, True):
        with pytest.raises(ValueError, match="samples"):
            ResidualPersistence(bad)


def test_the_node_parameter_table_is_documented():
    from pathlib import Path

    from ddarm_description.parameters import parameter_table_markdown
    from ddarm_torque_estimator.parameters import EstimatorParameters
    doc = Path(__file__).resolve().parents[2] / "docs" / "TORQUE_ESTIMATOR.md"
    assert parameter_table_markdown(EstimatorParameters) in doc.read_text(), "regenerate the table"
