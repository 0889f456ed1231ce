"""The per-joint servo: PV, PVA, torque, passive and hold modes, the App. C position law, gain
scheduling on G_ii(q), input checks and bumpless mode switching. Pure Python + numpy, no ROS.

Units: rad, rad/s, rad/s², A (phase-current amplitude request to the drive), Nm, s.
Equations and the reasons behind them: docs/CONTROL.md.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ddarm_description import ArmModel, MotorCatalogue, load_arm, load_catalogue

from .design import (
    PVA_MIN_POLE_RATIO,
    CurrentLoop,
    NormalisedGains,
    design_lag_s,
    pv_gains,
    pva_gains,
    torque_integral_time_s,
)
from .params import Mode, PositionLaw, ReferenceSource, ServoParameters, TorqueSource
from .ticks import TickInputs

_POSITION_MODES = (Mode.POSITION, Mode.POSITION_ACCEL)
_TORQUE_MODES = (Mode.TORQUE, Mode.OPEN_LOOP)      # the position reference is not used


@dataclass(frozen=True)
class ServoOutput:
    """One servo sample.

    ``error`` is the position error r − θ (rad) in position modes and hold, the torque error
    τ_demand − τ̂ (Nm) in torque mode, 0 in passive and open loop. ``saturated`` is true when the current clamp,
    the App. C error clamp or the 12-bit D/A clamp limited this sample. ``reference_rejected`` holds
    the reason when this sample's reference was refused (the last good one was used instead).
    """
    current_command_a: float
    error: float
    saturated: bool
    mode: Mode
    reference_rejected: str | None = None
    stale: bool = False
    reference_rad: float = math.nan
    """The position reference given to this sample (hold: the held position); from ``tick``."""
    torque_estimate_missing: bool = False
    """Torque mode had no estimate for this tick: the servo went into hold."""


@dataclass
class _Reference:
    position_rad: float
    velocity_rad_s: float
    acceleration_rad_s2: float
    feedforward_nm: float


def _finite(*values: float) -> bool:
    return all(isinstance(v, (int, float)) and math.isfinite(v) for v in values)


class AccelerationEstimator:
    """α̂ = k_t i / J + d̂, with d̂ = LPF(quasi-derivative of the tach − k_t i / J).

    The current term is immediate and nearly noise-free but blind to external torques (gravity,
    friction); the differentiated tach sees the true acceleration but is noisy and late. The
    complementary blend takes the current above 1/(2π τ_f) and the tach below it, so at rest
    α̂ → 0 even while the motor holds a load (the thesis's "motor currents plus the quasi-derivative
    of the tach"). The difference quotient of the tach is the mean over the last period, so it is
    compared with the mean of the two current samples that bound it.
    """

    def __init__(self, filter_time_s: float, period_s: float):
        self._alpha = period_s / (filter_time_s + period_s)   # backward-Euler first-order low-pass
        self._period_s = period_s
        self._velocity: float | None = None
        self._current_accel = 0.0
        self.disturbance_rad_s2 = 0.0

    def update(self, velocity_rad_s: float, motor_torque_nm: float, inertia_kg_m2: float) -> float:
        current_accel = motor_torque_nm / inertia_kg_m2
        if self._velocity is not None:
            tach_accel = (velocity_rad_s - self._velocity) / self._period_s
            mismatch = tach_accel - 0.5 * (current_accel + self._current_accel)
            self.disturbance_rad_s2 += self._alpha * (mismatch - self.disturbance_rad_s2)
        self._velocity = velocity_rad_s
        self._current_accel = current_accel
        return current_accel + self.disturbance_rad_s2


class JointServo:
    """One joint's servo. ``step`` is called once per period with the latest measurements."""

    def __init__(self, params: ServoParameters, arm: ArmModel | None = None,
                 catalogue: MotorCatalogue | None = None):
        reason = params.validate()
        if reason:
            raise ValueError(reason)
        self.arm = arm if arm is not None else load_arm(params.arm)
        if params.joint not in self.arm.joint_names:
            raise ValueError(f"joint must be one of {', '.join(self.arm.joint_names)}; got {params.joint!r}")
        reason = self._fitted_design_problem(params)
        if reason:
            raise ValueError(reason)
        self.index = self.arm.joint_names.index(params.joint)
        motor = self.arm.params.joints[self.index].motor
        if motor is None:
            raise ValueError(f"{self.arm.name}: joint {params.joint} has no catalogue motor")
        self.drive = (catalogue or self.arm.catalogue or load_catalogue()).drive(motor)
        self.loop = CurrentLoop.from_drive(self.drive)
        self.lower_rad = float(self.arm.lower[self.index])
        self.upper_rad = float(self.arm.upper[self.index])
        self.nominal_configuration = self.arm.nominal_configuration()
        self._configuration = self.nominal_configuration.copy()
        self._mode = Mode(params.mode)
        self._reference: _Reference | None = None
        self._hold_position_rad: float | None = None
        self._last_output_a = 0.0
        self._transfer_offset_a = 0.0
        self._switch_pending = False
        self._torque_integral_nm_s = 0.0
        self._last_fresh_t: float | None = None
        self._last_stamp: float | None = None
        self._measurement: tuple[float, float, float, float] | None = None
        self._stale = False
        self.accel = AccelerationEstimator(params.accel_filter_time_s, params.period_s)
        self._sample_ns: int | None = None
        self._scheduled_q: np.ndarray | None = None
        self._modelled_current_a = 0.0
        self._topic_reference: float | None = None
        self._topic_demand_nm = 0.0
        self._commander_demand_nm = 0.0
        self.last_output: ServoOutput | None = None
        self._apply(params)

    # ------------------------------------------------------------------ configuration
    def _apply(self, params: ServoParameters) -> None:
        self.tau_s = design_lag_s(self.loop, params.period_s)
        fitted = self.arm.params.servo_design_of(params.joint)
        pv = pv_gains(self.tau_s / fitted.pv_speed_factor)
        pva = pva_gains(self.tau_s, params.pva_pole_ratio * fitted.pva_pole_ratio_factor)
        self.torque_loop_gain = params.torque_loop_gain * fitted.torque_loop_gain_factor
        self.torque_feedforward = fitted.torque_feedforward
        self.pv_velocity_feedforward = fitted.pv_velocity_feedforward
        self.torque_integral_time_s = torque_integral_time_s(self.tau_s) * fitted.torque_integral_time_factor
        self.gains = {
            Mode.POSITION: NormalisedGains(pv.kp_per_s2 * params.kp_scale, pv.kv_per_s * params.kv_scale, 0.0),
            Mode.POSITION_ACCEL: NormalisedGains(pva.kp_per_s2 * params.kp_scale,
                                                 pva.kv_per_s * params.kv_scale, pva.ka * params.ka_scale),
        }
        self.current_limit_a = params.current_limit_fraction * self.drive.motor.instantaneous_current_a
        # the bus limits di/dt to V_bus/L: reversing the clamp current takes 2 I_lim L / V_bus,
        # during which the deceleration ramps in, i.e. half of it is lost as dead time
        self.current_reversal_s = (self.current_limit_a * self.drive.phase_inductance_h
                                   / self.drive.amplifier.bus_voltage_v)
        self.params = params
        self._decay = (math.exp(-params.period_s / params.bumpless_time_s)
                       if params.bumpless_time_s > 0.0 else 0.0)
        s = self.drive.sensors
        self.counts_per_rad = s.resolver_counts_per_rev / (2.0 * math.pi)
        self.dac_limit_counts = s.dac_limit_counts
        # one D/A count, through the ±full-scale command volts and the amplifier's k1/K_i
        self.amps_per_dac_count = (self.drive.amplifier.command_full_scale_v / s.dac_limit_counts
                                   * self.drive.current_demand_a_per_v)
        self._update_inertia()

    def _fitted_design_problem(self, params: ServoParameters) -> str | None:
        """Why ``params`` cannot be used with this arm's fitted design factors, or None."""
        factor = self.arm.params.servo_design_of(params.joint).pva_pole_ratio_factor
        if params.pva_pole_ratio * factor < PVA_MIN_POLE_RATIO:
            return (f"pva_pole_ratio {params.pva_pole_ratio} times the arm set {self.arm.name}'s fitted factor "
                    f"{factor} for {params.joint} is below 1/3 (the acceleration gain would be negative)")
        return None

    def set_parameters(self, params: ServoParameters) -> str | None:
        """Apply new parameters at run time; returns the reason when refused (nothing changes).
        ``params.mode`` is only the start-up mode: switch at run time with ``set_mode``."""
        reason = params.validate() or self._fitted_design_problem(params)
        if reason:
            return reason
        if (params.arm, params.joint) != (self.params.arm, self.params.joint):
            return "arm and joint cannot change at run time (create a new servo)"
        if (params.accel_filter_time_s, params.period_s) != (self.params.accel_filter_time_s,
                                                             self.params.period_s):
            # the estimator's state is kept otherwise, so a gain change is not a bump
            self.accel = AccelerationEstimator(params.accel_filter_time_s, params.period_s)
        if params.reference_source == ReferenceSource.TOPIC.value != self.params.reference_source:
            # continue from the reference in use, so switching the source is not a step
            self._topic_reference = self._reference.position_rad if self._reference else None
        self._apply(params)
        return None

    def _update_inertia(self) -> None:
        q = self._configuration if self.params.schedule_gains else self.nominal_configuration
        self.inertia_kg_m2 = float(self.arm.inertia_matrix(q)[self.index, self.index])
        # a_b: a fraction of what the current clamp can give this inertia
        self.braking_accel_rad_s2 = (self.params.braking_accel_fraction * self.current_limit_a
                                     / self.loop.amps_per_nm / self.inertia_kg_m2)

    def set_configuration(self, q) -> str | None:
        """Joint vector of the whole arm for the gain schedule GAIN(IPOS,KP); refused when not finite
        or outside the joint limits (the schedule then keeps the previous configuration)."""
        q = np.asarray(q, float)
        if q.shape != (self.arm.n,) or not self.arm.within_limits(q):
            return f"configuration {q.tolist()} is not a finite joint vector inside the limits"
        self._configuration = q.copy()
        self._update_inertia()
        return None

    def _passive_current_a(self, position: float, velocity: float) -> float:
        """Passive mode's output: 0, plus the gravity torque's current when compensating (gravity
        at this joint's measured angle: the schedule's configuration updates coarsely), plus the
        PV velocity loop's −K_v q̇ when it is closed; within the current clamp."""
        torque = 0.0
        if self.params.passive_gravity_compensation:
            q = self._configuration.copy()
            q[self.index] = position
            torque += float(self.arm.gravity_torque(q)[self.index])
        if self.params.passive_velocity_loop:
            torque -= self.torque_gains_nm(Mode.POSITION)[1] * velocity
        limit = self.current_limit_a
        return min(limit, max(-limit, torque * self.loop.amps_per_nm))

    def torque_gains_nm(self, mode: Mode) -> tuple[float, float, float]:
        """(K_p Nm/rad, K_v Nm s/rad, K_a Nm s²/rad) of a position mode at the scheduled inertia."""
        g = self.gains[mode]
        j = self.inertia_kg_m2
        return j * g.kp_per_s2, j * g.kv_per_s, j * g.ka

    # ------------------------------------------------------------------ modes
    @property
    def mode(self) -> Mode:
        return self._mode

    def set_mode(self, mode: Mode | str) -> str | None:
        """Switch mode at run time; the next step starts the bumpless transfer. Returns the reason
        when refused: an unknown mode, or a servoing mode other than hold while the joint state is
        stale."""
        try:
            mode = Mode(mode)
        except ValueError:
            return f"unknown mode {mode!r} (known: {', '.join(m.value for m in Mode)})"
        if self._stale and mode not in (Mode.PASSIVE, Mode.HOLD):
            return "joint state is stale: only passive or hold are accepted"
        if mode is not self._mode:
            self._enter(mode)
        return None

    def restart_clock(self) -> None:
        """Simulated time started over (a simulator reset): forget the measurement times, so the
        next measurement is fresh although its stamp is earlier than the last one."""
        self._last_stamp = None
        self._last_fresh_t = None
        self._stale = False
        self._sample_ns = None
        self.accel = AccelerationEstimator(self.params.accel_filter_time_s, self.params.period_s)

    def _enter(self, mode: Mode) -> None:
        self._mode = mode
        self._switch_pending = True
        self._torque_integral_nm_s = 0.0
        self._hold_position_rad = None      # captured from the next measurement

    # ------------------------------------------------------------------ user inputs
    def set_topic_reference(self, reference_rad: float) -> str | None:
        """The user's position reference (``/ddarm/<joint>/reference``), used with
        ``reference_source: topic``; returns the reason when refused (the last good one is kept)."""
        reason = self.reference_problem(reference_rad)
        if reason is None:
            self._topic_reference = float(reference_rad)
        return reason

    @property
    def topic_reference(self) -> float | None:
        return self._topic_reference

    def set_topic_torque_demand(self, demand_nm: float) -> str | None:
        """The user's torque demand (``/ddarm/<joint>/torque_reference``), used with
        ``torque_source: topic``; refused unless finite."""
        if not _finite(demand_nm):
            return "must be finite"
        self._topic_demand_nm = float(demand_nm)
        return None

    @property
    def torque_demand_nm(self) -> float:
        return (self._topic_demand_nm if self.params.torque_source == TorqueSource.TOPIC.value
                else self._commander_demand_nm)

    # ------------------------------------------------------------------ tick
    def tick(self, inputs: TickInputs) -> ServoOutput | None:
        """One lockstep tick from the assembled inputs (``ddarm_control.ticks``). A new sample is
        computed every ``period_s`` (the ticks between hold the command: returns None then).

        The pieces of the law that live outside ``step``: the gain schedule is re-evaluated when
        the arm has moved ``schedule_step_rad``; the reference comes from ``reference_source``
        (none yet: hold where the joint is); the torque demand from ``torque_source``; the phase
        currents give the current's magnitude and its sign comes from the current loop's model (the
        drive's current lags the request by the loop's time constant, so signing it with the last
        request is wrong around every zero crossing: a switching error inside the acceleration loop
        that sustained a ~19 Hz limit cycle, 14 mrad peak to peak after a 0.05 rad PVA step; the
        model's sign leaves 0.02 mrad); torque mode without an estimate holds."""
        k = inputs.stamp_ns
        period_ns = round(self.params.period_s * 1e9)
        if self._sample_ns is not None and k - self._sample_ns < period_ns - period_ns // 100:
            return None
        self._sample_ns = k
        m = inputs.measurement
        q = m.configuration_rad
        if (q.size and self.params.schedule_gains
                and (self._scheduled_q is None
                     or np.max(np.abs(q - self._scheduled_q)) >= self.params.schedule_step_rad)):
            if self.set_configuration(q) is None:
                self._scheduled_q = q
        if inputs.torque_demand_nm is not None:
            self._commander_demand_nm = inputs.torque_demand_nm
        estimate_missing = self._mode is Mode.TORQUE and inputs.torque_estimate_nm is None
        if estimate_missing:
            self.set_mode(Mode.HOLD)
        if self.params.reference_source == ReferenceSource.TOPIC.value:
            if self._topic_reference is None:
                self._topic_reference = m.position_rad if math.isfinite(m.position_rad) else None
            r = (self._topic_reference, 0.0, 0.0) if self._topic_reference is not None else None
        else:
            r = inputs.reference
        if r is None:
            r = (m.position_rad, 0.0, 0.0)
        signed_current = math.copysign(inputs.current_amplitude_a, self._modelled_current_a)
        torque = inputs.torque_estimate_nm if inputs.torque_estimate_nm is not None else 0.0
        out = self.step(k * 1e-9, m.position_rad, m.velocity_rad_s, signed_current, torque, r[0], r[1],
                        self.torque_demand_nm, reference_acceleration=r[2], measurement_stamp=m.stamp_ns * 1e-9)
        decay = math.exp(-self.params.period_s / self.loop.time_constant_s)
        self._modelled_current_a = (decay * self._modelled_current_a
                                    + (1.0 - decay) * self.loop.dc_gain * out.current_command_a)
        in_force = r[0] if out.mode is not Mode.HOLD else m.position_rad + out.error
        out = ServoOutput(out.current_command_a, out.error, out.saturated, out.mode, out.reference_rejected,
                          out.stale, in_force, estimate_missing)
        self.last_output = out
        return out

    # ------------------------------------------------------------------ step
    def step(self, t: float, measured_position: float, measured_velocity: float,
             measured_current: float, torque_estimate: float, reference: float,
             reference_velocity: float, feedforward_torque: float, *,
             reference_acceleration: float = 0.0, measurement_stamp: float | None = None) -> ServoOutput:
        """One servo period at time ``t`` (s).

        Measurements: position (rad), tach velocity (rad/s), current amplitude (A), torque estimate
        (Nm). Reference: position (rad), velocity (rad/s), acceleration (rad/s²) and feedforward
        torque (Nm); in torque and open-loop modes ``feedforward_torque`` is the torque demand and
        the position reference is not used. ``measurement_stamp`` is the time the measurements were taken
        (None: now); a measurement is fresh when its stamp advanced and every value is finite.
        """
        self._take_measurement(t, measured_position, measured_velocity, measured_current,
                               torque_estimate, measurement_stamp)
        if self._measurement is None:       # nothing valid received yet: cannot servo
            return self._emit(0.0, 0.0, False, None)
        position, velocity, current, torque_est = self._measurement
        rejected = self._take_reference(position, reference, reference_velocity,
                                        reference_acceleration, feedforward_torque)
        alpha = self.accel.update(velocity, self.loop.kt_nm_per_a * current, self.inertia_kg_m2)

        mode = self._mode
        if mode is Mode.PASSIVE:
            self._switch_pending = False
            self._transfer_offset_a = 0.0
            return self._emit(self._passive_current_a(position, velocity), 0.0, False, rejected)
        clipped = False
        if mode is Mode.OPEN_LOOP:
            # the thesis's analyser drove the amplifier directly: the excitation is passed on as it
            # is, without a bumpless offset that would add its own decay to the identified response
            self._switch_pending = False
            self._transfer_offset_a = 0.0
            error = 0.0
            raw_a = self._reference.feedforward_nm * self.loop.amps_per_nm
        elif mode is Mode.TORQUE:
            demand = self._reference.feedforward_nm
            error = demand - torque_est
            torque = ((demand if self.torque_feedforward else 0.0)
                      + self.torque_loop_gain * (error + self._torque_integral_nm_s / self.torque_integral_time_s))
            raw_a = torque * self.loop.amps_per_nm
        else:
            if mode is Mode.HOLD:
                if self._hold_position_rad is None:
                    self._hold_position_rad = position
                ref = _Reference(self._hold_position_rad, 0.0, 0.0, 0.0)
                law = Mode.POSITION_ACCEL
            else:
                ref = self._reference
                law = mode
            error = ref.position_rad - position
            raw_a, clipped = self._position_law(law, ref, position, velocity, alpha)

        if self._switch_pending:
            self._transfer_offset_a = (self._last_output_a - raw_a) if self._decay > 0.0 else 0.0
            self._switch_pending = False
        else:
            self._transfer_offset_a *= self._decay
        demanded = raw_a + self._transfer_offset_a
        command = min(max(demanded, -self.current_limit_a), self.current_limit_a)
        saturated = clipped or command != demanded
        if mode is Mode.TORQUE and not saturated:
            # conditional integration: the integrator does not wind up against the clamp
            self._torque_integral_nm_s += error * self.params.period_s
        return self._emit(command, error, saturated, rejected)

    def _position_law(self, law: Mode, ref: _Reference, position: float, velocity: float,
                      alpha: float) -> tuple[float, bool]:
        """Current request of the PV/PVA law (A) and whether a clamp inside the law acted.

        Linear law in cascade form: the position error asks for the velocity (K_p/K_v) e. Beyond
        e_lin = τ_clamp/K_p (where K_p e alone would reach the current clamp) the demand follows
        the braking curve instead, (K_p/K_v) e_lin + v_b(|e| − e_lin) with
        v_b(d) = a_b (√(t_r² + 2d/a_b) − t_r): the speed from which the joint stops within d at
        the braking acceleration a_b after a current reversal dead time t_r (stopping distance
        v t_r + v²/(2 a_b)). Inside e_lin this is exactly K_p e + K_v (ṙ − ω); a PV law without the
        velocity fed forward (``ServoDesign.pv_velocity_feedforward``) takes ṙ = 0."""
        kp, kv, ka = self.torque_gains_nm(law)
        fed_velocity = ref.velocity_rad_s if law is not Mode.POSITION or self.pv_velocity_feedforward else 0.0
        rate_torque = kv * (fed_velocity - velocity)
        if law is Mode.POSITION_ACCEL:
            rate_torque += ka * (ref.acceleration_rad_s2 - alpha)
        inner_a = (rate_torque + ref.feedforward_nm) * self.loop.amps_per_nm
        if self.params.position_law == PositionLaw.APP_C.value:
            position_a, clipped = self._app_c_position_current(kp, ref.position_rad, position)
            return position_a + inner_a, clipped
        error = ref.position_rad - position
        if kv == 0.0 or kp == 0.0:
            return (kp * error) * self.loop.amps_per_nm + inner_a, False
        e_lin = self.current_limit_a / self.loop.amps_per_nm / kp
        beyond = abs(error) - e_lin
        if beyond <= 0.0:
            return kp * error * self.loop.amps_per_nm + inner_a, False
        a_b, t_r = self.braking_accel_rad_s2, self.current_reversal_s
        demand = kp / kv * e_lin + a_b * (math.sqrt(t_r * t_r + 2.0 * beyond / a_b) - t_r)
        return kv * math.copysign(demand, error) * self.loop.amps_per_nm + inner_a, True

    def _app_c_position_current(self, kp_nm_per_rad: float, reference_rad: float,
                                position_rad: float) -> tuple[float, bool]:
        """App. C position loop as the text intends (docs/CONTROL.md §4): 16-bit resolver counts,
        error clamp ±2047, saturating gain (minimum below the low error limit, maximum above the
        high one, linear between), gain applied to the error, output clamped to the 12-bit D/A and
        converted to amperes through the drive's command scale. The error is reference − position
        (the listing's IPOS − IREF with the output polarity handled here)."""
        n = self.drive.sensors.resolver_counts_per_rev
        iref = int(math.floor(reference_rad * self.counts_per_rad))
        ipos = int(math.floor(position_rad * self.counts_per_rad))
        ierr = (iref - ipos + n // 2) % n - n // 2          # 16-bit two's-complement difference
        lim = self.dac_limit_counts
        clipped = abs(ierr) > lim
        ierr = max(-lim, min(lim, ierr))
        # designed Kp in D/A counts per resolver count: Nm/rad -> Nm per count -> A -> D/A counts
        nominal = kp_nm_per_rad / self.counts_per_rad * self.loop.amps_per_nm / self.amps_per_dac_count
        icont = int(round(nominal * self._appc_gain_ratio(abs(ierr)) * ierr))
        if abs(icont) > lim:
            clipped = True
            icont = max(-lim, min(lim, icont))
        return icont * self.amps_per_dac_count, clipped

    def _appc_gain_ratio(self, abs_error_counts: int) -> float:
        p = self.params
        lo, hi = p.appc_error_low_counts, p.appc_error_high_counts
        if abs_error_counts <= lo:
            return p.appc_gain_min_ratio
        if abs_error_counts >= hi:
            return p.appc_gain_max_ratio
        return p.appc_gain_min_ratio + (p.appc_gain_max_ratio - p.appc_gain_min_ratio) * (
            (abs_error_counts - lo) / (hi - lo))

    # ------------------------------------------------------------------ inputs
    def _take_measurement(self, t: float, position: float, velocity: float, current: float,
                          torque: float, stamp: float | None) -> None:
        stamp = t if stamp is None else stamp
        fresh = (_finite(position, velocity, current, torque, stamp)
                 and (self._last_stamp is None or stamp > self._last_stamp))
        if fresh:
            self._last_stamp = stamp
            self._last_fresh_t = stamp
            self._measurement = (float(position), float(velocity), float(current), float(torque))
        if self._last_fresh_t is None:
            return
        # half a period of slack: the comparison must not depend on the rounding of t
        stale = t - self._last_fresh_t > (self.params.stale_periods + 0.5) * self.params.period_s
        if stale and not self._stale and self._mode is not Mode.PASSIVE:
            if self._mode is not Mode.HOLD:
                self._enter(Mode.HOLD)
        self._stale = stale

    def _take_reference(self, position: float, reference: float, velocity: float,
                        acceleration: float, feedforward: float) -> str | None:
        if self._reference is None:
            # before any good reference: hold where the joint is
            self._reference = _Reference(position, 0.0, 0.0, 0.0)
        reason = self.reference_problem(reference, velocity, acceleration, feedforward)
        if reason is None:
            self._reference = _Reference(float(reference), float(velocity), float(acceleration),
                                         float(feedforward))
        return reason

    def reference_problem(self, reference: float, velocity: float = 0.0, acceleration: float = 0.0,
                          feedforward: float = 0.0) -> str | None:
        """Why this reference would be refused in the current mode, or None (the check ``step``
        applies; the node also runs it on arrival to log a refused topic reference at once)."""
        if not _finite(reference, velocity, acceleration, feedforward):
            return "reference, its derivatives and the feedforward must be finite"
        if self._mode not in _TORQUE_MODES and not self.lower_rad <= reference <= self.upper_rad:
            return (f"reference {reference:.6g} rad outside the joint range "
                    f"[{self.lower_rad:.6g}, {self.upper_rad:.6g}] rad")
        return None

    def _emit(self, command: float, error: float, saturated: bool, rejected: str | None) -> ServoOutput:
        self._last_output_a = command
        return ServoOutput(command, error, saturated, self._mode, rejected, self._stale)

