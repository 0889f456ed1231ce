"""The closed-chain inertia tensor G(q) against independent computations.

Tolerances: 1e-9 relative where both sides are exact to rounding (the finite differences use a
4th-order stencil, truncation ~h^4 = 1e-12); 1e-12 absolute on closed forms evaluated in float64.
"""
import numpy as np
import pytest
from description_samples import random_configurations

from ddarm_description import decoupling_residuals, load_arm


def _d4(f, h):
    """4th-order central difference of f at 0."""
    return (-f(2 * h) + 8 * f(h) - 8 * f(-h) + f(-2 * h)) / (12 * h)


def _kinetic_energy_fd(arm, q, qd, h=1e-3):
    """½ Σ m v² + ½ ωᵀ I_world ω from finite differences of the body poses along q̇."""
    total = 0.0
    for body in arm.bodies:
        v = _d4(lambda s, body=body: arm.body_pose(body, q + s * qd)[1], h)
        rdot = _d4(lambda s, body=body: arm.body_pose(body, q + s * qd)[0], h)
        rot = arm.body_pose(body, q)[0]
        w_hat = rdot @ rot.T
        w = np.array([w_hat[2, 1], w_hat[0, 2], w_hat[1, 0]])
        total += 0.5 * body.mass_kg * v @ v + 0.5 * w @ (rot @ body.inertia_kg_m2 @ rot.T) @ w
    return total


def test_kinetic_energy_from_finite_differences_matches_G(arm, rng):
    for q in random_configurations(arm, 8, seed=3):
        qd = rng.normal(size=arm.n)
        expected = 0.5 * qd @ arm.inertia_matrix(q) @ qd
        assert _kinetic_energy_fd(arm, q, qd) == pytest.approx(expected, rel=1e-9)


def test_G_symmetric_positive_definite(arm):
    for q in random_configurations(arm, 20, seed=4):
        g = arm.inertia_matrix(q)
        np.testing.assert_allclose(g, g.T, atol=1e-14)
        assert np.all(np.linalg.eigvalsh(g) > 0)


def test_mit_planar_block_matches_thesis_6_1():
    for name in ("mit_3dof", "mit_3dof_unbalanced"):
        arm = load_arm(name)
        p = arm.params
        l2, l3, l4, l5, l6 = (p.links[f"link{i}"] for i in range(2, 7))
        rotor = arm.catalogue.motor("bl25").rotor_inertia_kg_m2   # (6.1) leaves the rotors out
        i = lambda link: link.inertia_kg_m2[1]  # noqa: E731 - moment about the horizontal joint axis
        h22 = (i(l2) + l2.mass_kg * l2.com_m ** 2 + i(l4) + l4.mass_kg * l4.com_m ** 2
               + i(l5) + l5.mass_kg * l5.com_m ** 2 + l6.mass_kg * l2.length_m ** 2)
        h33 = (i(l3) + l3.mass_kg * l3.com_m ** 2 + (l4.mass_kg + l5.mass_kg) * l3.length_m ** 2
               + i(l6) + l6.mass_kg * l6.com_m ** 2)
        coeff = (l5.mass_kg * l3.length_m * l5.com_m + l6.mass_kg * l2.length_m * l6.com_m
                 - l4.mass_kg * l3.length_m * l4.com_m)
        for q in random_configurations(arm, 20, seed=5):
            g = arm.inertia_matrix(q)
            assert g[1, 1] - rotor == pytest.approx(h22, abs=1e-12)
            assert g[2, 2] - rotor == pytest.approx(h33, abs=1e-12)
            assert g[1, 2] == pytest.approx(coeff * np.cos(q[2] - q[1]), abs=1e-12)


def test_mit_decoupled_and_invariant():
    arm = load_arm("mit_3dof")
    samples = random_configurations(arm, 100, seed=6)
    gs = np.array([arm.inertia_matrix(q) for q in samples])
    for g in gs:
        off = g - np.diag(np.diag(g))
        assert np.max(np.abs(off)) < 1e-9 * np.min(np.diag(g))
    assert np.ptp(gs[:, 1, 1]) < 1e-12 and np.ptp(gs[:, 2, 2]) < 1e-12
    assert np.ptp(gs[:, 0, 0]) > 0.5   # the base inertia does vary with reach (§6.2.3)
    r = decoupling_residuals(arm.params)
    assert r.max_abs() < 1e-15 and r.ratio_6_5 == pytest.approx(2.0, rel=1e-12)


def test_mit_h11_matches_thesis_spatial_formula():
    """h11 of §6.2.3 (mass terms, g3 = 0 as the thesis assumes) + link rotation about the vertical."""
    arm = load_arm("mit_3dof_unbalanced")   # g6 != 0 exercises the cross term
    p = arm.params
    l2, l3, l4, l5, l6 = (p.links[f"link{i}"] for i in range(2, 7))
    a2, a3 = -l2.lateral_m, l3.lateral_m
    assert l3.com_m == 0.0 and l6.lateral_m == l2.lateral_m and l4.lateral_m == -a3 and l5.lateral_m == a3
    m = {k: p.links[f"link{k}"].mass_kg for k in range(2, 7)}
    g2, g4, g5, g6 = l2.com_m, l4.com_m, l5.com_m, l6.com_m
    L2, L3 = l2.length_m, l3.length_m
    # configuration-independent part: turntable, base rotor, and the motors on the shoulder axis
    # (axisymmetric, so their moment about the vertical does not change as they turn)
    motors = [b for b in arm.bodies if b.name.endswith(("_rotor", "_stator"))]
    fixed = p.base.inertia_kg_m2[2] + p.base.mass_kg * (p.base.com_xyz_m[0] ** 2 + p.base.com_xyz_m[1] ** 2)
    fixed += sum(b.inertia_kg_m2[2, 2] if b.orientation is None and b.name == "joint1_rotor" else b.inertia_kg_m2[0, 0]
                 for b in motors)
    fixed += sum(b.mass_kg * (b.offset_m[0] ** 2 + b.offset_m[1] ** 2) for b in motors)
    for q in random_configurations(arm, 20, seed=7):
        c2, s2, c3, s3 = np.cos(q[1]), np.sin(q[1]), np.cos(q[2]), np.sin(q[2])
        mass = (m[2] * (a2 ** 2 + g2 ** 2 * c2 ** 2) + m[3] * a3 ** 2
                + m[4] * (a3 ** 2 + L3 ** 2 * c3 ** 2 + g4 ** 2 * c2 ** 2)
                + m[5] * (a3 ** 2 + L3 ** 2 * c3 ** 2 + g5 ** 2 * c2 ** 2)
                + m[6] * (a2 ** 2 + L2 ** 2 * c2 ** 2 + g6 ** 2 * c3 ** 2)
                + 2 * c2 * c3 * (-m[4] * L3 * g4 + m[5] * L3 * g5 + m[6] * L2 * g6))
        # a link turned by θ in the vertical plane: axial moment weighted sin²θ, normal cos²θ
        rotation = sum(l.inertia_kg_m2[0] * s ** 2 + l.inertia_kg_m2[2] * c ** 2
                       for l, s, c in ((l2, s2, c2), (l4, s2, c2), (l5, s2, c2), (l3, s3, c3), (l6, s3, c3)))
        assert arm.inertia_matrix(q)[0, 0] == pytest.approx(mass + rotation + fixed, abs=1e-12)


def test_unbalanced_mit_is_coupled():
    arm = load_arm("mit_3dof_unbalanced")
    r = decoupling_residuals(arm.params)
    assert abs(r.c23) > 0.1 and abs(r.c12) > 1e-3 and abs(r.c13) > 1e-3
    q = np.radians([0.0, 90.0, -30.0])
    g = arm.inertia_matrix(q)
    assert abs(g[1, 2]) > 0.05 * np.sqrt(g[1, 1] * g[2, 2])
    assert g[0, 1] == pytest.approx(r.c12 * np.sin(q[1]), abs=1e-12)
    assert g[0, 2] == pytest.approx(r.c13 * np.sin(q[2]), abs=1e-12)


def _kd_links(arm):
    return [arm.params.links[f"link{i}"] for i in range(1, len(arm.params.links) + 1)]


def test_kd_types_match_appendix_D():
    """Kim & Desa's D (SOURCES §1G) with Table 1 data; I are centroidal."""
    t1, t2, t3 = load_arm("kd_type1"), load_arm("kd_type2"), load_arm("kd_type3")
    rng = np.random.default_rng(8)
    for _ in range(20):
        q1, q2 = rng.uniform(-np.pi, np.pi, 2)
        (a, b) = _kd_links(t1)
        I1, I2 = a.inertia_kg_m2[1], b.inertia_kg_m2[1]
        c2 = np.cos(q2)
        d = np.array([[I1 + a.mass_kg * a.com_m ** 2 + I2 + b.mass_kg * (b.com_m ** 2 + 2 * b.com_m * a.length_m * c2
                                                                         + a.length_m ** 2),
                       I2 + b.mass_kg * (b.com_m ** 2 + b.com_m * a.length_m * c2)],
                      [0, I2 + b.mass_kg * b.com_m ** 2]])
        d[1, 0] = d[0, 1]
        np.testing.assert_allclose(t1.inertia_matrix(np.array([q1, q2])), d, atol=1e-12)

        l1, l2, l3, l4 = _kd_links(t2)
        I = [l.inertia_kg_m2[1] for l in (l1, l2, l3, l4)]
        m = [l.mass_kg for l in (l1, l2, l3, l4)]
        a_ = [l.com_m for l in (l1, l2, l3, l4)]
        d11 = I[0] + m[0] * a_[0] ** 2 + m[2] * l1.length_m ** 2 + I[3] + m[3] * a_[3] ** 2
        d22 = I[1] + m[1] * a_[1] ** 2 + m[3] * l2.length_m ** 2 + I[2] + m[2] * a_[2] ** 2
        d12 = (m[3] * a_[3] * l2.length_m + m[2] * a_[2] * l1.length_m) * np.cos(q1 - q2)
        np.testing.assert_allclose(t2.inertia_matrix(np.array([q1, q2])), [[d11, d12], [d12, d22]], atol=1e-12)

        k1, k2 = _kd_links(t3)
        d11 = k1.inertia_kg_m2[1] + k1.mass_kg * k1.com_m ** 2 + k2.mass_kg * k1.length_m ** 2
        d12 = k2.mass_kg * k2.com_m * k1.length_m * np.cos(q1 - q2)
        d22 = k2.inertia_kg_m2[1] + k2.mass_kg * k2.com_m ** 2
        np.testing.assert_allclose(t3.inertia_matrix(np.array([q1, q2])), [[d11, d12], [d12, d22]], atol=1e-12)


def test_coriolis_satisfies_passivity_and_lagrange(arm, rng):
    """Ġ - 2C is skew-symmetric, and c(q, q̇) = d/dt(∂T/∂q̇) - ∂T/∂q at q̈ = 0 (finite differences)."""
    for q in random_configurations(arm, 4, seed=9):
        qd = rng.normal(size=arm.n)
        gamma = arm.christoffel(q)
        c_matrix = np.einsum("ijk,k->ij", gamma, qd)
        g_dot = np.einsum("ijk,k->ij", arm.inertia_derivative(q), qd)
        np.testing.assert_allclose(g_dot - 2 * c_matrix, -(g_dot - 2 * c_matrix).T, atol=1e-10)
        h = 1e-3
        dgq_dt = _d4(lambda s, q=q, qd=qd: arm.inertia_matrix(q + s * qd) @ qd, h)
        dT_dq = np.array([_d4(lambda s, q=q, qd=qd, k=k: 0.5 * qd @ arm.inertia_matrix(q + s * np.eye(arm.n)[k]) @ qd,
                              h) for k in range(arm.n)])
        np.testing.assert_allclose(arm.coriolis(q, qd), dgq_dt - dT_dq, atol=1e-9)


def test_gravity_is_gradient_of_potential(arm):
    def potential(q):
        return sum(b.mass_kg * arm.gravity * arm.body_pose(b, q)[1][2] for b in arm.bodies)
    for q in random_configurations(arm, 5, seed=10):
        grad = np.array([_d4(lambda s, q=q, k=k: potential(q + s * np.eye(arm.n)[k]), 1e-3) for k in range(arm.n)])
        np.testing.assert_allclose(arm.gravity_torque(q), grad, atol=1e-9)


def test_mit_gravity_matches_derived_closed_form():
    """SOURCES §1C: tg2 = g cos a2 (m2g2 - m4g4 + m5g5 + m6l2), tg3 = g cos a3 (m3g3 + (m4+m5)l3 + m6g6)."""
    arm = load_arm("mit_3dof_unbalanced")
    l2, l3, l4, l5, l6 = (arm.params.links[f"link{i}"] for i in range(2, 7))
    for q in random_configurations(arm, 10, seed=11):
        tg2 = arm.gravity * np.cos(q[1]) * (l2.mass_kg * l2.com_m - l4.mass_kg * l4.com_m
                                            + l5.mass_kg * l5.com_m + l6.mass_kg * l2.length_m)
        tg3 = arm.gravity * np.cos(q[2]) * (l3.mass_kg * l3.com_m + (l4.mass_kg + l5.mass_kg) * l3.length_m
                                            + l6.mass_kg * l6.com_m)
        np.testing.assert_allclose(arm.gravity_torque(q), [0.0, tg2, tg3], atol=1e-12)


def test_horizontal_arms_have_no_gravity_torque():
    for name in ("kd_type1", "kd_type2", "kd_type3"):
        arm = load_arm(name)
        for q in random_configurations(arm, 5):
            np.testing.assert_allclose(arm.gravity_torque(q), 0.0, atol=1e-12)


def test_bad_joint_vector_length_rejected():
    arm = load_arm("mit_3dof")
    with pytest.raises(ValueError, match="length 3"):
        arm.inertia_matrix(np.zeros(2))


def _with_normals(name: str, normals: dict[str, float]):
    import dataclasses

    from ddarm_description import ArmModel, load_arm_parameters
    params = load_arm_parameters(name)
    links = {k: dataclasses.replace(v, com_normal_m=normals[k]) if k in normals else v
             for k, v in params.links.items()}
    return ArmModel.from_params(dataclasses.replace(params, links=links))


def test_off_axis_mass_centres_add_the_quadrature_terms():
    """Every planar link's mass centre moved across its axis (com_normal_m, on top of the
    unbalanced set's along-axis errors): G's off-diagonal terms are the module docstring's
    c cos/sin + d cos/sin forms at any configuration, to 1e-12 kg m² (closed forms, no fit)."""
    arm = _with_normals("mit_3dof_unbalanced", {"link2": 0.011, "link3": -0.02, "link4": 0.013,
                                                "link5": -0.007, "link6": 0.014})
    r = decoupling_residuals(arm.params)
    assert min(abs(r.d12), abs(r.d13), abs(r.s23)) > 1e-4
    for q in random_configurations(arm, 20, seed=11):
        g = arm.inertia_matrix(q)
        assert g[0, 1] == pytest.approx(r.c12 * np.sin(q[1]) + r.d12 * np.cos(q[1]), abs=1e-12)
        assert g[0, 2] == pytest.approx(r.c13 * np.sin(q[2]) + r.d13 * np.cos(q[2]), abs=1e-12)
        assert g[1, 2] == pytest.approx(r.c23 * np.cos(q[2] - q[1]) + r.s23 * np.sin(q[2] - q[1]), abs=1e-12)


def test_a_forearm_mass_centre_across_its_axis_couples_most_at_a_right_angle():
    """The balanced arm with only the forearm's mass centre 14 mm across its axis: G23 =
    −m6 l2 n6 sin(α3 − α2), largest at 90° between the links and zero when they are in line; its
    weight adds m6 g n6 cos(α3 + 90°) to joint 3's gravity torque (1e-9 Nm)."""
    arm = _with_normals("mit_3dof", {"link6": 0.014})
    p = arm.params
    fa, up = p.links["link6"], p.links["link2"]
    for rel in (90.0, 95.0, 140.0, 180.0):
        q = np.radians([0.0, 90.0, 90.0 - rel])
        assert arm.inertia_matrix(q)[1, 2] == pytest.approx(
            -fa.mass_kg * up.length_m * 0.014 * np.sin(q[2] - q[1]), abs=1e-12)
    q = np.radians([0.0, 90.0, -30.0])
    balanced = _with_normals("mit_3dof", {}).gravity_torque(q)[2]
    assert arm.gravity_torque(q)[2] == pytest.approx(
        balanced + fa.mass_kg * p.gravity_m_s2 * 0.014 * np.cos(q[2] + np.pi / 2), abs=1e-9)


@pytest.mark.parametrize("value", [float("nan"), float("inf"), "x"])
def test_a_non_finite_off_axis_mass_centre_is_refused(tmp_path, value):
    import yaml

    from ddarm_description.errors import ParameterError
    from ddarm_description.params import load_arm_parameters, resolve_arm_path
    data = yaml.safe_load(resolve_arm_path("mit_3dof").read_text())
    data["links"]["link6"]["com_normal_m"] = value
    path = tmp_path / "bad.yaml"
    path.write_text(yaml.safe_dump(data))
    with pytest.raises(ParameterError, match="com_normal_m"):
        load_arm_parameters(str(path))


def _with_link_fields(name: str, fields: dict[str, dict], **arm_fields):
    import dataclasses

    from ddarm_description import ArmModel, load_arm_parameters
    params = load_arm_parameters(name)
    links = {k: dataclasses.replace(v, **fields.get(k, {})) for k, v in params.links.items()}
    return ArmModel.from_params(dataclasses.replace(params, links=links, **arm_fields))


# each within what its link's second moments admit (|I_yz| ≤ √(S_yy S_zz) and alike): a rigid body
_PRODUCTS = {"link2": (0.02, 0.001, -0.004), "link3": (-0.003, 0.0005, 0.001), "link4": (0.001, 0.0, 0.0001),
             "link5": (-0.001, 0.0, -0.0001), "link6": (0.03, -0.002, 0.008)}


def test_principal_directions_off_the_joint_axes_add_to_the_base_terms():
    """Products of inertia on every planar link: G's base terms are the module docstring's
    c sin + d cos forms with the products subtracted, at 20 configurations to 1e-12 kg m²; the
    planar block G22, G23, G33 does not change (1e-12)."""
    arm = _with_link_fields("mit_3dof_unbalanced", {k: {"inertia_products_kg_m2": v} for k, v in _PRODUCTS.items()})
    for link in arm.params.links.values():
        principal = np.linalg.eigvalsh(link.inertia_tensor())
        assert principal[0] > 0 and principal[2] <= principal[0] + principal[1]
    plain = load_arm("mit_3dof_unbalanced")
    r, r0 = decoupling_residuals(arm.params), decoupling_residuals(plain.params)
    assert r.d13 == pytest.approx(r0.d13 - 0.001 - 0.008, abs=1e-15)
    assert r.c12 == pytest.approx(r0.c12 - 0.02 - 0.001 + 0.001, abs=1e-15)
    for q in random_configurations(arm, 20, seed=12):
        g = arm.inertia_matrix(q)
        assert g[0, 1] == pytest.approx(r.c12 * np.sin(q[1]) + r.d12 * np.cos(q[1]), abs=1e-12)
        assert g[0, 2] == pytest.approx(r.c13 * np.sin(q[2]) + r.d13 * np.cos(q[2]), abs=1e-12)
        np.testing.assert_allclose(g[1:, 1:], plain.inertia_matrix(q)[1:, 1:], atol=1e-12)


def test_a_tilted_shoulder_couples_the_base_by_each_joints_planar_momentum():
    """The shoulder axis turned 3° about the radial axis: G1j = cos ε G1j(0) − sin ε Σ_k Gkj(0)
    over the planar joints (the planar angular momentum about the tilted axis), the planar block
    unchanged, at 20 configurations to 1e-12 kg m²; inverse kinematics returns the configuration
    that put the tip there (1e-9 rad)."""
    eps = np.radians(3.0)
    arm = _with_link_fields("mit_3dof_identified", {}, shoulder_axis_tilt_rad=eps)
    plain = load_arm("mit_3dof_identified")
    for q in random_configurations(arm, 20, seed=13):
        g, g0 = arm.inertia_matrix(q), plain.inertia_matrix(q)
        np.testing.assert_allclose(g[0, 1:], np.cos(eps) * g0[0, 1:] - np.sin(eps) * g0[1:, 1:].sum(axis=0),
                                   atol=1e-12)
        np.testing.assert_allclose(g[1:, 1:], g0[1:, 1:], atol=1e-12)
        solutions = arm.inverse_kinematics(arm.tip_position(q))
        assert min(np.max(np.abs(s - q)) for s in solutions) < 1e-9


@pytest.mark.parametrize("products, match", [
    ([0.0, float("nan"), 0.0], "inertia_products_kg_m2"), ([float("inf"), 0.0, 0.0], "inertia_products_kg_m2"),
    ([0.0, 0.0], "inertia_products_kg_m2"), ("x", "inertia_products_kg_m2"),
    ([0.0, 0.0, 0.9], "not a rigid body"), ([0.2, 0.0, 0.0], "not a rigid body")])
def test_a_bad_product_of_inertia_is_refused(tmp_path, products, match):
    """NaN, inf, a wrong length or a tensor no rigid body has (a principal moment ≤ 0, or one
    larger than the other two together) is refused with the field named."""
    import yaml

    from ddarm_description.errors import ParameterError
    from ddarm_description.params import load_arm_parameters, resolve_arm_path
    data = yaml.safe_load(resolve_arm_path("mit_3dof").read_text())
    data["links"]["link6"]["inertia_products_kg_m2"] = products
    path = tmp_path / "bad.yaml"
    path.write_text(yaml.safe_dump(data))
    with pytest.raises(ParameterError, match=match):
        load_arm_parameters(str(path))


@pytest.mark.parametrize("arm_name, value, match", [
    ("mit_3dof", float("nan"), "finite"), ("mit_3dof", float("inf"), "finite"), ("mit_3dof", "x", "number"),
    ("mit_3dof", 12.0, "<= 10"), ("mit_3dof", -12.0, ">= -10"), ("kd_lab_arm", 1.0, "base yaw")])
def test_a_bad_shoulder_axis_tilt_is_refused(tmp_path, arm_name, value, match):
    import yaml

    from ddarm_description.errors import ParameterError
    from ddarm_description.params import load_arm_parameters, resolve_arm_path
    data = yaml.safe_load(resolve_arm_path(arm_name).read_text())
    data["shoulder_axis_tilt_deg"] = value
    path = tmp_path / "bad.yaml"
    path.write_text(yaml.safe_dump(data))
    with pytest.raises(ParameterError, match=match):
        load_arm_parameters(str(path))
