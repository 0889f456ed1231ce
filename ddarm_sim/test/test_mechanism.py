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


# Per-step checks. Each physics step's acceleration, Δq̇/dt, against the model's at the state the
# step started from, q̈ = G(q)⁻¹(τ − τ_g(q) − c(q, q̇)): PyBullet's semi-implicit Euler integrates
# exactly that acceleration into q̇ (then q̇ into q), so they agree to the solver's convergence.
# Tolerance 0.05 rad/s²: 1 % of joint 3's gravity-level acceleration (4-5 rad/s² here) or, through
# its 0.76 kg m², 0.04 Nm, what a per-step torque check at gravity-level loads has to resolve. The
# solver settings give 0.02 rad/s² at worst over the workspace (at the elbow range's very ends,
# ~1e-4 away from them); PyBullet's defaults were up to 11 rad/s² off in these tests.
STEP_TOL_RAD_S2 = 0.05
# the elbow range's ends (relative angle -147° and -33° of [-150°, -30°]): the pin's rows converge
# slowest there
ENDS_DEG = [(0, 120, -27), (0, 40, 7)]


def _step_errors(arm, mechanism, q0, torque, steps, qd0=None):
    """Per-step (measured − model) acceleration (rad/s², steps × joints) from reset(q0, qd0) with
    torques ``torque(k)`` (Nm); asserts that no end stop took part (the model has none)."""
    mechanism.reset(q0, qd0)
    dt = mechanism.config.physics_dt_s
    q, qd = mechanism.state()
    errors = []
    for k in range(steps):
        tau = np.asarray(torque(k), float)
        assert not any(mechanism.stop_torques(q, qd)) and mechanism.elbow_stop_torque(q, qd) == 0.0
        q1, qd1 = (np.asarray(v) for v in mechanism.step(tau))
        errors.append((qd1 - qd) / dt - arm.forward_dynamics(q, qd, tau))
        q, qd = q1, qd1
    return np.array(errors)


@pytest.mark.parametrize("q_deg", CONFIGS_DEG + ENDS_DEG)
@pytest.mark.parametrize("qd0", [(0.0, 0.0, 0.0), (1.5, -2.0, -1.5)])
def test_every_step_matches_model_at_gravity_level_loads(arm, mechanism, q_deg, qd0):
    """200 steps (40 ms) at gravity-level torques (half the gravity torque plus ±3 Nm, 10 ms
    period), from rest and moving (velocity terms then count): every step's acceleration, not the
    mean, within STEP_TOL_RAD_S2 of the model. PyBullet's default residual threshold let joint 3
    alternate between about −9.9 and +1.2 rad/s² where the model says −4.4."""
    q0 = np.radians(q_deg)
    base = 0.5 * arm.gravity_torque(q0)
    swing = np.array([3.0, -3.0, 2.0])
    errors = _step_errors(arm, mechanism, q0, lambda k: base + swing * np.sin(2 * np.pi * k / 50), 200,
                          np.asarray(qd0))
    worst = np.abs(errors).max(axis=0)
    assert worst.max() <= STEP_TOL_RAD_S2, f"worst per-step error per joint {worst.round(4)} rad/s²"


@pytest.mark.parametrize("q_deg", CONFIGS_DEG + ENDS_DEG)
def test_first_step_after_a_reset_matches_model_at_zero_torque(arm, mechanism, q_deg):
    """The first step after a reset, at zero torque (gravity only), after a hard-driven history:
    within STEP_TOL_RAD_S2 of the model (the old settings were 4-11 rad/s² off on joint 3, 90-225 %
    of the model's value: the early-stopping solver and the float32 loop pivots, each enough to
    fail), and the same to the bit as a fresh client's first step: no warm start or other solver
    state carries across a reset."""
    q0 = np.radians(q_deg)
    mechanism.reset(np.radians([10, 80, -30]))
    for _ in range(30):
        mechanism.step([150.0, -80.0, 60.0])
    error = _step_errors(arm, mechanism, q0, lambda k: np.zeros(3), 1)[0]
    assert np.abs(error).max() <= STEP_TOL_RAD_S2, f"first-step error {error.round(4)} rad/s²"
    with Mechanism(arm) as fresh:
        fresh.reset(q0)
        _, qd_fresh = fresh.step(np.zeros(3))
    mechanism.reset(q0)
    _, qd = mechanism.step(np.zeros(3))
    assert qd == qd_fresh


@pytest.mark.parametrize("q_deg", CONFIGS_DEG + ENDS_DEG[:1])
def test_joint3_cross_acceleration_each_step_with_only_joint2_driven(arm, mechanism, q_deg):
    """Only joint 2 driven (100 Nm), 200 steps: joint 3's acceleration at every step within
    STEP_TOL_RAD_S2 of the model's, which has no inertial coupling (G is diagonal in joints 2, 3)
    and only gravity and, once moving, velocity terms. The old settings gave joint 3 a spurious
    ±3.3 rad/s² that averaged out. (The other end of the elbow range is left out: joint 2's push
    drives the elbow into its stop within the 40 ms.)"""
    errors = _step_errors(arm, mechanism, np.radians(q_deg), lambda k: [0.0, 100.0, 0.0], 200)
    assert np.abs(errors[:, 2]).max() <= STEP_TOL_RAD_S2, f"joint 3: {np.abs(errors[:, 2]).max():.4f} rad/s²"
    assert np.abs(errors).max() <= STEP_TOL_RAD_S2


@pytest.mark.parametrize("q_deg, torque, swing_first", [((30, 60, -40), (0.0, 0.0, 0.0), False),
                                                        ((0, 90, -10), (3.0, -2.0, 2.0), False),
                                                        ((0, 90, -10), (0.0, 0.0, 0.0), True)])
def test_locked_fixture_reads_the_model_gravity_torque_every_step(arm, mechanism, q_deg, torque, swing_first):
    """Every joint locked (still), gravity-level motor torques: from the first control tick (5
    steps) to 2000 steps the fixture reads τ_g(q) − τ_motor within 0.02 Nm at every step: 0.5 % of
    joint 3's gravity torque (3.6 Nm here). Also when locked while swinging. The old settings read
    0.25-3.8 Nm off, two of the cases still 0.7-1 Nm off between 1000 and 2000 steps."""
    q0 = np.radians(q_deg)
    mechanism.reset(q0)
    if swing_first:
        for _ in range(200):
            mechanism.step([50.0, 40.0, -20.0])
    for j in range(3):
        mechanism.set_locked(j, True)
    tau = np.array(torque)
    worst = 0.0
    for k in range(1, 2001):
        q, _ = mechanism.step(tau)
        if k >= 5:
            worst = max(worst, float(np.abs(mechanism.fixture_torques() - (arm.gravity_torque(q) - tau)).max()))
    assert worst <= 0.02, f"fixture off the model by {worst:.4f} Nm"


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
    with pytest.raises(ValueError, match="constraint_inner_iterations"):
        Mechanism(arm, MechanismConfig(constraint_inner_iterations=0))
    for bad in (-1e-9, float("nan")):
        with pytest.raises(ValueError, match="solver_residual_threshold"):
            Mechanism(arm, MechanismConfig(solver_residual_threshold=bad))


def _arm_with_friction(coulomb_nm, viscous_nm_s):
    import dataclasses

    from ddarm_description import ArmModel, load_arm_parameters
    params = load_arm_parameters("mit_3dof")
    joints = tuple(dataclasses.replace(j, coulomb_friction_nm=c, viscous_friction_nm_s_per_rad=v)
                   for j, c, v in zip(params.joints, coulomb_nm, viscous_nm_s))
    return ArmModel.from_params(dataclasses.replace(params, joints=joints))


def test_coulomb_friction_holds_below_and_opposes_above_its_torque():
    """Base joint (vertical axis, no gravity torque on it) with 10 Nm of dry friction: 8 Nm does
    not move it (stiction); 60 Nm accelerates it at (60 - 10)/h11 within 2 %, as the frictionless
    acceptance above; the other joints held by their own friction against nothing."""
    arm = _arm_with_friction([10.0, 0.0, 0.0], [0.0, 0.0, 0.0])
    q = np.radians([0, 90, -10])
    with Mechanism(arm) as m:
        m.reset(q)
        for _ in range(50):
            _, qd = m.step([8.0, 0.0, 0.0])
        assert abs(qd[0]) < 1e-6, f"8 Nm against 10 Nm of stiction moved the base at {qd[0]} rad/s"
        m.reset(q)
        for _ in range(5):
            _, qd = m.step([60.0, 0.0, 0.0])
    h = arm.inertia_matrix(q)
    expected = np.linalg.solve(h, np.array([60.0 - 10.0, 0.0, 0.0]) - arm.gravity_torque(q))
    measured = np.asarray(qd) / (5 * 2e-4)
    assert measured[0] == pytest.approx(expected[0], rel=0.02)


def test_viscous_friction_decays_a_spinning_joint_at_b_over_h():
    """Base spinning at 2 rad/s with no torque and 5 Nm s/rad: q̇ decays as exp(-b t / h11);
    joints 2 and 3 locked by the fixture, so that h11 stays that of the start (free, they fall
    and the base's rate changes by 0.6 % in 0.2 s with no friction at all); 0.2 s, within 0.2 %."""
    q = np.radians([0, 90, -10])

    def spin(arm):
        with Mechanism(arm) as m:
            m.reset(q, [2.0, 0.0, 0.0])
            m.set_locked(1, True)
            m.set_locked(2, True)
            for _ in range(1000):
                _, qd = m.step([0.0, 0.0, 0.0])
        return qd[0]

    arm = _arm_with_friction([0.0, 0.0, 0.0], [5.0, 0.0, 0.0])
    h11 = arm.inertia_matrix(q)[0, 0]
    assert spin(arm) == pytest.approx(2.0 * math.exp(-5.0 * 0.2 / h11), rel=2e-3)
    assert spin(load_arm("mit_3dof")) == pytest.approx(2.0, rel=1e-4), "the ideal set: no decay"


@pytest.mark.parametrize("name", ["mit_3dof_unbalanced", "mit_3dof_identified"])
def test_the_model_gravity_holds_the_arm_still_balanced_or_not(name):
    """The servos' gravity feed-forward (``ArmModel.gravity_torque``) and the PyBullet linkage agree
    on every arm set, an unbalanced forearm (g6 = 0.08 m, m4 != m5) included: applied as joint
    torques at rest it leaves the arm still. 1e-7 rad over 200 physics steps (40 ms): a gravity
    torque error of 1 mNm on joint 3's 0.76 kg m² would move it 1e-6 rad in that time."""
    model = load_arm(name)
    q = np.radians([0.0, 90.0, -5.0])
    tau = model.gravity_torque(q)
    with Mechanism(model) as m:
        m.reset(q)
        for _ in range(200):
            m.step(tau)
        moved, speed = m.state()
    np.testing.assert_allclose(moved, q, atol=1e-7)
    np.testing.assert_allclose(speed, 0.0, atol=1e-5)


def test_linkage_with_mass_centres_off_their_axes_matches_the_model():
    """The URDF places a mass centre across its link's axis where the model does: with the forearm's
    14 mm and the crank's 20 mm off axis, the gravity feed-forward holds the arm still (1e-7 rad
    over 200 steps, as above) and each step's acceleration under joint-3 torque matches the model
    at the per-step tolerance."""
    import dataclasses

    from ddarm_description import ArmModel, load_arm_parameters
    params = load_arm_parameters("mit_3dof")
    links = dict(params.links)
    links["link6"] = dataclasses.replace(links["link6"], com_normal_m=0.014)
    links["link3"] = dataclasses.replace(links["link3"], com_normal_m=0.02)
    model = ArmModel.from_params(dataclasses.replace(params, links=links))
    q = np.radians([0.0, 90.0, -5.0])
    _holds_still_and_follows_the_model(model, q, model.gravity_torque(q) + np.array([0.0, 0.0, 20.0]))


def _holds_still_and_follows_the_model(model, q, drive, velocities=(None,)):
    """The gravity feed-forward holds the linkage at q (1e-7 rad over 200 steps); then, from q at
    each of ``velocities``, 20 steps of ``drive`` (Nm) follow the model at the per-step tolerance."""
    with Mechanism(model) as m:
        m.reset(q)
        for _ in range(200):
            m.step(model.gravity_torque(q))
        moved, _ = m.state()
        np.testing.assert_allclose(moved, q, atol=1e-7)
        for qd0 in velocities:
            errors = _step_errors(model, m, q, lambda k: drive, 20, qd0)
            assert np.max(np.abs(errors)) < STEP_TOL_RAD_S2


@pytest.mark.parametrize("tilt_deg, products", [
    (0.0, {"link6": (0.03, -0.002, 0.008), "link3": (-0.003, 0.0005, 0.001)}), (3.0, {})])
def test_linkage_with_products_of_inertia_or_a_tilted_shoulder_matches_the_model(tilt_deg, products):
    """The URDF carries a link's products of inertia and a tilted shoulder as the model has them:
    the gravity feed-forward holds the arm still (1e-7 rad over 200 steps) and, under a 60 Nm joint-3
    torque, each step's accelerations, the base's cross-acceleration among them, match the model
    at the per-step tolerance (from rest and moving)."""
    import dataclasses

    from ddarm_description import ArmModel, load_arm_parameters
    params = load_arm_parameters("mit_3dof_identified")
    links = {k: dataclasses.replace(v, inertia_products_kg_m2=products[k]) if k in products else v
             for k, v in params.links.items()}
    model = ArmModel.from_params(dataclasses.replace(params, links=links,
                                                     shoulder_axis_tilt_rad=np.radians(tilt_deg)))
    q = np.radians([0.0, 90.0, -5.0])
    drive = model.gravity_torque(q) + np.array([0.0, 0.0, 60.0])
    _holds_still_and_follows_the_model(model, q, drive, (None, np.array([1.0, -1.5, 2.0])))
    # what the imperfection adds to the base's cross-acceleration is large against the tolerance
    plain = ArmModel.from_params(params)
    added = model.forward_dynamics(q, np.zeros(3), drive)[0] - plain.forward_dynamics(q, np.zeros(3), drive)[0]
    assert abs(added) > 2 * STEP_TOL_RAD_S2
