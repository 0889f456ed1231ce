"""The PyBullet linkage against the arm model (ddarm_description)."""
import math

import numpy as np
import pytest

from ddarm_description import load_arm
from ddarm_sim.mechanism import Mechanism, MechanismConfig


@pytest.fixture(scope="module")
def arm():
    return load_arm("mit_3dof")


@pytest.fixture
def mechanism(arm):
    with Mechanism(arm) as m:
        yield m


CONFIGS_DEG = [(0, 90, -10), (30, 60, -40), (-50, 120, 20), (100, 45, -60)]


@pytest.mark.parametrize("q_deg", CONFIGS_DEG)
@pytest.mark.parametrize("joint, torque", [(0, 200.0), (1, 100.0), (2, 60.0)])
def test_acceleration_from_rest_matches_model(arm, mechanism, q_deg, joint, torque):
    """Acceptance: a known torque on one joint, the other drives disabled: q̈ = G⁻¹(τ − τ_g)
    within 2 % (the velocity terms are nil at rest; 1 ms of motion keeps them below 1e-4)."""
    q = np.radians(q_deg)
    tau = np.zeros(3)
    tau[joint] = torque
    mechanism.reset(q)
    steps = 5
    for _ in range(steps):
        _, qd = mechanism.step(tau)
    measured = np.asarray(qd) / (steps * mechanism.config.physics_dt_s)
    expected = np.linalg.solve(arm.inertia_matrix(q), tau - arm.gravity_torque(q))
    assert np.max(np.abs(measured - expected)) <= 0.02 * np.max(np.abs(expected))


def test_decoupled_arm_gives_no_cross_acceleration_beyond_gravity(arm, mechanism):
    """With G diagonal, a torque on joint 2 accelerates joint 3 only through gravity."""
    q = np.radians([0, 90, 0])                  # forearm horizontal: joint 3 gravity is m g l3 (m4+m5)
    mechanism.reset(q)
    for _ in range(5):
        _, qd_with = mechanism.step([0.0, 150.0, 0.0])
    mechanism.reset(q)
    for _ in range(5):
        _, qd_without = mechanism.step([0.0, 0.0, 0.0])
    assert abs(qd_with[2] - qd_without[2]) < 1e-3 * abs(qd_with[1])


def test_payload_slows_the_arm_as_the_model_says():
    loaded = load_arm("mit_3dof", payload_kg=10.0)
    q = np.radians([0, 70, -20])
    with Mechanism(loaded) as m:
        m.reset(q)
        for _ in range(5):
            _, qd = m.step([0.0, 150.0, 0.0])
    expected = np.linalg.solve(loaded.inertia_matrix(q), np.array([0, 150.0, 0]) - loaded.gravity_torque(q))
    measured = np.asarray(qd) / (5 * 2e-4)
    assert np.max(np.abs(measured - expected)) <= 0.02 * np.max(np.abs(expected))


def test_loop_closure_holds_over_60_s_aggressive_run(arm, mechanism):
    """Acceptance: < 0.1 mm over 60 s. Aggressive: multi-sine torques at 45 % of each motor's
    peak, which drive the base past the thesis's 12.5 rad/s top speed, and repeatedly into
    every end stop (bumpers included)."""
    rng = np.random.default_rng(0)
    freqs = rng.uniform(0.3, 3.0, size=(3, 3))
    phases = rng.uniform(0, 2 * np.pi, size=(3, 3))
    peak = 0.45 * np.array([660.0, 230.0, 230.0]) / 3
    mechanism.reset(np.radians([0, 90, -10]))
    dt = mechanism.config.physics_dt_s
    worst, top_speed, hit_stop = 0.0, 0.0, np.zeros(3, dtype=bool)
    for k in range(int(60.0 / dt)):
        t = k * dt
        tau = peak * np.sin(2 * np.pi * freqs * t + phases).sum(axis=1)
        q, qd = (np.asarray(v) for v in mechanism.step(tau))
        if k % 20 == 0:
            worst = max(worst, mechanism.loop_closure_error_m())
            top_speed = max(top_speed, abs(qd[0]))
            hit_stop |= (q <= arm.lower) | (q >= arm.upper)
    assert worst < 1e-4, f"loop opened by {worst * 1e3:.3f} mm"
    assert top_speed > 12.5 and hit_stop.sum() >= 2      # the run was as aggressive as stated


def test_end_stops_hold_without_exploding(arm, mechanism):
    """Drive joint 2 into its upper stop at full torque: it stays within ~1° of the limit."""
    mechanism.reset(np.radians([0, 150, 0]))
    for _ in range(5000):
        q, qd = mechanism.step([0.0, 230.0, 0.0])
    q, qd = np.asarray(q), np.asarray(qd)
    assert np.all(np.isfinite(q)) and q[1] - arm.upper[1] < np.radians(1.0)
    assert abs(qd[1]) < 0.05


def test_fixture_lock_holds_and_reports_reaction(arm, mechanism):
    mechanism.reset(np.radians([0, 90, -10]))
    mechanism.set_locked(1, True)
    q0 = mechanism.state()[0]
    for _ in range(500):
        q, _ = mechanism.step([0.0, 150.0, 0.0])
    assert abs(q[1] - q0[1]) < 1e-5
    # the fixture carries the motor torque and gravity: τ_fixture + 150 − τ_g = 0
    assert mechanism.fixture_torques()[1] == pytest.approx(-(150.0 - arm.gravity_torque(q)[1]), rel=1e-3)
    mechanism.set_locked(1, False)
    for _ in range(50):
        _, qd = mechanism.step([0.0, 150.0, 0.0])
    assert qd[1] > 0.1


def test_turning_fixture_drives_the_joint_at_its_speed_whatever_the_motor_torque(arm, mechanism):
    """A dynamometer: the locked joint turns at the fixture's speed against ±150 Nm of motor torque
    (1e-4 rad/s: the fixture's velocity motor, 1.2 kNm, leaves a solver residual far below that),
    and the fixture reacts the motor torque and gravity as when still."""
    mechanism.reset(np.radians([0, 60, -10]))
    speed = math.radians(5.0)
    mechanism.set_locked(1, True, speed)
    q0 = mechanism.state()[0][1]
    for sign in (1.0, -1.0):
        for _ in range(2500):                    # 0.5 s
            q, qd = mechanism.step([0.0, sign * 150.0, 0.0])
        assert qd[1] == pytest.approx(speed, abs=1e-4)
        assert mechanism.fixture_torques()[1] == pytest.approx(-(sign * 150.0 - arm.gravity_torque(q)[1]), rel=2e-3)
    assert q[1] - q0 == pytest.approx(speed * 1.0, abs=2e-4)
    with pytest.raises(ValueError, match="finite"):
        mechanism.set_locked(1, True, float("nan"))


def test_tip_force_moves_the_tip(arm, mechanism):
    q = np.radians([0, 90, -10])
    mechanism.reset(q)
    np.testing.assert_allclose(mechanism.tip_position(), arm.tip_position(q), atol=1e-6)
    for _ in range(5):
        _, qd = mechanism.step(arm.gravity_torque(q), tip_force_n=[0.0, 0.0, -100.0])
    expected = np.linalg.solve(arm.inertia_matrix(q), arm.tip_jacobian(q).T @ np.array([0, 0, -100.0]))
    np.testing.assert_allclose(np.asarray(qd) / (5 * 2e-4), expected, rtol=0.02, atol=0.02 * np.abs(expected).max())


def test_bad_inputs_rejected(arm, mechanism):
    with pytest.raises(ValueError, match="finite"):
        mechanism.reset([0.0, np.nan, 0.0])
    with pytest.raises(ValueError, match="length 3"):
        mechanism.reset([0.0, 1.0])
    with pytest.raises(ValueError, match="physics_dt_s"):
        Mechanism(arm, MechanismConfig(physics_dt_s=0.0))
    with pytest.raises(ValueError, match="solver_iterations"):
        Mechanism(arm, MechanismConfig(solver_iterations=2))
