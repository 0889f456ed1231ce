"""Per-joint PWM current-loop amplifier, 3-phase brushless motor and magnetic brake (thesis fig. 7-3).

Each phase p has its own H-bridge with the proportional current loop of fig. 7-3:
``v_p = clip(k_a K_i (i_ref,p - i_p), ±V_bus)``, ``L di_p/dt = v_p - r i_p - e_p``, with the
reference ``i_ref,p = I sin(θ_cmd + φ_p)`` from the commutation ROM (10-bit rotor word), the
back-emf ``e_p = K ω k(θ) sin(θ_e + φ_p)`` and the torque ``τ = K k(θ) Σ i_p sin(θ_e + φ_p)``,
where ``k(θ) = 1 + Σ a_h cos(n_h θ + ψ_h)`` is the catalogue Kt ripple (docs/DRIVE_MODEL.md), plus,
while the bridge commutates, the even-in-current reluctance term ``k_r |i|²`` of a misadjusted
commutation (``MotorSpec.reluctance_torque_nm_per_a2``; its current angle is the misadjustment's,
which the loop holds: a shorted or freewheeling winding's current is at another angle, and its
reluctance torque is left out).

The state of a joint is the stationary-frame current phasor ``X`` and the zero-sequence current
``i0``: ``i_p = Im(X e^{jφ_p}) + i0``. While no phase voltage can reach the bus the three loops are
linear and, with the speed constant over a physics step, are integrated *exactly* in the rotor
frame with one complex exponential (no substeps, no loop over phases). When a phase can reach the
rail, or an open bridge still carries current, that joint's phases are integrated in substeps, each
with the exact exponential of the regime (loop closed / at the rail) the phase is in. A disabled
bridge either opens (the phases freewheel through the diodes until their current is 0) or, with
``shorted``, closes its low side on every phase (dynamic braking: ``L di_p/dt = -r i_p - e_p``,
a drag torque of ``(3/2) K² ω r / (r² + (ω_e L)²)`` at constant speed), one of the things "the
other motors are not servoing" may have meant in Table 7-II (issue 14).

The exact path is scalar Python complex arithmetic per joint: on 3 joints it measured 4-6x cheaper
than the same algebra on 3-element numpy arrays, whose per-call overhead dominates.

What must stay consistent with this model (change them together):
- ``ddarm_description.motors.DriveModel``: the parameters (L, k_a K_i, k1) placed on the fig. 7-3
  poles, the current loop's time constant and DC gain, and ``MotorSpec.winding_resistance_ohm``;
- ``ddarm_control.design.CurrentLoop`` (the servos' design model: the same loop as a first-order lag)
  and ``ddarm_control.plant.SingleJointPlant`` (its DC-equivalent, for the servo tests);
- ``ddarm_torque_estimator.estimator`` (the torque of (7.1) from the phase currents, with the same
  phase angles ``motors.PHASE_ANGLES_RAD`` and ripple ``RippleHarmonic``);
- ``ddarm_sim.thermal`` (the copper losses this drive accumulates heat the winding it reads back).
"""
from __future__ import annotations

import cmath
import math
from collections.abc import Sequence
from dataclasses import dataclass
from enum import Enum, IntFlag
from typing import NamedTuple

import numpy as np

from ddarm_description.motors import PHASE_ANGLES_RAD, THREE_PHASE_FACTOR, DriveModel

from .thermal import derate_factor

_TO_PHASES = np.exp(1j * PHASE_ANGLES_RAD)                    # i_p = Im(X e^{jφ_p}) + i0
_FROM_PHASES = (2.0j / 3.0) * np.exp(-1j * PHASE_ANGLES_RAD)  # X = Σ_p i_p (2j/3) e^{-jφ_p}
_PHASES = PHASE_ANGLES_RAD.tolist()

DEFAULT_MAX_SUBSTEP_S = 5.0e-5
"""Longest electrical substep while a phase is at the rail: 4 per 0.2 ms step; error against a fine
ODE solution < 2 mA (0.01 % of I_inst), test_drive.py::test_matches_fine_ode_reference."""
MAX_BRAKE_STICK_OMEGA_DT = 0.5
"""Upper bound on ω_stick·dt: the physics applies the brake torque explicitly over one step."""
_MIN_BIN_SPAN = 1.0e-6
"""Below this many commutation bins per step the bin-average is the midpoint sample (avoids cancellation)."""


class PhaseSequence(str, Enum):
    """Order of the phases relative to the rotor angle (CONVENTIONS.md)."""
    FORWARD = "forward"    # θ_e = +pole_pairs θ + offset
    REVERSED = "reversed"  # θ_e = -pole_pairs θ + offset, as App. B is wired

    @property
    def sign(self) -> float:
        return 1.0 if self is PhaseSequence.FORWARD else -1.0


class DriveFault(IntFlag):
    """Latched drive faults; any of them opens the bridge and engages the brake until reset."""
    NONE = 0
    OVER_TEMPERATURE = 1
    INVALID_REQUEST = 2


@dataclass(frozen=True)
class BrakeParams:
    """Spring-applied magnetic brake (not in the catalogue; defaults argued in docs/DRIVE_MODEL.md §3).

    Elasto-plastic stick model: the lining is a spring ``k`` with damping ``c`` to an anchor that is
    set where the rotor is when the brake engages; the anchor slides once the spring torque reaches
    the holding torque (the brake then acts as Coulomb friction).
    - ``holding_torque_ratio``: holding torque as a multiple of the catalogue's
      ``brake_holding_torque_nm`` (1 = the catalogue value; a knob for fault studies).
    - ``stick_frequency_hz``: ``sqrt(k/J_rotor)/2π``, sets the stiffness from the rotor inertia.
    - ``damping_ratio``: ``c / (2 sqrt(k J_rotor))``.
    """
    holding_torque_ratio: float = 1.0
    stick_frequency_hz: float = 300.0
    damping_ratio: float = 0.7


@dataclass(frozen=True)
class JointDriveConfig:
    """One joint's drive: the catalogue model plus the wiring the estimator must calibrate."""
    model: DriveModel
    phase_sequence: PhaseSequence = PhaseSequence.REVERSED
    commutation_offset_rad: float = 0.0
    brake: BrakeParams = BrakeParams()


class DriveStepResult(NamedTuple):
    """Torques to apply over the physics step just integrated, Nm, one entry per joint."""
    motor_torque_nm: np.ndarray
    brake_torque_nm: np.ndarray


@dataclass(frozen=True)
class DriveStatus:
    """Drive state for the status topic, one entry per joint."""
    enabled: tuple[bool, ...]
    faults: tuple[DriveFault, ...]
    brake_engaged: tuple[bool, ...]
    derate_factor: tuple[float, ...]
    current_limit_a: tuple[float, ...]
    winding_temperature_c: tuple[float, ...]
    winding_resistance_ohm: tuple[float, ...]


class _JointDrive:
    """Amplifier, motor and brake of one joint (scalar state; the bank steps all joints)."""

    __slots__ = ("pp", "offset", "k_phase", "kt", "k_rel", "l", "ka_ki", "v_bus", "i_inst", "lsb",
                 "comm_c", "comm_half", "comm_per_bin", "harmonics", "motor", "ambient_c", "derate_start_c", "fault_c",
                 "brake_k", "brake_c", "brake_hold", "dt", "n_sub", "t_edges", "t_mid",
                 "r", "lam", "i0_decay", "sub_decay_loop", "sub_decay_rail",
                 "x", "i0", "power_sum_w", "enabled", "faults", "on", "limit", "derate",
                 "temperature_c", "has_current", "brake_anchor", "brake_fresh", "brake_release", "shorted",
                 "braking", "brake_open")

    def __init__(self, cfg: JointDriveConfig, dt: float, n_sub: int):
        m = cfg.model
        mo = m.motor
        th = mo.thermal
        self.pp = cfg.phase_sequence.sign * mo.pole_pairs
        self.offset = float(cfg.commutation_offset_rad)
        if not math.isfinite(self.offset):
            raise ValueError(f"commutation offset must be finite, got {self.offset}")
        self.k_phase = mo.phase_torque_constant_nm_per_a
        self.kt = THREE_PHASE_FACTOR * self.k_phase
        self.k_rel = mo.reluctance_torque_nm_per_a2
        self.l = m.phase_inductance_h
        self.ka_ki = m.pwm_gain_v_per_v * m.current_feedback_gain_v_per_a
        self.v_bus = m.amplifier.bus_voltage_v
        self.i_inst = mo.instantaneous_current_a
        self.lsb = 2.0 * math.pi / (1 << m.sensors.commutation_bits)
        # ROM angle at the bin centre: the command leads the rotor by c (1/2 - frac u), u = θ/LSB
        self.comm_c = self.pp * self.lsb
        self.comm_half = cmath.exp(0.5j * self.comm_c)
        self.comm_per_bin = 2.0 * math.sin(0.5 * self.comm_c) / self.comm_c
        self.harmonics = tuple((float(h.per_revolution), h.amplitude, h.phase_rad) for h in mo.torque_ripple)
        self.motor = mo
        self.ambient_c = th.ambient_c
        self.derate_start_c = th.derate_start_c
        self.fault_c = th.fault_c
        b = cfg.brake
        if b.stick_frequency_hz <= 0.0 or b.damping_ratio < 0.0 or b.holding_torque_ratio <= 0.0:
            raise ValueError("brake: stick_frequency_hz and holding_torque_ratio must be > 0, damping_ratio >= 0")
        w_stick = 2.0 * math.pi * b.stick_frequency_hz
        if w_stick * dt > MAX_BRAKE_STICK_OMEGA_DT:
            raise ValueError(f"brake stick frequency {b.stick_frequency_hz} Hz too high for dt={dt} s: need "
                             f"2π f dt <= {MAX_BRAKE_STICK_OMEGA_DT} (the physics applies it explicitly)")
        j_rotor = mo.rotor_inertia_kg_m2
        self.brake_k = j_rotor * w_stick ** 2
        self.brake_c = 2.0 * b.damping_ratio * math.sqrt(self.brake_k * j_rotor)
        self.brake_hold = b.holding_torque_ratio * mo.brake_holding_torque_nm
        self.dt = dt
        self.n_sub = n_sub
        self.t_edges = [dt * k / n_sub for k in range(n_sub + 1)]
        self.t_mid = [dt * (k + 0.5) / n_sub for k in range(n_sub)]
        self.x = 0j
        self.i0 = 0.0
        self.power_sum_w = 0.0
        self.enabled = False
        self.faults = DriveFault.NONE
        self.derate = 1.0
        self.has_current = False
        self.brake_anchor = 0.0
        self.brake_fresh = True
        self.brake_release = False
        self.shorted = False
        self.set_temperature(self.ambient_c)

    def set_temperature(self, t: float) -> None:
        r = self.motor.winding_resistance_ohm(t)
        if not r > 0.0:
            raise ValueError(f"winding temperature {t} °C gives a non-positive resistance")
        self.temperature_c = t
        self.r = r
        self.lam = (r + self.ka_ki) / self.l       # 1/DriveModel.current_loop_time_constant_s at temperature
        hs = self.dt / self.n_sub
        self.i0_decay = math.exp(-self.lam * self.dt)      # also the decay of every loop mode
        self.sub_decay_loop = math.exp(-self.lam * hs)
        self.sub_decay_rail = math.exp(-(r / self.l) * hs)
        self.derate = derate_factor(t, self.derate_start_c, self.fault_c)
        if t > self.fault_c:
            self.faults |= DriveFault.OVER_TEMPERATURE
        self.refresh()

    def refresh(self) -> None:
        """Derived flags, after any change of enabled, faults, brake release, shorting or temperature."""
        self.on = self.enabled and self.faults == DriveFault.NONE
        # the coil holds the brake open while the drive runs, or on a manual release; a fault
        # always lets the spring apply it
        self.brake_open = self.on or (self.brake_release and self.faults == DriveFault.NONE)
        # a fault opens the bridge whatever it was told: no dynamic braking then
        self.braking = self.shorted and not self.on and self.faults == DriveFault.NONE
        self.limit = self.i_inst * self.derate if self.on else 0.0
        if self.brake_open:
            self.brake_fresh = True           # a released brake grips wherever it next engages
        self.has_current = self.x != 0.0 or self.i0 != 0.0

    def phase_currents(self) -> np.ndarray:
        return (self.x * _TO_PHASES).imag + self.i0

    def step(self, req: float, angle: float, speed: float) -> tuple[float, float]:
        """Integrate one physics step; returns (step-mean motor torque, brake torque), Nm."""
        lim = self.limit
        req = lim if req > lim else (-lim if req < -lim else req)
        dt = self.dt
        pp = self.pp
        theta_e = pp * angle + self.offset
        w_e = pp * speed
        mid = angle + 0.5 * dt * speed
        ripple = 1.0
        for order, amp, phase in self.harmonics:
            ripple += amp * math.cos(order * mid + phase)
        emf = self.k_phase * speed * ripple
        brake = 0.0 if self.brake_open else self._brake(angle, speed)
        if not (self.on or self.has_current or self.braking):
            return 0.0, brake
        lsb = self.lsb
        if self.on:
            ref = req * self._commutation(angle / lsb, (angle + dt * speed) / lsb)
            z0 = cmath.exp(1j * theta_e)
            a = self.lam + 1j * w_e
            i_ss = (self.ka_ki * ref - emf) / (self.l * a)
            d = self.x * z0.conjugate() - i_ss
            # on the whole step |i(t) - i_ss| <= |d|, so |v_p| <= k_a K_i (|ref - i_ss| + |d| + |i0|)
            if self.ka_ki * (abs(ref - i_ss) + abs(d) + abs(self.i0)) <= self.v_bus:
                turn = cmath.exp(1j * w_e * dt)
                decay = self.i0_decay * turn.conjugate()          # e^{-a dt}, e^{-λ dt} is cached
                i_mean = i_ss + d * (1.0 - decay) / (a * dt)
                x = (i_ss + d * decay) * z0 * turn
                self.x = x
                self.i0 *= self.i0_decay
                self.power_sum_w += self.r * (THREE_PHASE_FACTOR * (x.real * x.real + x.imag * x.imag)
                                              + 3.0 * self.i0 * self.i0)
                return (self.kt * i_mean.real * ripple
                        + self.k_rel * (i_mean.real * i_mean.real + i_mean.imag * i_mean.imag)), brake
        return self._substeps(req, angle, speed, theta_e, w_e, ripple, emf), brake

    def _commutation(self, u0: float, u1: float) -> complex:
        """Mean of the command phasor ``exp(j c (1/2 - frac u))`` while u sweeps linearly u0 -> u1."""
        span = u1 - u0
        c = self.comm_c
        if abs(span) < _MIN_BIN_SPAN:
            f = 0.5 * (u0 + u1)
            return cmath.exp(1j * c * (0.5 - (f - math.floor(f))))
        k0 = math.floor(u0)
        k1 = math.floor(u1)
        # primitive F(u) = floor(u) per_bin + e^{jc/2} (1 - e^{-jc frac u})/(jc)
        diff = (k1 - k0) * self.comm_per_bin + self.comm_half * (
            cmath.exp(-1j * c * (u0 - k0)) - cmath.exp(-1j * c * (u1 - k1))) / (1j * c)
        return diff / span

    def _substeps(self, req: float, angle: float, speed: float, theta_e: float, w_e: float,
                  ripple: float, emf: float) -> float:
        # scalar loops: on 3-vectors numpy's per-call cost made this path ~10x slower
        n = self.n_sub
        v_bus = self.v_bus
        r = self.r
        dr = self.sub_decay_rail
        dl = self.sub_decay_loop
        ka_ki = self.ka_ki
        loop_r = r + ka_ki
        on = self.on
        braking = self.braking
        lsb = self.lsb
        i = self.phase_currents().tolist()
        edges = [(angle + speed * t) / lsb for t in self.t_edges]
        torque = 0.0
        power = 0.0
        for k in range(n):
            theta = theta_e + w_e * self.t_mid[k]
            command = ka_ki * req * self._commutation(edges[k], edges[k + 1]) if on else 0j
            cmd_re, cmd_im = command.real, command.imag
            for p in range(3):
                phase = theta + _PHASES[p]
                wave = math.sin(phase)
                e = emf * wave
                ip = i[p]
                if on:
                    ref = cmd_re * wave + cmd_im * math.cos(phase)    # k_a K_i i_ref,p = Im(command e^{j phase})
                    v = ref - ka_ki * ip
                    if v > v_bus:
                        ss, decay = (v_bus - e) / r, dr
                    elif v < -v_bus:
                        ss, decay = (-v_bus - e) / r, dr
                    else:
                        ss, decay = (ref - e) / loop_r, dl
                    new = ss + (ip - ss) * decay
                elif braking:
                    # every phase shorted through the low side: no voltage on the winding
                    ss = -e / r
                    new = ss + (ip - ss) * dr
                else:
                    # an open bridge freewheels through its diodes: -V_bus on the winding until i = 0
                    ss = (math.copysign(v_bus, -ip) - e) / r
                    new = ss + (ip - ss) * dr
                    if new * ip <= 0.0:
                        new = 0.0
                mean = 0.5 * (ip + new)
                torque += mean * wave
                power += mean * mean
                i[p] = new
        abc = np.array(i)
        self.x = complex(abc @ _FROM_PHASES)
        self.i0 = (i[0] + i[1] + i[2]) / 3.0
        self.has_current = any(v != 0.0 for v in i)
        self.power_sum_w += r * power / n
        # Σ_p i_p² = (3/2) |i|² for the phasor's amplitude |i|
        reluctance = self.k_rel * power / (THREE_PHASE_FACTOR * n) if on else 0.0
        return self.k_phase * torque / n * ripple + reluctance

    def _brake(self, angle: float, speed: float) -> float:
        if self.brake_fresh:
            self.brake_anchor = angle
            self.brake_fresh = False
        hold = self.brake_hold
        spring = self.brake_k * (angle - self.brake_anchor)
        if abs(spring) > hold:
            # the lining slips: the anchor is dragged so the spring stays at the holding torque
            spring = math.copysign(hold, spring)
            self.brake_anchor = angle - spring / self.brake_k
        total = spring + self.brake_c * speed
        return -(hold if total > hold else (-hold if total < -hold else total))


class DriveBank:
    """The drives of all joints, stepped together at the physics rate.

    Per ``step`` the caller passes the current request (phase-current amplitude, A), rotor angle (rad)
    and speed (rad/s) at the start of the step; the bank integrates the phase currents over
    ``physics_dt_s`` and returns the step-mean motor torque and the brake torque to apply over it.
    Drives start disabled (brake engaged) at ambient temperature.
    """

    def __init__(self, joints: Sequence[JointDriveConfig], physics_dt_s: float = 2.0e-4,
                 max_substep_s: float = DEFAULT_MAX_SUBSTEP_S):
        if not joints:
            raise ValueError("DriveBank needs at least one joint")
        if not (math.isfinite(physics_dt_s) and physics_dt_s > 0.0):
            raise ValueError(f"physics_dt_s must be finite and > 0, got {physics_dt_s}")
        if not (math.isfinite(max_substep_s) and max_substep_s > 0.0):
            raise ValueError(f"max_substep_s must be finite and > 0, got {max_substep_s}")
        self._n_sub = max(1, math.ceil(physics_dt_s / max_substep_s - 1e-9))
        self._joints = [_JointDrive(j, physics_dt_s, self._n_sub) for j in joints]
        self._n = len(joints)
        self._power_steps = 0
        self._status: DriveStatus | None = None
        """Cached: the status changes only through the bank's setters and a latched fault."""

    @property
    def n_joints(self) -> int:
        return self._n

    @property
    def substeps_at_rail(self) -> int:
        """Electrical substeps per physics step on a joint whose bridge may saturate."""
        return self._n_sub

    def _vector(self, values: Sequence[float] | np.ndarray, what: str) -> list[float]:
        if type(values) is list and len(values) == self._n:
            return values                     # the simulation's inner loop passes plain lists
        v = np.asarray(values, dtype=float)
        if v.shape != (self._n,):
            raise ValueError(f"{what}: expected shape ({self._n},), got {v.shape}")
        return v.tolist()

    # ----------------------------------------------------------------------------------- commands
    def _set_flags(self, values: Sequence[bool] | np.ndarray, attribute: str, what: str) -> None:
        flags = np.asarray(values, dtype=bool)
        if flags.shape != (self._n,):
            raise ValueError(f"expected {self._n} {what} flags, got shape {flags.shape}")
        for j, flag in zip(self._joints, flags.tolist()):
            setattr(j, attribute, flag)
            j.refresh()
        self._status = None

    def set_enabled(self, enabled: Sequence[bool] | np.ndarray) -> None:
        """Enable or disable each bridge. A faulted joint stays open until ``reset_faults``."""
        self._set_flags(enabled, "enabled", "enable")

    def set_shorted(self, shorted: Sequence[bool] | np.ndarray) -> None:
        """While a joint's bridge is disabled, short its windings (dynamic braking) instead of
        opening them; a fault opens the bridge regardless."""
        self._set_flags(shorted, "shorted", "shorted-winding")

    def set_brake_released(self, released: Sequence[bool] | np.ndarray) -> None:
        """Manual brake release per joint (the coil energised with the bridge open), so a disabled
        joint moves freely; a fault re-applies the brake regardless."""
        self._set_flags(released, "brake_release", "brake-release")

    def reset_faults(self) -> None:
        """Clear latched faults; over-temperature re-latches while the winding is above fault_c."""
        for j in self._joints:
            j.faults = DriveFault.OVER_TEMPERATURE if j.temperature_c > j.fault_c else DriveFault.NONE
            j.refresh()
        self._status = None

    def set_winding_temperature_c(self, temperature_c: Sequence[float] | np.ndarray) -> None:
        """Winding temperatures from the thermal model, °C: resistance, derating, over-temperature fault."""
        t = self._vector(temperature_c, "winding temperature")
        if not math.isfinite(sum(t)):
            raise ValueError(f"winding temperatures must be finite, got {t}")
        for j, v in zip(self._joints, t):
            j.set_temperature(v)
        self._status = None

    # ------------------------------------------------------------------------------------ outputs
    def phase_currents_a(self) -> np.ndarray:
        """True phase currents (a, b, c) at the end of the last step, A, shape (joints, 3)."""
        x = np.array([j.x for j in self._joints])
        i0 = np.array([j.i0 for j in self._joints])
        return (x[:, None] * _TO_PHASES).imag + i0[:, None]

    def drain_mean_dissipation_w(self) -> np.ndarray:
        """Mean copper loss Σ r(T) i_p² per joint since the previous call, W (feeds the thermal model)."""
        steps = self._power_steps
        out = np.array([j.power_sum_w / steps if steps else 0.0 for j in self._joints])
        for j in self._joints:
            j.power_sum_w = 0.0
        self._power_steps = 0
        return out

    def status(self) -> DriveStatus:
        if self._status is not None:
            return self._status
        js = self._joints
        self._status = DriveStatus(
            enabled=tuple(j.enabled for j in js),
            faults=tuple(j.faults for j in js),
            brake_engaged=tuple(not j.brake_open for j in js),
            derate_factor=tuple(j.derate for j in js),
            current_limit_a=tuple(j.limit for j in js),
            winding_temperature_c=tuple(j.temperature_c for j in js),
            winding_resistance_ohm=tuple(j.r for j in js))
        return self._status

    # --------------------------------------------------------------------------------------- step
    def step(self, current_request_a: Sequence[float] | np.ndarray, rotor_angle_rad: Sequence[float] | np.ndarray,
             rotor_speed_rad_s: Sequence[float] | np.ndarray) -> DriveStepResult:
        """Integrate all drives over one physics step from the state at its start.

        A non-finite current request latches ``INVALID_REQUEST`` on that joint (bridge opens, brake
        engages). A non-finite rotor angle or speed raises ``ValueError``: the simulation state is
        corrupt and must not be integrated further.
        """
        motor, brake = self.step_lists(self._vector(current_request_a, "current request"),
                                       self._vector(rotor_angle_rad, "rotor angle"),
                                       self._vector(rotor_speed_rad_s, "rotor speed"))
        return DriveStepResult(np.array(motor), np.array(brake))

    def step_lists(self, req: list[float], angle: list[float], speed: list[float]) -> tuple[list[float], list[float]]:
        """``step`` for the simulation's inner loop: plain lists of one float per joint in (not
        checked for length), (motor torques, brake torques) lists out, no arrays built."""
        if not math.isfinite(sum(angle) + sum(speed)):
            raise ValueError(f"non-finite rotor state: angle {angle}, speed {speed}")
        if not math.isfinite(sum(req)):
            for j, v in zip(self._joints, req):
                if not math.isfinite(v):
                    j.faults |= DriveFault.INVALID_REQUEST
                    j.refresh()
            self._status = None
            req = [v if math.isfinite(v) else 0.0 for v in req]
        motor = []
        brake = []
        for j, r, a, w in zip(self._joints, req, angle, speed):
            m, b = j.step(r, a, w)
            motor.append(m)
            brake.append(b)
        self._power_steps += 1
        return motor, brake
