"""The arm's linkage in PyBullet: the generated URDF, its loop closures, end stops, torque I/O.

PyBullet is the rigid-body integrator only; drives, sensors and time live elsewhere. Facts about
PyBullet this module relies on (docs/RUNTIME_NOTES.md §6, and checked in the tests):
- default velocity motors hold every joint until disabled (maxForce 0);
- multibody links get a default linear/angular damping of 0.04, which is not in the arm model;
- constraint pivots are given in the link's *centre-of-mass* frame, not the URDF link frame;
- the loop closure holds (5e-4 mm at worst over the 60 s aggressive test; 0.06 mm with
  PyBullet's solver defaults) only if the constraint's maxForce exceeds the loop's peak force;
- the constraint solver (projected Gauss-Seidel) stops as soon as its squared residual falls
  below ``solverResidualThreshold``, 1e-7 by default, an absolute figure: at 0.2 ms steps the
  impulses are so small that it stops after a sweep or two, and the per-step accelerations came
  out several rad/s² wrong (alternating about the right mean), the fixture's reading up to 1 Nm;
- the pin's rows converge slowly near the ends of the elbow's range, where the parallelogram
  flattens: inner sweeps over the joint rows (``numNonContactInnerIterations``) buy far more there
  than outer ones (MechanismConfig);
- the solver keeps no warm start across steps or resets: the first step after a reset does not
  depend on what ran before;
- PyBullet's transform helpers (multiplyTransforms, invertTransform) return float32: loop pivots
  computed with them left the pin ~1e-8 m open at every reset, and the constraint's error
  correction closing it within ~20 steps made up to 1.5 rad/s² of spurious acceleration;
- fixed links folded into their carriers halve the step cost; the URDF generator does the merge
  (``merge_fixed``) because PyBullet's own URDF_MERGE_FIXED_LINKS drops the parallel-axis terms
  (the base inertia came out half the model's);
- a rigid joint limit stopping a link within one step fights the loop closure (the pin opens by
  ~0.1 mm at each impact), so the joint ranges end in stiff spring-damper stops, as the bumpers of
  a real arm do, with PyBullet's rigid limits moved out as a backstop only.
"""
from __future__ import annotations

import math
import operator
import tempfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pybullet

from ddarm_description import ArmModel
from ddarm_description.urdf import UrdfModel, generate_urdf


def _rotation(quaternion) -> np.ndarray:
    """Rotation matrix of a unit quaternion (x, y, z, w), in double precision: PyBullet's own
    transform helpers (multiplyTransforms, invertTransform) round their results to float32."""
    x, y, z, w = (float(v) for v in quaternion)
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                     [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                     [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])


@dataclass(frozen=True)
class MechanismConfig:
    """Physics settings. Times in s, forces in N."""
    physics_dt_s: float = 0.0002
    solver_iterations: int = 10
    """PyBullet's numSolverIterations: outer sweeps of the constraint solver over every row."""
    constraint_inner_iterations: int = 5
    """PyBullet's numNonContactInnerIterations: sweeps over the joint rows (loop pin, fixture,
    motors, backstop limits) within each outer sweep. 10 × 5 keeps every step's accelerations
    within 0.02 rad/s² of the arm model over the whole workspace (that at the elbow range's very
    ends; ~1e-4 rad/s² away from them), and a locked fixture's reading within 0.003 Nm from the
    first tick (0.02 Nm at the ends). Running every sweep, 20 × 1 left up to 4 rad/s² near the
    ends, 100 × 1 0.01 rad/s² but at 26 µs a step against 15, 10 × 4 0.08 rad/s²
    (bench/solver_settings.py)."""
    solver_residual_threshold: float = 1.0e-16
    """PyBullet's solverResidualThreshold: the solver stops once an outer sweep's squared impulse
    change, summed over the rows, falls below it. An absolute figure, so it bounds the
    acceleration error absolutely, about √threshold / (inertia · dt): 1e-16 leaves ~1e-4 rad/s²
    at 0.2 ms (measured; 1e-12 0.03), while letting well-conditioned configurations stop after a
    few sweeps: +1 µs per step over PyBullet's defaults, where 0 (every sweep, always) costs
    +5 µs for the same worst case. PyBullet's default, 1e-7, stopped after a sweep or two:
    errors of several rad/s². The worst case at the elbow range's ends, set by the sweeps, is the
    same at 0.02-1 ms steps."""
    loop_max_force_n: float = 1.0e6
    """Above the loop's peak force in any motion (an end-stop impact at full speed loads the pin
    with ~1e5 N); a lower cap lets the loop open."""
    fixture_max_torque_nm: float = 1.0e4
    """Holding torque of the calibration fixture (joint lock), well above every motor's peak."""
    stop_stiffness_nm_per_rad: float = 2.0e5
    """End-stop bumper stiffness: a full-speed impact penetrates about 1°."""
    stop_damping_nm_s_per_rad: float = 1.5e3
    """End-stop damping, near critical for the joints' inertias (0.8-5 kg m²)."""
    backstop_margin_rad: float = math.radians(10.0)
    gui: bool = False

    def validate(self) -> None:
        if not (math.isfinite(self.physics_dt_s) and 1e-6 <= self.physics_dt_s <= 0.01):
            raise ValueError(f"physics_dt_s must be in [1e-6, 0.01] s, got {self.physics_dt_s}")
        if self.solver_iterations < 10:
            raise ValueError(f"solver_iterations must be >= 10 (the loop opens below), got {self.solver_iterations}")
        if self.constraint_inner_iterations < 1:
            raise ValueError(f"constraint_inner_iterations must be >= 1, got {self.constraint_inner_iterations}")
        if not (math.isfinite(self.solver_residual_threshold) and self.solver_residual_threshold >= 0.0):
            raise ValueError(f"solver_residual_threshold must be finite and >= 0, got {self.solver_residual_threshold}")
        for name in ("loop_max_force_n", "fixture_max_torque_nm", "stop_stiffness_nm_per_rad",
                     "stop_damping_nm_s_per_rad", "backstop_margin_rad"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0):
                raise ValueError(f"{name} must be finite and > 0, got {value}")


class Mechanism:
    """One arm in its own PyBullet client. Joint vectors follow ``arm.joint_names``."""

    def __init__(self, arm: ArmModel, config: MechanismConfig | None = None):
        self.arm = arm
        self.config = config or MechanismConfig()
        self.config.validate()
        self.urdf: UrdfModel = generate_urdf(arm, merge_fixed=True)
        self.client = pybullet.connect(pybullet.GUI if self.config.gui else pybullet.DIRECT)
        try:
            self._load()
        except Exception:
            pybullet.disconnect(self.client)
            raise

    def _load(self) -> None:
        c = self.client
        pybullet.setGravity(0.0, 0.0, -self.arm.gravity, physicsClientId=c)
        # engine-wide settings: they last for the client's life, resets included
        pybullet.setPhysicsEngineParameter(fixedTimeStep=self.config.physics_dt_s,
                                           numSolverIterations=self.config.solver_iterations,
                                           numNonContactInnerIterations=self.config.constraint_inner_iterations,
                                           solverResidualThreshold=self.config.solver_residual_threshold,
                                           numSubSteps=0, physicsClientId=c)
        with tempfile.TemporaryDirectory() as tmp:
            path = self.urdf.write(Path(tmp) / f"{self.arm.name}.urdf")
            self.body = pybullet.loadURDF(
                str(path), useFixedBase=True,
                flags=pybullet.URDF_USE_INERTIA_FROM_FILE, physicsClientId=c)
        count = pybullet.getNumJoints(self.body, physicsClientId=c)
        infos = [pybullet.getJointInfo(self.body, i, physicsClientId=c) for i in range(count)]
        self._joint_index = {info[1].decode(): i for i, info in enumerate(infos)}
        self._link_index = {info[12].decode(): i for i, info in enumerate(infos)}
        self._revolute = [i for i, info in enumerate(infos) if info[2] == pybullet.JOINT_REVOLUTE]
        self.actuated = [self._joint_index[name] for name in self.urdf.actuated_joints]
        for link in [-1] + list(range(count)):
            pybullet.changeDynamics(self.body, link, linearDamping=0.0, angularDamping=0.0,
                                    jointDamping=0.0, physicsClientId=c)
        margin = self.config.backstop_margin_rad
        for i in self._revolute:
            lower, upper = infos[i][8], infos[i][9]
            pybullet.changeDynamics(self.body, i, jointLowerLimit=lower - margin, jointUpperLimit=upper + margin,
                                    physicsClientId=c)
        pybullet.setJointMotorControlArray(self.body, self._revolute, pybullet.VELOCITY_CONTROL,
                                           forces=[0.0] * len(self._revolute), physicsClientId=c)
        self._closures = []
        for closure in self.urdf.loop_closures:
            parent, child = self._link_index[closure.parent], self._link_index[closure.child]
            cid = pybullet.createConstraint(
                self.body, parent, self.body, child, pybullet.JOINT_POINT2POINT, [0.0, 0.0, 0.0],
                self._in_com_frame(parent, closure.parent_xyz), self._in_com_frame(child, closure.child_xyz),
                physicsClientId=c)
            pybullet.changeConstraint(cid, maxForce=self.config.loop_max_force_n, physicsClientId=c)
            self._closures.append((cid, parent, child, closure.parent_xyz, closure.child_xyz))
        self._tip_parent = self._link_index[self.urdf.tip_parent]
        self._locked = np.zeros(self.arm.n, dtype=bool)
        self._any_locked = False
        rel = self.arm.params.relative_limits_rad
        self._relative_limits = rel
        # generalised direction of the relative (forearm vs upper arm) angle in joint space
        self._relative_row = self.urdf.joint_map.get("elbow")
        self._lower, self._upper = self.arm.lower.tolist(), self.arm.upper.tolist()
        self._elbow = self._joint_index.get("elbow")
        self._torque_joints = self.actuated + ([self._elbow] if self._elbow is not None else [])
        # Dry friction as PyBullet's joint motor at zero target speed with the friction torque as
        # its force limit: the solver then holds a joint at rest against any smaller torque
        # (stiction) and opposes motion with exactly that torque, which a torque formula cannot at
        # a 0.2 ms step without chattering. The fixture uses the same motor (set_locked).
        self._coulomb = [j.coulomb_friction_nm for j in self.arm.params.joints]
        self._viscous = [j.viscous_friction_nm_s_per_rad for j in self.arm.params.joints]
        self._has_viscous = any(self._viscous)
        pybullet.setJointMotorControlArray(self.body, self.actuated, pybullet.VELOCITY_CONTROL,
                                           targetVelocities=[0.0] * self.arm.n, forces=self._coulomb,
                                           physicsClientId=c)
        self._q, self._qd = (v.tolist() for v in self.state())

    def _in_com_frame(self, link: int, xyz) -> list[float]:
        """A point given in the URDF link frame, expressed in PyBullet's COM frame of that link."""
        info = pybullet.getDynamicsInfo(self.body, link, physicsClientId=self.client)
        return (_rotation(info[4]).T @ (np.asarray(xyz, float) - np.asarray(info[3], float))).tolist()

    # ------------------------------------------------------------------ state
    def reset(self, q, qd=None) -> None:
        """Place the closed chain at joint vector q (rad), velocities qd (rad/s, default 0)."""
        q = np.asarray(q, float)
        qd = np.zeros(self.arm.n) if qd is None else np.asarray(qd, float)
        if (q.shape != (self.arm.n,) or qd.shape != (self.arm.n,)
                or not (np.all(np.isfinite(q)) and np.all(np.isfinite(qd)))):
            raise ValueError(f"reset needs finite joint vectors of length {self.arm.n}")
        angles = self.urdf.joint_positions(q)
        rates = self.urdf.joint_positions(qd)       # the map is linear, so it maps rates too
        for name, angle in angles.items():
            pybullet.resetJointState(self.body, self._joint_index[name], angle, rates[name],
                                     physicsClientId=self.client)
        self._q, self._qd = (v.tolist() for v in self.state())

    def state(self) -> tuple[np.ndarray, np.ndarray]:
        """Joint positions (rad) and velocities (rad/s) of the actuated joints."""
        states = pybullet.getJointStates(self.body, self.actuated, physicsClientId=self.client)
        return np.array([s[0] for s in states]), np.array([s[1] for s in states])

    def fixture_torques(self) -> np.ndarray:
        """Torque (Nm) each locked joint's fixture is exerting (0 for free joints)."""
        if not self._any_locked:
            return np.zeros(self.arm.n)
        states = pybullet.getJointStates(self.body, self.actuated, physicsClientId=self.client)
        return np.where(self._locked, [s[3] for s in states], 0.0)

    def tip_position(self) -> np.ndarray:
        state = pybullet.getLinkState(self.body, self._tip_parent, computeForwardKinematics=True,
                                      physicsClientId=self.client)
        return np.array(pybullet.multiplyTransforms(state[4], state[5], list(self.urdf.tip_xyz), [0, 0, 0, 1])[0])

    def _stop(self, over: float, rate: float) -> float:
        """Spring-damper bumper torque; damping only while moving further in, so it never pulls."""
        torque = -self.config.stop_stiffness_nm_per_rad * over
        if over * rate > 0.0:
            torque -= self.config.stop_damping_nm_s_per_rad * rate
        return torque

    def stop_torques(self, q, qd) -> list[float]:
        """End-stop torques (Nm) on the actuated joints; plain floats, as this runs every step."""
        out = []
        for angle, rate, lo, hi in zip(q, qd, self._lower, self._upper):
            over = angle - lo if angle < lo else (angle - hi if angle > hi else 0.0)
            out.append(self._stop(over, rate) if over else 0.0)
        return out

    def elbow_stop_torque(self, q, qd) -> float:
        """Torque (Nm) of the bumper between forearm and upper arm, applied at the elbow pin itself:
        applied at the motors instead, it would have to pass through the loop's pin."""
        if self._relative_row is None or self._relative_limits is None:
            return 0.0
        rel = sum(map(operator.mul, self._relative_row, q))
        lo, hi = self._relative_limits
        over = rel - lo if rel < lo else (rel - hi if rel > hi else 0.0)
        return self._stop(over, sum(map(operator.mul, self._relative_row, qd))) if over else 0.0

    def loop_closure_error_m(self) -> float:
        """Largest distance between the two halves of a cut pin (m); 0 for a serial arm."""
        worst = 0.0
        for _, parent, child, parent_xyz, child_xyz in self._closures:
            points = []
            for link, xyz in ((parent, parent_xyz), (child, child_xyz)):
                s = pybullet.getLinkState(self.body, link, computeForwardKinematics=True, physicsClientId=self.client)
                points.append(pybullet.multiplyTransforms(s[4], s[5], list(xyz), [0, 0, 0, 1])[0])
            worst = max(worst, float(np.linalg.norm(np.subtract(points[0], points[1]))))
        return worst

    # ------------------------------------------------------------------ inputs
    def set_locked(self, joint: int, locked: bool, velocity_rad_s: float = 0.0) -> None:
        """Calibration fixture: hold a joint at ``velocity_rad_s`` (0: still; otherwise it turns the
        shaft like a dynamometer) with up to ``fixture_max_torque_nm``."""
        if not math.isfinite(velocity_rad_s):
            raise ValueError(f"fixture velocity must be finite, got {velocity_rad_s}")
        self._locked[joint] = locked
        self._any_locked = bool(self._locked.any())
        pybullet.setJointMotorControl2(self.body, self.actuated[joint], pybullet.VELOCITY_CONTROL,
                                       targetVelocity=float(velocity_rad_s) if locked else 0.0,
                                       force=self.config.fixture_max_torque_nm if locked else self._coulomb[joint],
                                       physicsClientId=self.client)

    def step(self, joint_torques, tip_force_n=None) -> tuple[list[float], list[float]]:
        """Advance one physics step with motor torques (Nm) on the actuated joints (end-stop and
        joint-friction torques are added here) and an optional force (N, world frame) at the tip.
        Returns the joint positions (rad) and velocities (rad/s) after the step, as lists: this
        is the inner loop, where numpy's per-call cost on 3-vectors dominates."""
        q, qd = self._q, self._qd
        torques = [float(a) + b for a, b in zip(joint_torques, self.stop_torques(q, qd))]
        if self._has_viscous:
            torques = [t - v * rate for t, v, rate in zip(torques, self._viscous, qd)]
        if self._elbow is not None:
            torques.append(self.elbow_stop_torque(q, qd))
        pybullet.setJointMotorControlArray(self.body, self._torque_joints, pybullet.TORQUE_CONTROL,
                                           forces=torques, physicsClientId=self.client)
        if tip_force_n is not None:
            pybullet.applyExternalForce(self.body, self._tip_parent, list(tip_force_n), self.tip_position().tolist(),
                                        pybullet.WORLD_FRAME, physicsClientId=self.client)
        pybullet.stepSimulation(physicsClientId=self.client)
        states = pybullet.getJointStates(self.body, self.actuated, physicsClientId=self.client)
        self._q, self._qd = [s[0] for s in states], [s[1] for s in states]
        return self._q, self._qd

    def close(self) -> None:
        if self.client is not None and pybullet.isConnected(self.client):
            pybullet.disconnect(self.client)
        self.client = None

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
