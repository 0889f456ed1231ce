"""Commander profiles against their definitions."""

import numpy as np
import pytest

from ddarm_control.profiles import (
    ChirpProfile,
    DelayedStep,
    FilePlayback,
    MinimumJerkMove,
    ProfileError,
    SineProfile,
    StaircaseProfile,
    StepProfile,
    TrapezoidalMove,
    cartesian_move,
    cartesian_target,
    parse_reference_csv,
)
from ddarm_description import UnreachableError, load_arm

ARM = load_arm("mit_3dof")
DT = 1e-3


def _samples(profile, dt=DT, extra=0.05):
    t = np.arange(0.0, profile.duration_s + extra, dt)
    s = [profile.sample(x) for x in t]
    return (t, np.array([x.position for x in s]), np.array([x.velocity for x in s]),
            np.array([x.acceleration for x in s]))


def test_step_and_sine_definitions():
    s = StepProfile([0.1, 1.0, -0.5]).sample(0.0)
    assert list(s.position) == [0.1, 1.0, -0.5] and not s.velocity.any()
    p = SineProfile([1.0], [0.2], 2.0, 1.0)
    t, q, v, a = _samples(p)
    moving = t < 1.0
    np.testing.assert_allclose(q[moving, 0], 1.0 + 0.2 * np.sin(4 * np.pi * t[moving]), atol=1e-12)
    # the velocity is the derivative of the position: central differences, O(dt²) ≈ 1e-4 rel
    np.testing.assert_allclose(np.gradient(q[moving, 0], DT)[1:-1], v[moving, 0][1:-1], rtol=0,
                               atol=2e-4 * 0.2 * 4 * np.pi * 4 * np.pi)
    assert p.done(1.0) and p.progress(0.5) == 0.5
    with pytest.raises(ProfileError, match="frequency"):
        SineProfile([1.0], [0.2], -1.0, 1.0)


def test_chirp_sweeps_and_derivatives_agree():
    p = ChirpProfile([0.0], [0.01], 1.0, 20.0, 2.0)
    assert p.frequency_hz(0.0) == 1.0 and p.frequency_hz(2.0) == 20.0
    t, q, v, a = _samples(p, dt=1e-4, extra=0.0)
    inner = slice(2, -2)
    # central differences at 0.1 ms against the analytic derivatives: error ~ (ω dt)²/6 ≤ 0.3 %
    np.testing.assert_allclose(np.gradient(q[:, 0], 1e-4)[inner], v[inner, 0], atol=0.003 * 0.01 * 2 * np.pi * 20)
    np.testing.assert_allclose(np.gradient(v[:, 0], 1e-4)[inner], a[inner, 0],
                               atol=0.006 * 0.01 * (2 * np.pi * 20) ** 2)



def test_logarithmic_chirp_spends_equal_time_per_decade():
    p = ChirpProfile([0.0], [0.01], 0.1, 100.0, 3.0, sweep="logarithmic")
    assert p.frequency_hz(0.0) == pytest.approx(0.1) and p.frequency_hz(1.0) == pytest.approx(1.0)
    assert p.frequency_hz(3.0) == pytest.approx(100.0)
    t, q, v, a = _samples(p, dt=1e-5, extra=0.0)
    inner = slice(2, -2)
    # same central-difference bound as the linear chirp, at 0.01 ms and 100 Hz: (ω dt)²/6 < 1e-4
    np.testing.assert_allclose(np.gradient(q[:, 0], 1e-5)[inner], v[inner, 0], atol=1e-3 * 0.01 * 2 * np.pi * 100)
    np.testing.assert_allclose(np.gradient(v[:, 0], 1e-5)[inner], a[inner, 0],
                               atol=2e-3 * 0.01 * (2 * np.pi * 100) ** 2)
    # zero crossings: the instantaneous frequency from their spacing follows f0 (f1/f0)^(t/T)
    up = np.nonzero((q[:-1, 0] < 0) & (q[1:, 0] >= 0))[0]
    mid, period = 0.5 * (t[up[1:]] + t[up[:-1]]), np.diff(t[up])
    late = mid > 2.0          # f > 10 Hz: f changes < 25 % per period, 1/period ≈ f(mid) to 0.3 %
    np.testing.assert_allclose(1.0 / period[late], [p.frequency_hz(m) for m in mid[late]], rtol=0.01)
    with pytest.raises(ProfileError, match="sweep"):
        ChirpProfile([0.0], [0.01], 0.1, 100.0, 3.0, sweep="quadratic")


def test_delayed_step_holds_then_jumps():
    p = DelayedStep([0.0, 1.0], [5.0, 1.0], 0.2)
    assert list(p.sample(0.1999).position) == [0.0, 1.0] and list(p.sample(0.2).position) == [5.0, 1.0]
    assert not p.sample(0.3).velocity.any() and p.done(0.2) and not p.done(0.1)
    for bad in (-0.1, float("nan")):
        with pytest.raises(ProfileError, match="delay_s"):
            DelayedStep([0.0], [1.0], bad)
    with pytest.raises(ProfileError, match="final"):
        DelayedStep([0.0], [1.0, 2.0], 0.1)


def test_staircase_zero_then_ascending_holds_each_way_then_offset():
    p = StaircaseProfile([1.0], [10.0], 2, 0.01, 0.1)
    values = [float(p.sample(k * 1e-3).position[0]) for k in range(100)]
    cycle = [1.0] * 10 + [6.0] * 10 + [11.0] * 10 + [1.0] * 10 + [-4.0] * 10 + [-9.0] * 10
    assert values == (cycle + cycle)[:100]          # 60 ms cycle, repeated, each hold 10 ticks exactly
    assert p.sample(0.1).position[0] == 1.0 and p.done(0.1) and not p.sample(0.05).velocity.any()
    for args, word in (((0, 0.01, 1.0), "levels"), ((2, 0.0, 1.0), "hold_s"), ((2, 0.01, float("inf")), "duration_s")):
        with pytest.raises(ProfileError, match=word):
            StaircaseProfile([0.0], [1.0], *args)


@pytest.mark.parametrize("goal", [[1.0, 2.5, -1.0], [0.01, 1.001, -0.2]])
def test_trapezoid_respects_limits_and_arrives(goal):
    start, vmax, amax = np.array([0.0, 1.0, -0.2]), np.array([2.0, 1.0, 3.0]), np.array([10.0, 4.0, 6.0])
    p = TrapezoidalMove(start, goal, vmax, amax)
    t, q, v, a = _samples(p, dt=1e-4)
    assert np.all(np.abs(v) <= vmax * (1 + 1e-9)) and np.all(np.abs(a) <= amax * (1 + 1e-9))
    np.testing.assert_allclose(q[-1], goal, atol=1e-12)
    assert not v[-1].any()
    # position is the integral of velocity (trapezoid rule at 0.1 ms: error << 1e-6 rad)
    np.testing.assert_allclose(start + np.trapezoid(v, t, axis=0), goal, atol=1e-6)
    # the slowest joint uses its full limits: its time equals the single-joint minimum
    d = np.abs(np.array(goal) - start)
    tmin = np.where(d < vmax ** 2 / amax, 2 * np.sqrt(d / amax), d / vmax + vmax / amax)
    assert p.duration_s == pytest.approx(tmin.max())


def test_minimum_jerk_endpoints_and_limits():
    start, goal = np.array([0.0, 1.0, -0.5]), np.array([1.5, 2.0, -0.4])
    vmax, amax = 2.0, 5.0
    p = MinimumJerkMove(start, goal, vmax, amax)
    for t, q in ((0.0, start), (p.duration_s, goal)):
        s = p.sample(t)
        np.testing.assert_allclose(s.position, q, atol=1e-12)
        np.testing.assert_allclose(s.velocity, 0.0, atol=1e-12)
        np.testing.assert_allclose(s.acceleration, 0.0, atol=1e-12)
    # just inside the ends the boundary derivatives vanish continuously (v ~ t², a ~ t)
    eps = 1e-4 * p.duration_s
    assert np.abs(p.sample(eps).velocity).max() < 1e-6 and np.abs(p.sample(eps).acceleration).max() < 1e-2
    t, q, v, a = _samples(p, dt=1e-4)
    assert np.abs(v).max() <= vmax * (1 + 1e-9) and np.abs(a).max() <= amax * (1 + 1e-9)
    # one limit is active on the largest joint (15/8 Δ/T = vmax or 10/√3 Δ/T² = amax)
    assert max(np.abs(v).max() / vmax, np.abs(a).max() / amax) == pytest.approx(1.0, rel=1e-3)
    # jerk from the polynomial: 60Δ/T³ at the ends (its maximum)
    jerk = np.gradient(a[:, 0], 1e-4)
    assert abs(jerk[2]) == pytest.approx(60 * 1.5 / p.duration_s ** 3, rel=1e-2)


def test_file_playback_timing_and_loop_count():
    ref = parse_reference_csv("# q1,q2,q3\n0.0,1.0,-0.5\n\n0.1,1.1,-0.4\n0.2,1.2,-0.3\n", 3, ARM)
    p = FilePlayback(ref, dwell_s=0.25, loops=2)
    assert p.duration_s == pytest.approx(3 * 2 * 0.25)
    seen = [(p.index(t), p.sample(t).position[0]) for t in np.arange(0.0, 1.6, 0.05)]
    # every 0.25 s the next row; after the 2nd loop the last row is held
    assert p.index(0.0) == (0, 0) and p.index(0.26) == (0, 1) and p.index(0.76) == (1, 0)
    assert p.index(1.49) == (1, 2) and p.index(10.0) == (1, 2) and p.done(1.5)
    changes = [i for i in range(1, len(seen)) if seen[i][1] != seen[i - 1][1]]
    assert len(changes) == 5                                  # 6 dwell slots, 5 transitions
    assert np.allclose(np.diff(np.array(changes) * 0.05), 0.25)


@pytest.mark.parametrize("text, where", [
    ("0,1,-0.5\n0,1\n", ":2: expected 3 values, got 2"),
    ("0,1,-0.5\n# c\n0,abc,0\n", ":3: not a number"),
    ("0,nan,0\n", ":1: values must be finite"),
    ("0,5.0,-0.5\n", ":1: joint2 = 5 rad outside"),
    ("0,0.5,1.0\n", ":1: configuration violates"),
    ("# only comments\n", "no reference rows"),
])
def test_malformed_reference_files_are_rejected_with_line_numbers(text, where):
    with pytest.raises(ProfileError, match=where.replace("(", r"\(")):
        parse_reference_csv(text, 3, ARM, "ref.csv")


def test_cartesian_target_takes_the_nearest_branch():
    q_current = np.array([0.3, 1.2, -0.6])
    tip = ARM.tip_position(q_current)
    q = cartesian_target(ARM, tip, q_current + 0.01)
    np.testing.assert_allclose(q, q_current, atol=1e-9)
    np.testing.assert_allclose(ARM.tip_position(q), tip, atol=1e-12)
    branches = ARM.inverse_kinematics(tip)
    assert len(branches) >= 1
    move = cartesian_move(ARM, ARM.tip_position(np.array([-0.2, 1.0, -0.4])), q_current, 1.0, 4.0)
    np.testing.assert_allclose(ARM.tip_position(move.sample(move.duration_s).position),
                               ARM.tip_position(np.array([-0.2, 1.0, -0.4])), atol=1e-9)
    with pytest.raises(UnreachableError):
        cartesian_target(ARM, [5.0, 0.0, 0.5], q_current)
