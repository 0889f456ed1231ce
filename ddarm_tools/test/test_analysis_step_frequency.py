"""Step metrics, -3 dB bandwidth and two-pole identification on signals with known answers."""
from __future__ import annotations

import numpy as np
import pytest
from scipy import optimize, signal

from ddarm_tools.analysis import AnalysisInputError
from ddarm_tools.analysis import frequency as fr
from ddarm_tools.analysis import step as st
from ddarm_tools.analysis.synthetic import second_order

FS = 1000.0


def underdamped_step(t, zeta, wn):
    """Unit step response of wn²/(s² + 2ζ wn s + wn²), closed form."""
    wd = wn * np.sqrt(1 - zeta**2)
    return 1 - np.exp(-zeta * wn * t) * (np.cos(wd * t) + zeta / np.sqrt(1 - zeta**2) * np.sin(wd * t))


def analytic_crossing(level, zeta, wn):
    """First time the closed form reaches `level` (it rises monotonically up to the first peak)."""
    peak = np.pi / (wn * np.sqrt(1 - zeta**2))
    return optimize.brentq(lambda t: underdamped_step(t, zeta, wn) - level, 0.0, peak, xtol=1e-12)


def analytic_settling(zeta, wn, band=0.02):
    """Last time |y - 1| = band: scan finely backwards from well after the envelope is inside."""
    t = np.linspace(0, 10.0 / (zeta * wn), 2_000_001)
    outside = np.nonzero(np.abs(underdamped_step(t, zeta, wn) - 1) > band)[0][-1]
    y = lambda x: abs(underdamped_step(x, zeta, wn) - 1) - band  # noqa: E731
    return optimize.brentq(y, t[outside], t[outside + 1], xtol=1e-12)


@pytest.mark.parametrize("zeta,wn_hz", [(0.3, 2.0), (0.5, 5.0), (0.7, 1.0)])
def test_second_order_step_metrics_match_the_closed_form(zeta, wn_hz):
    wn = 2 * np.pi * wn_hz
    t = np.arange(-0.5, 12.0 / (zeta * wn), 1 / FS)
    step_time = 0.0
    y = np.where(t >= step_time, underdamped_step(np.maximum(t, 0.0), zeta, wn), 0.0)
    m = st.step_metrics(t, 3.0 * y + 1.0, step_time)   # an offset and a gain change nothing
    # crossings are interpolated linearly between 1 ms samples of a smooth curve: the error is
    # O(dt² y''/y') ~ 1e-5 s; 5e-5 s leaves room for the steepest case (ζ = 0.3 at 2 Hz)
    assert m.delay_time_s == pytest.approx(analytic_crossing(0.5, zeta, wn), abs=5e-5)
    assert m.rise_time_s == pytest.approx(analytic_crossing(0.9, zeta, wn) - analytic_crossing(0.1, zeta, wn), abs=1e-4)
    # the sampled peak is within half a sample of the true one, where the curve is flat to O(dt²)
    assert m.overshoot_pct == pytest.approx(100 * np.exp(-np.pi * zeta / np.sqrt(1 - zeta**2)), abs=0.01)
    assert m.peak_time_s == pytest.approx(np.pi / (wn * np.sqrt(1 - zeta**2)), abs=1 / FS)
    assert m.settling_time_s == pytest.approx(analytic_settling(zeta, wn), abs=2e-4)
    # the final value is the mean of the last 10 % of the record, where the decaying envelope
    # (gain 3) is still at most 3 e^{-0.9·12} / sqrt(1 - ζ²)
    envelope = 3 * np.exp(-0.9 * 12) / np.sqrt(1 - zeta**2)
    assert (m.initial_value, m.final_value) == pytest.approx((1.0, 4.0), abs=envelope)


def test_step_time_is_the_largest_reference_jump_and_the_window_can_end():
    t = np.arange(0, 4, 1 / FS)
    reference = np.where(t >= 1.0, 0.5, 0.0) + np.where(t >= 3.0, -0.5, 0.0) + 0.001 * (t > 2.0)
    step_time, jump = st.step_time_from_reference(t, reference)
    assert step_time == pytest.approx(1.0) and jump == pytest.approx(0.5)
    y = np.where(t >= 1.0, 0.5 * (1 - np.exp(-(t - 1.0) / 0.05)), 0.0)
    m = st.step_metrics(t, y, step_time, end_time_s=2.9)
    assert m.delay_time_s == pytest.approx(0.05 * np.log(2), abs=5e-5)   # first order: τ ln 2
    assert m.overshoot_pct == pytest.approx(0.0, abs=1e-9)   # a monotone rise (float rounding only)


def test_step_metrics_reject_bad_input():
    t = np.arange(0, 2, 1 / FS)
    with pytest.raises(AnalysisInputError, match="no step"):
        st.step_metrics(t, np.ones_like(t), 1.0)
    with pytest.raises(AnalysisInputError, match="NaN"):
        st.step_metrics(t, np.where(t > 1.5, np.nan, t), 1.0)
    with pytest.raises(AnalysisInputError, match="before the step"):
        st.step_metrics(t, t, -1.0)
    with pytest.raises(AnalysisInputError, match="never changes"):
        st.step_time_from_reference(t, np.zeros_like(t))
    with pytest.raises(AnalysisInputError, match="at least 3"):
        st.step_metrics([], [], 0.0)


def exact_bandwidth_hz(zeta, wn_hz):
    """-3 dB frequency of wn²/(s² + 2ζ wn s + wn²) (|H(0)| = 1), closed form."""
    return wn_hz * np.sqrt(1 - 2 * zeta**2 + np.sqrt(4 * zeta**4 - 4 * zeta**2 + 2))


@pytest.mark.parametrize("zeta,wn_hz", [(0.4, 3.0), (0.7, 3.0), (1.0, 10.0)])
def test_bandwidth_of_a_known_transfer_function(zeta, wn_hz):
    f = np.geomspace(0.01, 100, 4000)
    _, h = signal.freqs(*second_order(zeta, wn_hz), worN=2 * np.pi * f)
    bw = fr.bandwidth_3db(fr.FrequencyResponse(f, h, np.ones_like(f)))
    # half power (-3.01 dB) is the closed form's definition; bins 0.23 % apart in f, |H| flat
    # to 1e-3 dB over the lowest decade (0.01-0.1 Hz), so 0.1 % covers the interpolation
    assert bw.bandwidth_hz == pytest.approx(exact_bandwidth_hz(zeta, wn_hz), rel=1e-3)
    assert bw.phase_at_bandwidth_deg == pytest.approx(np.degrees(np.angle(
        signal.freqs(*second_order(zeta, wn_hz), worN=[2 * np.pi * bw.bandwidth_hz])[1][0])), abs=0.1)


def test_a_narrow_dip_below_the_roll_off_is_not_the_bandwidth():
    """A -6 dB dip 0.1 octave wide at 0.5 Hz (the ripple of a gravity-loaded joint's sweep) does
    not count: |H| comes back above half power well within a third of an octave."""
    f = np.geomspace(0.01, 100, 4000)
    _, h = signal.freqs(*second_order(0.7, 3.0), worN=2 * np.pi * f)
    dip = np.abs(np.log2(f / 0.5)) < 0.05
    h = h * np.where(dip, 10 ** (-6 / 20), 1.0)
    bw = fr.bandwidth_3db(fr.FrequencyResponse(f, h, np.ones_like(f)))
    assert bw.bandwidth_hz == pytest.approx(exact_bandwidth_hz(0.7, 3.0), rel=1e-3)


def simulate(num, den, u, delay_ticks=0):
    b, a, _ = signal.cont2discrete((num, den), 1 / FS, method="zoh")
    y = signal.lfilter(np.ravel(b), a, u)
    return np.concatenate([np.zeros(delay_ticks), y[:y.size - delay_ticks]])


def test_bandwidth_from_a_simulated_chirp():
    t = np.arange(0, 60, 1 / FS)
    u = signal.chirp(t, 0.1, t[-1], 20.0, method="logarithmic")
    y = simulate(*second_order(0.7, 3.0), u)
    bw = fr.bandwidth_3db(fr.estimate_frf(u, y, FS))
    # H1 of a swept sine with Hann segments is biased where the sweep crosses a segment edge
    # (output lags the input by the group delay, ~0.07 s here, while the window weight changes):
    # -0.06 dB at 3 Hz and +0.03 dB in the low band are seen, i.e. -1 % on the bandwidth
    assert bw.bandwidth_hz == pytest.approx(exact_bandwidth_hz(0.7, 3.0), rel=0.015)
    assert bw.low_frequency_gain_db == pytest.approx(0.0, abs=0.05)


@pytest.mark.parametrize("seed", [1, 2, 3])
def test_open_loop_fit_recovers_the_thesis_poles_from_a_noisy_chirp(seed):
    p1, p2 = 2 * np.pi * 3.65, 2 * np.pi * 68.0
    dc = 10 ** (35 / 20)
    t = np.arange(0, 60, 1 / FS)
    u = signal.chirp(t, 0.2, t[-1], 200.0, method="logarithmic")
    y = simulate([dc * p1 * p2], [1, p1 + p2, p1 * p2], u, delay_ticks=1)
    y += 0.01 * np.std(y) * np.random.default_rng(seed).standard_normal(y.size)   # 1 % output noise
    fit = fr.fit_two_pole(fr.estimate_frf(u, y, FS), hold_s=1 / FS)
    # 1 % noise and the truncated response at the end of the sweep: 0.3 % (slow) and 0.8 %
    # (fast) seen over six seeds; the identification's stated tolerance is 1 % and 1.5 %
    assert fit.poles_hz[0] == pytest.approx(3.65, rel=0.01)
    assert fit.poles_hz[1] == pytest.approx(68.0, rel=0.015)
    assert fit.dc_gain_db == pytest.approx(35.0, abs=0.1)
    assert fit.real_poles
    # one tick of lockstep delay plus half a tick from the zero-order hold
    assert fit.delay_s == pytest.approx(1.5 / FS, abs=0.2 / FS)
    unheld = fr.fit_two_pole(fr.estimate_frf(u, y, FS))          # without the hold: the fast pole moves
    assert abs(unheld.poles_hz[1] / 68.0 - 1) > abs(fit.poles_hz[1] / 68.0 - 1)


def test_frequency_analysis_rejects_unusable_input():
    t = np.arange(0, 5, 1 / FS)
    with pytest.raises(AnalysisInputError, match="constant"):
        fr.estimate_frf(np.ones_like(t), t, FS)
    with pytest.raises(AnalysisInputError, match="NaN"):
        fr.estimate_frf(np.where(t > 4, np.nan, np.sin(t)), t, FS)
    f = np.geomspace(0.1, 10.0, 50)
    flat = fr.FrequencyResponse(f, np.ones(50, complex), np.ones(50))
    with pytest.raises(AnalysisInputError, match="does not fall 3 dB"):
        fr.bandwidth_3db(flat)
    with pytest.raises(AnalysisInputError, match="need bins above"):
        fr.bandwidth_3db(flat, low_band_ratio=200.0)
    with pytest.raises(AnalysisInputError, match="coherence"):
        fr.fit_two_pole(fr.FrequencyResponse(f, np.ones(50, complex), np.full(50, 0.1)))


def test_no_load_poles_are_recovered_from_the_loaded_drive_model():
    """The catalogue drive loaded with the arm's base inertia has a 0.17 Hz slow pole; scaling a0
    by J/J_m gives back the catalogue's no-load 3.65/68 Hz (to rounding: the model is exact)."""
    from ddarm_description import load_arm
    from ddarm_tools.analysis.frequency import no_load_poles_hz
    arm = load_arm("mit_3dof")
    drive = arm.catalogue.drive("bl35")
    rotor = drive.motor.rotor_inertia_kg_m2
    total = float(arm.inertia_matrix(np.radians([-120.0, 90.0, -10.0]))[0, 0])
    _, den = drive.transfer_function(total - rotor)
    den = np.asarray(den, dtype=float) / den[0]
    loaded = drive.open_loop_poles_hz(total - rotor)
    assert loaded[0] < 0.1 * drive.open_loop_poles_hz()[0], "the arm moves the slow pole a decade down"
    np.testing.assert_allclose(no_load_poles_hz(den[1], den[2], total, rotor), drive.open_loop_poles_hz(), rtol=1e-9)
    with pytest.raises(AnalysisInputError, match="rotor inertia"):
        no_load_poles_hz(den[1], den[2], rotor / 2, rotor)
    with pytest.raises(AnalysisInputError):
        no_load_poles_hz(den[1], den[2], float("nan"), rotor)
