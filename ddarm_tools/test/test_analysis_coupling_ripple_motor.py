"""Coupling dB ratio, torque-ripple harmonics, tip kinematics, stiffness, k_m and temperatures
on signals with known answers."""
from __future__ import annotations

import numpy as np
import pytest

from ddarm_description import load_arm
from ddarm_tools.analysis import AnalysisInputError
from ddarm_tools.analysis import coupling as cp
from ddarm_tools.analysis import motor as mo
from ddarm_tools.analysis import ripple as rp
from ddarm_tools.analysis import tip as tp

FS = 1000.0


@pytest.mark.parametrize("f_hz,ratio", [(0.5, 10 ** (-48 / 20)), (5.0, 10 ** (-31 / 20))])
def test_coupling_is_the_db_ratio_of_two_sinusoids(f_hz, ratio):
    t = np.arange(0, 20.3, 1 / FS)          # not a whole number of periods: the window must trim it
    active = 0.3 * np.sin(2 * np.pi * f_hz * t) + 1.0
    passive = ratio * 0.3 * np.sin(2 * np.pi * f_hz * t + 1.0) - 0.2
    r = cp.coupling_ratio(t, active, passive)
    # peak-to-peak of a sine sampled at 1 kHz misses the true peak by at most 1 - cos(π f dt):
    # 5e-5 of the amplitude at 5 Hz, i.e. 4e-4 dB
    assert r.ratio_db == pytest.approx(20 * np.log10(ratio), abs=1e-3)
    assert r.periods == int(20.3 * f_hz)
    # the refined frequency of a noise-free sine is exact to the optimiser's 1e-9, so is the fit
    assert r.frequency_hz == pytest.approx(f_hz, rel=1e-7)
    assert r.fundamental_ratio_db == pytest.approx(20 * np.log10(ratio), abs=1e-5)
    exact = cp.coupling_ratio(t, active, passive, frequency_hz=f_hz)
    assert exact.fundamental_ratio_db == pytest.approx(20 * np.log10(ratio), abs=1e-6)


def test_passive_drift_inflates_peak_to_peak_but_not_the_fundamental():
    t = np.arange(0, 10, 1 / FS)
    active = np.sin(2 * np.pi * 5 * t)
    passive = 0.001 * np.sin(2 * np.pi * 5 * t) + 0.002 * t       # a free axis creeping under gravity
    r = cp.coupling_ratio(t, active, passive, frequency_hz=5.0)
    assert r.fundamental_ratio_db == pytest.approx(-60.0, abs=1e-6)   # the fit takes the drift out
    assert r.ratio_db > -40.0                                     # the drift (0.02) dominates the p-p


def test_coupling_rejects_a_frozen_axis_and_a_short_record():
    t = np.arange(0, 1, 1 / FS)
    with pytest.raises(AnalysisInputError, match="does not move at all"):
        cp.coupling_ratio(t, np.sin(2 * np.pi * 5 * t), np.zeros_like(t), 5.0)
    with pytest.raises(AnalysisInputError, match="shorter than one period"):
        cp.coupling_ratio(t, np.sin(2 * np.pi * 5 * t), np.sin(t), 0.5)


def test_a_frozen_axis_with_a_known_resolution_is_a_bound_not_a_ratio():
    """The ideal decoupled arm's passive axis in the ground truth does not move at all: the
    coupling is below 20 log10(resolution / active p-p), reported as that bound."""
    t = np.arange(0, 1, 1 / FS)
    active = 0.08 * np.sin(2 * np.pi * 5 * t)
    r = cp.coupling_ratio(t, active, np.full_like(t, 1.5707963267948966), 5.0, resolution=2.2e-16)
    assert r.upper_bound and r.passive_peak_to_peak == 0.0
    assert r.ratio_db == r.fundamental_ratio_db == pytest.approx(20 * np.log10(2.2e-16 / np.ptp(active)), rel=1e-3)
    moving = cp.coupling_ratio(t, active, 1e-3 * active + 1.0, 5.0, resolution=2.2e-16)
    assert not moving.upper_bound and moving.ratio_db == pytest.approx(-60.0, abs=0.1)


def ripple_run(span_rad, samples=72_000, noise=0.0, seed=0):
    """Constant 50 Nm; the estimate carries 4 % at 18/rev and 3 % at 36/rev (the bl25 catalogue)."""
    theta = np.linspace(-1.0, -1.0 + span_rad, samples)
    truth = np.full(samples, 50.0)
    error = 0.04 * np.cos(18 * theta + 0.3) + 0.03 * np.cos(36 * theta + 1.7)
    estimate = truth * (1 + error) + noise * np.random.default_rng(seed).standard_normal(samples)
    return theta, estimate, truth, error


def test_ripple_harmonic_content_over_one_revolution():
    theta, estimate, truth, error = ripple_run(2 * np.pi)
    r = rp.torque_ripple(np.mod(theta, 2 * np.pi), estimate, truth, harmonic_orders=(18, 36))   # wrapped resolver
    assert r.full_revolution
    # averaging over a 0.5° bin scales order n by sinc(n w / 2): 0.9990 at 18, 0.9959 at 36
    w = 2 * np.pi / 720
    for n, amplitude in ((18, 4.0), (36, 3.0)):
        assert r.harmonics_pct[n] == pytest.approx(amplitude * np.sin(n * w / 2) / (n * w / 2), rel=1e-4)
        assert r.spectrum_pct[np.argmin(np.abs(r.orders_per_rev - n))] == pytest.approx(r.harmonics_pct[n], rel=1e-3)
    assert set(r.dominant_orders) == {18.0, 36.0}
    assert r.rms_error_pct == pytest.approx(100 * np.sqrt((0.04**2 + 0.03**2) / 2), rel=1e-4)
    assert r.max_error_pct == pytest.approx(100 * np.max(np.abs(error)), rel=1e-12)


def test_ripple_over_a_partial_sweep_and_with_noise():
    theta, estimate, truth, _ = ripple_run(np.radians(140.0), noise=0.5)   # joint-2 range, 1 % noise
    r = rp.torque_ripple(theta, estimate, truth, harmonic_orders=(18, 36))
    assert not r.full_revolution
    # least squares over 280 bins each averaging ~257 samples: noise 1 %/√72000 per amplitude,
    # plus the bin sinc (< 0.5 %); 1 % relative covers both
    assert r.harmonics_pct[18] == pytest.approx(4.0, rel=0.01)
    assert r.harmonics_pct[36] == pytest.approx(3.0, rel=0.01)
    # Hann-windowed spectrum of a 140° span: 2.57 cycles/rev resolution, peaks within one bin
    assert sorted(r.dominant_orders) == pytest.approx([18.0, 36.0], abs=2.6)
    # noise makes the per-sample maximum larger than the binned one
    assert r.max_error_pct > r.max_binned_error_pct


def test_ripple_rejects_zero_mean_torque_and_a_standstill():
    theta, estimate, _, _ = ripple_run(2 * np.pi, samples=1000)
    with pytest.raises(AnalysisInputError, match="mean true torque is zero"):
        rp.torque_ripple(theta, estimate, np.sin(np.linspace(0, 2 * np.pi, 1001)[:-1]))
    with pytest.raises(AnalysisInputError, match="rotor moves only"):
        rp.torque_ripple(np.zeros(1000), estimate, np.full(1000, 50.0))


def test_tip_profile_of_a_base_rotation_matches_the_circle():
    arm = load_arm("mit_3dof")
    t = np.arange(0, 2, 1 / FS)
    amplitude, w = 1.5, 2 * np.pi * 1.0
    q = np.column_stack([amplitude * np.sin(w * t), np.full_like(t, 1.2), np.full_like(t, -0.4)])
    profile = tp.tip_profile(arm, t, q, smooth_s=0.02)
    radius = np.hypot(*arm.tip_position(q[0])[:2])
    qd, qdd = amplitude * w * np.cos(w * t), -amplitude * w**2 * np.sin(w * t)
    exact_accel = radius * np.sqrt(qdd**2 + qd**4)[10:-10]   # tangential and centripetal, interior
    assert profile.start_reach_m == pytest.approx(radius)
    # a cubic Savitzky-Golay fit over 21 ms of a 1 Hz motion errs by ~(w·0.01 s)²/10 ~ 4e-4
    assert profile.peak_speed_m_s == pytest.approx(radius * amplitude * w, rel=1e-3)
    assert profile.peak_acceleration_m_s2 == pytest.approx(exact_accel.max(), rel=2e-3)
    assert profile.peak_acceleration_g == pytest.approx(exact_accel.max() / 9.80665, rel=2e-3)
    # along the path only: r |q̈| at its largest (where the rate, and so the centripetal part, is 0);
    # the 5 %-of-peak-speed gate leaves out a sliver of the turning points, hence 1 %
    assert profile.peak_tangential_acceleration_m_s2 == pytest.approx(radius * amplitude * w ** 2, rel=1e-2)
    assert profile.peak_tangential_acceleration_m_s2 < 0.9 * profile.peak_acceleration_m_s2


def test_tip_ramp_acceleration_is_the_slope_of_the_speed_rise():
    """Fig. 7-6's acceleration is the slope of the speed ramp: a trapezoidal base slew at alpha
    rad/s² must give r·alpha, however sharp the transient at the ramp's ends (here a 5 ms
    overshoot spike that the peak-acceleration figure picks up)."""
    arm = load_arm("mit_3dof")
    t = np.arange(0, 0.6, 1 / FS)
    alpha, top = 80.0, 10.0                      # rad/s², rad/s: the ramp lasts 125 ms
    rate = np.clip(alpha * (t - 0.05), 0.0, top)
    rate = rate + np.where((t > 0.175) & (t < 0.180), 3.0, 0.0)     # a spike at the ramp's end
    q1 = np.concatenate([[0.0], np.cumsum(0.5 * (rate[1:] + rate[:-1]) / FS)])
    q = np.column_stack([q1 - 1.5, np.full_like(t, 1.0), np.full_like(t, -0.5)])
    profile = tp.tip_profile(arm, t, q, smooth_s=0.02)
    radius = profile.start_reach_m
    # the 20-80 % window holds 75 ms of exact ramp; the cubic filter is exact on it away from the
    # corners (10 ms either side), so 0.5 % covers the filter's reach into the corners
    assert profile.ramp_acceleration_m_s2 == pytest.approx(radius * alpha, rel=5e-3)
    assert 0.05 < profile.ramp_window_s[0] < profile.ramp_window_s[1] < 0.175     # inside the ramp
    assert profile.peak_acceleration_m_s2 > 1.5 * profile.ramp_acceleration_m_s2
    # no rise from rest within the record (a record that starts at full speed): no ramp, not a wrong one
    moving = tp.tip_profile(arm, t[200:], q[200:], smooth_s=0.02)
    assert moving.ramp_acceleration_m_s2 is None and moving.ramp_window_s is None


def test_stiffness_of_a_known_joint_compliance():
    arm = load_arm("mit_3dof")
    q0 = np.array([0.3, 1.2, -0.4])
    compliance = np.diag([2e-6, 3e-6, 3e-6])        # rad/Nm, a servo of ~4e5 Nm/rad
    force = np.array([30.0, -20.0, -100.0])
    jac = arm.tip_jacobian(q0)
    q1 = q0 + compliance @ jac.T @ force
    r = tp.servo_stiffness(arm, np.tile(q0, (50, 1)), np.tile(q1, (50, 1)), force, resolver_lsb_rad=2 * np.pi / 65536)
    direction = force / np.linalg.norm(force)
    linear = np.linalg.norm(force) / (1e3 * direction @ jac @ compliance @ jac.T @ force)
    # the FK's second-order term is ~|dq| ~ 3e-4 relative to the linear displacement
    assert r.stiffness_n_per_mm == pytest.approx(linear, rel=1e-3)
    assert r.resolution_mm == pytest.approx(1e3 * 2 * np.pi / 65536 * np.sum(np.abs(direction @ jac)))
    with pytest.raises(AnalysisInputError, match="did not yield"):
        tp.servo_stiffness(arm, np.tile(q0, (5, 1)), np.tile(q1, (5, 1)), -force)
    with pytest.raises(AnalysisInputError, match="not all zero"):
        tp.servo_stiffness(arm, np.tile(q0, (5, 1)), np.tile(q1, (5, 1)), [0.0, 0.0, 0.0])


def test_motor_constant_is_the_slope_of_torque_vs_root_power():
    motor = load_arm("mit_3dof").catalogue.motor("bl25")
    rng = np.random.default_rng(4)
    torque = np.repeat([-150.0, -80.0, -20.0, 40.0, 100.0, 200.0], 500)
    theta_e = rng.uniform(0, 2 * np.pi, torque.size)
    amplitude = torque / motor.kt_nm_per_a
    currents = amplitude[:, None] * np.sin(theta_e[:, None] + np.radians([0.0, 120.0, 240.0]))
    currents += 0.01 * rng.standard_normal(currents.shape) + 0.05     # noise and a common offset
    fit = mo.fit_motor_constant(torque, mo.dissipation_w(currents, motor.phase_resistance_ohm))
    # (7.1) with 1.5 R I0² of loss gives τ/√P = kt/√(1.5 R), the catalogue's rated k_m; the flow
    # correction removes the common offset; 10 mA of noise adds < 0.1 % of power at >= 2.6 A
    assert fit.motor_constant_nm_per_sqrt_w == pytest.approx(motor.motor_constant_nm_per_sqrt_w, rel=2e-3)
    assert fit.through_origin_nm_per_sqrt_w == pytest.approx(motor.motor_constant_nm_per_sqrt_w, rel=2e-3)
    assert fit.samples_used == 3000 - 500          # |τ| = 20 Nm < 15 % of 200 Nm is left out
    assert fit.r_squared > 0.999


def test_flow_correction_and_power_bad_input():
    balanced = np.sin(np.radians([[10.0, 130.0, 250.0]]))
    np.testing.assert_allclose(mo.flow_corrected(balanced), balanced, atol=1e-15)
    corrected = mo.flow_corrected(balanced + 0.1)
    assert corrected.sum() == pytest.approx(0.0, abs=1e-15)
    np.testing.assert_array_equal(mo.flow_corrected(np.zeros((1, 3))), np.zeros((1, 3)))
    with pytest.raises(AnalysisInputError, match="3 columns"):
        mo.dissipation_w(np.ones((4, 2)), 1.0)
    with pytest.raises(AnalysisInputError, match="> 0"):
        mo.dissipation_w(np.ones((4, 3)), -1.0)
    with pytest.raises(AnalysisInputError, match="several torque levels"):
        mo.fit_motor_constant(np.full(10, 5.0), np.full(10, 3.0))


def test_temperature_summary_of_an_exponential_rise():
    t = np.arange(0, 600, 0.1)
    temperature = 25.0 + 120.0 * (1 - np.exp(-t / 200.0))
    s = mo.temperature_summary(t, temperature, derate_start_c=130.0, fault_c=155.0)
    crossing = -200.0 * np.log(1 - 105.0 / 120.0)               # 25 + 120 (1 - e^{-t/200}) = 130
    # from the first sample at or above 130 °C to the last sample: one sample interval of slack
    assert s.time_at_or_above_derate_s == pytest.approx(t[-1] - crossing, abs=0.1)
    assert s.max_c == pytest.approx(temperature[-1]) and not s.reached_fault
    assert s.rise_k == pytest.approx(120.0 * (1 - np.exp(-599.9 / 200.0)))
    assert mo.temperature_summary(t, temperature + 20.0, 130.0, 155.0).reached_fault
    with pytest.raises(AnalysisInputError, match="absolute zero"):
        mo.temperature_summary(t, temperature - 400.0, 130.0, 155.0)
