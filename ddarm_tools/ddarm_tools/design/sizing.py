"""Actuator sizing for a required isotropic acceleration (Kim & Desa §5; SOURCES §1G).

Case 1 (arm parameters independent of the actuators) is ``accel_sets.minimum_torques``.
Case 2 is the fig. 7 loop: start with massless actuators, size them, put their mass on the arm,
and repeat until both torques change by at most ``tolerance`` (relative) between iterations.
The convergence test uses |change| (KD (2.29)-(2.30) print the signed change, which would accept
any decrease as converged).

Where an actuator's mass goes follows the mechanism kind: on a ``serial_2r`` arm motor 2 rides on
the proximal link at its distal end (the elbow); every other actuator of the supported kinds is
on the base and does not change the moving links.
"""
from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, replace

import numpy as np

from .accel_sets import PlanarDynamics, minimum_torques
from .errors import DesignInputError


@dataclass(frozen=True)
class ActuatorMassModel:
    """Actuator mass (kg) as a function of its torque rating: ``fixed_kg + kg_per_nm * tau_o``.

    ``valid_range_nm`` is the torque range the model (e.g. one motor with selectable gearing,
    KD §5.4: ~1.1 kg for 0.2-5 Nm) stands for; sized torques outside it are flagged.
    """
    fixed_kg: float
    kg_per_nm: float = 0.0
    valid_range_nm: tuple[float, float] = (0.0, float("inf"))

    def __post_init__(self):
        if self.fixed_kg < 0.0 or self.kg_per_nm < 0.0 or not np.isfinite(self.fixed_kg + self.kg_per_nm):
            raise DesignInputError(f"actuator mass model needs finite, non-negative values, got {self}")
        if not 0.0 <= self.valid_range_nm[0] < self.valid_range_nm[1]:
            raise DesignInputError(f"actuator torque range must be 0 <= low < high, got {self.valid_range_nm}")

    def mass_kg(self, tau_o: float) -> float:
        return 0.0 if tau_o <= 0.0 else self.fixed_kg + self.kg_per_nm * tau_o


def add_point_mass(link, mass_kg: float, distance_m: float):
    """A LinkParams with a point mass on the link axis at ``distance_m`` from its proximal pivot:
    new mass, mass centre and centroidal inertias (parallel-axis theorem; the axial moment of a
    point on the axis is unchanged)."""
    if mass_kg == 0.0:
        return link
    total = link.mass_kg + mass_kg
    com = (link.mass_kg * link.com_m + mass_kg * distance_m) / total
    shift = link.mass_kg * (link.com_m - com) ** 2 + mass_kg * (distance_m - com) ** 2
    axial, about_joint, normal = link.inertia_kg_m2
    return replace(link, mass_kg=total, com_m=com, inertia_kg_m2=(axial, about_joint + shift, normal + shift))


def mount_actuators(params, tau_o: np.ndarray, mass_model: ActuatorMassModel):
    """``params`` (ddarm_description ArmParameters, actuators massless) with the actuators of
    ratings tau_o (Nm) mounted on the moving links."""
    if params.kind != "serial_2r":
        return params
    proximal = params.role("proximal")
    loaded = add_point_mass(proximal, mass_model.mass_kg(float(tau_o[1])), proximal.length_m)
    return replace(params, links={**params.links, proximal.name: loaded})


@dataclass(frozen=True)
class SizingIteration:
    """One pass of the fig. 7 loop: the torques (Nm) sized on the arm of that pass."""
    iteration: int
    tau_o_nm: np.ndarray
    relative_change: np.ndarray | None
    arm_links: dict


@dataclass(frozen=True)
class SizingResult:
    condition: str
    a_required_m_s2: float
    tau_o_nm: np.ndarray
    converged: bool
    iterations: list[SizingIteration]
    out_of_range: list[int]   # actuators (1-based) whose size lies outside the mass model's range


def size_actuators(build_model: Callable[[object], PlanarDynamics], params, q, a_required: float,
                   condition: str, mass_model: ActuatorMassModel, *, qd=None, rate_max=None,
                   tolerance: float = 1e-3, max_iterations: int = 50) -> SizingResult:
    """Fig. 7 loop. ``build_model(params)`` turns arm parameters into the dynamics model.

    ``tolerance`` is the relative torque change accepted as converged (KD's eps_1 = eps_2).
    """
    if not 0.0 < tolerance < 1.0:
        raise DesignInputError(f"convergence tolerance must be in (0, 1), got {tolerance}")
    if max_iterations < 1:
        raise DesignInputError(f"max_iterations must be >= 1, got {max_iterations}")
    tau_old = np.zeros(2)
    log: list[SizingIteration] = []
    arm_params = params
    for iteration in range(1, max_iterations + 1):
        tau_new = minimum_torques(build_model(arm_params), q, a_required, condition,
                                  qd=qd, rate_max=rate_max)
        change = np.abs(tau_new - tau_old) / tau_old if np.all(tau_old > 0.0) else None
        log.append(SizingIteration(iteration, tau_new, change, dict(arm_params.links)))
        if change is not None and np.all(change <= tolerance):
            break
        tau_old = tau_new
        arm_params = mount_actuators(params, tau_new, mass_model)
    converged = log[-1].relative_change is not None and bool(np.all(log[-1].relative_change <= tolerance))
    lo, hi = mass_model.valid_range_nm
    out = [i + 1 for i, t in enumerate(log[-1].tau_o_nm) if not lo <= t <= hi]
    return SizingResult(condition, float(a_required), log[-1].tau_o_nm, converged, log, out)
