"""Arm loading for the design commands and small adapters over ddarm_description's ArmModel."""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .errors import DesignInputError


def tools_config_dir() -> Path:
    """ddarm_tools' config directory (source tree or colcon install share)."""
    source_tree = Path(__file__).resolve().parents[2] / "config"
    if source_tree.is_dir():
        return source_tree
    from ament_index_python.packages import get_package_share_directory
    return Path(get_package_share_directory("ddarm_tools")) / "config"


def resolve_arm(name_or_path: str):
    """An ArmModel from a ddarm_description set name or a YAML path.
    Bad files raise ddarm_description.ParameterError (a ValueError)."""
    from ddarm_description import load_arm

    return load_arm(name_or_path)


def require_planar(arm) -> None:
    if arm.n != 2:
        raise DesignInputError(f"{arm.name}: this analysis needs a planar 2-dof arm, it has {arm.n} joints")


def link_angle_transform(arm) -> np.ndarray:
    """T with (theta1, theta2) = T q: absolute link angles from the arm's joint coordinates
    (identity for base-driven arms, [[1, 0], [1, 1]] for a serial arm with q2 relative)."""
    require_planar(arm)
    return arm.link_angle_matrix


@dataclass
class JointInertiaAdded:
    """A planar dynamics model with a constant inertia added to one diagonal entry of D
    (kg m²): a rotor or pulley on that joint. Constant, so the velocity terms are unchanged."""
    model: object
    joint: int
    extra_kg_m2: float

    def inertia_matrix(self, q):
        d = np.array(self.model.inertia_matrix(q), dtype=float)
        d[self.joint, self.joint] += self.extra_kg_m2
        return d

    def coriolis(self, q, qd):
        return self.model.coriolis(q, qd)

    def tip_jacobian_planar(self, q):
        return self.model.tip_jacobian_planar(q)

    def tip_bias_acceleration_planar(self, q, qd):
        return self.model.tip_bias_acceleration_planar(q, qd)
