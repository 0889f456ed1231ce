"""Acceleration sets of horizontal planar 2-dof arms (Kim & Desa 1989, Part II; SOURCES §1G).

The tip acceleration is ``xdd = A tau + k(q, qd)`` with ``A = J D^-1`` (m/s² per Nm) and the
velocity term ``k = Jdot qd - J D^-1 c(q, qd)`` (m/s²), which equals KD's ``B{qd}²``.
Every set here is a parallelogram whose sides are parallel to the columns a1, a2 of A, so it is
stored in slab form ``{x : lower_i <= n_i · x <= upper_i}``: n_1 is the unit normal of the side
pair swept by tau_1 = ±tau_1o (perpendicular to a2), n_2 that of tau_2 = ±tau_2o (perpendicular
to a1), each signed so that +tau_i moves towards ``upper_i``.

- start-up set  S_tau = A T                       (centred on the origin)
- in-motion set S_u   = A T + k(q, qd)            (centred on k)
- local set           = intersection of S_u over qd in the rate box F, i.e. the accelerations
  available whatever the joint rates in F. Its isotropic acceleration is KD (1.152),
  ``min_i(|det A| tau_io/||a_j|| - rho_max_i)``; its slabs are the start-up slabs narrowed by the
  extremes of n_i · k over F, computed exactly because n_i · k is a quadratic form in qd.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

import numpy as np

from ._linalg import checked_inverse, fmt_q, positive_vector
from .errors import DesignInputError

VERTEX_NAMES = ("A'", "B'", "C'", "D'")
"""Images of the torque-box corners (+,+), (+,-), (-,-), (-,+) (KD §6.2 naming)."""
_VERTEX_SIGNS = np.array([[1, 1], [1, -1], [-1, -1], [-1, 1]])


class PlanarDynamics(Protocol):
    """What the acceleration-set analysis needs of an arm (ddarm_description.ArmModel has it)."""

    def inertia_matrix(self, q: np.ndarray) -> np.ndarray: ...            # D, kg m²
    def coriolis(self, q: np.ndarray, qd: np.ndarray) -> np.ndarray: ...   # c, Nm
    def tip_jacobian_planar(self, q: np.ndarray) -> np.ndarray: ...        # J, m/rad
    def tip_bias_acceleration_planar(self, q: np.ndarray, qd: np.ndarray) -> np.ndarray: ...  # Jdot qd


def _state(q, qd=None) -> tuple[np.ndarray, np.ndarray]:
    q = np.asarray(q, dtype=float)
    if q.shape != (2,) or not np.all(np.isfinite(q)):
        raise DesignInputError(f"configuration must be 2 finite joint angles (rad), got {q.tolist()}")
    qd = np.zeros(2) if qd is None else np.asarray(qd, dtype=float)
    if qd.shape != (2,) or not np.all(np.isfinite(qd)):
        raise DesignInputError(f"joint rates must be 2 finite values (rad/s), got {qd.tolist()}")
    return q, qd


def acceleration_matrix(model: PlanarDynamics, q) -> np.ndarray:
    """A = J D^-1 (m/s² per Nm) at q; SingularConfigurationError where J or D is singular."""
    q, _ = _state(q)
    jac = np.asarray(model.tip_jacobian_planar(q), dtype=float)
    if jac.shape != (2, 2):
        raise DesignInputError(f"acceleration sets need a planar 2-dof arm; J has shape {jac.shape}")
    checked_inverse(jac, "the tip Jacobian J", fmt_q(q))
    return jac @ checked_inverse(model.inertia_matrix(q), "the inertia matrix D", fmt_q(q))


def velocity_term(model: PlanarDynamics, q, qd) -> np.ndarray:
    """k = Jdot qd - J D^-1 c(q, qd) (m/s²): the tip acceleration at zero torque."""
    q, qd = _state(q, qd)
    d_inv = checked_inverse(model.inertia_matrix(q), "the inertia matrix D", fmt_q(q))
    return (np.asarray(model.tip_bias_acceleration_planar(q, qd), dtype=float)
            - np.asarray(model.tip_jacobian_planar(q), dtype=float) @ d_inv @ model.coriolis(q, qd))


def velocity_quadratic_forms(model: PlanarDynamics, q) -> np.ndarray:
    """M with ``k_r(qd) = qd^T M[r] qd`` (shape (2, 2, 2)), by polarization.

    k is a homogeneous quadratic form in qd for any rigid-body arm (both Jdot qd and the
    Christoffel torques are), so three evaluations determine it exactly.
    """
    k1 = velocity_term(model, q, (1.0, 0.0))
    k2 = velocity_term(model, q, (0.0, 1.0))
    k12 = 0.5 * (velocity_term(model, q, (1.0, 1.0)) - k1 - k2)
    return np.stack([np.array([[k1[r], k12[r]], [k12[r], k2[r]]]) for r in range(2)])


def box_extrema(form: np.ndarray, half_widths: np.ndarray) -> tuple[float, np.ndarray, float, np.ndarray]:
    """Exact (min, argmin, max, argmax) of x^T form x over the box |x_i| <= half_widths_i.

    A quadratic form's only interior critical point is the origin (value 0), so the extremes lie
    at the origin, a corner, or a stationary point of the form restricted to an edge.
    """
    candidates = [np.zeros(2)] + [s * half_widths for s in _VERTEX_SIGNS]
    for fixed in range(2):
        free = 1 - fixed
        if form[free, free] != 0.0:
            for sign in (-1.0, 1.0):
                x = np.zeros(2)
                x[fixed] = sign * half_widths[fixed]
                x[free] = -form[fixed, free] * x[fixed] / form[free, free]
                if abs(x[free]) <= half_widths[free]:
                    candidates.append(x)
    values = [float(x @ form @ x) for x in candidates]
    lo, hi = int(np.argmin(values)), int(np.argmax(values))
    return values[lo], candidates[lo], values[hi], candidates[hi]


@dataclass(frozen=True)
class AccelerationSet:
    """Parallelogram ``{x : lower_i <= normals[i] · x <= upper_i}`` of tip accelerations (m/s²).

    ``worst_rates[i]`` (rad/s) is, for a local set, the joint-rate vector in F that binds side
    pair i nearest the origin; for other sets it is the one rate vector used (zero at start-up).
    """
    kind: str
    q: np.ndarray
    normals: np.ndarray
    lower: np.ndarray
    upper: np.ndarray
    worst_rates: np.ndarray

    @property
    def empty(self) -> bool:
        return bool(np.any(self.lower > self.upper))

    @property
    def vertices(self) -> np.ndarray:
        """(4, 2) vertices A', B', C', D' (m/s²); an empty set has none."""
        if self.empty:
            return np.zeros((0, 2))
        bounds = np.stack([self.lower, self.upper])
        slab_values = np.array([[bounds[(s1 + 1) // 2, 0], bounds[(s2 + 1) // 2, 1]]
                                for s1, s2 in _VERTEX_SIGNS])
        return np.linalg.solve(self.normals, slab_values.T).T

    @property
    def side_margins(self) -> np.ndarray:
        """Signed distance (m/s²) from the origin to the nearer side of each side pair; < 0 outside."""
        return np.minimum(self.upper, -self.lower)

    @property
    def isotropic_margin(self) -> float:
        """KD's isotropic acceleration with its sign: > 0 is the radius of the largest disc about
        the origin inside the set; <= 0 means the origin is not inside and none exists."""
        return float(np.min(self.side_margins))

    @property
    def isotropic(self) -> float | None:
        """Isotropic acceleration (m/s²), or None when it does not exist."""
        margin = self.isotropic_margin
        return margin if margin > 0.0 else None

    @property
    def binding_side(self) -> int:
        """1 or 2: the actuator whose torque limit sets the isotropic acceleration."""
        return int(np.argmin(self.side_margins)) + 1

    @property
    def maximum(self) -> float | None:
        """Largest acceleration magnitude in the set (a vertex norm, m/s²); None if empty."""
        verts = self.vertices
        return float(np.max(np.linalg.norm(verts, axis=1))) if len(verts) else None


def _slab_frame(a_matrix: np.ndarray, tau_max: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Unit normals (rows) and start-up half-widths |det A| tau_io / ||a_j|| of the two side pairs."""
    a1, a2 = a_matrix[:, 0], a_matrix[:, 1]
    normals = np.array([[a2[1], -a2[0]] / np.linalg.norm(a2), [a1[1], -a1[0]] / np.linalg.norm(a1)])
    normals *= np.sign([normals[0] @ a1, normals[1] @ a2])[:, None]
    return normals, np.abs(np.array([normals[0] @ a1, normals[1] @ a2])) * tau_max


def startup_set(model: PlanarDynamics, q, tau_max) -> AccelerationSet:
    """Start-up set A T at rest (KD (1.34)); tau_max = (tau_1o, tau_2o) in Nm."""
    tau_max = positive_vector(tau_max, 2, "torque limits tau_o (Nm)")
    normals, half = _slab_frame(acceleration_matrix(model, q), tau_max)
    return AccelerationSet("start-up", np.asarray(q, float), normals, -half, half, np.zeros((2, 2)))


def inmotion_set(model: PlanarDynamics, q, qd, tau_max) -> AccelerationSet:
    """In-motion set A T + k(q, qd) (KD (1.39)); qd in the model's joint coordinates (rad/s)."""
    tau_max = positive_vector(tau_max, 2, "torque limits tau_o (Nm)")
    normals, half = _slab_frame(acceleration_matrix(model, q), tau_max)
    centre = normals @ velocity_term(model, q, qd)
    qd = np.asarray(qd, dtype=float)
    return AccelerationSet("in-motion", np.asarray(q, float), normals, centre - half, centre + half,
                           np.stack([qd, qd]))


def velocity_projection_extrema(model: PlanarDynamics, q, rate_max, normals) -> list[tuple]:
    """For each unit normal, the exact (min, argmin, max, argmax) of normal · k(qd) over F."""
    rate_max = positive_vector(rate_max, 2, "joint-rate limits qd_o (rad/s)")
    forms = velocity_quadratic_forms(model, q)
    return [box_extrema(np.tensordot(n, forms, axes=1), rate_max) for n in normals]


def local_set(model: PlanarDynamics, q, tau_max, rate_max) -> AccelerationSet:
    """Accelerations available at q for every joint-rate vector in F = {|qd_i| <= qd_io}."""
    tau_max = positive_vector(tau_max, 2, "torque limits tau_o (Nm)")
    normals, half = _slab_frame(acceleration_matrix(model, q), tau_max)
    extrema = velocity_projection_extrema(model, q, rate_max, normals)
    lower = np.array([e[2] for e in extrema]) - half
    upper = np.array([e[0] for e in extrema]) + half
    # the rate vector binding side pair i is the one with the largest |n_i · k|
    worst = np.stack([e[3] if e[2] >= -e[0] else e[1] for e in extrema])
    return AccelerationSet("local", np.asarray(q, float), normals, lower, upper, worst)


def velocity_induced_points(model: PlanarDynamics, q, rate_max, per_edge: int = 50) -> np.ndarray:
    """k(qd) for qd on the boundary of F (m/s², (4 per_edge, 2)); for plots of KD's S_qd."""
    rate_max = positive_vector(rate_max, 2, "joint-rate limits qd_o (rad/s)")
    forms = velocity_quadratic_forms(model, q)
    t = np.linspace(-1.0, 1.0, per_edge, endpoint=False)
    edge = [np.column_stack([np.ones_like(t), t]), np.column_stack([-t, np.ones_like(t)]),
            np.column_stack([-np.ones_like(t), -t]), np.column_stack([t, -np.ones_like(t)])]
    qd = np.vstack(edge) * rate_max
    return np.einsum("pi,rij,pj->pr", qd, forms, qd)


def minimum_torques(model: PlanarDynamics, q, a_required: float, condition: str,
                    qd=None, rate_max=None) -> np.ndarray:
    """Smallest (tau_1o, tau_2o) in Nm giving an isotropic acceleration >= a_required (m/s²).

    ``condition``: 'start-up' (KD 2.9-2.10), 'in-motion' at rates qd (2.16-2.17) or 'local' over
    the rate box rate_max (2.23-2.24): ``tau_io = (a' + rho_i) / (n_i · a_i)`` with rho_i the
    velocity term's reach towards side pair i (0, |n_i·k| or its maximum over F).
    """
    if not np.isfinite(a_required) or a_required <= 0.0:
        raise DesignInputError(f"required acceleration must be > 0 m/s², got {a_required}")
    normals, unit_half = _slab_frame(acceleration_matrix(model, q), np.ones(2))
    if condition == "start-up":
        reach = np.zeros(2)
    elif condition == "in-motion":
        if qd is None:
            raise DesignInputError("in-motion sizing needs the joint rates qd")
        reach = np.abs(normals @ velocity_term(model, q, qd))
    elif condition == "local":
        if rate_max is None:
            raise DesignInputError("local sizing needs the joint-rate limits qd_o")
        reach = np.array([max(-e[0], e[2]) for e in velocity_projection_extrema(model, q, rate_max, normals)])
    else:
        raise DesignInputError(f"condition must be start-up, in-motion or local, got {condition!r}")
    return (a_required + reach) / unit_half
