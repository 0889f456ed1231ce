"""Kinematics and dynamics of a parameter set: bodies, FK/IK, Jacobians, G(q), gravity.

Every arm is a base pivot with two absolute planar link angles ``θ = T q_planar`` (T = identity
except for the serial arm, whose second joint is relative), optionally turned by a base yaw.
Each rigid body's mass centre is a sum of ``length · e(θ_k + φ)`` terms in the plane (φ = 0 along
a link, π/2 across it) plus a constant offset, and its orientation follows one planar angle (or
none), so the closed parallelogram is described by independent coordinates and G(q) is the closed
chain's joint-space inertia.

Frames: the *mechanism frame* has x radial, y lateral (the planar joint axes), z up; a positive
planar angle turns x towards z, i.e. a rotation about -y. A tilted shoulder
(``shoulder_axis_tilt_rad``, ε) turns everything that moves with a planar link by Rx(ε) about
the shoulder pivot (0, 0, h): the plane of motion and the joint axis (0, cos ε, sin ε) with it.
Horizontal-plane arms are the same mechanism turned by R0 = Rx(-90°), so their plane coordinates
are world (x, y) and gravity lies along the joint axes. A body frame has x along its link, y along the joint axis.
"""
from __future__ import annotations

import itertools
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .errors import ParameterError, UnreachableError
from .motors import MotorCatalogue, load_catalogue
from .params import ArmParameters, load_arm_parameters

_COMPLEX_STEP = 1e-30
PAYLOAD_RADIUS_M = 0.02


@dataclass(frozen=True)
class Body:
    """A rigid body of the arm: mass, mass-centre expression and centroidal inertia."""
    name: str
    link: str                                # the URDF link that carries this body
    mass_kg: float
    terms: tuple[tuple[int, float, float], ...]  # planar mass centre = Σ length · e(θ[index] + phase)
    offset_m: tuple[float, float, float]     # constant part in the mechanism frame, before yaw
    orientation: int | None                  # planar angle the body turns with; None: only yaw
    inertia_kg_m2: np.ndarray                # 3x3, body frame (x along link, y joint axis)


def _rot_pitch(theta):
    """Rotation about -y by theta (mechanism convention), complex-safe."""
    c, s = np.cos(theta), np.sin(theta)
    z, o = 0 * c, 0 * c + 1
    return np.array([[c, z, -s], [z, o, z], [s, z, c]])


def _rot_roll(angle):
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def _rot_yaw(alpha):
    c, s = np.cos(alpha), np.sin(alpha)
    z, o = 0 * c, 0 * c + 1
    return np.array([[c, -s, z], [s, c, z], [z, z, o]])


_R0 = {"vertical": np.eye(3), "horizontal": np.array([[1.0, 0, 0], [0, 0, 1.0], [0, -1.0, 0]])}


def _shell_inertia(mass: float, outer_radius: float, length: float) -> np.ndarray:
    """Stator as a thick ring (inner radius 0.6 of outer) with its axis along body y."""
    inner = 0.6 * outer_radius
    axial = 0.5 * mass * (outer_radius ** 2 + inner ** 2)
    transverse = mass * (3.0 * (outer_radius ** 2 + inner ** 2) + length ** 2) / 12.0
    return np.diag([transverse, axial, transverse])


class ArmModel:
    """Model math of one parameter set. All methods take joint vectors in rad (and rad/s)."""

    def __init__(self, params: ArmParameters, catalogue: MotorCatalogue | None = None,
                 payload_kg: float = 0.0):
        if not math.isfinite(payload_kg) or payload_kg < 0.0:
            raise ValueError(f"payload mass must be finite and >= 0 kg, got {payload_kg}")
        self.params = params
        self.payload_kg = float(payload_kg)
        self.catalogue = (catalogue if catalogue is not None else
                          load_catalogue(overrides=params.catalogue_overrides, overrides_source=params.source))
        self.n = len(params.joints)
        self.joint_names = params.joint_names
        self.lower = np.array([j.lower_rad for j in params.joints])
        self.upper = np.array([j.upper_rad for j in params.joints])
        self.gravity = params.gravity_m_s2
        self._yaw = params.base_yaw
        self._r0 = _R0[params.plane]
        self._tilt = _rot_roll(params.shoulder_axis_tilt_rad)
        # the servos evaluate G and gravity every tick: an untilted arm skips the identity products
        self._tilted = params.shoulder_axis_tilt_rad != 0.0
        self._pivot = np.array([0.0, 0.0, params.shoulder_height_m])
        self._planar_axis = self._shoulder(np.array([0.0, -1.0, 0.0]))
        self._transform = (np.array([[1.0, 0.0], [1.0, 1.0]]) if params.kind == "serial_2r"
                           else np.eye(2))
        self.bodies, self._tip_terms, self._tip_offset = self._build_bodies()
        for j in params.joints:
            if j.motor is not None:
                self.catalogue.motor(j.motor)

    @classmethod
    def from_params(cls, params: ArmParameters, catalogue: MotorCatalogue | None = None,
                    payload_kg: float = 0.0) -> ArmModel:
        return cls(params, catalogue, payload_kg)

    @property
    def name(self) -> str:
        return self.params.name

    @property
    def link_angle_matrix(self) -> np.ndarray:
        """T with absolute planar link angles θ = T q_planar (identity unless q2 is relative)."""
        return self._transform.copy()

    # ------------------------------------------------------------------ bodies
    def _build_bodies(self):
        p = self.params
        h = p.shoulder_height_m
        bodies: list[Body] = []

        def link_body(role, terms, orientation, carrier=None):
            link = p.role(role)
            if link is None:
                return None
            # (index, length) along a link; the link's own mass centre may also sit across its axis
            terms = [(index, length, 0.0) for index, length in terms]
            if link.com_normal_m:
                terms.append((orientation, link.com_normal_m, 0.5 * math.pi))
            bodies.append(Body(link.name, carrier or link.name, link.mass_kg, tuple(terms),
                               (0.0, link.lateral_m, h), orientation, link.inertia_tensor()))
            return link

        if p.kind == "parallel_drive":
            up, cr = p.role("upper_arm"), p.role("crank")
            link_body("upper_arm", [(0, up.com_m)], 0)
            link_body("crank", [(1, cr.com_m)], 1)
            link_body("coupler", [(1, cr.length_m), (0, p.role("coupler").com_m)], 0)
            if p.role("counter_coupler") is not None:
                # rigid with the coupler, so the coupler's URDF link carries it
                link_body("counter_coupler", [(1, cr.length_m), (0, -p.role("counter_coupler").com_m)], 0,
                          carrier=p.role("coupler").name)
            fa = link_body("forearm", [(0, up.length_m), (1, p.role("forearm").com_m)], 1)
            tip_terms = ((0, up.length_m, 0.0), (1, fa.length_m, 0.0))
            tip_lateral = fa.lateral_m
        else:
            prox = link_body("proximal", [(0, p.role("proximal").com_m)], 0)
            dist = link_body("distal", [(0, prox.length_m), (1, p.role("distal").com_m)], 1)
            tip_terms = ((0, prox.length_m, 0.0), (1, dist.length_m, 0.0))
            tip_lateral = dist.lateral_m

        if p.base is not None:
            bodies.append(Body(p.base.name, p.base.name, p.base.mass_kg, (), p.base.com_xyz_m, None,
                               np.diag(p.base.inertia_kg_m2)))
        base_link = p.base.name if p.base is not None else "base_link"
        planar_links = {0: (p.role("upper_arm") or p.role("proximal")).name,
                        1: (p.role("crank") or p.role("distal")).name}
        for index, joint in enumerate(p.joints):
            if joint.motor is None:
                continue
            motor = self.catalogue.motor(joint.motor)
            rotor = motor.rotor_inertia_tensor()
            if self._yaw and index == 0:
                # base motor: rotor turns with the yaw about z; its stator is on the ground
                bodies.append(Body(f"{joint.name}_rotor", base_link, motor.rotor_mass_kg, (),
                                   (0.0, 0.0, joint.motor_height_m), None, rotor[[0, 2, 1]][:, [0, 2, 1]]))
                continue
            planar = index - (1 if self._yaw else 0)
            offset = (0.0, joint.motor_lateral_m, h)
            bodies.append(Body(f"{joint.name}_rotor", planar_links[planar], motor.rotor_mass_kg, (),
                               offset, planar, rotor))
            if not self._yaw:
                continue  # without a turntable the stators sit on the ground
            bodies.append(Body(f"{joint.name}_stator", base_link, motor.stator_mass_kg, (), offset, None,
                               _shell_inertia(motor.stator_mass_kg, 0.5 * motor.diameter_m, motor.axial_length_m)))
        tip_offset = (0.0, tip_lateral, h)
        if self.payload_kg > 0.0:
            # a compact payload fixed at the tip, turning with the distal link: a 2 cm solid sphere
            sphere = 0.4 * self.payload_kg * PAYLOAD_RADIUS_M ** 2
            bodies.append(Body("payload", "tip", self.payload_kg, tuple(tip_terms), tip_offset, 1,
                               np.eye(3) * sphere))
        return bodies, tip_terms, tip_offset

    # ------------------------------------------------------------ kinematics
    def _split(self, q):
        q = np.asarray(q)
        if q.shape != (self.n,):
            raise ValueError(f"{self.name}: joint vector must have length {self.n}, got shape {q.shape}")
        yaw = q[0] if self._yaw else 0 * q[0]
        theta = self._transform @ (q[1:] if self._yaw else q)
        return yaw, theta

    def _shoulder(self, x):
        """x (a vector or rotation in a planar link's frame) turned by the shoulder's tilt."""
        return self._tilt @ x if self._tilted else x

    def _planar_point(self, terms, offset, theta, tilted=True):
        """Mechanism-frame point (before yaw); ``tilted`` for a point that moves with a planar link."""
        point = np.array(offset, dtype=theta.dtype)
        for index, length, phase in terms:
            angle = theta[index] + phase
            point = point + length * np.array([np.cos(angle), 0 * angle, np.sin(angle)])
        return self._pivot + self._tilt @ (point - self._pivot) if tilted and self._tilted else point

    def _point_jacobian(self, terms, offset, q, tilted=True):
        """World position (3,) and its Jacobian (3, n) of a point given by planar terms."""
        yaw, theta = self._split(q)
        rz = _rot_yaw(yaw)
        local = self._planar_point(terms, offset, theta, tilted)
        jac = np.zeros((3, self.n), dtype=local.dtype)
        first = 1 if self._yaw else 0
        if self._yaw:
            jac[:, 0] = np.array([-local[1], local[0], 0 * local[0]]) @ rz.T
        for index, length, phase in terms:
            angle = theta[index] + phase
            d = length * np.array([-np.sin(angle), 0 * angle, np.cos(angle)])
            if tilted:
                d = self._shoulder(d)
            jac[:, first:] += np.outer(rz @ d, self._transform[index])
        return self._r0 @ rz @ local, self._r0 @ jac

    def body_pose(self, body: Body, q):
        """Rotation (3x3, body to world) and mass-centre position (3,) of one body."""
        yaw, theta = self._split(q)
        rz = _rot_yaw(yaw)
        tilted = body.orientation is not None
        rot = rz @ self._shoulder(_rot_pitch(theta[body.orientation])) if tilted else rz
        return self._r0 @ rot, self._r0 @ rz @ self._planar_point(body.terms, body.offset_m, theta, tilted)

    def tip_position(self, q) -> np.ndarray:
        """Tip position in the world frame (m)."""
        return self._point_jacobian(self._tip_terms, self._tip_offset, q)[0]

    def tip_jacobian(self, q) -> np.ndarray:
        """d(tip)/dq, shape (3, n), m/rad."""
        return self._point_jacobian(self._tip_terms, self._tip_offset, q)[1]

    def tip_bias_acceleration(self, q, qd) -> np.ndarray:
        """J̇ q̇ (m/s²): the tip acceleration at zero joint acceleration."""
        q, qd = np.asarray(q, float), np.asarray(qd, float)
        jq = self.tip_jacobian(q + 1j * _COMPLEX_STEP * qd)
        return (jq.imag / _COMPLEX_STEP) @ qd

    def _plane_rows(self) -> list[int]:
        if self.n != 2:
            raise ValueError(f"{self.name}: planar tip coordinates exist only for 2-dof planar arms")
        return [0, 1] if self.params.plane == "horizontal" else [0, 2]

    def tip_position_planar(self, q) -> np.ndarray:
        """Tip in plane coordinates (m): world (x, y) for horizontal arms, (x, z) for vertical."""
        return self.tip_position(q)[self._plane_rows()]

    def tip_jacobian_planar(self, q) -> np.ndarray:
        return self.tip_jacobian(q)[self._plane_rows()]

    def tip_bias_acceleration_planar(self, q, qd) -> np.ndarray:
        return self.tip_bias_acceleration(q, qd)[self._plane_rows()]

    # -------------------------------------------------------------- dynamics
    def _body_jacobians(self, q):
        yaw, theta = self._split(q)
        rz = _rot_yaw(yaw)
        first = 1 if self._yaw else 0
        out = []
        for body in self.bodies:
            _, jv = self._point_jacobian(body.terms, body.offset_m, q, tilted=body.orientation is not None)
            jw = np.zeros((3, self.n), dtype=jv.dtype)
            if self._yaw:
                jw[:, 0] = self._r0 @ np.array([0.0, 0.0, 1.0])
            rot = rz
            if body.orientation is not None:
                rot = rz @ self._shoulder(_rot_pitch(theta[body.orientation]))
                jw[:, first:] += np.outer(self._r0 @ rz @ self._planar_axis,
                                          self._transform[body.orientation])
            out.append((jv, jw, self._r0 @ rot))
        return out

    def inertia_matrix(self, q) -> np.ndarray:
        """Joint-space inertia G(q) of the closed chain (kg m²), symmetric n x n."""
        q = np.asarray(q)
        g = np.zeros((self.n, self.n), dtype=np.result_type(q.dtype, float))
        for body, (jv, jw, rot) in zip(self.bodies, self._body_jacobians(q)):
            inertia_world = rot @ body.inertia_kg_m2 @ rot.T
            g = g + body.mass_kg * jv.T @ jv + jw.T @ inertia_world @ jw
        return g

    def inertia_derivative(self, q) -> np.ndarray:
        """∂G_ij/∂q_k as an (n, n, n) array indexed [i, j, k] (complex step: exact to rounding)."""
        q = np.asarray(q, float)
        out = np.empty((self.n, self.n, self.n))
        for k in range(self.n):
            dq = np.zeros(self.n)
            dq[k] = _COMPLEX_STEP
            out[:, :, k] = self.inertia_matrix(q + 1j * dq).imag / _COMPLEX_STEP
        return out

    def christoffel(self, q) -> np.ndarray:
        """Γ_ijk = ½(∂G_ij/∂q_k + ∂G_ik/∂q_j - ∂G_jk/∂q_i), so c_i = Σ Γ_ijk q̇_j q̇_k."""
        d = self.inertia_derivative(q)
        return 0.5 * (d + d.transpose(0, 2, 1) - d.transpose(2, 0, 1))

    def coriolis(self, q, qd) -> np.ndarray:
        """Centrifugal and Coriolis joint torques c(q, q̇) (Nm)."""
        qd = np.asarray(qd, float)
        return np.einsum("ijk,j,k->i", self.christoffel(q), qd, qd)

    def gravity_torque(self, q) -> np.ndarray:
        """τ_g = ∂V/∂q with V = Σ m g z (Nm); the dynamics read G q̈ + c + τ_g = τ."""
        tau = np.zeros(self.n)
        for body, (jv, _, _) in zip(self.bodies, self._body_jacobians(np.asarray(q, float))):
            tau += body.mass_kg * self.gravity * jv[2]
        return tau

    def forward_dynamics(self, q, qd, tau) -> np.ndarray:
        """Joint accelerations (rad/s²) for joint torques tau (Nm)."""
        rhs = np.asarray(tau, float) - self.coriolis(q, qd) - self.gravity_torque(q)
        return np.linalg.solve(self.inertia_matrix(np.asarray(q, float)), rhs)

    def motor_constants(self) -> np.ndarray:
        """Motor constant k_m (Nm/√W) per joint: the joint's own value, else its catalogue motor's."""
        out = []
        for j in self.params.joints:
            if j.motor_constant_nm_per_sqrt_w is not None:
                out.append(j.motor_constant_nm_per_sqrt_w)
            elif j.motor is not None:
                out.append(self.catalogue.motor(j.motor).motor_constant_nm_per_sqrt_w)
            else:
                raise ParameterError(self.params.source, f"joints.{j.name}",
                                     "no motor and no motor_constant_nm_per_sqrt_w")
        return np.array(out)

    def nominal_configuration(self) -> np.ndarray:
        """Mid-range of every joint (rad): where the simulator starts by default and the servos'
        unscheduled gains are designed. Raises ValueError when it violates the relative limit
        (then a start configuration must be given)."""
        q = 0.5 * (self.lower + self.upper)
        if not self.within_limits(q):
            raise ValueError(f"{self.name}: the joint mid-ranges {q.tolist()} violate the relative limits")
        return q

    def joint_motors(self, joints=None) -> dict:
        """The catalogue motor (``MotorSpec``) of each named joint (default: every joint); a name the
        arm does not have, or a joint without a catalogue motor, raises ValueError naming it."""
        by_name = {j.name: j for j in self.params.joints}
        joints = tuple(by_name) if joints is None else tuple(joints)
        unknown = [j for j in joints if j not in by_name]
        if unknown:
            raise ValueError(f"arm {self.name} has no joint {unknown} (joints: {list(by_name)})")
        missing = [j for j in joints if by_name[j].motor is None]
        if missing:
            raise ValueError(f"arm {self.name}: joint {missing} has no catalogue motor")
        return {j: self.catalogue.motor(by_name[j].motor) for j in joints}

    # ------------------------------------------------------------------- limits
    def relative_angle(self, q) -> float:
        """θ_b - θ_a: forearm (or distal link) angle relative to the upper arm (rad)."""
        _, theta = self._split(np.asarray(q, float))
        return float(theta[1] - theta[0])

    def within_limits(self, q, tol: float = 1e-9) -> bool:
        q = np.asarray(q, float)
        if q.shape != (self.n,) or not np.all(np.isfinite(q)):
            return False
        if np.any(q < self.lower - tol) or np.any(q > self.upper + tol):
            return False
        rel = self.params.relative_limits_rad
        if rel is not None:
            r = self.relative_angle(q)
            if r < rel[0] - tol or r > rel[1] + tol:
                return False
        return True

    def _wraps_into(self, angle: float, index: int) -> list[float]:
        """Every angle + 2πk inside the limits of joint ``index`` (ranges may exceed 2π)."""
        lo, hi = self.lower[index], self.upper[index]
        k = math.ceil((lo - angle) / (2 * math.pi) - 1e-12)
        out = []
        while angle + 2 * math.pi * k <= hi + 1e-12:
            out.append(angle + 2 * math.pi * k)
            k += 1
        return out

    # ---------------------------------------------------------- inverse kinematics
    def inverse_kinematics(self, target) -> list[np.ndarray]:
        """All joint solutions placing the tip at ``target`` (world m; 2-vector in plane coords
        for planar arms, 3-vector for base-yaw arms) inside the joint limits, best first.

        Raises UnreachableError when none exists.
        """
        target = np.asarray(target, float)
        if not np.all(np.isfinite(target)):
            raise UnreachableError(f"{self.name}: target must be finite, got {target}")
        (_, l1, _), (_, l2, _) = self._tip_terms
        lateral, height = self._tip_offset[1], self._tip_offset[2]
        if self._yaw:
            if target.shape != (3,):
                raise ValueError(f"{self.name}: a tip target is a 3-vector (x, y, z), got {target.shape}")
            rho2 = target[0] ** 2 + target[1] ** 2
            # in the (tilted) plane: height above the pivot fixes w, and with it the lateral offset
            c, s = self._tilt[1, 1], self._tilt[2, 1]
            w = (target[2] - height - lateral * s) / c
            lateral_tilted = lateral * c - w * s
            if rho2 < lateral_tilted ** 2:
                raise UnreachableError(f"{self.name}: target {target} is inside the lateral offset "
                                       f"({abs(lateral_tilted):.4f} m) of the arm plane")
            radial = math.sqrt(rho2 - lateral_tilted ** 2)
            planar_targets = []
            for u in (radial, -radial):
                yaw = math.atan2(target[1], target[0]) - math.atan2(lateral_tilted, u)
                planar_targets.append((yaw, u, w))
        else:
            if target.shape != (2,):
                raise ValueError(f"{self.name}: a planar tip target is a 2-vector, got {target.shape}")
            if self.params.plane == "vertical":
                planar_targets = [(None, target[0], target[1] - height)]
            else:
                planar_targets = [(None, target[0], target[1])]
        solutions = []
        for yaw, u, w in planar_targets:
            d2 = u * u + w * w
            cos_rel = (d2 - l1 * l1 - l2 * l2) / (2 * l1 * l2)
            if cos_rel > 1 + 1e-12 or cos_rel < -1 - 1e-12:
                continue
            for sign in (1.0, -1.0):
                rel = sign * math.acos(min(1.0, max(-1.0, cos_rel)))
                theta_a = math.atan2(w, u) - math.atan2(l2 * math.sin(rel), l1 + l2 * math.cos(rel))
                theta = np.array([theta_a, theta_a + rel])
                q_planar = np.linalg.solve(self._transform, theta)
                q = np.concatenate([[yaw], q_planar]) if self._yaw else q_planar
                for candidate in itertools.product(*(self._wraps_into(float(a), i) for i, a in enumerate(q))):
                    candidate = np.array(candidate)
                    if self.within_limits(candidate) and not any(np.allclose(candidate, s) for s in solutions):
                        solutions.append(candidate)
        if not solutions:
            raise UnreachableError(f"{self.name}: target {target.tolist()} is out of reach within "
                                   f"the joint limits")
        return solutions


def load_arm(name_or_path: str | Path, catalogue: MotorCatalogue | None = None,
             payload_kg: float = 0.0) -> ArmModel:
    """Load a parameter set by name (see ``list_arms()``) or YAML path into an ArmModel,
    optionally with a point payload (kg) at the tip."""
    return ArmModel(load_arm_parameters(name_or_path), catalogue, payload_kg)
