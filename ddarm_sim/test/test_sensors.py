"""Resolver, tachometer and phase-current chain against App. B and the catalogue's SensorSpec."""
from __future__ import annotations

import math

import numpy as np
import pytest

from ddarm_description.motors import load_catalogue
from ddarm_sim.sensors import (
    SensorBank,
    adc_counts,
    adc_volts,
    isolation_output_v,
    nominal_phase_current_a,
    resolver_angle_rad,
    resolver_counts,
)

SPEC = load_catalogue().sensors
LSB_V = 1.0 / SPEC.adc_counts_per_v


def test_resolver_quantisation_and_wrap():
    """16-bit word: the quantised angle lies in (θ - LSB, θ] of the true one; the word wraps per rev."""
    lsb = SPEC.resolver_count_rad
    assert lsb == pytest.approx(2 * math.pi / 2 ** 16)
    one_count = resolver_angle_rad(np.array([1, 0]), SPEC.resolver_bits)
    assert one_count[0] - one_count[1] == pytest.approx(lsb, rel=1e-12)
    angles = np.linspace(-math.pi + 1e-9, math.pi - 1e-9, 100001)
    counts = resolver_counts(angles, SPEC.resolver_bits)
    assert counts.min() >= 0 and counts.max() < SPEC.resolver_counts_per_rev
    err = angles - resolver_angle_rad(counts, SPEC.resolver_bits)
    assert err.min() >= -1e-12 and err.max() < lsb
    assert resolver_counts(np.array([-0.5 * lsb]), SPEC.resolver_bits)[0] == SPEC.resolver_counts_per_rev - 1
    assert np.array_equal(resolver_counts(angles + 2 * math.pi, SPEC.resolver_bits)[1:-1], counts[1:-1])


def test_adc_code_math_matches_appendix_b_and_clips():
    """N = round(204.8 V + 2048) clipped to 0..4095; App. B's V = (N - 2048)/204.8 recovers V to half an LSB."""
    v = np.linspace(-9.99, 9.99, 20001)
    n = adc_counts(v, SPEC)
    assert np.all(np.abs(adc_volts(n, SPEC) - v) <= 0.5 * LSB_V + 1e-12)
    codes = np.arange(4096)
    assert np.array_equal(adc_volts(codes, SPEC), (codes - 2048) / 204.8)
    assert np.array_equal(adc_counts(np.array([-10.5, -10.0, 0.0, 9.995, 10.0, 12.0]), SPEC),
                          [0, 0, 2048, 4095, 4095, 4095])
    assert nominal_phase_current_a(np.array([2048 + 204.8 * 3]), SPEC)[0] == pytest.approx(3.0 / 0.3)


def test_isolation_amplifier_offsets_gain_errors_and_near_zero_compression():
    """Noise-free chain: zero current reads the App. B offsets; a large current carries the per-phase
    gain error (compression there is u(1 - d²/2u²) to < 1e-5); at u = d the output is u/√2."""
    offsets = np.array(SPEC.isolation_offsets_v)
    gains = SPEC.current_sense_v_per_a * (1 + np.array(SPEC.isolation_gain_errors))
    assert np.array_equal(isolation_output_v(np.zeros(3), SPEC), offsets)
    big = 20.0
    out = isolation_output_v(np.full(3, big), SPEC) - offsets
    assert out / (gains * big) == pytest.approx(np.ones(3), abs=1e-5)
    d = SPEC.isolation_deadband_v
    out = isolation_output_v(d / gains, SPEC) - offsets
    assert out == pytest.approx(np.full(3, d / math.sqrt(2.0)), rel=1e-12)
    # odd: compression acts the same on both polarities
    assert isolation_output_v(-d / gains, SPEC) - offsets == pytest.approx(-out, rel=1e-12)


def test_full_chain_offsets_reach_measured_amperes_and_instantaneous_current_fits_the_adc():
    """At zero current the mean measured amperes are offset/(R_s·G); the noise (0.8 LSB rms) dithers
    the ADC, so a 4000-sample mean sits within 0.1 LSB + 5 σ/√N of it. 30 A stays inside ±10 V."""
    bank = SensorBank(SPEC, 1, np.random.default_rng(3))
    n = 4000
    got = np.array([bank.sample([0.0], [0.0], np.zeros((1, 3))).phase_currents_a[0] for _ in range(n)])
    lsb_a = LSB_V / SPEC.current_sense_v_per_a
    sigma_a = SPEC.current_noise_v_rms / SPEC.current_sense_v_per_a
    want = np.array(SPEC.isolation_offsets_v) / SPEC.current_sense_v_per_a
    assert np.all(np.abs(got.mean(axis=0) - want) < 0.1 * lsb_a + 5 * sigma_a / math.sqrt(n))
    assert got.std(axis=0) == pytest.approx(np.full(3, math.hypot(sigma_a, lsb_a / math.sqrt(12))), rel=0.1)
    codes = bank.sample([0.0], [0.0], np.array([[30.0, -30.0, 30.0]])).phase_adc_counts
    assert np.all((codes > 0) & (codes < 4095))


def test_tachometer_gain_ripple_and_noise():
    """Over one revolution at 10 rad/s the mean is 2.2 V/(rad/s) x ω (ripple averages out, noise mean
    within 5σ/√N); peak ripple is the catalogue fraction (< 1 %) within the noise; noise rms ± 5 %."""
    rng = np.random.default_rng(11)
    bank = SensorBank(SPEC, 1, rng)
    speed = 10.0
    angles = np.linspace(0.0, 2 * math.pi, 20000, endpoint=False)
    tach = np.array([bank.sample([a], [speed], np.zeros((1, 3))).tach_v[0] for a in angles])
    nominal = SPEC.tach_gain_v_per_rad_s * speed
    n = len(angles)
    assert tach.mean() == pytest.approx(nominal, abs=5 * SPEC.tach_noise_v_rms / math.sqrt(n))
    ripple = tach / nominal - 1.0
    # amplitude of the ripple harmonic, by projection: noise leaves < 5σ√(2/N)/nominal
    order = SPEC.tach_ripple_per_revolution
    c = 2.0 / n * np.sum(ripple * np.exp(-1j * order * angles))
    noise_floor = 5 * SPEC.tach_noise_v_rms * math.sqrt(2 / n) / nominal
    assert abs(c) == pytest.approx(SPEC.tach_ripple_fraction, abs=noise_floor)
    assert SPEC.tach_ripple_fraction < 0.01
    residual = tach - nominal * (1 + np.real(c * np.exp(1j * order * angles)))
    assert residual.std() == pytest.approx(SPEC.tach_noise_v_rms, rel=0.05)
    reading = bank.sample([0.0], [speed], np.zeros((1, 3)))
    assert reading.velocity_rad_s[0] == pytest.approx(reading.tach_v[0] / SPEC.tach_gain_v_per_rad_s)


def test_same_seed_same_readings_other_seed_differs():
    def run(seed):
        bank = SensorBank(SPEC, 3, np.random.default_rng(seed))
        out = []
        for k in range(50):
            r = bank.sample([0.1 * k, -0.2, 1.0], [1.0, 2.0, -3.0], np.full((3, 3), 0.5 * k))
            out.append(np.concatenate([r.tach_v, r.phase_adc_counts.ravel(), r.resolver_counts]))
        return np.array(out)
    assert np.array_equal(run(5), run(5))
    assert not np.array_equal(run(5), run(6))


def test_the_bank_is_the_module_chain_to_the_bit():
    """SensorBank.sample runs the chain in scalar Python for speed; it must give exactly what the
    module's array functions give on the same draws (same generator, same order of draws)."""
    seed, n = 11, 3
    bank = SensorBank(SPEC, n, np.random.default_rng(seed))
    rng = np.random.default_rng(seed)
    ripple_phase = rng.uniform(0.0, 2.0 * math.pi, n)
    noise_scale = np.array([SPEC.tach_noise_v_rms] + [SPEC.current_noise_v_rms] * 3)
    for k in range(200):
        angle = np.array([0.013 * k - 1.0, 1.2 + 0.002 * k, -0.4 - 0.031 * k])
        speed = np.array([3.0 * math.sin(0.05 * k), -2.0, 0.1 * k])
        currents = np.outer([20.0 * math.sin(0.07 * k), 0.004 * k, -35.0], [1.0, -0.5, -0.5])
        got = bank.sample(angle, speed, currents)
        noise = rng.standard_normal((n, 4)) * noise_scale
        counts = resolver_counts(angle, SPEC.resolver_bits)
        ripple = 1.0 + SPEC.tach_ripple_fraction * np.sin(float(SPEC.tach_ripple_per_revolution) * angle + ripple_phase)
        tach = SPEC.tach_gain_v_per_rad_s * speed * ripple + noise[:, 0]
        codes = adc_counts(isolation_output_v(currents, SPEC) + noise[:, 1:], SPEC)
        assert np.array_equal(got.resolver_counts, counts)
        assert np.array_equal(got.position_rad, resolver_angle_rad(counts, SPEC.resolver_bits))
        assert np.array_equal(got.tach_v, tach)
        assert np.array_equal(got.velocity_rad_s, tach / SPEC.tach_gain_v_per_rad_s)
        assert np.array_equal(got.phase_adc_counts, codes)
        assert np.array_equal(got.phase_currents_a, nominal_phase_current_a(codes, SPEC))


def test_bad_inputs_are_rejected():
    bank = SensorBank(SPEC, 2, np.random.default_rng(0))
    with pytest.raises(ValueError, match="non-finite"):
        bank.sample([0.0, math.nan], [0.0, 0.0], np.zeros((2, 3)))
    with pytest.raises(ValueError, match="non-finite"):
        bank.sample([0.0, 0.0], [0.0, 0.0], np.array([[0.0, math.inf, 0.0], [0.0, 0.0, 0.0]]))
    with pytest.raises(ValueError, match="shapes"):
        bank.sample([0.0], [0.0], np.zeros((2, 3)))
    with pytest.raises(ValueError, match="n_joints"):
        SensorBank(SPEC, 0, np.random.default_rng(0))
