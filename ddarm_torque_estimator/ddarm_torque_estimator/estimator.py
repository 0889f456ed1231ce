"""Joint torque from measured phase currents (thesis §7.5.1, (7.1), App. A and App. B), pure numpy.

Estimation chain, per sample (docs/TORQUE_ESTIMATOR.md has the equations and the reasons):

1. ADC counts -> volts with the App. B constants of ``SensorSpec``: ``V = (N - 2048)/204.8``.
2. Remove the calibrated per-phase isolation-amplifier offsets (V) and convert to amperes with the
   *nominal* sense gain (shunt x isolation gain), times a per-phase gain correction.
3. The current-sum (KCL) residual ``F = i_a + i_b + i_c`` is reported as a health signal; a wye
   winding cannot carry a net current, so a large F means a broken sensor channel.
4. Flow correction (A.i): ``i_p <- i_p - (F/F*) |i_p|`` with ``F* = sum |i_p|`` (guarded for F* = 0).
5. Electrical angle ``theta_e = order * pole_pairs * theta_rotor + commutation_offset``; ``order`` is
   -1 for the App. B wiring (phase sequence opposite to the resolver count).
6. Torque ``tau = (kt/1.5) * sum_p i_p sin(theta_e + phi_p) * (1 + ripple(theta_rotor))``: ``kt`` is per
   ampere of phase-current *amplitude* (motor convention), the per-phase constant of (7.1) is kt/1.5
   (SOURCES §3C-1); ``kt`` is chosen per torque direction by the sign of the sum.

Bad input policy: the core is stateless, so a block and the same samples one by one give identical
results. A sample with a non-finite current or angle is returned as torque 0 Nm and zero currents,
flagged unhealthy (``FAULT_NONFINITE``), and an error is logged; holding the last good value is a
policy for the consumer (the node), which knows the sample order and how stale a value may become.
"""
from __future__ import annotations

import logging
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from ddarm_description._fields import Fields, load_yaml
from ddarm_description.errors import ParameterError
from ddarm_description.motors import PHASE_ANGLES_RAD, THREE_PHASE_FACTOR, MotorSpec, RippleHarmonic, SensorSpec

LOG = logging.getLogger(__name__)

FORMAT_TAG = "ddarm_torque_calibration/1"

FAULT_NONFINITE = 1
"""A current or the rotor angle was NaN or infinite."""
FAULT_RESIDUAL = 2
"""The KCL residual exceeded the calibrated threshold."""
FAULT_SATURATED = 4
"""An ADC channel sat at a rail (0 or full scale): the current is unknown beyond it."""


class CalibrationError(ParameterError):
    """A calibration file or value is invalid; names the file and the field at fault."""


@dataclass(frozen=True)
class Calibration:
    """Everything the estimator needs for one joint beyond the sensor catalogue."""
    joint: str
    motor: str
    pole_pairs: int
    offsets_v: tuple[float, float, float]
    """Isolation-amplifier output offsets of phases a, b, c (V), subtracted before scaling."""
    gain_corrections: tuple[float, float, float]
    """Multipliers of the nominally scaled phase currents (dimensionless, mean 1)."""
    phase_order: int
    """+1: phase sequence follows the resolver count; -1: opposite (App. B wiring)."""
    commutation_offset_rad: float
    """Electrical angle at rotor angle 0 (rad, electrical)."""
    kt_positive_nm_per_a: float
    kt_negative_nm_per_a: float
    """Torque per ampere of phase-current amplitude, for positive and negative torque."""
    ripple: tuple[RippleHarmonic, ...]
    residual_threshold_a: float
    """|i_a + i_b + i_c| above this is a sensor fault."""
    even_torque_nm_per_a2: float = 0.0
    """k_e of the torque's even-in-current term k_e i², i the estimated current amplitude (Nm/A²):
    what a misadjusted commutation on a salient rotor adds in both directions (the drive model's
    ``reluctance_torque_nm_per_a2``), which kt± alone fit only at one current."""
    note: str = ""
    checked: bool = field(default=False, repr=False, compare=False)
    """True when built by the file parser, which has checked every field already."""

    def __post_init__(self) -> None:
        if not self.checked:
            _validate(self, "<Calibration>")

    def with_changes(self, **changes: Any) -> Calibration:
        return replace(self, **changes)


def uncalibrated(motor: MotorSpec, sensors: SensorSpec, joint: str) -> Calibration:
    """Nominal calibration from the catalogue alone.

    Offsets are App. B's, gains are nominal, Kt is the catalogue's for both directions and there is
    no ripple correction. The phase order and commutation offset are *not known from anything*: we
    take App. B's relation θ_e = 120° - pole_pairs·X (order -1, offset 120°), which holds only for a
    drive wired and aligned like the thesis one; a real or simulated drive must be calibrated.
    """
    kt = motor.kt_nm_per_a
    return Calibration(
        joint=joint, motor=motor.name, pole_pairs=motor.pole_pairs,
        offsets_v=tuple(sensors.isolation_offsets_v), gain_corrections=(1.0, 1.0, 1.0),
        phase_order=-1, commutation_offset_rad=math.radians(120.0),
        kt_positive_nm_per_a=kt, kt_negative_nm_per_a=kt, ripple=(),
        # Drives trip on a current sum of a few per cent of peak current (ground-fault detection);
        # 5 % of the instantaneous rating is far above gain errors and noise at the catalogue values.
        residual_threshold_a=0.05 * motor.instantaneous_current_a,
        note="uncalibrated: App. B offsets, catalogue Kt, App. B phase order/offset (assumed)")


@dataclass(frozen=True)
class Estimate:
    """Result of one call; every array has the sample shape ``(...)`` (currents ``(..., 3)``)."""
    torque_nm: np.ndarray
    currents_a: np.ndarray
    """Offset-, gain- and flow-corrected phase currents (A)."""
    residual_a: np.ndarray
    """KCL residual i_a + i_b + i_c before the flow correction (A)."""
    fault: np.ndarray
    """Bit mask of FAULT_* (uint8); 0 = healthy."""

    @property
    def healthy(self) -> np.ndarray:
        return self.fault == 0


def flow_correct(currents_a: np.ndarray) -> np.ndarray:
    """(A.i): share the current-sum residual F among the phases in proportion to |i_p|.

    The result sums to zero; balanced currents are returned unchanged (F = 0). When F* = Σ|i_p| is
    zero all currents are zero and there is nothing to correct: the guard returns them as they are.
    """
    i = np.asarray(currents_a, dtype=float)
    mag = np.abs(i)
    f = i.sum(axis=-1, keepdims=True)
    f_star = mag.sum(axis=-1, keepdims=True)
    ratio = np.divide(f, f_star, out=np.zeros_like(f), where=f_star > 0.0)
    return i - ratio * mag


def torque_weights(electrical_angle_rad: np.ndarray) -> np.ndarray:
    """sin(θ_e + φ_p) for p = a, b, c, shape (..., 3)."""
    return np.sin(np.asarray(electrical_angle_rad, dtype=float)[..., None] + PHASE_ANGLES_RAD)


RippleArrays = tuple[np.ndarray, np.ndarray, np.ndarray]
"""Amplitudes, harmonic numbers per revolution and phases (rad) of the joints' ripple harmonics,
shape (joints, harmonics), zero-padded to the joint with the most."""


def _ripple_arrays(ripples: Sequence[tuple[RippleHarmonic, ...]]) -> RippleArrays:
    count = max((len(r) for r in ripples), default=0)
    out = np.zeros((3, len(ripples), count))
    for j, ripple in enumerate(ripples):
        for k, h in enumerate(ripple):
            out[:, j, k] = h.amplitude, h.per_revolution, h.phase_rad
    return out[0], out[1], out[2]


def _ripple_sum(arrays: RippleArrays, theta: np.ndarray, joint: int | slice) -> np.ndarray:
    """1 + Σ a cos(n θ + ψ) of the joints ``joint`` (an index: one joint's; a slice: θ's last axis is
    the joints'), harmonic by harmonic in order (a padded harmonic adds exactly 0)."""
    amplitude, per_revolution, phase = (a[joint] for a in arrays)
    out = np.ones_like(theta)
    for k in range(amplitude.shape[-1]):
        out = out + amplitude[..., k] * np.cos(per_revolution[..., k] * theta + phase[..., k])
    return out


class TorqueEstimator:
    """Vectorised torque estimate for one joint, or for several joints at once (a sequence of
    calibrations): any sample shape, one call."""

    def __init__(self, calibration: Calibration | Sequence[Calibration], sensors: SensorSpec, *,
                 flow_correction: bool = True, ripple_compensation: bool = True):
        """``flow_correction=False`` reproduces the App. B listing, which omits (A.i) (SOURCES §3B-10);
        ``ripple_compensation=False`` is the "without correction" estimate of fig. 7-8. A sequence of
        calibrations makes one estimator of those joints: its samples have a joint axis (the last of
        the rotor angle's, the one before the phases' of the counts), in the sequence's order, and
        each joint's result is bit for bit what its own estimator gives."""
        stacked = not isinstance(calibration, Calibration)
        calibrations = tuple(calibration) if stacked else (calibration,)
        self.calibrations = calibrations
        self.calibration = calibrations[0] if not stacked else None
        """The one joint's calibration (None when stacked: see ``calibrations``)."""
        self.sensors = sensors
        self.flow_correction = flow_correction
        self.ripple_compensation = ripple_compensation
        self._joint: int | slice = slice(None) if stacked else 0

        def per_joint(values) -> np.ndarray:
            return np.asarray(values)[self._joint]
        # Per-phase amperes per volt after offset removal, folded once so a sample costs one multiply.
        self._amps_per_v = per_joint([np.asarray(c.gain_corrections) / sensors.current_sense_v_per_a
                                      for c in calibrations])
        self._offsets_v = per_joint([c.offsets_v for c in calibrations])
        self._angle_gain = per_joint([c.phase_order * c.pole_pairs for c in calibrations])
        self._angle_offset_rad = per_joint([c.commutation_offset_rad for c in calibrations])
        self._kt_positive = per_joint([c.kt_positive_nm_per_a for c in calibrations])
        self._kt_negative = per_joint([c.kt_negative_nm_per_a for c in calibrations])
        # None when no joint has an even term: the control tick then skips its three array operations
        even = [c.even_torque_nm_per_a2 for c in calibrations]
        self._even = per_joint(even) if any(even) else None
        self._residual_threshold_a = per_joint([c.residual_threshold_a for c in calibrations])
        self._ripple = _ripple_arrays([c.ripple for c in calibrations])
        self._names = ", ".join(c.joint for c in calibrations)
        self._full_scale = (1 << sensors.adc_bits) - 1

    def volts(self, adc_counts: np.ndarray) -> np.ndarray:
        """App. B conversion V = (N - 2048)/204.8, shape (..., 3)."""
        s = self.sensors
        return (np.asarray(adc_counts, dtype=float) - s.adc_zero_count) / s.adc_counts_per_v

    def currents_a(self, adc_counts: np.ndarray) -> np.ndarray:
        """Offset- and gain-corrected phase currents (A) before the flow correction."""
        return (self.volts(adc_counts) - self._offsets_v) * self._amps_per_v

    def electrical_angle_rad(self, rotor_angle_rad: np.ndarray) -> np.ndarray:
        return self._angle_gain * np.asarray(rotor_angle_rad, dtype=float) + self._angle_offset_rad

    def estimate(self, adc_counts: np.ndarray, rotor_angle_rad: np.ndarray) -> Estimate:
        """Torque (Nm) from ADC counts (..., 3) and the rotor angle (...) in rad."""
        counts = np.asarray(adc_counts, dtype=float)
        theta = np.asarray(rotor_angle_rad, dtype=float)
        if counts.shape[-1:] != (3,) or counts.shape[:-1] != theta.shape or (
                isinstance(self._joint, slice) and theta.shape[-1:] != (len(self.calibrations),)):
            raise ValueError(f"adc_counts must have shape (..., 3) matching rotor angle {theta.shape}"
                             f"{' whose last axis is the joints' if isinstance(self._joint, slice) else ''}, "
                             f"got {counts.shape}")
        bad = ~(np.isfinite(counts).all(axis=-1) & np.isfinite(theta))
        if bad.any():
            LOG.error("torque estimator %s: %d of %d samples have non-finite currents or angle; "
                      "returned as 0 Nm, flagged", self._names, int(bad.sum()), bad.size)
            counts = np.where(bad[..., None], float(self.sensors.adc_zero_count), counts)
            theta = np.where(bad, 0.0, theta)
        saturated = ((counts <= 0.0) | (counts >= self._full_scale)).any(axis=-1)
        raw = self.currents_a(counts)
        residual = raw.sum(axis=-1)
        currents = flow_correct(raw) if self.flow_correction else raw
        s = np.einsum("...p,...p->...", currents, torque_weights(self.electrical_angle_rad(theta)))
        kt = np.where(s >= 0.0, self._kt_positive, self._kt_negative)
        torque = kt / THREE_PHASE_FACTOR * s
        if self.ripple_compensation:
            torque = torque * _ripple_sum(self._ripple, theta, self._joint)
        if self._even is not None:
            amplitude = s / THREE_PHASE_FACTOR
            torque = torque + self._even * amplitude * amplitude
        fault = (np.where(bad, FAULT_NONFINITE, 0)
                 | np.where(~bad & (np.abs(residual) > self._residual_threshold_a), FAULT_RESIDUAL, 0)
                 | np.where(~bad & saturated, FAULT_SATURATED, 0)).astype(np.uint8)
        torque = np.where(bad, 0.0, torque)
        currents = np.where(bad[..., None], 0.0, currents)
        residual = np.where(bad, 0.0, residual)
        return Estimate(torque, currents, residual, fault)


class ResidualPersistence:
    """Debounce of the KCL-residual fault of one joint, sample by sample.

    A residual above the threshold is confirmed as a sensor fault only after ``samples``
    consecutive such samples. A broken channel or a jumped offset persists; the zero-sequence
    current that unequal rail clipping of the independent per-phase H-bridges drives during a fast
    current change (docs/DRIVE_MODEL.md) decays with the current loop's 2.2 ms time constant and is
    not a fault: it carries no torque, and holding the estimate through it blinds the torque loop.
    """

    def __init__(self, samples: int):
        if isinstance(samples, bool) or not isinstance(samples, int) or samples < 1:
            raise ValueError(f"samples must be an integer >= 1, got {samples!r}")
        self.samples = samples
        self.run = 0
        self.transients = 0
        """Residual samples not confirmed as faults (they ended within ``samples``)."""

    def confirm(self, fault: int) -> int:
        """The fault bits to act on for this sample's bits ``fault``."""
        if not fault & FAULT_RESIDUAL:
            self.run = 0
            return fault
        self.run += 1
        if self.run >= self.samples:
            return fault
        self.transients += 1
        return fault & ~FAULT_RESIDUAL


# --- YAML persistence ------------------------------------------------------------------------------

_FIELDS = {"motor", "pole_pairs", "offsets_v", "gain_corrections", "phase_order", "commutation_offset_rad",
           "kt_positive_nm_per_a", "kt_negative_nm_per_a", "ripple", "residual_threshold_a",
           "even_torque_nm_per_a2", "note"}
_RIPPLE_FIELDS = {"per_revolution", "amplitude", "phase_rad"}


def _parse(joint: str, f: Fields) -> Calibration:
    """One joint's calibration from its mapping; every field type- and range-checked (the file and
    the field at fault are named)."""
    f.unknown_keys(_FIELDS)
    if not isinstance(joint, str) or not joint:
        raise f.error("", f"joint name must be a non-empty string, got {joint!r}")
    order = f.integer("phase_order")
    if order not in (1, -1):
        raise f.error("phase_order", f"must be 1 or -1, got {order!r}")
    ripple = []
    for h in f.items("ripple"):
        h.unknown_keys(_RIPPLE_FIELDS)
        amplitude = h.number("amplitude", minimum=0.0)
        if amplitude >= 0.5:
            raise h.error("amplitude", f"must be in [0, 0.5), got {amplitude}")
        ripple.append(RippleHarmonic(h.integer("per_revolution", minimum=1), amplitude, h.number("phase_rad")))
    gains = f.numbers("gain_corrections", 3)
    if min(gains) <= 0.0:
        raise f.error("gain_corrections", f"must be 3 numbers > 0 (phases a, b, c), got {list(gains)}")
    return Calibration(
        joint=joint, motor=f.string("motor"), pole_pairs=f.integer("pole_pairs", minimum=1),
        offsets_v=f.numbers("offsets_v", 3), gain_corrections=gains, phase_order=order,
        commutation_offset_rad=f.number("commutation_offset_rad"),
        kt_positive_nm_per_a=f.number("kt_positive_nm_per_a", positive=True),
        kt_negative_nm_per_a=f.number("kt_negative_nm_per_a", positive=True),
        ripple=tuple(ripple), residual_threshold_a=f.number("residual_threshold_a", positive=True),
        even_torque_nm_per_a2=f.number("even_torque_nm_per_a2", 0.0), note=f.string("note", ""), checked=True)


def _to_mapping(c: Calibration) -> dict[str, Any]:
    """The file's mapping of one calibration (floats round-trip through YAML)."""
    number = lambda v: float(v) if isinstance(v, (int, float)) and not isinstance(v, bool) else v  # noqa: E731
    return {
        "motor": c.motor, "pole_pairs": c.pole_pairs,
        "offsets_v": [number(v) for v in c.offsets_v], "gain_corrections": [number(v) for v in c.gain_corrections],
        "phase_order": c.phase_order, "commutation_offset_rad": number(c.commutation_offset_rad),
        "kt_positive_nm_per_a": number(c.kt_positive_nm_per_a),
        "kt_negative_nm_per_a": number(c.kt_negative_nm_per_a),
        "ripple": [{"per_revolution": h.per_revolution, "amplitude": number(h.amplitude),
                    "phase_rad": number(h.phase_rad)} for h in c.ripple],
        "residual_threshold_a": number(c.residual_threshold_a),
        "even_torque_nm_per_a2": number(c.even_torque_nm_per_a2), "note": c.note,
    }


def _validate(c: Calibration, source: str) -> None:
    """A Calibration built in code passes the same checks as one read from a file."""
    if not isinstance(c.offsets_v, tuple) or not isinstance(c.gain_corrections, tuple) or not isinstance(
            c.ripple, tuple) or not all(isinstance(h, RippleHarmonic) for h in c.ripple):
        raise CalibrationError(source, f"joints.{c.joint}", "offsets, gains and ripple must be tuples "
                                                            "(the ripple of RippleHarmonic)")
    _parse(c.joint, Fields(_to_mapping(c), source, f"joints.{c.joint}", CalibrationError))


def load_calibrations(path: str | Path) -> dict[str, Calibration]:
    """Read a calibration file (one entry per joint); every field is checked."""
    source = str(path)
    top = Fields(load_yaml(Path(path), CalibrationError), source, "", CalibrationError)
    if top.raw("format", None) != FORMAT_TAG:
        raise top.error("format", f"must be {FORMAT_TAG!r}, got {top.raw('format', None)!r}")
    joints = top.raw("joints", None)
    if not isinstance(joints, Mapping) or not joints:
        raise top.error("joints", "must be a non-empty mapping of joint name -> calibration")
    return {str(j): _parse(str(j), top.sub("joints").sub(j)) for j in joints}


def save_calibrations(path: str | Path, calibrations: Mapping[str, Calibration]) -> None:
    """Write calibrations so that ``load_calibrations`` returns them exactly (floats round-trip)."""
    joints = {}
    for name, c in calibrations.items():
        if name != c.joint:
            raise ValueError(f"key {name!r} does not match calibration joint {c.joint!r}")
        joints[name] = _to_mapping(c)
    Path(path).write_text(yaml.safe_dump({"format": FORMAT_TAG, "joints": joints}, sort_keys=False))
