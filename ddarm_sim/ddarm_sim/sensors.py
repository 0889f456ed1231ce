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
        self._tach_ripple_phase = rng.uniform(0.0, 2.0 * math.pi, n_joints).tolist()
        self._noise_scale = np.array([spec.tach_noise_v_rms] + [spec.current_noise_v_rms] * 3)
        # the chain's per-phase constants, once, as the floats the per-tick loop reads
        self._iso_gain = (spec.current_sense_v_per_a * (1.0 + np.asarray(spec.isolation_gain_errors))).tolist()
        self._iso_offset = [float(v) for v in spec.isolation_offsets_v]

    def sample(self, rotor_angle_rad: np.ndarray, rotor_speed_rad_s: np.ndarray,
               phase_currents_a: np.ndarray) -> SensorReadings:
        """Measure true joint angles (rad), speeds (rad/s) and phase currents (A, shape (J, 3)).

        The same chain as the module's array functions, in scalar Python: on 3 joints numpy's
        per-call cost was most of the tick (about 45 calls); the operations and their order are
        the same, so the readings are identical to the bit (test_sensors.py).
        """
        angle = np.asarray(rotor_angle_rad, dtype=float)
        speed = np.asarray(rotor_speed_rad_s, dtype=float)
        currents = np.asarray(phase_currents_a, dtype=float)
        if angle.shape != self._ones.shape or speed.shape != self._ones.shape or currents.shape != (self._n, 3):
            raise ValueError(f"expected shapes ({self._n},), ({self._n},), ({self._n}, 3); got "
                             f"{angle.shape}, {speed.shape}, {currents.shape}")
        angles, speeds, phase_currents = angle.tolist(), speed.tolist(), currents.tolist()
        if not math.isfinite(sum(angles) + sum(speeds) + sum(map(sum, phase_currents))):
            raise ValueError(f"non-finite sensor input: angle {angle}, speed {speed}, currents {currents}")
        s = self._spec
        noise = (self._rng.standard_normal((self._n, 4)) * self._noise_scale).tolist()
        words = 1 << s.resolver_bits
        to_counts, to_rad, half = words / (2.0 * math.pi), 2.0 * math.pi / words, words // 2
        tach_gain, ripple_fraction, order = s.tach_gain_v_per_rad_s, s.tach_ripple_fraction, self._ripple_order
        d, cpv, zero = s.isolation_deadband_v, s.adc_counts_per_v, s.adc_zero_count
        code_offset, top, sense = zero + 0.5, float((1 << s.adc_bits) - 1), s.current_sense_v_per_a
        iso_gain, iso_offset = self._iso_gain, self._iso_offset
        counts, position, tach, velocity, codes, amperes = [], [], [], [], [], []
        for a, w, phase_i, nz, ripple_phase in zip(angles, speeds, phase_currents, noise,
                                                   self._tach_ripple_phase):
            c = math.floor(a * to_counts) % words
            counts.append(c)
            position.append((c - words if c >= half else c) * to_rad)
            v = tach_gain * w * (1.0 + ripple_fraction * math.sin(order * a + ripple_phase)) + nz[0]
            tach.append(v)
            velocity.append(v / tach_gain)
            row_codes, row_amperes = [], []
            for i, g, off, n in zip(phase_i, iso_gain, iso_offset, nz[1:]):
                u = i * g
                if d > 0.0:
                    u = u * abs(u) / math.sqrt(u * u + d * d)
                code = int(min(max(math.floor((u + off + n) * cpv + code_offset), 0.0), top))
                row_codes.append(code)
                row_amperes.append((code - zero) / cpv / sense)
            codes.append(row_codes)
            amperes.append(row_amperes)
        return SensorReadings(resolver_counts=np.array(counts, dtype=np.int64),
                              position_rad=np.array(position),
                              tach_v=np.array(tach),
                              velocity_rad_s=np.array(velocity),
                              phase_adc_counts=np.array(codes, dtype=np.int64),
                              phase_currents_a=np.array(amperes))
