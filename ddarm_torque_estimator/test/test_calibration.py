"""Calibration fit against the synthetic chain; fig. 7-7 and 7-8 experiments; the CW/CCW asymmetry."""
from __future__ import annotations

import math

import estimator_synthetic as synthetic
import numpy as np
import pytest

from ddarm_torque_estimator.calibration import (
    CalibrationData,
    CalibrationFitError,
    direction_sensitivities_v_per_nm,
    fit_calibration,
    variation_pct_of_mean,
)
from ddarm_torque_estimator.estimator import TorqueEstimator, load_calibrations, save_calibrations

FIG78_TORQUE_NM = 50.0
"""Constant torque of the fig. 7-8 sweep: 2/3 of the 25 cm motor's continuous torque (77 Nm)."""


def as_data(run: synthetic.Run) -> CalibrationData:
    return CalibrationData(run.rotor_angle_rad, run.adc_counts, run.applied_torque_nm, run.zero_current_adc)


@pytest.fixture(scope="module")
def drifted_chain(chain):
    """Offsets deliberately not App. B's, so a fit that copied the nominal values would fail."""
    return chain.with_(offsets_v=(-0.101, -0.214, -0.162), commutation_offset_rad=2.6)


@pytest.fixture(scope="module")
def fitted(drifted_chain, motor, sensors):
    run = synthetic.calibration_run(drifted_chain, np.random.default_rng(10))
    return run, fit_calibration(as_data(run), motor, sensors, "joint2")


def test_offsets_gains_order_and_commutation_are_recovered(drifted_chain, fitted):
    _, result = fitted
    c = result.calibration
    # 400 zero-current samples with 4 mV rms noise (0.8 LSB, which dithers the quantiser): the mean
    # is within 0.2 mV (1 sigma); 1 mV is 5 sigma.
    np.testing.assert_allclose(c.offsets_v, drifted_chain.offsets_v, atol=1e-3)
    # Only relative gains are observable (KCL); c_p (1 + g_p) must be the same for all phases.
    product = np.asarray(c.gain_corrections) * (1 + np.asarray(drifted_chain.sensors.isolation_gain_errors))
    assert np.ptp(product) / product.mean() < 2e-3
    assert c.phase_order == drifted_chain.phase_sequence == -1
    err = math.remainder(c.commutation_offset_rad - drifted_chain.commutation_offset_rad, 2 * math.pi)
    # Quantisation and the dead band scatter the space-vector angle by ~0.1 deg after averaging.
    assert abs(math.degrees(err)) < 0.5
    assert result.coherence[-1] > 0.99 and result.coherence[1] < 0.1


@pytest.mark.parametrize("sequence, offset", [(1, -1.0), (-1, 0.2), (1, 3.0)])
def test_phase_order_and_offset_both_sequences(chain, motor, sensors, sequence, offset):
    ch = chain.with_(phase_sequence=sequence, commutation_offset_rad=offset)
    run = synthetic.calibration_run(ch, np.random.default_rng(11), positions=60, levels=3)
    c = fit_calibration(as_data(run), motor, sensors, "joint2").calibration
    assert c.phase_order == sequence
    assert abs(math.degrees(math.remainder(c.commutation_offset_rad - offset, 2 * math.pi))) < 0.5


def test_ripple_and_kt_recovered(chain, fitted):
    _, result = fitted
    c = result.calibration
    truth = {h.per_revolution: h for h in chain.motor.torque_ripple}
    assert {h.per_revolution for h in c.ripple} == {chain.motor.poles, chain.motor.stator_slots} == set(truth)
    for h in c.ripple:
        # The flow correction and dead band add small components at multiples of the electrical
        # frequency (9/rev), two of which coincide with 18 and 36/rev: 0.3 points of amplitude.
        assert abs(h.amplitude - truth[h.per_revolution].amplitude) < 3e-3
        assert abs(math.remainder(h.phase_rad - truth[h.per_revolution].phase_rad, 2 * math.pi)) < 0.1
    # The synthetic motor is symmetric, so a correct calibration gives equal Kt for both directions.
    assert abs(c.kt_positive_nm_per_a / c.kt_negative_nm_per_a - 1) < 2e-3
    # Kt absorbs the common gain error and the dead band's average loss: within 3 % of the catalogue.
    assert abs(c.kt_positive_nm_per_a / chain.motor.kt_nm_per_a - 1) < 0.03


def test_before_after_statistics(fitted, capsys):
    _, result = fitted
    print(result.report())
    assert "after " in capsys.readouterr().out
    for before, after in zip(result.before, result.after):
        # Uncalibrated uses App. B's commutation, unrelated to this drive: the estimate is nonsense.
        assert before.max_abs_error_pct > 20.0
        assert after.max_abs_error_pct < 6.0          # thesis acceptance
        assert after.rms_error_pct < 1.5
        assert abs(after.sensitivity - 1) < 5e-3


def fig78(chain, calibration, sensors, torque_nm, rng):
    """Fig. 7-8: constant applied torque, rotor swept over one revolution in 0.25 deg steps."""
    theta = np.linspace(0, 2 * math.pi, 1440, endpoint=False)
    counts = chain.adc(chain.phase_currents(np.full_like(theta, torque_nm), theta), rng)
    out = {}
    for corrected in (False, True):
        est = TorqueEstimator(calibration, sensors, ripple_compensation=corrected)
        est = est.estimate(counts, chain.resolver(theta))
        assert est.healthy.all()
        out[corrected] = variation_pct_of_mean(est.torque_nm)
    return theta, out


@pytest.mark.parametrize("torque", [FIG78_TORQUE_NM, -FIG78_TORQUE_NM])
def test_fig78_ripple_uncorrected_and_corrected(drifted_chain, fitted, sensors, torque, capsys):
    _, result = fitted
    theta, var = fig78(drifted_chain, result.calibration, sensors, torque, np.random.default_rng(12))
    # Without correction the estimate follows 1/(1 + ripple): the catalogue ripple alone predicts it.
    predicted = variation_pct_of_mean(1.0 / (drifted_chain.kt_of_theta(theta) / drifted_chain.motor.kt_nm_per_a))
    with capsys.disabled():
        print(f"\nfig 7-8 at {torque:+.0f} Nm: uncorrected +-{var[False]:.2f} % of mean "
              f"(ripple alone predicts +-{predicted:.2f} %), corrected +-{var[True]:.2f} %")
    assert abs(var[False] - predicted) < 1.0
    assert var[False] <= 10.0               # thesis: +-10 %
    assert var[True] <= 2.0                 # thesis +-6 %; our target +-2 %


def test_calibration_file_round_trip_gives_identical_estimates(fitted, sensors, tmp_path):
    run, result = fitted
    path = tmp_path / "torque_calibration.yaml"
    save_calibrations(path, {"joint2": result.calibration})
    loaded = load_calibrations(path)["joint2"]
    a = TorqueEstimator(result.calibration, sensors).estimate(run.adc_counts, run.rotor_angle_rad).torque_nm
    b = TorqueEstimator(loaded, sensors).estimate(run.adc_counts, run.rotor_angle_rad).torque_nm
    np.testing.assert_array_equal(a, b)


def test_fitted_threshold_passes_healthy_data_and_trips_on_offset_jump(drifted_chain, fitted, sensors):
    run, result = fitted
    est = TorqueEstimator(result.calibration, sensors)
    assert est.estimate(run.adc_counts, run.rotor_angle_rad).healthy.all()
    jumped = run.adc_counts.copy()
    jumped[:, 0] += 0.5 * sensors.adc_counts_per_v          # phase-a channel offset jumps by 0.5 V
    assert not est.estimate(jumped, run.rotor_angle_rad).healthy.any()


def test_unidentifiable_and_bad_runs_are_refused(chain, motor, sensors):
    rng = np.random.default_rng(13)
    theta = np.full(40, 0.3)
    tau = np.tile([20.0, -20.0, 40.0, -40.0], 10)
    zero = chain.adc(np.zeros((50, 3)), rng)
    one_position = CalibrationData(chain.resolver(theta), chain.adc(chain.phase_currents(tau, theta), rng), tau, zero)
    with pytest.raises(CalibrationFitError, match="do not span two dimensions"):
        fit_calibration(one_position, motor, sensors, "joint2")
    # 2 deg mechanical = 18 deg electrical: enough for the gains, but the wrong order's vectors turn
    # by only 36 deg and do not cancel, so the order cannot be told apart.
    narrow = 0.3 + np.radians(np.linspace(0, 2, 40))
    run = CalibrationData(chain.resolver(narrow), chain.adc(chain.phase_currents(tau, narrow), rng), tau, zero)
    with pytest.raises(CalibrationFitError, match="phase order not identifiable"):
        fit_calibration(run, motor, sensors, "joint2")
    counts = chain.adc(chain.phase_currents(tau, theta), rng)
    counts[3, 1] = np.nan
    with pytest.raises(CalibrationFitError, match="non-finite"):
        CalibrationData(chain.resolver(theta), counts, tau, zero)
    run = synthetic.calibration_run(chain, rng, positions=60, levels=3)
    broken = run.adc_counts.copy()
    broken[:, 2] = sensors.adc_zero_count                   # phase-c channel dead
    with pytest.raises(CalibrationFitError, match="KCL"):
        fit_calibration(CalibrationData(run.rotor_angle_rad, broken, run.applied_torque_nm, run.zero_current_adc),
                        motor, sensors, "joint2")


# --- fig. 7-7: CW/CCW sensitivity asymmetry ------------------------------------------------------------

FIG77_TORQUES_NM = np.concatenate([np.linspace(2, 60, 30), -np.linspace(2, 60, 30)])
"""Fig. 7-7: applied torques at one rotor position, through the near-zero region, both directions."""


def fig77_ratios(chain, calibration, sensors, positions_rad, *, flow_correction=True):
    """Negative/positive-direction sensitivity ratio (V/Nm), one fig. 7-7 experiment per position.

    Noise is off: the quantity is a systematic slope difference, and noise would only blur it.
    """
    quiet = chain.with_(noise_v_rms=0.0)
    est = TorqueEstimator(calibration, sensors, flow_correction=flow_correction)
    rng = np.random.default_rng(0)
    ratios, slopes = [], []
    for p in positions_rad:
        theta = np.full_like(FIG77_TORQUES_NM, p)
        counts = quiet.adc(quiet.phase_currents(FIG77_TORQUES_NM, theta), rng)
        data = CalibrationData(quiet.resolver(theta), counts, FIG77_TORQUES_NM, np.zeros((10, 3)))
        pos, neg = direction_sensitivities_v_per_nm(est, data, np.ones(len(FIG77_TORQUES_NM), bool))
        ratios.append(neg / pos)
        slopes.append(pos)
    return np.array(ratios), np.array(slopes)


# Rotor positions over one electrical period (40 deg mechanical for 9 pole pairs), 1 deg apart.
PERIOD_POSITIONS = np.radians(np.arange(0.0, 40.0, 1.0))


def test_commutation_error_alone_scales_both_directions_alike(drifted_chain, fitted, sensors, capsys):
    """SOURCES §3B-11 holds in our chain: the chain is odd in the current once offsets are removed
    (gain errors, dead band, flow correction are all odd), so a commutation error scales CW and CCW
    by the same cos(eps)."""
    _, result = fitted
    c = result.calibration
    _, base = fig77_ratios(drifted_chain, c, sensors, PERIOD_POSITIONS)
    for eps_deg in (10.0, 30.0):
        wrong = c.with_changes(commutation_offset_rad=c.commutation_offset_rad + math.radians(eps_deg))
        ratios, slopes = fig77_ratios(drifted_chain, wrong, sensors, PERIOD_POSITIONS)
        with capsys.disabled():
            print(f"\nfig 7-7, offsets removed, commutation off by {eps_deg:.0f} deg el: CCW/CW ratio "
                  f"{ratios.min():.4f}..{ratios.max():.4f}, slope x{np.mean(slopes / base):.4f} "
                  f"(cos = {math.cos(math.radians(eps_deg)):.4f})")
        # Only ADC rounding is even-ish (round-half-to-even): 0.2 % bounds it at these currents.
        assert np.max(np.abs(ratios - 1)) < 2e-3
        # The common slope follows cos(eps) to 1 %: the dead-band error of the phase nearest zero
        # current gets a weight ~sin(eps) and varies at 6x the electrical rate (up to 0.7 % here).
        np.testing.assert_allclose(slopes / base, math.cos(math.radians(eps_deg)), rtol=1e-2)


def test_offset_error_through_flow_correction_gives_thesis_size_asymmetry(drifted_chain, fitted, sensors, capsys):
    """The mechanism that does produce a slope asymmetry: isolation offsets left in the currents.

    Their common-mode part is invisible to the torque sum (Σ sin(θ_e + φ_p) = 0) but the flow
    correction (A.i) spreads it over the phases in proportion to |i_p|, an even function of the
    current: a torque-independent bias at each rotor position, which tilts the CW and CCW
    through-origin lines in opposite directions. A commutation error widens the spread.
    """
    _, result = fitted
    c = result.calibration
    no_offsets = c.with_changes(offsets_v=(0.0, 0.0, 0.0))
    thesis_ratio = 0.260 / 0.223
    spreads = {}
    for eps_deg in (0.0, 30.0):
        cal = no_offsets.with_changes(commutation_offset_rad=c.commutation_offset_rad + math.radians(eps_deg))
        ratios, _ = fig77_ratios(drifted_chain, cal, sensors, PERIOD_POSITIONS)
        plain, _ = fig77_ratios(drifted_chain, cal, sensors, PERIOD_POSITIONS, flow_correction=False)
        spreads[eps_deg] = ratios
        with capsys.disabled():
            print(f"\nfig 7-7, offsets NOT removed, commutation off by {eps_deg:.0f} deg el: CCW/CW ratio "
                  f"{ratios.min():.3f}..{ratios.max():.3f} with (A.i), {plain.min():.3f}..{plain.max():.3f} "
                  f"without; thesis {thesis_ratio:.3f}")
        # Without the flow correction only the differential offsets act: a smaller effect.
        assert np.max(np.abs(plain - 1)) < np.max(np.abs(ratios - 1))
    assert spreads[0.0].max() > thesis_ratio * 0.98 or spreads[0.0].min() < 1 / (thesis_ratio * 0.98)
    assert np.ptp(spreads[30.0]) > np.ptp(spreads[0.0])
    # Calibration (offsets from zero-current samples, fitted commutation) removes it.
    fixed, _ = fig77_ratios(drifted_chain, c, sensors, PERIOD_POSITIONS)
    assert np.max(np.abs(fixed - 1)) < 2e-3


def test_an_even_term_is_fitted_beside_kt_and_applied_by_the_estimator(fitted, sensors, motor):
    """A motor whose torque is kt x + k_e i² (the drive model's reluctance term): the fit recovers
    kt and k_e to 1e-6 (noise-free, exact model), where a linear fit per direction would tilt kt± by
    k_e times the current, and the estimator adds k_e i² to what kt gives, i = s/1.5."""
    from ddarm_torque_estimator.calibration import _ripple_and_kt
    rng = np.random.default_rng(3)
    theta = rng.uniform(0.0, 2 * math.pi, 2000)
    current = rng.choice([-1.0, 1.0], 2000) * rng.uniform(1.0, 8.0, 2000)
    kt, k_e = 7.6, 0.09
    s = 1.5 * current
    tau = kt * current + k_e * current ** 2
    kt_p, kt_n, even, ripple = _ripple_and_kt(s, theta, tau, (18, 36))
    assert (kt_p, kt_n, even) == (pytest.approx(kt, rel=1e-6), pytest.approx(kt, rel=1e-6),
                                  pytest.approx(k_e, rel=1e-6))
    assert max(h.amplitude for h in ripple) < 1e-6
    run, result = fitted
    c = result.calibration
    assert c.even_torque_nm_per_a2 == pytest.approx(0.0, abs=0.01 * motor.kt_nm_per_a / motor.instantaneous_current_a)
    # without ripple and with one kt, the estimate without the term is kt i: i follows from it
    linear = c.with_changes(ripple=(), kt_negative_nm_per_a=c.kt_positive_nm_per_a, even_torque_nm_per_a2=0.0)
    plain = TorqueEstimator(linear, sensors).estimate(run.adc_counts, run.rotor_angle_rad)
    with_even = TorqueEstimator(linear.with_changes(even_torque_nm_per_a2=k_e), sensors).estimate(
        run.adc_counts, run.rotor_angle_rad)
    i = plain.torque_nm / c.kt_positive_nm_per_a
    np.testing.assert_allclose(with_even.torque_nm - plain.torque_nm, k_e * i ** 2, rtol=1e-9, atol=1e-12)


@pytest.mark.parametrize("value", [float("nan"), float("inf"), "x"])
def test_a_non_finite_even_term_is_refused(fitted, value, tmp_path):
    """A calibration file's even term is checked like every other field (the field is named)."""
    import yaml

    from ddarm_torque_estimator.estimator import CalibrationError
    path = tmp_path / "c.yaml"
    save_calibrations(path, {"joint2": fitted[1].calibration})
    data = yaml.safe_load(path.read_text())
    data["joints"]["joint2"]["even_torque_nm_per_a2"] = value
    path.write_text(yaml.safe_dump(data))
    with pytest.raises(CalibrationError, match="even_torque_nm_per_a2"):
        load_calibrations(path)
