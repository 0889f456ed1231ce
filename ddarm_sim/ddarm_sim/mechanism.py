"""The arm's linkage in PyBullet: the generated URDF, its loop closures, end stops, torque I/O.

PyBullet is the rigid-body integrator only; drives, sensors and time live elsewhere. Facts about
PyBullet this module relies on (docs/RUNTIME_NOTES.md §6, and checked in the tests):
- default velocity motors hold every joint until disabled (maxForce 0);
- multibody links get a default linear/angular damping of 0.04, which is not in the arm model;
- constraint pivots are given in the link's *centre-of-mass* frame, not the URDF link frame;
- the loop closure holds to ~1e-3 mm with >= 20 solver iterations only if the constraint's
  maxForce exceeds the loop's peak force;
- fixed links folded into their carriers halve the step cost; the URDF generator does the merge
  (``merge_fixed``) because PyBullet's own URDF_MERGE_FIXED_LINKS drops the parallel-axis terms
  (the base inertia came out half the model's);
- a rigid joint limit stopping a link within one step fights the loop closure (the pin opens by
  ~0.1 mm at each impact), so the joint ranges end in stiff spring-damper stops, as the bumpers of
  a real arm do, with PyBullet's rigid limits moved out as a backstop only.
"""
from __future__ import annotations

import math
import tempfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pybullet

from ddarm_description import ArmModel
from ddarm_description.urdf import UrdfModel, generate_urdf


@dataclass(frozen=True)
class MechanismConfig:
    """Physics settings. Times in s, forces in N."""
    physics_dt_s: float = 0.0002
    solver_iterations: int = 20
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
        pybullet.setPhysicsEngineParameter(fixedTimeStep=self.config.physics_dt_s,
                                           numSolverIterations=self.config.solver_iterations,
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
        rel = self.arm.params.relative_limits_rad
        self._relative_limits = rel
        # generalised direction of the relative (forearm vs upper arm) angle in joint space
        self._relative_row = self.urdf.joint_map.get("elbow")
        self._lower, self._upper = self.arm.lower.tolist(), self.arm.upper.tolist()
        self._elbow = self._joint_index.get("elbow")
        self._torque_joints = self.actuated + ([self._elbow] if self._elbow is not None else [])
        self._q, self._qd = (v.tolist() for v in self.state())

    def _in_com_frame(self, link: int, xyz) -> list[float]:
        """A point given in the URDF link frame, expressed in PyBullet's COM frame of that link."""
        info = pybullet.getDynamicsInfo(self.body, link, physicsClientId=self.client)
        inv_pos, inv_orn = pybullet.invertTransform(info[3], info[4])
        point, _ = pybullet.multiplyTransforms(inv_pos, inv_orn, list(xyz), [0, 0, 0, 1])
        return list(point)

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
        rel = sum(c * a for c, a in zip(self._relative_row, q))
        lo, hi = self._relative_limits
        over = rel - lo if rel < lo else (rel - hi if rel > hi else 0.0)
        return self._stop(over, sum(c * a for c, a in zip(self._relative_row, qd))) if over else 0.0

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
        pybullet.setJointMotorControl2(self.body, self.actuated[joint], pybullet.VELOCITY_CONTROL,
                                       targetVelocity=float(velocity_rad_s) if locked else 0.0,
                                       force=self.config.fixture_max_torque_nm if locked else 0.0,
                                       physicsClientId=self.client)

    def step(self, joint_torques, tip_force_n=None) -> tuple[list[float], list[float]]:
        """Advance one physics step with motor torques (Nm) on the actuated joints (end-stop
        torques are added here) and an optional force (N, world frame) at the tip.
        Returns the joint positions (rad) and velocities (rad/s) after the step, as lists: this
        is the inner loop, where numpy's per-call cost on 3-vectors dominates."""
        q, qd = self._q, self._qd
        torques = [float(a) + b for a, b in zip(joint_torques, self.stop_torques(q, qd))]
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
