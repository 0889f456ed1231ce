"""Resolver, tachometer and phase-current measurement chain of each joint (SOURCES §1D, App. B).

All constants come from ``ddarm_description`` ``SensorSpec``; every random draw from the one
``numpy.random.Generator`` given to ``SensorBank`` (same seed, same readings). The chain and the
choices not in the catalogue are documented in docs/DRIVE_MODEL.md §5.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ddarm_description.motors import SensorSpec


def resolver_counts(angle_rad: np.ndarray, bits: int) -> np.ndarray:
    """R/D word of the joint angle: ``floor(θ/2π · 2^bits) mod 2^bits`` (CONVENTIONS.md)."""
    n = 1 << bits
    return np.mod(np.floor(np.asarray(angle_rad) * (n / (2.0 * math.pi))), n).astype(np.int64)


def resolver_angle_rad(counts: np.ndarray, bits: int) -> np.ndarray:
    """Angle of a resolver word, wrapped to [-π, π) rad (the word itself is one revolution)."""
    n = 1 << bits
    c = np.asarray(counts)
    return (c - n * (c >= n // 2)) * (2.0 * math.pi / n)


def adc_counts(volts: np.ndarray, spec: SensorSpec) -> np.ndarray:
    """12-bit ADC code ``clip(round(204.8 V + 2048), 0, 4095)`` (App. B); round half up."""
    top = float((1 << spec.adc_bits) - 1)
    code = np.floor(np.asarray(volts) * spec.adc_counts_per_v + (spec.adc_zero_count + 0.5))
    return np.minimum(np.maximum(code, 0.0), top).astype(np.int64)


def adc_volts(counts: np.ndarray, spec: SensorSpec) -> np.ndarray:
    """Inverse of the ADC code as App. B converts it: ``V = (N - 2048)/204.8``."""
    return (np.asarray(counts, dtype=float) - spec.adc_zero_count) / spec.adc_counts_per_v


def nominal_phase_current_a(counts: np.ndarray, spec: SensorSpec) -> np.ndarray:
    """Measured amperes: ADC code through the *nominal* chain (offsets and gain errors stay in)."""
    return adc_volts(counts, spec) / spec.current_sense_v_per_a


def isolation_output_v(phase_currents_a: np.ndarray, spec: SensorSpec) -> np.ndarray:
    """Noise-free isolation-amplifier output for phase currents of shape (..., 3), V.

    ``u = 30 (1 + g_p) R_s i_p`` is compressed near zero, ``u |u| / sqrt(u² + d²)`` with ``d`` the
    catalogue ``isolation_deadband_v`` (gain 0 at zero, 0.71 at |u| = d, > 0.98 beyond 5 d), then
    the output offset of phase p is added.
    """
    gain = spec.current_sense_v_per_a * (1.0 + np.asarray(spec.isolation_gain_errors))
    offsets = np.asarray(spec.isolation_offsets_v)
    return _compress(np.asarray(phase_currents_a) * gain, spec.isolation_deadband_v) + offsets


def _compress(u: np.ndarray, d: float) -> np.ndarray:
    return u * np.abs(u) / np.sqrt(u * u + d * d) if d > 0.0 else u


@dataclass(frozen=True)
class SensorReadings:
    """One control tick's measurements for all joints (the sensor topics' payloads)."""
    resolver_counts: np.ndarray      # (J,) int, 16-bit word
    position_rad: np.ndarray         # (J,) resolver angle, wrapped to [-π, π)
    tach_v: np.ndarray               # (J,) tachometer volts
    velocity_rad_s: np.ndarray       # (J,) tach volts / tach gain
    phase_adc_counts: np.ndarray     # (J, 3) int, ADC codes of phases a, b, c
    phase_currents_a: np.ndarray     # (J, 3) nominal-chain amperes from the codes


class SensorBank:
    """Resolver, tach and current-sensing chains of ``n_joints`` joints sharing one generator."""

    def __init__(self, spec: SensorSpec, n_joints: int, rng: np.random.Generator):
        if n_joints < 1:
            raise ValueError(f"n_joints must be >= 1, got {n_joints}")
        self._spec = spec
        self._n = n_joints
        self._rng = rng
        self._ones = np.ones(n_joints)
        self._ripple_order = float(spec.tach_ripple_per_revolution)
        # each tach's commutator is at its own, fixed, unknown angle relative to the resolver
        self._tach_ripple_phase = rng.uniform(0.0, 2.0 * math.pi, n_joints)
        self._noise_scale = np.array([spec.tach_noise_v_rms] + [spec.current_noise_v_rms] * 3)
        # the chain's per-phase constants, once (np.asarray of the spec tuples costs ~1 µs a call)
        self._iso_gain = spec.current_sense_v_per_a * (1.0 + np.asarray(spec.isolation_gain_errors))
        self._iso_offset = np.asarray(spec.isolation_offsets_v, dtype=float)
        self._ones3 = np.ones(3)

    def sample(self, rotor_angle_rad: np.ndarray, rotor_speed_rad_s: np.ndarray,
               phase_currents_a: np.ndarray) -> SensorReadings:
        """Measure true joint angles (rad), speeds (rad/s) and phase currents (A, shape (J, 3))."""
        angle = np.asarray(rotor_angle_rad, dtype=float)
        speed = np.asarray(rotor_speed_rad_s, dtype=float)
        currents = np.asarray(phase_currents_a, dtype=float)
        if angle.shape != self._ones.shape or speed.shape != self._ones.shape or currents.shape != (self._n, 3):
            raise ValueError(f"expected shapes ({self._n},), ({self._n},), ({self._n}, 3); got "
                             f"{angle.shape}, {speed.shape}, {currents.shape}")
        if not math.isfinite((angle + speed + currents @ self._ones3) @ self._ones):
            raise ValueError(f"non-finite sensor input: angle {angle}, speed {speed}, currents {currents}")
        s = self._spec
        noise = self._rng.standard_normal((self._n, 4)) * self._noise_scale
        counts = resolver_counts(angle, s.resolver_bits)
        ripple = 1.0 + s.tach_ripple_fraction * np.sin(self._ripple_order * angle + self._tach_ripple_phase)
        tach_v = s.tach_gain_v_per_rad_s * speed * ripple + noise[:, 0]
        iso_v = _compress(currents * self._iso_gain, s.isolation_deadband_v) + self._iso_offset
        codes = adc_counts(iso_v + noise[:, 1:], s)
        return SensorReadings(resolver_counts=counts,
                              position_rad=resolver_angle_rad(counts, s.resolver_bits),
                              tach_v=tach_v,
                              velocity_rad_s=tach_v / s.tach_gain_v_per_rad_s,
                              phase_adc_counts=codes,
                              phase_currents_a=nominal_phase_current_a(codes, s))
