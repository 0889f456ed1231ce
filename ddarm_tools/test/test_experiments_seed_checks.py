"""The consistency checks of the thesis's figures (seed_checks) against independent computations."""
import math

import numpy as np
import pytest

from ddarm_description import load_arm
from ddarm_tools.experiments import seed_checks
from ddarm_tools.experiments.reproduce import build_table


def test_bandwidth_acceleration_is_the_peak_of_the_attenuated_sine():
    """Independent: differentiate the -3 dB output sine twice numerically (1e-4 relative: the
    central difference's (ω h)²/12 at h = 10 µs)."""
    f, amplitude = 3.17, math.pi / 4
    t = np.arange(0.0, 1.0 / f, 1e-5)
    y = 10 ** (-3 / 20) * amplitude * np.sin(2 * math.pi * f * t)
    peak = np.max(np.abs(np.diff(y, 2))) / 1e-10
    check = seed_checks.slew_against_bandwidth(52.0, 0.75, f, amplitude)
    assert check.bandwidth_acceleration_rad_s2 == pytest.approx(peak, rel=1e-4)
    assert check.slew_acceleration_rad_s2 == pytest.approx(52.0 / 0.75)
    assert check.torque_limited_bandwidth_hz_factor == pytest.approx(math.sqrt(52.0 / 0.75 / peak), rel=1e-4)


def test_the_coupling_law_is_the_arm_models_g23_over_g22():
    """Independent: on the unbalanced arm (c23 ≠ 0) the model's |G23|/G22 at the Table 7-II
    configurations changes exactly as 20 log |cos(α3 - α2)| (G22 is constant on the six-bar), and
    the thesis's own rows come through unchanged."""
    arm = load_arm("mit_3dof_unbalanced")
    relative = [-95.0, -110.0, -130.0, -140.0]
    ratios = []
    for d in relative:
        g = arm.inertia_matrix(np.radians([0.0, 90.0, 90.0 + d]))
        ratios.append(abs(g[1, 2]) / g[1, 1])
    model_db = 20 * np.log10(np.array(ratios) / ratios[0])
    check = seed_checks.coupling_trend(relative, {"0.5 Hz": [-48, -57, -53, -52], "5 Hz": [-31, -40, -39, -32]})
    np.testing.assert_allclose(check.predicted_change_db, model_db, atol=1e-9)
    assert check.thesis_change_db["5 Hz"] == (0.0, -9.0, -8.0, -1.0)
    assert check.thesis_fast_minus_slow_db == (17.0, 17.0, 14.0, 20.0)


def test_the_report_carries_the_checks(tmp_path):
    build_table({"yt.km": 2.3}, {}, tmp_path)
    text = (tmp_path / "thesis.md").read_text()
    assert "3.18× as much" in text and "| -140° | +18.9 | -4.0 | -1.0 | +20.0 |" in text


def test_second_order_steps_match_scipy_and_the_torque_loop_fit_meets_the_three_figures():
    """Independent: scipy's step (lsim) of the same loops, and of the fitted tailed loop as one
    transfer function, its -3 dB point from scipy's freqresp; 1e-3 relative (the 10 µs grid)."""
    from scipy import signal

    from ddarm_tools.analysis.step import step_metrics
    (loop,) = seed_checks.second_order_steps(30.0, [0.43])
    wn = loop.natural_frequency_rad_s
    t = np.arange(0.0, 0.3, 1e-5)
    _, y = signal.step(signal.lti([wn * wn], [1.0, 2 * 0.43 * wn, wn * wn]), T=t)
    m = step_metrics(np.concatenate([-t[200:0:-1], t]), np.concatenate([np.zeros(200), y]), 0.0, pre_window_s=1e-3,
                     final_fraction=0.02)
    assert loop.delay_time_s == pytest.approx(m.delay_time_s, rel=1e-3)
    assert loop.settling_time_s == pytest.approx(m.settling_time_s, rel=1e-3)
    check = seed_checks.torque_loop(0.006, 0.060, 30.0)
    tl = check.tailed
    assert tl.exact and 0.0 < tl.dead_time_s <= 0.005
    fast, tail, slow = tl.fast_time_constant_s, tl.tail_fraction, tl.slow_time_constant_s
    t = np.arange(0.0, 0.5, 1e-5)             # the fit's record: its final value is that record's end
    num = np.polyadd((1 - tail) * np.array([slow, 1.0]), tail * np.array([fast, 1.0]))
    den = np.polymul([fast, 1.0], [slow, 1.0])
    _, y = signal.step(signal.lti(num, den), T=t)
    shifted = np.concatenate([np.zeros(round(tl.dead_time_s / 1e-5)), y])[:t.size]
    m = step_metrics(np.concatenate([-t[200:0:-1], t]), np.concatenate([np.zeros(200), shifted]), 0.0,
                     pre_window_s=1e-3, final_fraction=0.02)
    assert m.delay_time_s == pytest.approx(0.006, rel=1e-3) and m.settling_time_s == pytest.approx(0.060, rel=1e-3)
    w, h = signal.freqresp(signal.lti(num, den), w=np.linspace(1.0, 2000.0, 200001))
    assert w[np.argmax(np.abs(h) < 10 ** (-3 / 20))] / (2 * math.pi) == pytest.approx(30.0, rel=1e-3)
    # and no second-order loop of that bandwidth has both times within 10 %
    assert not any(abs(lp.delay_time_s - 0.006) < 6e-4 and abs(lp.settling_time_s - 0.060) < 6e-3
                   for lp in check.loops)
