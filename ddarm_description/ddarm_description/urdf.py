"""URDF generator: a parameter set as a URDF tree plus the loop closures the tree cannot hold.

URDF describes trees only. The parallelogram is cut at the coupler/forearm pin; the cut is written
into the file as a ``<loop_joint>`` element (ignored by URDF parsers that do not know it, PyBullet
included) and returned as :class:`LoopClosure` so a simulator can close it with a point-to-point
constraint. Every body of :class:`ArmModel` becomes one URDF link with its own inertial, attached
to its carrier by a fixed joint, so the file's mass properties can be checked body by body.
The belt of ``belt_2r`` is written as its kinematic equivalent, a 1:1 parallelogram of light
transmission links (``TRANSMISSION_MASS_KG`` each).
"""
from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .model import ArmModel

TRANSMISSION_MASS_KG = 1e-3
_BELT_PULLEY_RADIUS_M = 0.05
_PASSIVE_VELOCITY_RAD_S = 100.0
_ACTUATED_VELOCITY_RAD_S = 20.0


@dataclass(frozen=True)
class LoopClosure:
    """A revolute pin cut out of the tree: ``parent_xyz`` in parent's frame meets ``child_xyz``."""
    name: str
    parent: str
    child: str
    parent_xyz: tuple[float, float, float]
    child_xyz: tuple[float, float, float]
    axis: tuple[float, float, float]


@dataclass(frozen=True)
class UrdfModel:
    xml: str
    loop_closures: tuple[LoopClosure, ...]
    actuated_joints: tuple[str, ...]   # URDF joint names, in the arm's joint order
    tip_link: str
    tip_parent: str                      # the moving link the tip is fixed to
    tip_xyz: tuple[float, float, float]  # the tip in tip_parent's frame (m)
    joint_map: dict[str, tuple[float, ...]]   # URDF joint angle = coefficients · q, every revolute joint

    def joint_positions(self, q) -> dict[str, float]:
        """Angles of every revolute URDF joint (actuated and passive) on the closed chain at q."""
        q = np.asarray(q, float)
        return {name: float(np.dot(c, q)) for name, c in self.joint_map.items()}

    def write(self, path: str | Path) -> Path:
        path = Path(path)
        path.write_text(self.xml)
        return path


def _fmt(values) -> str:
    return " ".join(f"{float(v):.12g}" for v in values)


class _Builder:
    def __init__(self, name: str):
        self.robot = ET.Element("robot", name=name)
        self.links: set[str] = set()

    def link(self, name: str, mass: float = 0.0, com=(0.0, 0.0, 0.0), inertia=None):
        el = ET.SubElement(self.robot, "link", name=name)
        inertial = ET.SubElement(el, "inertial")
        ET.SubElement(inertial, "origin", xyz=_fmt(com), rpy="0 0 0")
        ET.SubElement(inertial, "mass", value=f"{mass:.12g}")
        i = np.zeros((3, 3)) if inertia is None else np.asarray(inertia)
        ET.SubElement(inertial, "inertia", ixx=f"{i[0, 0]:.12g}", ixy=f"{i[0, 1]:.12g}", ixz=f"{i[0, 2]:.12g}",
                      iyy=f"{i[1, 1]:.12g}", iyz=f"{i[1, 2]:.12g}", izz=f"{i[2, 2]:.12g}")
        self.links.add(name)

    def joint(self, name, kind, parent, child, xyz=(0.0, 0.0, 0.0), rpy=(0.0, 0.0, 0.0), axis=None,
              limits=None, effort=0.0, velocity=_PASSIVE_VELOCITY_RAD_S):
        el = ET.SubElement(self.robot, "joint", name=name, type=kind)
        ET.SubElement(el, "parent", link=parent)
        ET.SubElement(el, "child", link=child)
        ET.SubElement(el, "origin", xyz=_fmt(xyz), rpy=_fmt(rpy))
        if axis is not None:
            ET.SubElement(el, "axis", xyz=_fmt(axis))
        if limits is not None:
            ET.SubElement(el, "limit", lower=f"{limits[0]:.12g}", upper=f"{limits[1]:.12g}",
                          effort=f"{effort:.12g}", velocity=f"{velocity:.12g}")

    def loop(self, closure: LoopClosure):
        el = ET.SubElement(self.robot, "loop_joint", name=closure.name, type="revolute")
        ET.SubElement(el, "parent", link=closure.parent, xyz=_fmt(closure.parent_xyz))
        ET.SubElement(el, "child", link=closure.child, xyz=_fmt(closure.child_xyz))
        ET.SubElement(el, "axis", xyz=_fmt(closure.axis))

    def xml(self) -> str:
        ET.indent(self.robot)
        return '<?xml version="1.0"?>\n' + ET.tostring(self.robot, encoding="unicode") + "\n"


def combined_inertial(masses, coms, inertias) -> tuple[float, np.ndarray, np.ndarray]:
    """Mass, mass centre and inertia about it of rigidly joined bodies (inertias in one frame)."""
    mass = float(sum(masses))
    com = sum(m * np.asarray(c, float) for m, c in zip(masses, coms)) / mass
    inertia = np.zeros((3, 3))
    for m, c, i in zip(masses, coms, inertias):
        r = np.asarray(c, float) - com
        inertia += np.asarray(i) + m * (r @ r * np.eye(3) - np.outer(r, r))
    return mass, com, inertia


def generate_urdf(arm: ArmModel, merge_fixed: bool = False) -> UrdfModel:
    """Build the URDF of an arm model (frames: see the module docstring of ``model``).

    With ``merge_fixed`` every body is folded into the inertial of the moving link that carries
    it (parallel-axis theorem), so the file has one link per moving part: half the step cost in
    PyBullet, whose own URDF_MERGE_FIXED_LINKS drops the parallel-axis terms.
    """
    p = arm.params
    b = _Builder(p.name)
    pitch_axis = (0.0, -1.0, 0.0)          # a positive planar angle turns x towards z
    # a vertical plane's shoulder may be tilted about the radial axis (params: base-yaw arms only)
    plane_rpy = (p.shoulder_axis_tilt_rad, 0.0, 0.0) if p.plane == "vertical" else (-math.pi / 2, 0.0, 0.0)
    h = p.shoulder_height_m
    yaw = p.base_yaw
    joint_effort = {}
    for j in p.joints:
        joint_effort[j.name] = arm.catalogue.motor(j.motor).peak_torque_nm if j.motor else 1000.0

    if yaw:
        base_frame = p.base.name if p.base is not None else "turntable"
        planar_joints = p.joints[1:]
    else:
        base_frame = "world_base"
        planar_joints = p.joints
    ja, jb = planar_joints
    rel = p.relative_limits_rad or (-math.pi, math.pi)

    # Carrier frames: name -> (parent frame, origin in parent, angle index) for the planar links.
    if p.kind == "parallel_drive":
        up, cr, co, fa = (p.role(r) for r in ("upper_arm", "crank", "coupler", "forearm"))
        frames = [(up.name, ja.name, base_frame, (0, 0, h), plane_rpy, (ja.lower_rad, ja.upper_rad), True),
                  (cr.name, jb.name, base_frame, (0, 0, h), plane_rpy, (jb.lower_rad, jb.upper_rad), True),
                  (co.name, "crank_pin", cr.name, (cr.length_m, 0, 0), (0, 0, 0), (-rel[1], -rel[0]), False),
                  (fa.name, "elbow", up.name, (up.length_m, 0, 0), (0, 0, 0), rel, False)]
        closures = [LoopClosure("parallelogram", co.name, fa.name, (up.length_m, 0.0, 0.0),
                                (cr.length_m, 0.0, 0.0), pitch_axis)]
        tip_parent, tip_xyz = fa.name, (fa.length_m, fa.lateral_m, 0.0)
    elif p.kind == "serial_2r":
        px, ds = p.role("proximal"), p.role("distal")
        frames = [(px.name, ja.name, base_frame, (0, 0, h), plane_rpy, (ja.lower_rad, ja.upper_rad), True),
                  (ds.name, jb.name, px.name, (px.length_m, 0, 0), (0, 0, 0), (jb.lower_rad, jb.upper_rad), True)]
        closures = []
        tip_parent, tip_xyz = ds.name, (ds.length_m, ds.lateral_m, 0.0)
    else:  # belt_2r as a 1:1 parallelogram of transmission links
        px, ds = p.role("proximal"), p.role("distal")
        pulley, belt = f"{jb.name}_pulley", f"{jb.name}_belt"
        frames = [(px.name, ja.name, base_frame, (0, 0, h), plane_rpy, (ja.lower_rad, ja.upper_rad), True),
                  (pulley, jb.name, base_frame, (0, 0, h), plane_rpy, (jb.lower_rad, jb.upper_rad), True),
                  (belt, "belt_pin", pulley, (_BELT_PULLEY_RADIUS_M, 0, 0), (0, 0, 0), (-rel[1], -rel[0]), False),
                  (ds.name, "elbow", px.name, (px.length_m, 0, 0), (0, 0, 0), rel, False)]
        closures = [LoopClosure("belt", belt, ds.name, (px.length_m, 0.0, 0.0),
                                (_BELT_PULLEY_RADIUS_M, 0.0, 0.0), pitch_axis)]
        tip_parent, tip_xyz = ds.name, (ds.length_m, ds.lateral_m, 0.0)

    # Frame origins and orientations in the mechanism frame at q = 0, where every planar frame
    # is turned only by the shoulder's tilt: a body's inertial origin is its mass centre relative
    # to its carrier's origin, in the carrier's axes (the body's own axes there too).
    origin = {"world_base": np.zeros(3), base_frame: np.zeros(3)}
    turn = {"world_base": np.eye(3), base_frame: np.eye(3)}
    for name, _, parent, xyz, _, _, _ in frames:
        origin[name] = origin[parent] + turn[parent] @ np.asarray(xyz, float)
        turn[name] = arm._tilt if parent == base_frame else turn[parent]
    q0 = np.zeros(arm.n)
    bodies = {body.name: body for body in arm.bodies}

    def com_in(body, carrier):
        return turn[carrier].T @ (arm._r0.T @ arm.body_pose(body, q0)[1] - origin[carrier])

    def add_link(name):
        own = [bodies[name]] if name in bodies else []
        if merge_fixed:
            own += [body for body in arm.bodies if body.link == name and body.name != name]
        if own:
            mass, com, inertia = combined_inertial([o.mass_kg for o in own], [com_in(o, name) for o in own],
                                                   [o.inertia_kg_m2 for o in own])
            b.link(name, mass, com, inertia)
        else:  # a transmission link of the belt equivalent, or a massless frame
            b.link(name, TRANSMISSION_MASS_KG, (0.0, 0.0, 0.0), np.eye(3) * 1e-7)

    def add_carried(carrier):
        if merge_fixed:
            return
        for body in arm.bodies:
            if body.link == carrier and body.name != carrier:
                b.link(body.name, body.mass_kg, com_in(body, carrier), body.inertia_kg_m2)
                b.joint(f"{body.name}_mount", "fixed", carrier, body.name)

    b.link("world_base")
    actuated = []
    if yaw:
        j1 = p.joints[0]
        add_link(base_frame)
        b.joint(j1.name, "revolute", "world_base", base_frame, axis=(0, 0, 1),
                limits=(j1.lower_rad, j1.upper_rad), effort=joint_effort[j1.name],
                velocity=_ACTUATED_VELOCITY_RAD_S)
        actuated.append(j1.name)
        add_carried(base_frame)
    for name, joint, parent, xyz, rpy, limits, is_actuated in frames:
        add_link(name)
        b.joint(joint, "revolute", parent, name, xyz=xyz, rpy=rpy, axis=pitch_axis, limits=limits,
                effort=joint_effort.get(joint, 0.0),
                velocity=_ACTUATED_VELOCITY_RAD_S if is_actuated else _PASSIVE_VELOCITY_RAD_S)
        if is_actuated:
            actuated.append(joint)
        add_carried(name)
    payload = next((body for body in arm.bodies if body.name == "payload"), None)
    if merge_fixed and payload is not None:
        # fold the payload into the tip's carrier: rebuild that link's inertial with it
        carrier = b.robot.find(f"link[@name='{tip_parent}']")
        b.robot.remove(carrier)
        b.links.discard(tip_parent)
        parts = [bd for bd in arm.bodies if bd.link == tip_parent or bd.name in (tip_parent, "payload")]
        mass, com, inertia = combined_inertial([o.mass_kg for o in parts], [com_in(o, tip_parent) for o in parts],
                                               [o.inertia_kg_m2 for o in parts])
        b.link(tip_parent, mass, com, inertia)
    if not merge_fixed:   # a merged file keeps only moving links; the tip is tip_parent + tip_xyz
        if payload is None:
            b.link("tip")
        else:
            b.link("tip", payload.mass_kg, (0.0, 0.0, 0.0), payload.inertia_kg_m2)
        b.joint("tip_mount", "fixed", tip_parent, "tip", xyz=tip_xyz)
    for closure in closures:
        b.loop(closure)
    return UrdfModel(b.xml(), tuple(closures), tuple(actuated), "tip", tip_parent, tuple(tip_xyz),
                     _joint_map(arm, actuated))


def _joint_map(arm: ArmModel, actuated: list[str]) -> dict[str, tuple[float, ...]]:
    """Each revolute joint's angle as a linear function of the arm's joint vector."""
    n, first = arm.n, 1 if arm.params.base_yaw else 0
    theta = np.zeros((2, n))
    theta[:, first:] = arm.link_angle_matrix        # absolute planar angles θ = T q
    out = {}
    if first:
        out[actuated[0]] = tuple(np.eye(n)[0])
    out[actuated[first]] = tuple(np.eye(n)[first])
    out[actuated[first + 1]] = tuple(np.eye(n)[first + 1])
    if arm.params.kind == "parallel_drive":
        out["crank_pin"] = tuple(theta[0] - theta[1])
        out["elbow"] = tuple(theta[1] - theta[0])
    elif arm.params.kind == "belt_2r":
        out["belt_pin"] = tuple(theta[0] - theta[1])
        out["elbow"] = tuple(theta[1] - theta[0])
    return out


def parse_loop_closures(urdf_text: str) -> tuple[LoopClosure, ...]:
    """Read the ``<loop_joint>`` elements back from a generated URDF."""
    root = ET.fromstring(urdf_text)
    out = []
    for el in root.findall("loop_joint"):
        parent, child, axis = el.find("parent"), el.find("child"), el.find("axis")
        out.append(LoopClosure(el.get("name"), parent.get("link"), child.get("link"),
                               tuple(float(v) for v in parent.get("xyz").split()),
                               tuple(float(v) for v in child.get("xyz").split()),
                               tuple(float(v) for v in axis.get("xyz").split())))
    return tuple(out)
