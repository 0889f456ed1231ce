"""Motor catalogue (thesis Table 7-I), the fig. 7-3 amplifier and the drive's sensor chain.

Conventions (SI throughout):
- Phase currents are ``i_p = I0 sin(theta_e + phase_p)``; ``I0`` is the phase-current amplitude,
  the quantity Table 7-I's current limits refer to.
- ``kt_nm_per_a`` is torque per ampere of amplitude ``I0``; the per-phase constant of (7.1) is
  ``phase_torque_constant = kt / 1.5`` because sin² summed over three phases is 3/2 (SOURCES §3C-1).
- The per-phase back-emf amplitude is ``phase_torque_constant * omega`` (power balance).
- Dissipation at amplitude ``I0`` is ``1.5 R I0²`` (three phases, mean of sin² = 1/2), so the rated
  motor constant ``k_m = tau/sqrt(P)`` fixes the phase resistance.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ._fields import Fields, load_yaml
from .errors import ParameterError
from .paths import config_dir

THREE_PHASE_FACTOR = 1.5
"""sin²(θ) + sin²(θ+120°) + sin²(θ+240°) = 3/2 for every θ."""


def current_amplitude_a(phase_currents) -> float:
    """Phase-current amplitude (A) from the three measured phases: sqrt(2/3 Σ (i_p − ī)²).

    For balanced sinusoidal phases Σ i_p² = 3/2 I². The mean ī (zero-sequence part) is removed
    first: it carries the common part of the isolation offsets, which would otherwise read as a
    current at zero request. What is left of the offsets (their differences, a few tens of mA on
    these sensors) biases the amplitude slightly; the acceleration estimate's low-frequency tach
    path absorbs a constant bias (docs/CONTROL.md §7). Plain floats, not numpy: the simulator
    computes it every tick for every joint."""
    a, b, c = (float(i) for i in phase_currents)
    mean = (a + b + c) / 3.0
    return math.sqrt(2.0 / 3.0 * ((a - mean) ** 2 + (b - mean) ** 2 + (c - mean) ** 2))


PHASE_ANGLES_RAD = np.array([0.0, 2.0 * math.pi / 3.0, 4.0 * math.pi / 3.0])
"""φ_p of phases (a, b, c) in (7.1): i_p = I sin(θ_e + φ_p) (docs/CONVENTIONS.md)."""


@dataclass(frozen=True)
class RippleHarmonic:
    """One harmonic of the torque-constant ripple, Kt(θ) = Kt0 (1 + a cos(n θ + φ)), θ mechanical."""
    per_revolution: int
    amplitude: float
    phase_rad: float


@dataclass(frozen=True)
class ThermalSpec:
    """One-node winding thermal model: C dT/dt = P - (T - T_ambient)/R_th."""
    time_constant_s: float
    ambient_c: float
    insulation_limit_c: float
    derate_start_c: float
    fault_c: float
    resistance_tempco_per_k: float


@dataclass(frozen=True)
class MotorSpec:
    """A brushless motor of Table 7-I with its derived electrical parameters."""
    name: str
    description: str
    diameter_m: float
    peak_torque_nm: float
    rotor_inertia_kg_m2: float
    poles: int
    instantaneous_current_a: float
    continuous_current_a: float
    mass_kg: float
    motor_constant_nm_per_sqrt_w: float
    rotor_mass_kg: float
    axial_length_m: float
    stator_slots: int
    brake_holding_torque_nm: float
    torque_ripple: tuple[RippleHarmonic, ...]
    thermal: ThermalSpec
    reluctance_torque_nm_per_a2: float = 0.0
    """k_r of the torque's even-in-current term k_r |i|², Nm per A² of phase-current amplitude: the
    reluctance torque (3/2) p (L_d − L_q) i_d i_q of a salient rotor whose drive commutates with the
    current vector δ off the q axis (a misadjusted resolver, the thesis's cause of the fig. 7-7
    CW/CCW asymmetry, §7.5.1), = (3/4) p (L_d − L_q) sin 2δ |i|². One coefficient: fig. 7-7 fixes the
    product, not L_d − L_q and δ apart. 0 on a well-adjusted drive. |k_r| I_max ≤ K_t, so the
    torque keeps the current's sign up to the instantaneous current."""

    @property
    def pole_pairs(self) -> int:
        return self.poles // 2

    @property
    def kt_nm_per_a(self) -> float:
        """Torque per ampere of phase-current amplitude (peak torque / instantaneous current)."""
        return self.peak_torque_nm / self.instantaneous_current_a

    @property
    def phase_torque_constant_nm_per_a(self) -> float:
        """K_t of (7.1): torque = K_t Σ i_p sin(θ_e + phase_p)."""
        return self.kt_nm_per_a / THREE_PHASE_FACTOR

    @property
    def back_emf_v_s_per_rad(self) -> float:
        """Per-phase back-emf amplitude per rad/s of rotor speed."""
        return self.phase_torque_constant_nm_per_a

    @property
    def phase_resistance_ohm(self) -> float:
        """Phase resistance at ambient from the rated motor constant: k_m² = 1.5 K_t²/R."""
        k = self.phase_torque_constant_nm_per_a
        return THREE_PHASE_FACTOR * k * k / self.motor_constant_nm_per_sqrt_w ** 2

    @property
    def continuous_torque_nm(self) -> float:
        return self.kt_nm_per_a * self.continuous_current_a

    @property
    def stator_mass_kg(self) -> float:
        return self.mass_kg - self.rotor_mass_kg

    @property
    def thermal_resistance_k_per_w(self) -> float:
        """Chosen so that the continuous current reaches the insulation limit at ambient."""
        p_cont = THREE_PHASE_FACTOR * self.phase_resistance_ohm * self.continuous_current_a ** 2
        return (self.thermal.insulation_limit_c - self.thermal.ambient_c) / p_cont

    @property
    def thermal_capacitance_j_per_k(self) -> float:
        return self.thermal.time_constant_s / self.thermal_resistance_k_per_w

    def winding_resistance_ohm(self, temperature_c):
        """Copper phase resistance at ``temperature_c`` (°C, scalar or array):
        ``R_amb (1 + α (T − T_amb))``, ohm. The one home of the formula: the simulated drive and
        thermal model, and the motor-constant analysis of a bag, all take it from here."""
        th = self.thermal
        return self.phase_resistance_ohm * (1.0 + th.resistance_tempco_per_k * (temperature_c - th.ambient_c))

    def dissipation_w(self, current_amplitude_a: float) -> float:
        """Copper loss at ambient resistance for a phase-current amplitude."""
        return THREE_PHASE_FACTOR * self.phase_resistance_ohm * current_amplitude_a ** 2

    def rotor_inertia_tensor(self) -> np.ndarray:
        """Rotor inertia in a frame whose y axis is the motor axis (transverse: thick disk)."""
        j = self.rotor_inertia_kg_m2
        transverse = 0.5 * j + self.rotor_mass_kg * self.axial_length_m ** 2 / 12.0
        return np.diag([transverse, j, transverse])


@dataclass(frozen=True)
class AmplifierSpec:
    """PWM current-loop amplifier of fig. 7-3 (design targets, see DriveModel for gains)."""
    bus_voltage_v: float
    pwm_frequency_hz: float
    no_load_poles_hz: tuple[float, float]
    dc_gain_db: float
    command_full_scale_v: float


@dataclass(frozen=True)
class SensorSpec:
    """Resolver, tachometer and phase-current measurement chain (App. B)."""
    resolver_bits: int
    commutation_bits: int
    tach_gain_v_per_rad_s: float
    tach_ripple_fraction: float
    tach_noise_v_rms: float
    tach_ripple_per_revolution: int
    shunt_ohm: float
    isolation_gain_v_per_v: float
    isolation_offsets_v: tuple[float, float, float]
    isolation_gain_errors: tuple[float, float, float]
    isolation_deadband_v: float
    current_noise_v_rms: float
    adc_bits: int
    adc_counts_per_v: float
    adc_zero_count: int
    adc_channels: tuple[int, int, int]
    dac_bits: int
    dac_limit_counts: int

    @property
    def current_sense_v_per_a(self) -> float:
        """Nominal volts at the ADC per phase ampere (shunt x isolation gain); also the K_i of fig. 7-3."""
        return self.shunt_ohm * self.isolation_gain_v_per_v

    @property
    def resolver_counts_per_rev(self) -> int:
        return 1 << self.resolver_bits

    @property
    def resolver_count_rad(self) -> float:
        """One resolver count (rad): the position quantum of every measured joint angle."""
        return 2.0 * math.pi / self.resolver_counts_per_rev


@dataclass(frozen=True)
class DriveModel:
    """Amplifier + motor of fig. 7-3 for one joint, in its DC-equivalent (rotor-frame) form.

    Signal path: V_m = k_a (k1 ΔV - K_i i), L di/dt = V_m - r i - k_b ω, τ = k_t i, with i the
    phase-current amplitude. The inductance and loop gain are not in the seed; they are fixed by
    placing the no-load poles (rotor inertia only) where §7.3.1 measured them:
    pole sum (r + K_i k_a)/L and pole product k_t k_b/(J_m L).
    """
    motor: MotorSpec
    amplifier: AmplifierSpec
    sensors: SensorSpec

    @property
    def kt_nm_per_a(self) -> float:
        return self.motor.kt_nm_per_a

    @property
    def kb_v_s_per_rad(self) -> float:
        return self.motor.back_emf_v_s_per_rad

    @property
    def _pole_sum_rad_s(self) -> float:
        return 2.0 * math.pi * sum(self.amplifier.no_load_poles_hz)

    @property
    def _pole_product_rad2_s2(self) -> float:
        p1, p2 = self.amplifier.no_load_poles_hz
        return (2.0 * math.pi) ** 2 * p1 * p2

    @property
    def phase_inductance_h(self) -> float:
        return (self.kt_nm_per_a * self.kb_v_s_per_rad
                / (self.motor.rotor_inertia_kg_m2 * self._pole_product_rad2_s2))

    @property
    def current_loop_resistance_ohm(self) -> float:
        """r + K_i k_a: the winding plus the proportional current loop's gain (ohm), at ambient."""
        return self.motor.phase_resistance_ohm + self.current_feedback_gain_v_per_a * self.pwm_gain_v_per_v

    @property
    def current_loop_time_constant_s(self) -> float:
        """L / (r + K_i k_a): the closed current loop's time constant, the fast pole of fig. 7-3."""
        return self.phase_inductance_h / self.current_loop_resistance_ohm

    @property
    def current_loop_dc_gain(self) -> float:
        """K_i k_a / (r + K_i k_a): phase-current amplitude per amp of request in steady state (< 1)."""
        return self.current_feedback_gain_v_per_a * self.pwm_gain_v_per_v / self.current_loop_resistance_ohm

    @property
    def current_feedback_gain_v_per_a(self) -> float:
        """K_i: the amplifier's current feedback, through the same shunt and isolation amplifier."""
        return self.sensors.current_sense_v_per_a

    @property
    def pwm_gain_v_per_v(self) -> float:
        """k_a: bus volts applied per volt of current error."""
        loop_resistance = self.phase_inductance_h * self._pole_sum_rad_s
        return (loop_resistance - self.motor.phase_resistance_ohm) / self.current_feedback_gain_v_per_a

    @property
    def command_gain_v_per_v(self) -> float:
        """k1, chosen so the no-load DC gain ω_tach/ΔV is ``dc_gain_db`` (tach volts per volt)."""
        dc_gain = 10.0 ** (self.amplifier.dc_gain_db / 20.0)
        return dc_gain * self.kb_v_s_per_rad / (self.sensors.tach_gain_v_per_rad_s * self.pwm_gain_v_per_v)

    @property
    def current_demand_a_per_v(self) -> float:
        """Phase-current amplitude demanded per command volt: k1/K_i."""
        return self.command_gain_v_per_v / self.current_feedback_gain_v_per_a

    def transfer_function(self, load_inertia_kg_m2: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
        """ω/ΔV of fig. 7-3 as (numerator, denominator) polynomial coefficients in s, rad/s per V."""
        if not math.isfinite(load_inertia_kg_m2) or load_inertia_kg_m2 < 0.0:
            raise ValueError(f"load inertia must be finite and >= 0, got {load_inertia_kg_m2}")
        j = self.motor.rotor_inertia_kg_m2 + load_inertia_kg_m2
        l = self.phase_inductance_h
        ka = self.pwm_gain_v_per_v
        num = np.array([self.command_gain_v_per_v * ka * self.kt_nm_per_a / (j * l)])
        den = np.array([1.0,
                        (self.motor.phase_resistance_ohm + self.current_feedback_gain_v_per_a * ka) / l,
                        self.kt_nm_per_a * self.kb_v_s_per_rad / (j * l)])
        return num, den

    def open_loop_poles_hz(self, load_inertia_kg_m2: float = 0.0) -> np.ndarray:
        """Magnitudes of the two open-loop poles in Hz, slow first (real at the catalogue values)."""
        _, den = self.transfer_function(load_inertia_kg_m2)
        roots = np.roots(den)
        return np.sort(np.abs(roots)) / (2.0 * math.pi)

    def dc_gain_rad_s_per_v(self) -> float:
        return self.command_gain_v_per_v * self.pwm_gain_v_per_v / self.kb_v_s_per_rad


@dataclass(frozen=True)
class MotorCatalogue:
    motors: dict[str, MotorSpec]
    amplifier: AmplifierSpec
    sensors: SensorSpec
    source: str

    def motor(self, name: str) -> MotorSpec:
        try:
            return self.motors[name]
        except KeyError:
            raise ParameterError(self.source, f"motors.{name}",
                                 f"unknown motor (known: {', '.join(sorted(self.motors))})") from None

    def drive(self, motor_name: str) -> DriveModel:
        return DriveModel(self.motor(motor_name), self.amplifier, self.sensors)


def _motor(name: str, f: Fields) -> MotorSpec:
    ripple = f.raw("torque_ripple")
    if not isinstance(ripple, list):
        raise f.error("torque_ripple", "must be a list of harmonics")
    harmonics = []
    for i, _ in enumerate(ripple):
        h = Fields(ripple[i], f.source, f.path(f"torque_ripple[{i}]"))
        harmonics.append(RippleHarmonic(h.integer("per_revolution", minimum=1),
                                        h.number("amplitude", minimum=0.0, maximum=0.5),
                                        h.number("phase_rad")))
    t = f.sub("thermal")
    thermal = ThermalSpec(t.number("time_constant_s", positive=True), t.number("ambient_c"),
                          t.number("insulation_limit_c"), t.number("derate_start_c"),
                          t.number("fault_c"), t.number("resistance_tempco_per_k", nonnegative=True))
    if not thermal.ambient_c < thermal.derate_start_c < thermal.fault_c:
        raise t.error("derate_start_c", "need ambient_c < derate_start_c < fault_c")
    if thermal.insulation_limit_c <= thermal.ambient_c:
        raise t.error("insulation_limit_c", "must exceed ambient_c")
    poles = f.integer("poles", minimum=2)
    if poles % 2:
        raise f.error("poles", f"must be even (pole pairs), got {poles}")
    spec = MotorSpec(
        name=name, description=f.string("description", ""),
        diameter_m=f.number("diameter_m", positive=True),
        peak_torque_nm=f.number("peak_torque_nm", positive=True),
        rotor_inertia_kg_m2=f.number("rotor_inertia_kg_m2", positive=True),
        poles=poles,
        instantaneous_current_a=f.number("instantaneous_current_a", positive=True),
        continuous_current_a=f.number("continuous_current_a", positive=True),
        mass_kg=f.number("mass_kg", positive=True),
        motor_constant_nm_per_sqrt_w=f.number("motor_constant_nm_per_sqrt_w", positive=True),
        rotor_mass_kg=f.number("rotor_mass_kg", positive=True),
        axial_length_m=f.number("axial_length_m", positive=True),
        stator_slots=f.integer("stator_slots", minimum=3),
        brake_holding_torque_nm=f.number("brake_holding_torque_nm", positive=True),
        torque_ripple=tuple(harmonics), thermal=thermal,
        reluctance_torque_nm_per_a2=f.number("reluctance_torque_nm_per_a2", 0.0))
    if abs(spec.reluctance_torque_nm_per_a2) * spec.instantaneous_current_a > spec.kt_nm_per_a:
        raise f.error("reluctance_torque_nm_per_a2",
                      f"|k_r| I_max must not exceed K_t ({spec.kt_nm_per_a / spec.instantaneous_current_a:.4g} "
                      f"Nm/A² for this motor): the torque would change sign against the current")
    if spec.rotor_mass_kg >= spec.mass_kg:
        raise f.error("rotor_mass_kg", "must be less than mass_kg")
    if spec.continuous_current_a > spec.instantaneous_current_a:
        raise f.error("continuous_current_a", "must not exceed instantaneous_current_a")
    return spec


def _overridden(base: dict, overrides: dict, source: str, where: str = "catalogue_overrides") -> dict:
    """``base`` with ``overrides`` merged in, mapping by mapping; an override must name a key the
    catalogue has (a misspelt key would otherwise be ignored without a word)."""
    if not isinstance(overrides, dict):
        raise ParameterError(source, where, f"must be a mapping, got {overrides!r}")
    out = dict(base)
    for key, value in overrides.items():
        if key not in base:
            raise ParameterError(source, f"{where}.{key}", f"the catalogue has no such field "
                                                          f"(it has: {', '.join(map(str, base))})")
        if isinstance(base[key], dict):
            out[key] = _overridden(base[key], value, source, f"{where}.{key}")
        else:
            out[key] = value
    return out


def load_catalogue(path: str | Path | None = None, overrides: dict | None = None,
                   overrides_source: str = "<overrides>") -> MotorCatalogue:
    """Load and validate the motor catalogue (default: the package's ``config/motors.yaml``), with
    an arm set's ``catalogue_overrides`` merged in first (``overrides_source`` names that set)."""
    path = Path(path) if path is not None else config_dir() / "motors.yaml"
    data = load_yaml(path)
    source = str(path)
    if overrides:
        data = _overridden(data, overrides, overrides_source)
        source = f"{path} with the catalogue_overrides of {overrides_source}"
    root = Fields(data, source)
    root.unknown_keys({"motors", "amplifier", "sensors"})
    motors_f = root.sub("motors")
    motors = {name: _motor(name, motors_f.sub(name)) for name in motors_f.data}
    if not motors:
        raise root.error("motors", "no motor defined")
    a = root.sub("amplifier")
    poles = a.numbers("no_load_poles_hz", 2)
    if not 0.0 < poles[0] < poles[1]:
        raise a.error("no_load_poles_hz", "need 0 < slow pole < fast pole")
    amplifier = AmplifierSpec(a.number("bus_voltage_v", positive=True), a.number("pwm_frequency_hz", positive=True),
                              poles, a.number("dc_gain_db"), a.number("command_full_scale_v", positive=True))
    s = root.sub("sensors")
    sensors = SensorSpec(
        resolver_bits=s.integer("resolver_bits", minimum=8), commutation_bits=s.integer("commutation_bits", minimum=4),
        tach_gain_v_per_rad_s=s.number("tach_gain_v_per_rad_s", positive=True),
        tach_ripple_fraction=s.number("tach_ripple_fraction", minimum=0.0, maximum=0.5),
        tach_noise_v_rms=s.number("tach_noise_v_rms", nonnegative=True),
        tach_ripple_per_revolution=s.integer("tach_ripple_per_revolution", minimum=1),
        shunt_ohm=s.number("shunt_ohm", positive=True),
        isolation_gain_v_per_v=s.number("isolation_gain_v_per_v", positive=True),
        isolation_offsets_v=s.numbers("isolation_offsets_v", 3),
        isolation_gain_errors=s.numbers("isolation_gain_errors", 3),
        isolation_deadband_v=s.number("isolation_deadband_v", nonnegative=True),
        current_noise_v_rms=s.number("current_noise_v_rms", nonnegative=True),
        adc_bits=s.integer("adc_bits", minimum=8), adc_counts_per_v=s.number("adc_counts_per_v", positive=True),
        adc_zero_count=s.integer("adc_zero_count", minimum=0),
        adc_channels=tuple(int(c) for c in s.numbers("adc_channels", 3)),
        dac_bits=s.integer("dac_bits", minimum=8), dac_limit_counts=s.integer("dac_limit_counts", minimum=1))
    catalogue = MotorCatalogue(motors, amplifier, sensors, source)
    for name in motors:
        drive = catalogue.drive(name)
        if drive.pwm_gain_v_per_v <= 0.0:
            raise ParameterError(source, f"motors.{name}",
                                 "the no-load poles need a loop resistance above the phase resistance")
    return catalogue
