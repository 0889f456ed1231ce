"""Arm parameter sets: YAML files loaded into typed, validated dataclasses.

Three mechanism kinds cover the seeds:
- ``parallel_drive``: both planar actuators at one base pivot driving a parallelogram (the MIT
  six-bar of thesis ch. 6, Kim & Desa type 2, thesis prototype I). Roles: ``upper_arm`` (driven by
  the first planar joint), ``crank`` (second planar joint), ``coupler`` (rotates with the upper arm,
  pivots on the crank pin, closes the loop on the forearm), optional ``counter_coupler`` (rigid with
  the coupler, mass centre measured backwards from the crank pin), ``forearm`` (rotates with the
  crank, pivots at the elbow, carries the tip at ``length_m``), optional ``base``.
- ``serial_2r``: Kim & Desa type 1, second joint angle relative.
- ``belt_2r``: Kim & Desa type 3, second link driven from the base by a 1:1 belt (absolute angle).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field, fields
from pathlib import Path
from typing import Any

import numpy as np

from ._fields import Fields, load_yaml
from .errors import ParameterError
from .paths import config_dir

KINDS = ("parallel_drive", "serial_2r", "belt_2r")
ROLES = {
    "parallel_drive": ("upper_arm", "crank", "coupler", "forearm"),
    "serial_2r": ("proximal", "distal"),
    "belt_2r": ("proximal", "distal"),
}
OPTIONAL_ROLES = {"parallel_drive": ("counter_coupler", "base"), "serial_2r": (), "belt_2r": ()}


@dataclass(frozen=True)
class LinkParams:
    """A moving planar link. Principal centroidal inertia (axial, about the joint axis, normal)."""
    name: str
    role: str
    length_m: float
    mass_kg: float
    com_m: float
    lateral_m: float
    inertia_kg_m2: tuple[float, float, float]
    com_normal_m: float = 0.0
    """Mass centre off the link's axis in the arm's plane (m), towards the axis turned by +90°
    (a real link's balance error across its axis; 0 in every design set)."""
    inertia_products_kg_m2: tuple[float, float, float] = (0.0, 0.0, 0.0)
    """Centroidal products (I_xy, I_xz, I_yz) in the link's frame (x along it, y lateral, z its
    normal in the plane), as in a URDF ``<inertia>``: a principal direction off the joint axis,
    which the thesis's decoupling assumes away (YT §3.5 (iii), §6.2.3); 0 in every design set."""

    def inertia_tensor(self) -> np.ndarray:
        """Centroidal inertia (kg m²), 3x3 in the link's frame."""
        (ixx, iyy, izz), (ixy, ixz, iyz) = self.inertia_kg_m2, self.inertia_products_kg_m2
        return np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]])


@dataclass(frozen=True)
class BaseParams:
    """The turntable of a base-yaw arm: COM and principal inertia in the arm frame."""
    name: str
    mass_kg: float
    com_xyz_m: tuple[float, float, float]
    inertia_kg_m2: tuple[float, float, float]


@dataclass(frozen=True)
class JointParams:
    name: str
    lower_rad: float
    upper_rad: float
    motor: str | None = None
    motor_constant_nm_per_sqrt_w: float | None = None
    motor_lateral_m: float = 0.0
    motor_height_m: float = 0.0
    coulomb_friction_nm: float = 0.0
    """Dry friction at the joint (Nm): the torque it takes to move it, opposing its motion and,
    at rest, any smaller torque (stiction). 0 in the ideal sets; an imperfection of the real arm
    (issue 14: to be identified)."""
    viscous_friction_nm_s_per_rad: float = 0.0
    """Viscous friction at the joint (Nm s/rad), opposing the joint rate; 0 in the ideal sets."""


@dataclass(frozen=True)
class ServoDesign:
    """Factors (and the one choice) on the servo design rule of one joint (ddarm_control.design), fitted for an arm set
    by ``ddarm_tools identify`` (docs/IDENTIFICATION.md); 1 everywhere is the design rule itself.
    They multiply, so the servo's own ``kp_scale``, ``pva_pole_ratio`` and ``torque_loop_gain``
    keep their meaning relative to the fitted loop."""
    pv_speed_factor: float = 1.0
    """PV law: the cascade rule applied to the lag τ / factor (K_p × factor², K_v × factor; ζ stays 0.5)."""
    pva_pole_ratio_factor: float = 1.0
    """PVA law: the triple pole at factor × pva_pole_ratio / τ."""
    torque_loop_gain_factor: float = 1.0
    """Torque law: the PI gain times factor (the loop's crossover moves with it)."""
    torque_integral_time_factor: float = 1.0
    """Torque law: the PI's integral time, τ × factor (the rule puts the PI zero on the lag τ; below 1
    the integral acts faster than the lag, which moves the bandwidth against the delay)."""
    torque_feedforward: bool = True
    """Torque law: the demand is fed forward (the rule: the step is the current loop's) or not (the
    loop acts through its PI alone, the shape the thesis's §7.5.2 figures admit)."""
    pv_velocity_feedforward: bool = True
    """PV law: the reference's velocity enters the velocity term, K_p e + K_v (ṙ − ω) (the rule), or
    not, K_p e − K_v ω: position and velocity fed back to a position reference, as §7.3.2 says and
    App. C's references (positions only) are."""


BOOLEAN_SERVO_DESIGN_FIELDS = frozenset({"torque_feedforward", "pv_velocity_feedforward"})
"""The choices among ServoDesign's fields; every other field is a factor."""
SERVO_DESIGN_LIMITS = (0.01, 100.0)
"""Range accepted for each factor of ServoDesign: a factor outside it is a failed fit, not an arm."""
MAX_SHOULDER_AXIS_TILT_DEG = 10.0
"""A larger shoulder misalignment is a different arm, not an imperfection of this one."""


@dataclass(frozen=True)
class ArmParameters:
    name: str
    description: str
    kind: str
    plane: str
    base_yaw: bool
    gravity_m_s2: float
    shoulder_height_m: float
    joints: tuple[JointParams, ...]
    links: dict[str, LinkParams]
    base: BaseParams | None = None
    relative_limits_rad: tuple[float, float] | None = None
    source: str = "<dict>"
    servo_design: dict[str, ServoDesign] = field(default_factory=dict)
    """Per joint: the fitted factors on the servo design rule (absent joint: the rule itself)."""
    catalogue_overrides: dict[str, Any] = field(default_factory=dict)
    """Values of the motor catalogue (config/motors.yaml) this set changes, as a nested mapping of
    the catalogue's own keys (``sensors: {isolation_gain_v_per_v: ...}``); lists replace whole."""
    shoulder_axis_tilt_rad: float = 0.0
    """The planar joints' common axis turned about the radial axis, its lateral end up (rad):
    a misalignment of the real arm's shoulder, 0 in the design sets. It gives the base yaw an
    inertial coupling to each planar joint, -sin(tilt) times that joint's planar angular momentum
    coefficient (docs/ARM_MODEL.md); base-yaw arms only."""
    provenance: dict[str, Any] = field(default_factory=dict)
    """Free-form record of where fitted values came from (which figure, residuals); not read by code."""

    def servo_design_of(self, joint: str) -> ServoDesign:
        return self.servo_design.get(joint, ServoDesign())

    @property
    def joint_names(self) -> tuple[str, ...]:
        return tuple(j.name for j in self.joints)

    def role(self, role: str) -> LinkParams | None:
        for link in self.links.values():
            if link.role == role:
                return link
        return None

    @property
    def linkage_mass_kg(self) -> float:
        """Mass of the moving planar links, without motors or base."""
        return sum(link.mass_kg for link in self.links.values())


def list_arms() -> list[str]:
    """Names of the parameter sets shipped with the package."""
    return sorted(p.stem for p in config_dir().glob("*.yaml") if p.stem != "motors")


def resolve_arm_path(name_or_path: str | Path) -> Path:
    candidate = Path(name_or_path)
    if candidate.suffix in (".yaml", ".yml") or candidate.exists():
        return candidate
    path = config_dir() / f"{name_or_path}.yaml"
    if not path.exists():
        raise ParameterError(str(path), "<file>",
                             f"unknown arm '{name_or_path}' (known: {', '.join(list_arms())})")
    return path


def _check_inertia(f: Fields, key: str) -> tuple[float, float, float]:
    values = f.numbers(key, 3)
    if any(v <= 0.0 for v in values):
        raise f.error(key, f"principal inertias must be > 0, got {list(values)}")
    a, b, c = values
    # A rigid body's principal moments obey the triangle inequality; anything else is unphysical
    # and makes PyBullet's inverse inertia meaningless.
    tol = 1e-12
    if a > b + c + tol or b > a + c + tol or c > a + b + tol:
        raise f.error(key, f"principal inertias {list(values)} violate the triangle inequality")
    return values


def _link(name: str, f: Fields, kind: str) -> LinkParams | BaseParams:
    allowed_roles = ROLES[kind] + OPTIONAL_ROLES[kind]
    role = f.string("role", choices=allowed_roles)
    if role == "base":
        f.unknown_keys({"role", "mass_kg", "com_xyz_m", "inertia_kg_m2"})
        return BaseParams(name, f.number("mass_kg", positive=True), f.numbers("com_xyz_m", 3),
                          _check_inertia(f, "inertia_kg_m2"))
    f.unknown_keys({"role", "length_m", "mass_kg", "com_m", "com_normal_m", "lateral_m", "inertia_kg_m2",
                    "inertia_products_kg_m2"})
    link = LinkParams(name=name, role=role, length_m=f.number("length_m", positive=True),
                      mass_kg=f.number("mass_kg", positive=True), com_m=f.number("com_m"),
                      lateral_m=f.number("lateral_m", 0.0), inertia_kg_m2=_check_inertia(f, "inertia_kg_m2"),
                      com_normal_m=f.number("com_normal_m", 0.0),
                      inertia_products_kg_m2=f.numbers("inertia_products_kg_m2", 3, (0.0, 0.0, 0.0)))
    if any(link.inertia_products_kg_m2):
        # the full tensor must still be a rigid body's: its principal moments > 0 and a triangle
        principal = np.linalg.eigvalsh(link.inertia_tensor())
        if principal[0] <= 0.0 or principal[2] > principal[0] + principal[1] + 1e-12:
            raise f.error("inertia_products_kg_m2", f"with inertia_kg_m2 {list(link.inertia_kg_m2)} the "
                          f"principal moments {np.round(principal, 6).tolist()} are not a rigid body's")
    return link


def _joint(name: str, f: Fields) -> JointParams:
    f.unknown_keys({"lower_deg", "upper_deg", "motor", "motor_constant_nm_per_sqrt_w",
                    "motor_lateral_m", "motor_height_m", "coulomb_friction_nm", "viscous_friction_nm_s_per_rad"})
    lower, upper = f.number("lower_deg"), f.number("upper_deg")
    if not lower < upper:
        raise f.error("upper_deg", f"must exceed lower_deg ({lower})")
    motor = f.string("motor", None) if f.has("motor") else None
    km = f.number("motor_constant_nm_per_sqrt_w", positive=True) if f.has("motor_constant_nm_per_sqrt_w") else None
    return JointParams(name, math.radians(lower), math.radians(upper), motor, km,
                       f.number("motor_lateral_m", 0.0), f.number("motor_height_m", 0.0),
                       f.number("coulomb_friction_nm", 0.0, nonnegative=True),
                       f.number("viscous_friction_nm_s_per_rad", 0.0, nonnegative=True))


def arm_parameters_from_dict(data: dict, source: str = "<dict>") -> ArmParameters:
    """Validate a parameter-set mapping (as read from YAML) into ArmParameters."""
    root = Fields(data, source)
    root.unknown_keys({"name", "description", "kind", "plane", "base_yaw", "gravity_m_s2",
                       "shoulder_height_m", "shoulder_axis_tilt_deg", "joints", "relative_limits_deg", "links",
                       "servo_design", "catalogue_overrides", "provenance"})
    kind = root.string("kind", choices=KINDS)
    plane = root.string("plane", choices=("vertical", "horizontal"))
    base_yaw = root.raw("base_yaw", False)
    if not isinstance(base_yaw, bool):
        raise root.error("base_yaw", f"must be true or false, got {base_yaw!r}")
    if base_yaw and plane != "vertical":
        raise root.error("base_yaw", "a base yaw joint needs a vertical plane of motion")

    joints_f = root.sub("joints")
    joints = tuple(_joint(name, joints_f.sub(name)) for name in joints_f.data)
    expected = 3 if base_yaw else 2
    if len(joints) != expected:
        raise root.error("joints", f"a {kind} arm{' with base yaw' if base_yaw else ''} has "
                                   f"{expected} joints, got {len(joints)}")
    expected_names = tuple(f"joint{i + 1}" for i in range(expected))
    if tuple(j.name for j in joints) != expected_names:
        raise root.error("joints", f"joints must be named {', '.join(expected_names)} in order")

    links_f = root.sub("links")
    links: dict[str, LinkParams] = {}
    base = None
    for name in links_f.data:
        item = _link(name, links_f.sub(name), kind)
        if isinstance(item, BaseParams):
            if base is not None:
                raise links_f.error(name, "only one link may have role base")
            base = item
        else:
            links[name] = item
    roles = [link.role for link in links.values()]
    for role in ROLES[kind]:
        if roles.count(role) != 1:
            raise root.error("links", f"a {kind} arm needs exactly one link with role {role}, "
                                      f"found {roles.count(role)}")
    if len(set(roles)) != len(roles):
        raise root.error("links", "link roles must be unique")

    relative = None
    if root.has("relative_limits_deg"):
        lo, hi = root.numbers("relative_limits_deg", 2)
        if not lo < hi:
            raise root.error("relative_limits_deg", "need lower < upper")
        relative = (math.radians(lo), math.radians(hi))

    tilt_deg = root.number("shoulder_axis_tilt_deg", 0.0, minimum=-MAX_SHOULDER_AXIS_TILT_DEG,
                           maximum=MAX_SHOULDER_AXIS_TILT_DEG)
    if tilt_deg and not base_yaw:
        raise root.error("shoulder_axis_tilt_deg", "a tilted shoulder axis needs a base yaw joint")
    params = ArmParameters(
        name=root.string("name"), description=root.string("description", ""), kind=kind, plane=plane,
        base_yaw=base_yaw, gravity_m_s2=root.number("gravity_m_s2", 9.81, nonnegative=True),
        shoulder_height_m=root.number("shoulder_height_m", 0.0), joints=joints, links=links,
        base=base, relative_limits_rad=relative, source=source,
        servo_design=_servo_design(root, tuple(j.name for j in joints)),
        shoulder_axis_tilt_rad=math.radians(tilt_deg),
        catalogue_overrides=_mapping(root, "catalogue_overrides"), provenance=_mapping(root, "provenance"))
    _check_geometry(params, root)
    if params.catalogue_overrides:
        from .motors import load_catalogue
        load_catalogue(overrides=params.catalogue_overrides, overrides_source=source)   # refuses bad values here
    return params


def _mapping(root: Fields, key: str) -> dict[str, Any]:
    value = root.raw(key, {})
    if not isinstance(value, dict):
        raise root.error(key, f"must be a mapping, got {value!r}")
    return value


def _servo_design(root: Fields, joint_names: tuple[str, ...]) -> dict[str, ServoDesign]:
    if not root.has("servo_design"):
        return {}
    section = root.sub("servo_design")
    lo, hi = SERVO_DESIGN_LIMITS
    names = {f.name for f in fields(ServoDesign)}
    out = {}
    for joint in section.data:
        if joint not in joint_names:
            raise section.error(joint, f"unknown joint (joints: {', '.join(joint_names)})")
        f = section.sub(joint)
        f.unknown_keys(names)
        values: dict[str, Any] = {}
        for n in sorted(names & set(f.data)):
            if n in BOOLEAN_SERVO_DESIGN_FIELDS:
                if not isinstance(f.raw(n), bool):
                    raise f.error(n, f"must be true or false, got {f.raw(n)!r}")
                values[n] = f.raw(n)
            else:
                values[n] = f.number(n, minimum=lo, maximum=hi)
        out[joint] = ServoDesign(**values)
    return out


def _check_geometry(p: ArmParameters, root: Fields) -> None:
    if p.kind != "parallel_drive":
        return
    upper, crank, coupler, forearm = (p.role(r) for r in ROLES["parallel_drive"])
    if abs(coupler.length_m - upper.length_m) > 1e-9:
        raise ParameterError(p.source, f"links.{coupler.name}.length_m",
                             f"a parallelogram needs coupler length = upper-arm length "
                             f"({upper.length_m} m), got {coupler.length_m} m")
    if forearm.length_m < crank.length_m - 1e-12:
        raise ParameterError(p.source, f"links.{forearm.name}.length_m",
                             f"the forearm must reach the coupler pin at the crank length "
                             f"({crank.length_m} m), got {forearm.length_m} m")


def load_arm_parameters(name_or_path: str | Path) -> ArmParameters:
    """Load a shipped parameter set by name, or a user YAML by path."""
    path = resolve_arm_path(name_or_path)
    return arm_parameters_from_dict(load_yaml(path), str(path))
