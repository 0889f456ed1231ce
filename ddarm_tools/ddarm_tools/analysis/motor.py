"""Motor-constant identification (thesis §2.3.2, fig. 2-4) and winding temperatures.

- **Dissipation** P = Σ_p R i_p² (W) from the three measured phase currents after the (A.i) flow
  correction ``i_p - (F/F*)|i_p|`` (F = Σ i_p, F* = Σ |i_p|): a wye winding carries no net
  current, and the thesis uses flow-corrected currents for this measurement (SOURCES §4-2).
  R is the catalogue phase resistance, optionally per sample at the winding temperature.
- **Motor constant**: k_m = slope of the least-squares line |τ| = k_m √P + c (Nm/√W), τ from the
  simulator's truth or the estimator. Samples below ``min_torque_fraction`` of the largest |τ|
  are left out: near zero current the isolation amplifier is non-linear (fig. 7-7) and the
  sensor offsets dominate √P. The intercept c shows what is left of that bias; the fit through
  the origin (k_m = Σ|τ|√P / ΣP, eq. 2.1 read literally) is reported beside it.
- **Temperatures**: per joint, initial/final/maximum winding temperature and the time spent at or
  above the derating start of the catalogue's thermal model.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .errors import AnalysisInputError
from .signals import finite_signal, same_length


def flow_corrected(currents_a) -> np.ndarray:
    """(A.i): remove the KCL residual in proportion to each phase's magnitude; rows with no
    current (F* = 0) are returned unchanged."""
    i = finite_signal(currents_a, "phase currents", min_samples=1, ndim=2)
    if i.shape[1] != 3:
        raise AnalysisInputError(f"phase currents must have 3 columns (a, b, c), got {i.shape[1]}")
    # the estimator's flow_correct is the same three lines; ddarm_torque_estimator depends on
    # ddarm_tools (bag writing), so it cannot be imported from here
    residual = i.sum(axis=1, keepdims=True)
    magnitude = np.abs(i).sum(axis=1, keepdims=True)
    share = np.divide(residual, magnitude, out=np.zeros_like(residual), where=magnitude > 0.0)
    return i - share * np.abs(i)


def dissipation_w(currents_a, resistance_ohm, flow_correction: bool = True) -> np.ndarray:
    """Copper loss per sample, Σ R i_p²; ``resistance_ohm`` is a scalar or one value per sample."""
    i = flow_corrected(currents_a) if flow_correction else finite_signal(currents_a, "phase currents", 1, ndim=2)
    r = np.broadcast_to(np.asarray(resistance_ohm, dtype=float), (i.shape[0],))
    if not np.all(np.isfinite(r)) or np.any(r <= 0.0):
        raise AnalysisInputError("phase resistance must be finite and > 0")
    return r * np.sum(i * i, axis=1)


@dataclass(frozen=True)
class MotorConstantFit:
    motor_constant_nm_per_sqrt_w: float
    intercept_nm: float
    through_origin_nm_per_sqrt_w: float
    r_squared: float
    samples_used: int
    torque_threshold_nm: float
    sqrt_power: np.ndarray       # √W, the samples used
    torque_nm: np.ndarray        # |τ|, the samples used


def fit_motor_constant(torque_nm, power_w, min_torque_fraction: float = 0.15) -> MotorConstantFit:
    """k_m from the least-squares line |τ| vs √P (module docstring)."""
    torque = np.abs(finite_signal(torque_nm, "torque"))
    power = finite_signal(power_w, "dissipated power")
    same_length(("torque", torque), ("dissipated power", power))
    if np.any(power < 0.0):
        raise AnalysisInputError("dissipated power must be >= 0")
    if not 0.0 <= min_torque_fraction < 1.0:
        raise AnalysisInputError(f"min_torque_fraction must be in [0, 1), got {min_torque_fraction}")
    threshold = min_torque_fraction * float(np.max(torque))
    use = torque >= threshold
    x, y = np.sqrt(power[use]), torque[use]
    if x.size < 3 or np.ptp(x) == 0.0:
        raise AnalysisInputError(f"need >= 3 samples at different power above {threshold:.4g} Nm for a line, "
                                 f"have {x.size}: apply several torque levels")
    slope, intercept = np.polyfit(x, y, 1)
    predicted = slope * x + intercept
    total = np.sum((y - np.mean(y)) ** 2)
    r2 = 1.0 - np.sum((y - predicted) ** 2) / total if total > 0 else 1.0
    return MotorConstantFit(motor_constant_nm_per_sqrt_w=float(slope), intercept_nm=float(intercept),
                            through_origin_nm_per_sqrt_w=float(np.sum(x * y) / np.sum(x * x)),
                            r_squared=float(r2), samples_used=int(x.size), torque_threshold_nm=threshold,
                            sqrt_power=x, torque_nm=y)


@dataclass(frozen=True)
class TemperatureSummary:
    initial_c: float
    final_c: float
    max_c: float
    time_of_max_s: float
    rise_k: float
    time_at_or_above_derate_s: float
    derate_start_c: float
    fault_c: float
    reached_fault: bool


def temperature_summary(time_s, temperature_c, derate_start_c: float, fault_c: float) -> TemperatureSummary:
    """Summary of one winding's temperature record; time above the derating start is the sum of
    the sample intervals that begin at or above it."""
    time_s = finite_signal(time_s, "time")
    temperature = finite_signal(temperature_c, "winding temperature")
    same_length(("time", time_s), ("winding temperature", temperature))
    if np.any(np.diff(time_s) <= 0.0):
        raise AnalysisInputError("time stamps must increase")
    if np.any(temperature < -273.15):
        raise AnalysisInputError("winding temperature below absolute zero: is the field really °C?")
    k = int(np.argmax(temperature))
    above = float(np.sum(np.diff(time_s)[temperature[:-1] >= derate_start_c]))
    return TemperatureSummary(initial_c=float(temperature[0]), final_c=float(temperature[-1]),
                              max_c=float(temperature[k]), time_of_max_s=float(time_s[k]),
                              rise_k=float(temperature[k] - temperature[0]), time_at_or_above_derate_s=above,
                              derate_start_c=float(derate_start_c), fault_c=float(fault_c),
                              reached_fault=bool(temperature[k] >= fault_c))
