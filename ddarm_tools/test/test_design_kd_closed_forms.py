"""Kim & Desa Appendix closed forms (SOURCES §1G), used as the independent reference model of
the design tests, and the cross-check that ddarm_description's kd_type* models equal them."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pytest

# Table 1 of KD (SOURCES §2C) and the §5.4 lab arm; (l, a, m, I) per link, I centroidal.
TABLE1 = {
    "kd_type1": [(0.303, 0.196, 2.259, 0.129), (0.303, 0.088, 1.126, 0.103)],
    "kd_type2": [(0.303, 0.088, 1.126, 0.103)] * 4,
    "kd_type3": [(0.303, 0.088, 1.126, 0.103)] * 2,
}
LAB_INITIAL = [(0.303, 0.088, 1.126, 0.103), (0.254, 0.094, 1.120, 0.003)]   # KD §5.4
LAB_232 = [(0.303, 0.196, 2.259, 0.129), (0.254, 0.094, 1.129, 0.003)]       # KD (2.32)


@dataclass
class KDClosedForm:
    """D, V, J, E and {qd}² of KD's Appendix for manipulator type 1, 2 or 3."""
    kind: int
    links: list
    extra_d11: float = 0.0

    def _sq(self, qd):
        qd = np.asarray(qd, float)
        if self.kind == 1:
            return np.array([qd[0] ** 2, (qd[0] + qd[1]) ** 2 - qd[0] ** 2])
        return qd ** 2

    def inertia_matrix(self, q):
        (l1, a1, m1, i1), (l2, a2, m2, i2) = self.links[:2]
        if self.kind == 1:
            c2 = np.cos(q[1])
            d11 = i1 + m1 * a1**2 + i2 + m2 * (a2**2 + 2 * a2 * l1 * c2 + l1**2)
            d12 = i2 + m2 * (a2**2 + a2 * l1 * c2)
            d22 = i2 + m2 * a2**2
        elif self.kind == 2:
            (_, a3, m3, i3), (_, a4, m4, i4) = self.links[2:4]
            d11 = i1 + m1 * a1**2 + m3 * l1**2 + i4 + m4 * a4**2
            d22 = i2 + m2 * a2**2 + m4 * l2**2 + i3 + m3 * a3**2
            d12 = (m4 * a4 * l2 + m3 * a3 * l1) * np.cos(q[0] - q[1])
        else:
            d11 = i1 + m1 * a1**2 + m2 * l1**2
            d12 = m2 * a2 * l1 * np.cos(q[0] - q[1])
            d22 = i2 + m2 * a2**2
        return np.array([[d11 + self.extra_d11, d12], [d12, d22]])

    def v_matrix(self, q):
        (l1, a1, m1, i1), (l2, a2, m2, i2) = self.links[:2]
        if self.kind == 1:
            v = m2 * a2 * l1 * np.sin(q[1])
            return np.array([[0.0, -v], [v, 0.0]])
        if self.kind == 2:
            (_, a3, m3, _), (_, a4, m4, _) = self.links[2:4]
            v = (m4 * a4 * l2 + m3 * a3 * l1) * np.sin(q[0] - q[1])
        else:
            v = m2 * a2 * l1 * np.sin(q[0] - q[1])
        return np.array([[0.0, v], [-v, 0.0]])

    def tip_jacobian_planar(self, q):
        l1, l2 = self.links[0][0], self.links[1][0]
        if self.kind == 1:
            s1, c1, s12, c12 = np.sin(q[0]), np.cos(q[0]), np.sin(q[0] + q[1]), np.cos(q[0] + q[1])
            return np.array([[-l1 * s1 - l2 * s12, -l2 * s12], [l1 * c1 + l2 * c12, l2 * c12]])
        return np.array([[-l1 * np.sin(q[0]), -l2 * np.sin(q[1])], [l1 * np.cos(q[0]), l2 * np.cos(q[1])]])

    def e_matrix(self, q):
        jac = self.tip_jacobian_planar(q)
        return np.array([[jac[1, 0], jac[1, 1]], [-jac[0, 0], -jac[0, 1]]])

    def coriolis(self, q, qd):
        return self.v_matrix(q) @ self._sq(qd)

    def tip_bias_acceleration_planar(self, q, qd):
        return -self.e_matrix(q) @ self._sq(qd)

    def b_matrix(self, q):
        a_matrix = self.tip_jacobian_planar(q) @ np.linalg.inv(self.inertia_matrix(q))
        return -a_matrix @ self.v_matrix(q) - self.e_matrix(q)


def closed_form(name: str, extra_d11: float = 0.0) -> KDClosedForm:
    return KDClosedForm(int(name[-1]), TABLE1[name], extra_d11)


def _random_states(count=20, seed=7):
    rng = np.random.default_rng(seed)
    return rng.uniform(-np.pi, np.pi, (count, 2)), rng.uniform(-5.0, 5.0, (count, 2))


def test_e_matrix_matches_the_appendix_type1():
    # E of KD's Appendix, written out, against the rotation-of-J shortcut used above
    model, q = closed_form("kd_type1"), np.array([0.3, 1.1])
    l1, l2 = 0.303, 0.303
    e = np.array([[l1 * np.cos(q[0]) + l2 * np.cos(q.sum()), l2 * np.cos(q.sum())],
                  [l1 * np.sin(q[0]) + l2 * np.sin(q.sum()), l2 * np.sin(q.sum())]])
    np.testing.assert_allclose(model.e_matrix(q), e, rtol=1e-15)


@pytest.mark.parametrize("name", sorted(TABLE1))
def test_ddarm_description_kd_models_equal_the_appendix(name):
    """Cross-check of the lead's model: D, c, J and Jdot qd at random states.

    Tolerance 1e-9 relative: both sides are closed forms in double precision; anything larger is a
    modelling difference, not rounding.
    """
    from ddarm_description import load_arm

    arm, ref = load_arm(name), closed_form(name)
    for q, qd in zip(*_random_states()):
        np.testing.assert_allclose(arm.inertia_matrix(q), ref.inertia_matrix(q), rtol=1e-9, atol=1e-12)
        np.testing.assert_allclose(arm.tip_jacobian_planar(q), ref.tip_jacobian_planar(q), rtol=1e-9, atol=1e-12)
        np.testing.assert_allclose(arm.coriolis(q, qd), ref.coriolis(q, qd), rtol=1e-9, atol=1e-9)
        np.testing.assert_allclose(arm.tip_bias_acceleration_planar(q, qd),
                                   ref.tip_bias_acceleration_planar(q, qd), rtol=1e-9, atol=1e-9)
