"""Test-only stand-in for the simulator's drive and current-sensor chain (docs/CONVENTIONS.md).

Written independently of ``estimator.py`` (explicit per-phase formulas, no shared helpers) so the
tests compare two implementations of the conventions. The real chain is the simulator's; later
integration tests run the estimator against it.

Drive: an ideal current source commutated at the true electrical angle, holding the motor torque
that balances the calibration fixture, so the phase-current amplitude is
``I0 = tau / (kt (1 + ripple(theta)))`` (the ripple is the catalogue's). Sensor, per phase:
shunt -> isolation amplifier (gain x (1 + gain error), soft dead band ``v - d tanh(v/d)`` near zero,
output offset) -> noise at the ADC input -> ``N = clip(round(204.8 V + 2048), 0, 4095)``.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from ddarm_description.motors import MotorSpec, SensorSpec


@dataclass(frozen=True)
class Chain:
    """One joint's drive + sensor chain. Defaults come from the catalogue; tests override fields."""
    motor: MotorSpec
    sensors: SensorSpec
    phase_sequence: int = -1
    """-1 'reversed' (App. B, sim default), +1 'forward'."""
    commutation_offset_rad: float = 0.7
    """Electrical angle at rotor angle 0; arbitrary (the sim's is a parameter to be calibrated)."""
    offsets_v: tuple[float, float, float] | None = None
    gain_errors: tuple[float, float, float] | None = None
    deadband_v: float | None = None
    noise_v_rms: float | None = None
    ripple: tuple | None = None
    """(per_revolution, amplitude, phase_rad) triples; None = the catalogue's."""

    def _offsets(self) -> tuple[float, float, float]:
        return self.sensors.isolation_offsets_v if self.offsets_v is None else self.offsets_v

    def _gains(self) -> tuple[float, float, float]:
        return self.sensors.isolation_gain_errors if self.gain_errors is None else self.gain_errors

    def _deadband(self) -> float:
        return self.sensors.isolation_deadband_v if self.deadband_v is None else self.deadband_v

    def _noise(self) -> float:
        return self.sensors.current_noise_v_rms if self.noise_v_rms is None else self.noise_v_rms

    def _ripple(self) -> tuple:
        if self.ripple is None:
            return tuple((h.per_revolution, h.amplitude, h.phase_rad) for h in self.motor.torque_ripple)
        return self.ripple

    def with_(self, **kw) -> Chain:
        return replace(self, **kw)

    def kt_of_theta(self, theta: np.ndarray) -> np.ndarray:
        """Catalogue Kt(θ) per ampere of amplitude."""
        k = np.ones_like(np.asarray(theta, dtype=float))
        for n, a, psi in self._ripple():
            k = k + a * np.cos(n * theta + psi)
        return self.motor.kt_nm_per_a * k

    def electrical_angle(self, theta: np.ndarray) -> np.ndarray:
        return self.phase_sequence * self.motor.pole_pairs * np.asarray(theta) + self.commutation_offset_rad

    def phase_currents(self, torque_nm: np.ndarray, theta: np.ndarray) -> np.ndarray:
        """True phase currents (A), shape (..., 3), producing ``torque_nm`` at rotor angle ``theta``."""
        theta = np.asarray(theta, dtype=float)
        i0 = np.asarray(torque_nm, dtype=float) / self.kt_of_theta(theta)
        te = self.electrical_angle(theta)
        return np.stack([i0 * np.sin(te), i0 * np.sin(te + 2 * math.pi / 3), i0 * np.sin(te + 4 * math.pi / 3)],
                        axis=-1)

    def motor_torque(self, currents_a: np.ndarray, theta: np.ndarray) -> np.ndarray:
        """CONVENTIONS torque: K_phase Σ i_p sin(θ_e + φ_p) (1 + ripple)."""
        te = self.electrical_angle(theta)
        s = (currents_a[..., 0] * np.sin(te) + currents_a[..., 1] * np.sin(te + 2 * math.pi / 3)
             + currents_a[..., 2] * np.sin(te + 4 * math.pi / 3))
        return self.kt_of_theta(theta) / 1.5 * s

    def sensor_volts(self, currents_a: np.ndarray, rng: np.random.Generator) -> np.ndarray:
        """Isolation-amplifier output at the ADC input (V), noise included."""
        s = self.sensors
        v = currents_a * s.shunt_ohm * s.isolation_gain_v_per_v * (1.0 + np.asarray(self._gains()))
        d = self._deadband()
        if d > 0.0:
            v = v - d * np.tanh(v / d)
        v = v + np.asarray(self._offsets())
        return v + rng.normal(0.0, self._noise(), size=v.shape)

    def adc(self, currents_a: np.ndarray, rng: np.random.Generator) -> np.ndarray:
        s = self.sensors
        n = np.round(s.adc_counts_per_v * self.sensor_volts(currents_a, rng) + s.adc_zero_count)
        return np.clip(n, 0, (1 << s.adc_bits) - 1)

    def resolver(self, theta: np.ndarray) -> np.ndarray:
        """Resolver reading (rad): count = floor(θ/2π · 2^bits) mod 2^bits."""
        per_rev = 1 << self.sensors.resolver_bits
        count = np.mod(np.floor(np.asarray(theta) / (2 * math.pi) * per_rev), per_rev)
        return count * (2 * math.pi / per_rev)


@dataclass(frozen=True)
class Run:
    """A recorded calibration run: what the sim's fixture would log."""
    rotor_angle_rad: np.ndarray
    adc_counts: np.ndarray
    applied_torque_nm: np.ndarray
    zero_current_adc: np.ndarray
    true_rotor_angle_rad: np.ndarray


def calibration_run(chain: Chain, rng: np.random.Generator, *, max_torque_nm: float = 60.0,
                    levels: int = 6, positions: int = 240, zero_samples: int = 400) -> Run:
    """Joint locked at ``positions`` rotor angles over one revolution; at each, torques
    ±max·k/levels (k = 1..levels) are applied; plus zero-current samples (drive disabled)."""
    # Offsetting the grid by a random fraction avoids sampling the ripple only at its nodes.
    theta = (np.arange(positions) + rng.uniform()) * (2 * math.pi / positions)
    mags = max_torque_nm * np.arange(1, levels + 1) / levels
    torques = np.concatenate([mags, -mags])
    th, tq = np.meshgrid(theta, torques, indexing="ij")
    th, tq = th.ravel(), tq.ravel()
    counts = chain.adc(chain.phase_currents(tq, th), rng)
    zero = chain.adc(np.zeros((zero_samples, 3)), rng)
    return Run(chain.resolver(th), counts, tq, zero, th)
