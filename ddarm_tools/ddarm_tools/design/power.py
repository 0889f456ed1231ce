"""Power-dissipation analysis of an arm at stall (Youcef-Toumi 1985 ch. 2; SOURCES §1A).

Total motor dissipation for a static tip force F (N) is ``P = F^T L F`` (W) with
``L = J diag(1/km_i²) J^T`` (W/N², (2.4)); km_i in Nm/sqrt(W). At fixed P the attainable forces
form an ellipse with semi-axes sqrt(P/lambda_i) along the eigenvectors of L (2.5); the mean
power-dissipation ratio is ``lambda_m = trace(L)/n`` (2.6).

Serial vs parallel drive: with q = (theta1, theta2) the absolute angles of the two links, a
parallel drive (both motors on the base) actuates q directly, a serial drive actuates
(theta1, phi = theta2 - theta1) with motor 2 at the elbow. Their Jacobians differ by the
transmission ``J_serial = J_parallel K`` with ``K = [[1, 0], [1, 1]]``. The elbow angle of (2.8)
is the *interior* angle ``pi - phi`` (0 folded, 180° straight; SOURCES §3B-3).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ._linalg import checked_inverse, positive_vector
from .errors import DesignInputError

SERIAL_FROM_PARALLEL = np.array([[1.0, 0.0], [1.0, 1.0]])
"""d(theta1, theta2)/d(theta1, phi): absolute link angles from serial-drive joint angles."""


def dissipation_matrix(jacobian: np.ndarray, motor_constants) -> np.ndarray:
    """L = J diag(1/km²) J^T (W/N²) for a tip Jacobian J (m/rad) and motor constants (Nm/sqrt W)."""
    jacobian = np.asarray(jacobian, dtype=float)
    km = positive_vector(motor_constants, jacobian.shape[1], "motor constants km (Nm/sqrt(W))")
    return (jacobian / km**2) @ jacobian.T


def mean_dissipation_ratio(dissipation: np.ndarray) -> float:
    """lambda_m = trace(L)/n (W/N², (2.6)); n is the number of tip-force components."""
    return float(np.trace(dissipation) / dissipation.shape[0])


@dataclass(frozen=True)
class ForceEllipse:
    """Tip forces attainable at total dissipation ``power_w``: semi-axes (N) along ``axes`` columns.

    ``semi_axes_n[0]`` is the major semi-axis (smallest eigenvalue of L): the largest force per
    watt, ``sqrt(P/lambda_min)``.
    """
    power_w: float
    eigenvalues_w_per_n2: np.ndarray
    axes: np.ndarray
    semi_axes_n: np.ndarray

    @property
    def max_force_n(self) -> float:
        return float(self.semi_axes_n[0])

    @property
    def major_axis_angle_rad(self) -> float:
        return float(np.arctan2(self.axes[1, 0], self.axes[0, 0]))


def force_ellipse(dissipation: np.ndarray, power_w: float, where: str = "this configuration") -> ForceEllipse:
    """Force ellipse of L at total dissipation power_w (W); a singular L (zero eigenvalue,
    unbounded force along one direction) raises SingularConfigurationError."""
    if not np.isfinite(power_w) or power_w <= 0.0:
        raise DesignInputError(f"total dissipation must be > 0 W, got {power_w}")
    checked_inverse(dissipation, "the dissipation matrix L", where)
    eigenvalues, axes = np.linalg.eigh(dissipation)
    return ForceEllipse(float(power_w), eigenvalues, axes, np.sqrt(power_w / eigenvalues))


def interior_elbow_angle(theta_abs: np.ndarray) -> float:
    """Interior elbow angle (rad) of (2.8) from the absolute link angles (theta1, theta2)."""
    return float(np.pi - abs(np.angle(np.exp(1j * (theta_abs[1] - theta_abs[0])))))


def crossover_elbow_angle(l1_m: float, l4_m: float) -> float | None:
    """Interior elbow angle (rad) below which the serial drive dissipates less than the parallel
    drive, ``acos(l4/(2 l1))`` (§2.3.3); None when l4 >= 2 l1 (the parallel drive is never worse)."""
    if l1_m <= 0.0 or l4_m <= 0.0:
        raise DesignInputError(f"link lengths must be > 0 m, got l1 = {l1_m}, l4 = {l4_m}")
    ratio = l4_m / (2.0 * l1_m)
    return float(np.arccos(ratio)) if ratio < 1.0 else None

