"""FK / Jacobian / IK. Finite differences use a 4th-order stencil (truncation ~1e-12 m)."""
import numpy as np
import pytest
from description_samples import random_configurations

from ddarm_description import UnreachableError, load_arm


def _d4(f, h=1e-3):
    return (-f(2 * h) + 8 * f(h) - 8 * f(-h) + f(-2 * h)) / (12 * h)


def test_jacobian_equals_finite_differences_of_fk(arm):
    for q in random_configurations(arm, 10, seed=1):
        numeric = np.column_stack([_d4(lambda s, q=q, k=k: arm.tip_position(q + s * np.eye(arm.n)[k]))
                                   for k in range(arm.n)])
        np.testing.assert_allclose(arm.tip_jacobian(q), numeric, atol=1e-10)


def test_bias_acceleration_is_second_derivative_along_motion(arm, rng):
    for q in random_configurations(arm, 5, seed=2):
        qd = rng.normal(size=arm.n)
        h = 1e-3
        second = (-arm.tip_position(q + 2 * h * qd) + 16 * arm.tip_position(q + h * qd) - 30 * arm.tip_position(q)
                  + 16 * arm.tip_position(q - h * qd) - arm.tip_position(q - 2 * h * qd)) / (12 * h * h)
        np.testing.assert_allclose(arm.tip_bias_acceleration(q, qd), second, atol=1e-7)


def test_ik_of_fk_recovers_every_branch(arm):
    target_dim = 3 if arm.params.base_yaw else 2
    for q in random_configurations(arm, 25, seed=3):
        target = arm.tip_position(q) if target_dim == 3 else arm.tip_position_planar(q)
        solutions = arm.inverse_kinematics(target)
        assert any(np.allclose(s, q, atol=1e-9) for s in solutions), (q, solutions)
        for s in solutions:
            assert arm.within_limits(s)
            reached = arm.tip_position(s) if target_dim == 3 else arm.tip_position_planar(s)
            np.testing.assert_allclose(reached, target, atol=1e-9)


def test_mit_ik_returns_the_over_the_back_branch_where_it_exists():
    """Near the base axis the tip is also reached with the base turned round and the arm leaning back."""
    arm = load_arm("mit_3dof")
    counts = [len(arm.inverse_kinematics(arm.tip_position(q))) for q in random_configurations(arm, 300, seed=4)]
    assert max(counts) == 2 and min(counts) == 1
    q = next(q for q in random_configurations(arm, 300, seed=4)
             if len(arm.inverse_kinematics(arm.tip_position(q))) == 2)
    a, b = arm.inverse_kinematics(arm.tip_position(q))

    def radial(s):   # tip coordinate along the arm's own radial direction
        tip = arm.tip_position(s)
        return np.cos(s[0]) * tip[0] + np.sin(s[0]) * tip[1]
    assert radial(a) * radial(b) < 0


def test_unreachable_targets_raise():
    arm = load_arm("mit_3dof")
    with pytest.raises(UnreachableError, match="out of reach"):
        arm.inverse_kinematics([3.0, 0.0, 0.5])
    with pytest.raises(UnreachableError, match="lateral offset"):
        arm.inverse_kinematics([0.0, 0.0, 0.5])
    with pytest.raises(UnreachableError, match="finite"):
        arm.inverse_kinematics([np.nan, 0.0, 0.5])
    with pytest.raises(ValueError, match="3-vector"):
        arm.inverse_kinematics([0.5, 0.5])
    planar = load_arm("kd_type1")
    with pytest.raises(UnreachableError):
        planar.inverse_kinematics([0.7, 0.0])           # beyond l1 + l2 = 0.606 m


def test_target_reachable_only_outside_limits_raises():
    arm = load_arm("prototype1_fivebar")
    # a fully stretched arm needs an interior elbow angle of 180°, beyond the 170° limit
    with pytest.raises(UnreachableError):
        arm.inverse_kinematics([0.0, 1.0499])


def test_within_limits_rejects_bad_vectors():
    arm = load_arm("mit_3dof")
    assert not arm.within_limits(np.array([0.0, np.nan, 0.0]))
    assert not arm.within_limits(np.zeros(2))
    assert not arm.within_limits(np.radians([0.0, 90.0, 80.0]))      # joint3 above 60°
    assert not arm.within_limits(np.radians([0.0, 40.0, 30.0]))      # forearm folded onto lower arm
    assert arm.within_limits(np.radians([0.0, 90.0, 0.0]))


def test_planar_coordinates_only_for_two_dof_arms():
    with pytest.raises(ValueError, match="2-dof"):
        load_arm("mit_3dof").tip_position_planar(np.zeros(3))
    np.testing.assert_allclose(load_arm("kd_type1").tip_position_planar([0.0, 0.0]), [0.606, 0.0], atol=1e-15)
