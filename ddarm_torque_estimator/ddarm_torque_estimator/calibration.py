"""Fit a torque-estimator Calibration from a recorded calibration run (pure numpy).

The run (thesis §7.5.1, fig. 7-7/7-8, App. B.1): the joint is held by the calibration fixture at
many rotor positions while known torques are applied in both directions, plus samples with the
drive disabled (zero current). ``applied_torque_nm`` is the motor torque the fixture measures,
positive along the positive joint angle. Fitting order, each step using the ones before:

1. offsets: mean ADC volts of the zero-current samples, per phase;
2. per-phase gain corrections from Kirchhoff's law: the true currents sum to zero, so the gain
   vector c that makes Σ c_p i_p smallest (smallest eigenvector of Σ i iᵀ, normalised to mean 1)
   undoes the relative gain errors; the common scale is left to Kt;
3. phase order and commutation offset from the direction of the current space vector (below);
4. Kt for each torque direction and the Kt(θ) ripple at the pole and slot counts per revolution,
   by least squares on the model τ = (kt_±/1.5) Σ i_p sin(θ_e + φ_p) (1 + Σ a cos(nθ + ψ));
5. the KCL-residual fault threshold from the residuals seen in this (healthy) run.

Why not fit the offset by linear least squares of τ on Σ i sin(θ_e) and Σ i cos(θ_e)? With the
drive holding still, its currents are always aligned with its own commutation angle, so both sums
are proportional to the current amplitude and the 2-column design matrix is rank one: only the
projection is determined. The space-vector angle is the well-posed version of the same fit: it is
the offset that maximises Σ sign(τ) τ̂, i.e. agreement with the known torque.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ddarm_description.motors import PHASE_ANGLES_RAD, THREE_PHASE_FACTOR, MotorSpec, RippleHarmonic, SensorSpec

from .estimator import (
    Calibration,
    TorqueEstimator,
    flow_correct,
    torque_weights,
    uncalibrated,
)

ALTERNATING_ITERATIONS = 6
"""Kt_± and the ripple are fitted alternately; the coupling is the ripple amplitude (a few %), so the
fixed point is reached to 1e-6 relative in about four passes."""

RESIDUAL_FLOOR_LSB_PER_PHASE = 4
"""The fault threshold is never below 4 ADC steps per phase, so quantisation alone cannot trip it."""


class CalibrationFitError(ValueError):
    """The recorded run cannot determine a calibration (too few positions, inconsistent data)."""


@dataclass(frozen=True)
class CalibrationData:
    """Arrays of one calibration run. Shapes: angle (N,), counts (N, 3), torque (N,), zero (M, 3)."""
    rotor_angle_rad: np.ndarray
    adc_counts: np.ndarray
    applied_torque_nm: np.ndarray
    zero_current_adc: np.ndarray

    def __post_init__(self) -> None:
        for name in ("rotor_angle_rad", "adc_counts", "applied_torque_nm", "zero_current_adc"):
            a = np.asarray(getattr(self, name), dtype=float)
            if not np.isfinite(a).all():
                raise CalibrationFitError(f"calibration data '{name}' contains non-finite values")
            object.__setattr__(self, name, a)
        n = self.rotor_angle_rad.shape
        if len(n) != 1 or self.adc_counts.shape != n + (3,) or self.applied_torque_nm.shape != n:
            raise CalibrationFitError(f"need angle (N,), counts (N, 3), torque (N,); got {n}, "
                                      f"{self.adc_counts.shape}, {self.applied_torque_nm.shape}")
        if self.zero_current_adc.ndim != 2 or self.zero_current_adc.shape[1] != 3 or len(self.zero_current_adc) < 10:
            raise CalibrationFitError("need at least 10 zero-current samples of shape (M, 3)")


@dataclass(frozen=True)
class ErrorStats:
    """Estimate error over the loaded samples of one torque direction."""
    direction: str
    samples: int
    mean_applied_nm: float
    max_abs_error_pct: float
    """max |τ̂ - τ| as % of the mean |τ| of this direction."""
    rms_error_pct: float
    sensitivity: float
    """Least-squares slope of τ̂ against τ through the origin (1 = unbiased scale)."""

    def line(self, label: str) -> str:
        return (f"{label} {self.direction:8s} n={self.samples:5d} mean|tau|={self.mean_applied_nm:7.2f} Nm "
                f"max|err|={self.max_abs_error_pct:8.2f} % rms={self.rms_error_pct:7.2f} % "
                f"slope={self.sensitivity:.4f}")


@dataclass(frozen=True)
class CalibrationResult:
    calibration: Calibration
    before: tuple[ErrorStats, ErrorStats]
    after: tuple[ErrorStats, ErrorStats]
    coherence: dict[int, float]
    """Space-vector coherence per phase order (1 = currents locked to that order's angle)."""

    def report(self) -> str:
        c = self.calibration
        lines = [s.line("before") for s in self.before] + [s.line("after ") for s in self.after]
        lines.append(f"phase order {c.phase_order:+d} (coherence forward {self.coherence[1]:.3f}, "
                     f"reversed {self.coherence[-1]:.3f}), commutation offset "
                     f"{math.degrees(c.commutation_offset_rad):.2f} deg el")
        lines.append(f"kt+ {c.kt_positive_nm_per_a:.4f} kt- {c.kt_negative_nm_per_a:.4f} Nm/A, even term "
                     f"{c.even_torque_nm_per_a2:.4f} Nm/A²; ripple "
                     + ", ".join(f"{h.per_revolution}/rev {100 * h.amplitude:.2f} % @ {h.phase_rad:.3f} rad"
                                 for h in c.ripple))
        return "\n".join(lines)


def loaded_mask(applied_torque_nm: np.ndarray, min_fraction: float) -> np.ndarray:
    """Samples whose |τ| is at least ``min_fraction`` of the largest: the isolation amplifier's
    near-zero nonlinearity (fig. 7-7, "linear except around the origin") is excluded from fits."""
    mag = np.abs(applied_torque_nm)
    return mag >= min_fraction * mag.max()


def error_stats(estimator: TorqueEstimator, data: CalibrationData, mask: np.ndarray) -> tuple[ErrorStats, ErrorStats]:
    """(positive, negative) error statistics of ``estimator`` on ``data[mask]``."""
    est = estimator.estimate(data.adc_counts[mask], data.rotor_angle_rad[mask]).torque_nm
    tau = data.applied_torque_nm[mask]
    out = []
    for name, sel in (("positive", tau > 0), ("negative", tau < 0)):
        if not sel.any():
            raise CalibrationFitError(f"no loaded samples with {name} torque")
        t, e = tau[sel], est[sel]
        mean = float(np.mean(np.abs(t)))
        err = e - t
        out.append(ErrorStats(name, int(sel.sum()), mean, float(100 * np.max(np.abs(err)) / mean),
                              float(100 * np.sqrt(np.mean(err ** 2)) / mean), float(np.dot(e, t) / np.dot(t, t))))
    return out[0], out[1]


def variation_pct_of_mean(torque_nm: np.ndarray) -> float:
    """Fig. 7-8 statistic: max |τ̂ - mean τ̂| as % of mean τ̂, for a constant applied torque."""
    t = np.asarray(torque_nm, dtype=float)
    mean = float(np.mean(t))
    return float(100 * np.max(np.abs(t - mean)) / abs(mean))


def app_b_sum_v(estimator: TorqueEstimator, adc_counts: np.ndarray, rotor_angle_rad: np.ndarray) -> np.ndarray:
    """The App. B sum Σ V_p sin(θ_e + φ_p) in volts: offsets removed, flow-corrected (if the
    estimator is), before Kt."""
    currents = estimator.currents_a(adc_counts)
    if estimator.flow_correction:
        currents = flow_correct(currents)
    theta_e = estimator.electrical_angle_rad(rotor_angle_rad)
    return estimator.sensors.current_sense_v_per_a * np.einsum("np,np->n", currents, torque_weights(theta_e))


def direction_sensitivities_v_per_nm(estimator: TorqueEstimator, data: CalibrationData,
                                     mask: np.ndarray) -> tuple[float, float]:
    """Fig. 7-7 sensitivities (positive, negative direction): the App. B sum (``app_b_sum_v``)
    regressed on applied torque through the origin."""
    volts = app_b_sum_v(estimator, data.adc_counts[mask], data.rotor_angle_rad[mask])
    tau = data.applied_torque_nm[mask]
    out = []
    for sel in (tau > 0, tau < 0):
        out.append(float(np.dot(volts[sel], tau[sel]) / np.dot(tau[sel], tau[sel])))
    return out[0], out[1]


def _gain_corrections(currents_a: np.ndarray) -> np.ndarray:
    """Smallest-eigenvalue direction of Σ i iᵀ: the weights under which the currents obey KCL best."""
    eigval, eigvec = np.linalg.eigh(currents_a.T @ currents_a)
    if eigval[1] < 1e-3 * eigval[2]:
        # Balanced currents fill a plane only if the electrical angle varies; at one position they
        # lie on a line and any gain vector orthogonal to it "satisfies" KCL.
        raise CalibrationFitError("phase currents do not span two dimensions: spread the rotor positions "
                                  "over at least one electrical period")
    c = eigvec[:, 0]
    c = c / c.mean()
    if not (c > 0.0).all() or eigval[0] > 1e-2 * eigval[1]:
        raise CalibrationFitError(f"phase currents do not satisfy KCL under any positive gains "
                                  f"(eigenvalues {eigval}); a sensor channel is broken")
    return c


def _space_vector_fit(currents_a: np.ndarray, theta: np.ndarray, sign: np.ndarray,
                      pole_pairs: int) -> tuple[int, float, dict[int, float]]:
    """Phase order and commutation offset from Σ sign(τ) Σ_p i_p exp(j(order·p·θ + φ_p)).

    For the right order the per-sample vectors all point the same way (coherence near 1); for the
    wrong one they rotate at twice the electrical rate and cancel over a spread of positions.
    """
    coherence, angle = {}, {}
    for order in (1, -1):
        z = np.einsum("np,np->n", currents_a,
                      np.exp(1j * (order * pole_pairs * theta[:, None] + PHASE_ANGLES_RAD)))
        total = np.sum(sign * z)
        coherence[order] = float(np.abs(total) / np.sum(np.abs(z)))
        # Σ sign·τ̂ = Im(e^{jφ} total) is largest at φ = π/2 - arg(total).
        angle[order] = float(np.angle(np.exp(1j * (math.pi / 2 - np.angle(total)))))
    best = max(coherence, key=coherence.get)
    if coherence[best] < 0.9 or coherence[-best] > 0.5 * coherence[best]:
        raise CalibrationFitError(f"phase order not identifiable (coherence forward {coherence[1]:.3f}, "
                                  f"reversed {coherence[-1]:.3f}): spread the rotor positions over at "
                                  f"least one electrical period")
    return best, angle[best], coherence


def _ripple_and_kt(s: np.ndarray, theta: np.ndarray, tau: np.ndarray,
                   per_revolution: tuple[int, ...]) -> tuple[float, float, float, tuple[RippleHarmonic, ...]]:
    """Alternate: Kt_± and the even term k_e by least squares, τ = kt_± x + k_e i², x the rippled
    current amplitude s/1.5 k(θ), i = s/1.5 (an even term in a linear fit per direction would tilt
    each direction's Kt by k_e times the calibration's mean current, and leave an error that grows
    away from it); then the relative ripple by weighted least squares on (τ - k_e i²)/(kt_± s/1.5) - 1,
    weighted by (kt_± s/1.5)² so small currents count less."""
    basis = np.concatenate([np.stack([np.cos(n * theta), np.sin(n * theta)], axis=1) for n in per_revolution],
                           axis=1)
    ripple = np.ones_like(theta)
    coef = np.zeros(basis.shape[1])
    pos = s >= 0.0
    amplitude = s / THREE_PHASE_FACTOR
    square = amplitude * amplitude
    for _ in range(ALTERNATING_ITERATIONS):
        x = amplitude * ripple
        design = np.column_stack([np.where(pos, x, 0.0), np.where(pos, 0.0, x), square])
        (kt_p, kt_n, even), *_ = np.linalg.lstsq(design, tau, rcond=None)
        base = np.where(pos, kt_p, kt_n) * amplitude
        coef, *_ = np.linalg.lstsq(base[:, None] * basis, tau - even * square - base, rcond=None)
        ripple = 1.0 + basis @ coef
    terms = []
    for k, n in enumerate(per_revolution):
        a, b = coef[2 * k], coef[2 * k + 1]
        # a cos(nθ) + b sin(nθ) = A cos(nθ + ψ) with A = hypot(a, b), ψ = atan2(-b, a).
        terms.append(RippleHarmonic(int(n), float(math.hypot(a, b)), float(math.atan2(-b, a))))
    return float(kt_p), float(kt_n), float(even), tuple(terms)


def fit_calibration(data: CalibrationData, motor: MotorSpec, sensors: SensorSpec, joint: str, *,
                    before: Calibration | None = None, min_torque_fraction: float = 0.15) -> CalibrationResult:
    """Fit every calibration term; ``before`` (default: ``uncalibrated``) is evaluated for comparison."""
    if before is None:
        before = uncalibrated(motor, sensors, joint)
    loaded = loaded_mask(data.applied_torque_nm, min_torque_fraction)
    # Only the calibration-independent ADC -> volts conversion of this estimator is used below.
    nominal = TorqueEstimator(before, sensors)

    offsets = nominal.volts(data.zero_current_adc).mean(axis=0)
    scaled = (nominal.volts(data.adc_counts) - offsets) / sensors.current_sense_v_per_a
    gains = _gain_corrections(scaled[loaded])
    raw = scaled * gains
    currents = flow_correct(raw)

    theta, tau = data.rotor_angle_rad[loaded], data.applied_torque_nm[loaded]
    order, offset, coherence = _space_vector_fit(currents[loaded], theta, np.sign(tau), motor.pole_pairs)
    s = np.einsum("np,np->n", currents[loaded], torque_weights(order * motor.pole_pairs * theta + offset))
    if np.any(np.sign(s) != np.sign(tau)):
        raise CalibrationFitError(f"{int(np.sum(np.sign(s) != np.sign(tau)))} loaded samples give a torque "
                                  f"sum of the wrong sign after the phase fit; the run is inconsistent")
    kt_p, kt_n, even, ripple = _ripple_and_kt(s, theta, tau, (motor.poles, motor.stator_slots))

    zero_raw = (nominal.volts(data.zero_current_adc) - offsets) / sensors.current_sense_v_per_a * gains
    largest = max(float(np.max(np.abs(raw.sum(axis=1)))), float(np.max(np.abs(zero_raw.sum(axis=1)))))
    floor = 3 * RESIDUAL_FLOOR_LSB_PER_PHASE / (sensors.adc_counts_per_v * sensors.current_sense_v_per_a)
    # Twice the largest healthy residual: a fault needs a channel error well beyond gain drift.
    threshold = max(2.0 * largest, floor)

    fitted = Calibration(
        joint=joint, motor=motor.name, pole_pairs=motor.pole_pairs,
        offsets_v=tuple(float(v) for v in offsets), gain_corrections=tuple(float(g) for g in gains),
        phase_order=order, commutation_offset_rad=offset,
        kt_positive_nm_per_a=kt_p, kt_negative_nm_per_a=kt_n, ripple=ripple,
        residual_threshold_a=threshold, even_torque_nm_per_a2=even,
        note=f"fitted from {len(tau)} loaded and {len(data.zero_current_adc)} zero-current samples")
    return CalibrationResult(fitted, error_stats(TorqueEstimator(before, sensors), data, loaded),
                             error_stats(TorqueEstimator(fitted, sensors), data, loaded), coherence)
