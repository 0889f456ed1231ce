"""The simulated arm without ROS: linkage (PyBullet), drives, sensors and thermal, tick by tick.

Time is discrete: tick k starts at ``t_k = k · steps_per_tick · physics_dt_s``. ``sample()`` returns
what the sensors read at t_k (drawn once per tick, so repeated calls agree), ``advance(requests)``
integrates [t_k, t_k+1) holding the current requests. Everything random comes from one generator
seeded by ``SimConfig.seed``: the same seed and the same requests give the same samples.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ddarm_description import ArmModel, load_arm

from .drive import MAX_BRAKE_STICK_OMEGA_DT, BrakeParams, DriveBank, DriveFault, JointDriveConfig, PhaseSequence
from .mechanism import Mechanism, MechanismConfig
from .sensors import SensorBank
from .thermal import ThermalBank


@dataclass(frozen=True)
class SimConfig:
    """Simulation settings; every field is also a sim_node parameter (docs/INTERFACES.md)."""
    arm: str = "mit_3dof"
    seed: int = 0
    physics_dt_s: float = 2.0e-4
    steps_per_tick: int = 5
    payload_kg: float = 0.0
    initial_positions_rad: tuple[float, ...] | None = None
    phase_sequence: str = "reversed"
    commutation_offsets_rad: tuple[float, ...] | None = None
    thermal_period_ticks: int = 10
    gui: bool = False

    @property
    def tick_s(self) -> float:
        return self.physics_dt_s * self.steps_per_tick

    def validate(self, n_joints: int) -> None:
        if self.steps_per_tick < 1:
            raise ValueError(f"steps_per_tick must be >= 1, got {self.steps_per_tick}")
        if self.thermal_period_ticks < 1:
            raise ValueError(f"thermal_period_ticks must be >= 1, got {self.thermal_period_ticks}")
        if not (math.isfinite(self.payload_kg) and 0.0 <= self.payload_kg <= 100.0):
            raise ValueError(f"payload_kg must be in [0, 100] kg, got {self.payload_kg}")
        PhaseSequence(self.phase_sequence)
        for name in ("initial_positions_rad", "commutation_offsets_rad"):
            value = getattr(self, name)
            if value is not None and (len(value) != n_joints or not all(math.isfinite(v) for v in value)):
                raise ValueError(f"{name} must be {n_joints} finite numbers, got {value}")


@dataclass(frozen=True)
class TickSample:
    """Everything observable at t_k. Measured quantities carry the sensor chain's errors;
    ``true_*`` are ground truth. Arrays are per joint (phase arrays: joints x (a, b, c))."""
    tick: int
    time_s: float
    position_rad: np.ndarray
    velocity_rad_s: np.ndarray
    resolver_counts: np.ndarray
    phase_adc_counts: np.ndarray
    phase_currents_a: np.ndarray
    true_position_rad: np.ndarray
    true_velocity_rad_s: np.ndarray
    motor_torque_nm: np.ndarray
    """Mean motor torque over the last physics step (the delivered torque; 0 before the first)."""
    true_phase_currents_a: np.ndarray
    winding_temperature_c: np.ndarray
    derate_factor: np.ndarray
    faults: tuple[DriveFault, ...]
    brake_engaged: tuple[bool, ...]
    enabled: tuple[bool, ...]
    fixture_torque_nm: np.ndarray
    loop_closure_error_m: float = field(default=0.0)


class Simulation:
    """One simulated arm. Joint order is ``joint_names``."""

    def __init__(self, config: SimConfig | None = None, arm: ArmModel | None = None):
        self.config = config or SimConfig()
        self.arm = arm or load_arm(self.config.arm, payload_kg=self.config.payload_kg)
        self.joint_names = self.arm.joint_names
        n = self.arm.n
        self.config.validate(n)
        missing = [j.name for j in self.arm.params.joints if j.motor is None]
        if missing:
            raise ValueError(f"{self.arm.name}: the simulator needs a catalogue motor on every joint; "
                             f"none on {', '.join(missing)}")
        self._motors = [self.arm.catalogue.motor(j.motor) for j in self.arm.params.joints]
        # the solver settings are MechanismConfig's own (one owner)
        self.mechanism = Mechanism(self.arm, MechanismConfig(physics_dt_s=self.config.physics_dt_s,
                                                             gui=self.config.gui))
        self._external_torque = np.zeros(n)
        self._tip_force: np.ndarray | None = None
        self._passive = np.zeros(n, dtype=bool)
        self._shorted = False
        self._enabled = np.ones(n, dtype=bool)
        self._brake_release = np.zeros(n, dtype=bool)
        self.reset()

    # ------------------------------------------------------------------ lifecycle
    def reset(self) -> None:
        """Back to t = 0 at the initial configuration, drives enabled, generator re-seeded."""
        cfg, n = self.config, self.arm.n
        self._rng = np.random.default_rng(cfg.seed)
        offsets = cfg.commutation_offsets_rad or (0.0,) * n
        sequence = PhaseSequence(cfg.phase_sequence)
        # the brake lining's stiffness is bounded by the explicit physics step: the stiffest stable one
        stick_hz = min(BrakeParams.stick_frequency_hz, MAX_BRAKE_STICK_OMEGA_DT / (2 * math.pi * cfg.physics_dt_s))
        brake = BrakeParams(stick_frequency_hz=stick_hz)
        self.drives = DriveBank([JointDriveConfig(self.arm.catalogue.drive(j.motor), sequence, off, brake)
                                 for j, off in zip(self.arm.params.joints, offsets)], cfg.physics_dt_s)
        self.sensors = SensorBank(self.arm.catalogue.sensors, n, self._rng)
        self.thermal = ThermalBank(self._motors)
        q0 = np.array(cfg.initial_positions_rad) if cfg.initial_positions_rad else self.arm.nominal_configuration()
        if not self.arm.within_limits(q0):
            raise ValueError(f"initial positions {np.degrees(q0).round(2).tolist()} deg are outside the joint limits")
        for j in range(n):
            self.mechanism.set_locked(j, False)
        self.mechanism.reset(q0)
        self._q, self._qd = self.mechanism.state()
        self._motor_torque = np.zeros(n)
        self.tick = 0
        self._sample: TickSample | None = None
        self._apply_drive_flags()

    def close(self) -> None:
        self.mechanism.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    @property
    def time_s(self) -> float:
        return self.tick * self.config.tick_s

    # ------------------------------------------------------------------ inputs
    def _mask(self, values, what: str) -> np.ndarray:
        mask = np.asarray(values, dtype=bool)
        if mask.shape != (self.arm.n,):
            raise ValueError(f"{what}: expected {self.arm.n} flags, got shape {mask.shape}")
        return mask

    def _apply_drive_flags(self) -> None:
        # a passive joint is "not servoed" as in the coupling test: bridge open, brake released
        self.drives.set_enabled(self._enabled & ~self._passive)
        self.drives.set_brake_released(self._brake_release | self._passive)
        self.drives.set_shorted(self._passive & self._shorted)
        self._sample = None

    def set_enabled(self, enabled) -> None:
        self._enabled = self._mask(enabled, "enabled")
        self._apply_drive_flags()

    def set_brake_released(self, released) -> None:
        self._brake_release = self._mask(released, "brake released")
        self._apply_drive_flags()

    def set_passive(self, passive, shorted: bool = False) -> None:
        """Joints not servoed: bridge disabled, brake released; their windings open (the default:
        no current once it has freewheeled out) or ``shorted`` (dynamic braking, drive.py)."""
        self._passive = self._mask(passive, "passive")
        self._shorted = bool(shorted)
        self._apply_drive_flags()

    @property
    def passive(self) -> np.ndarray:
        return self._passive.copy()

    @property
    def brake_released(self) -> np.ndarray:
        return self._brake_release.copy()

    @property
    def motors(self):
        """Catalogue motor of each joint."""
        return tuple(self._motors)

    def reset_faults(self) -> None:
        self.drives.reset_faults()
        self._sample = None

    def set_external_torque(self, torque_nm) -> None:
        """A constant torque on each joint (Nm), e.g. the known loads of a calibration run."""
        torque = np.asarray(torque_nm, float)
        if torque.shape != (self.arm.n,) or not np.all(np.isfinite(torque)):
            raise ValueError(f"external torque must be {self.arm.n} finite values, got {torque_nm}")
        self._external_torque = torque

    def set_tip_force(self, force_n) -> None:
        """A constant force at the tip (N, world frame), or None."""
        if force_n is None:
            self._tip_force = None
            return
        force = np.asarray(force_n, float)
        if force.shape != (3,) or not np.all(np.isfinite(force)):
            raise ValueError(f"tip force must be 3 finite values, got {force_n}")
        self._tip_force = None if not np.any(force) else force

    def set_locked(self, locked, velocity_rad_s=None) -> None:
        """Calibration fixture on each flagged joint, turning it at ``velocity_rad_s`` (rad/s per
        joint; default still)."""
        velocity = np.zeros(self.arm.n) if velocity_rad_s is None else np.asarray(velocity_rad_s, float)
        if velocity.shape != (self.arm.n,) or not np.all(np.isfinite(velocity)):
            raise ValueError(f"fixture velocity: expected {self.arm.n} finite values, got {velocity_rad_s}")
        for j, flag in enumerate(self._mask(locked, "locked")):
            self.mechanism.set_locked(j, bool(flag), float(velocity[j]))

    def set_winding_temperature_c(self, temperature_c) -> None:
        """Fault injection: put the windings at a temperature (°C)."""
        self.thermal.set_temperature_c(temperature_c)
        self.drives.set_winding_temperature_c(self.thermal.temperature_c)
        self._sample = None

    # ------------------------------------------------------------------ stepping
    def sample(self) -> TickSample:
        """Sensor readings and ground truth at the current tick's time."""
        if self._sample is None:
            true_currents = self.drives.phase_currents_a()
            r = self.sensors.sample(self._q, self._qd, true_currents)
            status = self.drives.status()
            self._sample = TickSample(
                tick=self.tick, time_s=self.time_s, position_rad=r.position_rad, velocity_rad_s=r.velocity_rad_s,
                resolver_counts=r.resolver_counts, phase_adc_counts=r.phase_adc_counts,
                phase_currents_a=r.phase_currents_a, true_position_rad=self._q.copy(),
                true_velocity_rad_s=self._qd.copy(), motor_torque_nm=self._motor_torque.copy(),
                true_phase_currents_a=true_currents, winding_temperature_c=self.thermal.temperature_c,
                derate_factor=np.array(status.derate_factor), faults=status.faults,
                brake_engaged=status.brake_engaged, enabled=status.enabled,
                fixture_torque_nm=self.mechanism.fixture_torques())
        return self._sample

    def advance(self, current_request_a) -> None:
        """Integrate one tick holding the current requests (A, phase-current amplitude).
        Requests of passive joints are ignored (their bridges are open)."""
        request = np.asarray(current_request_a, float)
        if request.shape != (self.arm.n,):
            raise ValueError(f"expected {self.arm.n} current requests, got shape {request.shape}")
        q, qd = self._q.tolist(), self._qd.tolist()
        request, external = request.tolist(), self._external_torque.tolist()
        step_drives, step_linkage, tip_force = self.drives.step_lists, self.mechanism.step, self._tip_force
        for _ in range(self.config.steps_per_tick):
            motor, brake = step_drives(request, q, qd)
            q, qd = step_linkage([m + b + e for m, b, e in zip(motor, brake, external)], tip_force)
        self._q, self._qd = np.array(q), np.array(qd)
        self._motor_torque = np.array(motor)
        self.tick += 1
        if self.tick % self.config.thermal_period_ticks == 0:
            period = self.config.thermal_period_ticks * self.config.tick_s
            self.thermal.step(period, self.drives.drain_mean_dissipation_w())
            self.drives.set_winding_temperature_c(self.thermal.temperature_c)
        self._sample = None
