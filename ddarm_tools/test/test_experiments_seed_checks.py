"""The consistency checks of the thesis's figures (seed_checks) against independent computations."""
import math

import numpy as np
import pytest
import yaml

from ddarm_description import load_arm
from ddarm_description.paths import config_dir
from ddarm_tools.experiments import seed_checks
from ddarm_tools.experiments.reproduce import build_table


def test_bandwidth_acceleration_is_the_peak_of_the_attenuated_sine():
    """Independent: differentiate the -3 dB output sine twice numerically (1e-4 relative: the
    central difference's (ω h)²/12 at h = 10 µs); the -3 dB output is the half-power swing A/√2,
    where the bandwidth analysis reads the -3 dB point (20 log10(1/√2) = -3.01 dB)."""
    f, amplitude = 3.17, math.pi / 4
    t = np.arange(0.0, 1.0 / f, 1e-5)
    y = math.sqrt(0.5) * amplitude * np.sin(2 * math.pi * f * t)
    peak = np.max(np.abs(np.diff(y, 2))) / 1e-10
    check = seed_checks.slew_against_bandwidth(52.0, 0.75, f, amplitude)
    assert check.bandwidth_acceleration_rad_s2 == pytest.approx(peak, rel=1e-4)
    assert check.slew_acceleration_rad_s2 == pytest.approx(52.0 / 0.75)
    assert check.torque_limited_bandwidth_hz_factor == pytest.approx(math.sqrt(52.0 / 0.75 / peak), rel=1e-4)


def test_the_inertia_bound_is_where_the_peak_torque_swings_the_attenuated_sine():
    """Independent: at the bound, the inertia times the -3 dB output sine's peak acceleration (the
    same central difference as above, 1e-4) is the drive's peak torque; an inertia above it needs more."""
    f, amplitude, torque = 3.1, math.pi / 4, 230.0
    t = np.arange(0.0, 1.0 / f, 1e-5)
    peak = np.max(np.abs(np.diff(math.sqrt(0.5) * amplitude * np.sin(2 * math.pi * f * t), 2))) / 1e-10
    bound = seed_checks.inertia_bound("joint2", "bl25", torque, f, amplitude, 2.0)
    assert bound.max_inertia_kg_m2 * peak == pytest.approx(torque, rel=1e-4)
    assert bound.arm_inertia_kg_m2 * peak > torque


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


def test_one_mass_offset_in_a_general_direction_gives_table_7_2s_shape_with_configuration(tmp_path):
    """G23 = c23 cos Δ + s23 sin Δ of one offset passes zero at one Δ. Against rows made from such a
    law (zero at -118°, a level per frequency) the search finds that zero to its grid step and a worst
    row of 0 dB; against the thesis's rows it finds a zero between the 110° and 130° configurations with
    every row within ±2.5 dB (the along-axis law alone misses by 19 dB), and the arm model's G23 of
    the offset found follows the check's law."""
    relative = [-95.0, -110.0, -130.0, -140.0]
    law = 20 * np.log10(np.abs(np.sin(np.radians(np.array(relative) + 118.0))))
    made = seed_checks.coupling_trend(relative, {"0.5 Hz": list(law - 50.0), "5 Hz": list(law - 30.0)})
    assert made.offset_zero_deg == pytest.approx(-118.0, abs=0.05) and made.offset_worst_db < 1e-6
    thesis = seed_checks.coupling_trend(relative, {"0.5 Hz": [-48, -57, -53, -52], "5 Hz": [-31, -40, -39, -32]})
    assert -130.0 < thesis.offset_zero_deg < -110.0 and thesis.offset_worst_db < 2.5
    assert thesis.offset_change_db[0] == 0.0 and thesis.offset_change_db[1] < -6.0
    # the check's law is the arm's: an offset (n6, g6) on the forearm with G23 = 0 at the zero found
    zero = np.radians(thesis.offset_zero_deg)
    base = yaml.safe_load((config_dir() / "mit_3dof.yaml").read_text())
    base["links"]["link6"].update(com_normal_m=0.03, com_m=float(0.03 * np.tan(zero)))   # g6 cos = n6 sin
    path = tmp_path / "offset.yaml"
    path.write_text(yaml.safe_dump(base))
    arm = load_arm(path)
    g23 = np.array([abs(arm.inertia_matrix(np.radians([0.0, 90.0, 90.0 + d]))[1, 2]) for d in relative])
    np.testing.assert_allclose(20 * np.log10(g23 / g23[0]), thesis.offset_change_db, atol=1e-6)


def test_a_zero_on_a_configuration_is_never_the_offset_chosen():
    """A zero on a configuration (a -inf dB law) is skipped, not chosen, and the result stays finite."""
    check = seed_checks.coupling_trend([-90.0, -120.0], {"0.5 Hz": [-50.0, -60.0], "5 Hz": [-30.0, -40.0]},
                                       zero_step_deg=30.0)
    assert np.isfinite(check.offset_worst_db) and check.offset_zero_deg not in (-90.0, -120.0)


@pytest.mark.parametrize("step", [0.0, -1.0, math.nan, math.inf, 120.0])
def test_the_offset_search_refuses_a_grid_step_it_cannot_walk(step):
    with pytest.raises(ValueError, match="grid step"):
        seed_checks.coupling_trend([-95.0, -110.0], {"0.5 Hz": [-48.0, -57.0], "5 Hz": [-31.0, -40.0]},
                                   zero_step_deg=step)


def test_the_report_carries_the_checks(tmp_path):
    build_table({"yt.km": 2.3}, {}, tmp_path)
    text = (tmp_path / "thesis.md").read_text()
    assert "3.18× as much" in text and "| -140° | +18.9 | -0.2 | -4.0 | -1.0 | +20.0 |" in text
    assert "with its zero at -117.8° it puts every row within ±2.0 dB" in text
    assert "give the delay and the bandwidth within ±10 %; the longest settling among them is" in text
    # the inertia bounds: the identified arm's own G22 at the joint-2 bandwidth configuration, beside
    # the bound from Table 7-I's 230 Nm and the thesis's 3.1 Hz at ±45°
    g22 = load_arm("mit_3dof_identified").inertia_matrix(np.radians([0.0, 90.0, 0.0]))[1, 1]
    bound = 230.0 / (math.sqrt(0.5) * math.pi / 4 * (2 * math.pi * 3.1) ** 2)
    assert f"| joint2 (bl25, 230 Nm) | 3.1 Hz | {bound:.2f} kg m² | {g22:.2f} kg m² |" in text
    assert "Above its bound (joint1, joint2) a joint is torque-limited" in text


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
    check = seed_checks.torque_loop(0.006, 0.060, 30.0, 2.22e-3, 1e-3)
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
    assert w[np.argmax(np.abs(h) < math.sqrt(0.5))] / (2 * math.pi) == pytest.approx(30.0, rel=1e-3)
    # and no second-order loop of that bandwidth has both times within 10 %
    assert not any(abs(lp.delay_time_s - 0.006) < 6e-4 and abs(lp.settling_time_s - 0.060) < 6e-3
                   for lp in check.loops)


def test_the_pi_loop_scan_simulates_the_discrete_loop_that_scipy_gives():
    """The scan's vectorised loop against scipy's dstep and dfreqresp of the same closed loop,
    C P / (1 + C P z^-d) with P = (1 - a)/(z - a), C = K (1 + T / (T_i (z - 1))): delay within
    1e-6 s (both interpolate the same samples), settling on the same tick, bandwidth within one
    step of the scan's 600-point frequency grid (1.2 %)."""
    from scipy import signal
    lag, period = 2.22e-3, 1e-3
    a = math.exp(-period / lag)
    for gain, integral_s, extra in ((0.311, 2.7e-3, 0), (0.15, 1.2e-3, 0), (0.2, 3.0e-3, 2)):
        delay, settling, bandwidth = seed_checks._pi_loop_metrics(np.array([gain]), np.array([integral_s]), lag,
                                                                  period, extra)
        # open loop L = C P as polynomials in z; the measurement delay z^-d in the feedback path only
        c_num, c_den = gain * np.array([integral_s, period - integral_s]) / integral_s, np.array([1.0, -1.0])
        p_num, p_den = np.array([1.0 - a]), np.array([1.0, -a])
        num = np.polymul(c_num, p_num)
        den_open = np.polymul(c_den, p_den)
        shift = np.zeros(extra + 1)
        shift[0] = 1.0
        closed_num = np.polymul(num, shift)
        closed_den = np.polyadd(np.polymul(den_open, shift), num)
        _, (y,) = signal.dstep(signal.dlti(closed_num, closed_den, dt=period), n=600)
        y = y[:, 0]
        i = int(np.argmax(y >= 0.5))
        expected_delay = (i - 1 + (0.5 - y[i - 1]) / (y[i] - y[i - 1])) * period
        outside = np.where(np.abs(y - 1.0) > 0.02)[0]
        assert delay[0] == pytest.approx(expected_delay, abs=1e-6)
        assert settling[0] == pytest.approx((outside[-1] + 1) * period, abs=1e-9)
        w = np.linspace(1.0, math.pi / period, 200001)
        _, h = signal.dfreqresp(signal.dlti(closed_num, closed_den, dt=period), w=w * period)
        assert bandwidth[0] == pytest.approx(w[np.argmax(np.abs(h) < math.sqrt(0.5))] / (2 * math.pi), rel=0.012)


def test_the_pi_loop_scan_finds_the_loops_that_meet_delay_and_bandwidth_and_none_that_settles_in_60_ms():
    check = seed_checks.pi_loop_scan(0.006, 30.0, 2.22e-3, 1e-3)
    assert check.matching > 0 and check.at is not None
    assert check.longest_settling_s < 0.045                  # the thesis's 60 ms is out of this law's reach
    # a target the law meets with a slow settling: the scan reports it
    easy = seed_checks.pi_loop_scan(0.0088, 18.0, 2.22e-3, 1e-3)
    assert easy.matching > check.matching // 2 and easy.longest_settling_s > check.longest_settling_s
