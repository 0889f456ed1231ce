"""Acceleration sets, isotropic accelerations and sizing against the KD closed forms."""
from __future__ import annotations

import importlib.util
import sys
from pathlib import Path

import numpy as np
import pytest

from ddarm_tools.design import accel_sets as acc
from ddarm_tools.design import sizing as sz
from ddarm_tools.design.errors import DesignInputError, SingularConfigurationError


def _closed_forms():
    path = Path(__file__).with_name("test_design_kd_closed_forms.py")
    spec = importlib.util.spec_from_file_location("design_kd_closed_forms", path)
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module
    spec.loader.exec_module(module)
    return module


KD = _closed_forms()
Q45, Q90 = np.array([0.0, np.radians(45)]), np.array([0.0, np.radians(90)])


def kd_formula_iso(model, q, tau, qd=None):
    """(1.70)/(1.133) written with A and k = B{qd}² of the Appendix, independent of the slab code."""
    a = model.tip_jacobian_planar(q) @ np.linalg.inv(model.inertia_matrix(q))
    k = np.zeros(2) if qd is None else model.b_matrix(q) @ model._sq(qd)
    det = abs(np.linalg.det(a))
    return min((det * tau[0] - abs(a[1, 1] * k[0] - a[0, 1] * k[1])) / np.hypot(a[0, 1], a[1, 1]),
               (det * tau[1] - abs(a[1, 0] * k[0] - a[0, 0] * k[1])) / np.hypot(a[0, 0], a[1, 0]))


# Closed-form comparisons: both sides are double-precision evaluations of the same formula.
EXACT = dict(rtol=1e-10, atol=1e-10)


@pytest.mark.parametrize("name", sorted(KD.TABLE1))
@pytest.mark.parametrize("q", [Q45, Q90, np.array([0.7, -1.2])])
def test_startup_and_inmotion_iso_equal_kd_formulas(name, q):
    model = KD.closed_form(name)
    np.testing.assert_allclose(acc.startup_set(model, q, (30, 20)).isotropic_margin,
                               kd_formula_iso(model, q, (30, 20)), **EXACT)
    np.testing.assert_allclose(acc.inmotion_set(model, q, (5, -3), (30, 20)).isotropic_margin,
                               kd_formula_iso(model, q, (30, 20), (5, -3)), **EXACT)


def test_velocity_term_is_kd_b_times_qd_squared():
    model = KD.closed_form("kd_type1")
    for qd in [(5, -5), (1, 0), (-2, 3)]:
        np.testing.assert_allclose(acc.velocity_term(model, Q45, qd), model.b_matrix(Q45) @ model._sq(qd), **EXACT)


def test_startup_vertices_are_images_of_the_torque_corners():
    model = KD.closed_form("kd_type2")
    s = acc.startup_set(model, Q45, (30, 10))
    a = acc.acceleration_matrix(model, Q45)
    corners = np.array([[30, 10], [30, -10], [-30, -10], [-30, 10]])
    np.testing.assert_allclose(s.vertices, corners @ a.T, **EXACT)
    assert s.maximum == pytest.approx(np.max(np.linalg.norm(corners @ a.T, axis=1)), rel=1e-12)


def test_local_iso_is_the_worst_inmotion_iso_over_a_dense_rate_grid():
    model = KD.closed_form("kd_type1")
    grid = np.linspace(-5, 5, 81)
    worst = min(kd_formula_iso(model, Q45, (30, 30), (a, b)) for a in grid for b in grid)
    local = acc.local_set(model, Q45, (30, 30), (5, 5))
    # exact optimum vs a grid containing the corners: the grid can only be larger or equal
    assert local.isotropic_margin <= worst + 1e-9
    assert local.isotropic_margin == pytest.approx(worst, rel=1e-6)


def test_type1_local_isotropic_acceleration_does_not_exist():
    local = acc.local_set(KD.closed_form("kd_type1"), Q45, (30, 30), (5, 5))
    assert local.isotropic is None and local.isotropic_margin < 0
    assert np.allclose(np.abs(local.worst_rates[local.binding_side - 1]), (5, 5))
    # the torque to hold zero tip acceleration at the worst rates exceeds the 30 Nm limit
    model = KD.closed_form("kd_type1")
    qd = local.worst_rates[local.binding_side - 1]
    hold = -np.linalg.solve(acc.acceleration_matrix(model, Q45), acc.velocity_term(model, Q45, qd))
    assert np.max(np.abs(hold)) > 30.0


@pytest.mark.parametrize("scale", [0.5, 2.0, 7.3])
def test_startup_iso_scales_linearly_with_a_uniform_torque_scale(scale):
    model = KD.closed_form("kd_type3")
    base = acc.startup_set(model, Q45, (30, 25)).isotropic
    assert acc.startup_set(model, Q45, (30 * scale, 25 * scale)).isotropic == pytest.approx(scale * base, rel=1e-12)


def test_inmotion_iso_at_doubled_torque_is_at_least_twice():
    # SOURCES §3A: a_iso,im(2 tau) = 2 a_iso,im(tau) + c/||a|| >= 2 a_iso,im(tau)
    model = KD.closed_form("kd_type2")
    one = acc.inmotion_set(model, Q45, (5, -5), 30).isotropic_margin
    assert acc.inmotion_set(model, Q45, (5, -5), 60).isotropic_margin >= 2 * one


@pytest.mark.parametrize("cond,kw", [("start-up", {}), ("in-motion", {"qd": (1, 0)}), ("local", {"rate_max": 1})])
def test_minimum_torques_give_exactly_the_required_acceleration(cond, kw):
    model = KD.KDClosedForm(1, KD.LAB_232)
    tau = acc.minimum_torques(model, Q90, 3.0, cond, **kw)
    sets = {"start-up": lambda t: acc.startup_set(model, Q90, t),
            "in-motion": lambda t: acc.inmotion_set(model, Q90, kw.get("qd"), t),
            "local": lambda t: acc.local_set(model, Q90, t, kw.get("rate_max"))}[cond]
    np.testing.assert_allclose(sets(tau).side_margins, [3.0, 3.0], rtol=1e-10)


def test_seed_comparison_table2_startup_and_sizing():
    """Seed comparison (SOURCES §3A): printed to 3 significant figures, so within one unit of
    the last digit; these are the rows where the seed is self-consistent."""
    d = np.radians
    for name, values in {"kd_type1": (24.4, 26.9), "kd_type2": (21.5, 27.8)}.items():
        for q2, seed in zip((45, 90), values):
            assert abs(acc.startup_set(KD.closed_form(name), (0, d(q2)), 30).isotropic - seed) <= 0.1
    assert abs(acc.inmotion_set(KD.closed_form("kd_type1"), Q45, (5, -5), 30).isotropic - 20.8) <= 0.1
    tau = acc.minimum_torques(KD.KDClosedForm(1, KD.LAB_232), Q90, 3.0, "start-up")
    assert abs(tau[0] - 3.17) <= 0.01 and abs(tau[1] - 0.15) <= 0.01


def test_fig7_loop_converges_and_logs_each_iteration():
    from ddarm_description import ArmModel, load_arm

    lab = load_arm("kd_lab_arm")
    motor = sz.ActuatorMassModel(1.133, valid_range_nm=(0.2, 5.0))
    result = sz.size_actuators(ArmModel.from_params, lab.params, Q90, 3.0, "start-up", motor)
    assert result.converged and len(result.iterations) == 3
    # iteration 1 sizes the massless arm: equals Case 1 on the initial closed form
    np.testing.assert_allclose(result.iterations[0].tau_o_nm,
                               acc.minimum_torques(KD.KDClosedForm(1, KD.LAB_INITIAL), Q90, 3.0, "start-up"), **EXACT)
    # the loaded link 1 is the parallel-axis sum of the link and the motor at the elbow
    link1 = result.iterations[1].arm_links["link1"]
    assert link1.mass_kg == pytest.approx(1.126 + 1.133)
    assert link1.com_m == pytest.approx((1.126 * 0.088 + 1.133 * 0.303) / 2.259)
    loaded = [(0.303, link1.com_m, link1.mass_kg, link1.inertia_kg_m2[1]), KD.LAB_INITIAL[1]]
    np.testing.assert_allclose(result.tau_o_nm,
                               acc.minimum_torques(KD.KDClosedForm(1, loaded), Q90, 3.0, "start-up"), **EXACT)
    assert result.out_of_range == [2]   # 0.15 Nm is below the 0.2-5 Nm gearing range


def test_singular_configuration_and_bad_limits_raise_clear_errors():
    model = KD.closed_form("kd_type1")
    with pytest.raises(SingularConfigurationError, match="Jacobian"):
        acc.startup_set(model, (0.0, 0.0), 30)
    with pytest.raises(DesignInputError, match="torque limits"):
        acc.startup_set(model, Q45, (30, 0))
    with pytest.raises(DesignInputError, match="joint-rate limits"):
        acc.local_set(model, Q45, 30, (-1, 5))
    with pytest.raises(DesignInputError, match="required acceleration"):
        acc.minimum_torques(model, Q45, float("nan"), "start-up")
    with pytest.raises(DesignInputError, match="condition"):
        acc.minimum_torques(model, Q45, 3.0, "sideways")


def test_box_extrema_matches_brute_force():
    rng = np.random.default_rng(3)
    for _ in range(20):
        m = rng.normal(size=(2, 2))
        m = m + m.T
        half = rng.uniform(0.5, 5, 2)
        g = np.linspace(-1, 1, 401)
        pts = np.stack(np.meshgrid(g, g), -1).reshape(-1, 2) * half
        vals = np.einsum("pi,ij,pj->p", pts, m, pts)
        lo, _, hi, _ = acc.box_extrema(m, half)
        # grid step 1/200 of the box: the brute force is within O(step) of the exact extremes
        assert lo <= min(vals) + 1e-12 and hi >= max(vals) - 1e-12
        assert hi - max(vals) < 1e-3 * np.abs(m).max() * half.max() ** 2
