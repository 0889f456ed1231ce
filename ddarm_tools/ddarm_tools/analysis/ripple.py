"""Torque-estimator error vs rotor angle and its spectrum (thesis §7.5.1, fig. 7-8).

- **Error** e = (estimate - truth) / mean(truth), per sample (a fraction of the mean torque).
- **± % of mean**: 100 max|e| over the samples, and 100 rms(e). Sensor noise enters the per-sample
  maximum, so the maximum of the angle-binned error (noise averaged out within each bin, what a
  plot like fig. 7-8 shows) is reported too.
- **Spectrum vs rotor angle**: e is averaged on a uniform grid of mechanical rotor angle (bins of
  360°/``bins_per_rev``), then Fourier transformed, giving amplitudes in % of the mean per cycle
  per revolution. When the run covers a whole revolution the grid is one revolution (angles
  folded mod 2π) and integer orders fall exactly on bins; for a partial sweep the covered range
  is used with a Hann window (resolution 1/span cycles/rev).
- **Harmonics** at named orders (the rotor pole count and the stator slot count per revolution):
  least-squares amplitudes of cos/sin(n θ) plus a constant on the grid, exact for any coverage
  when the error consists of those harmonics.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .errors import AnalysisInputError
from .signals import finite_signal, same_length

MAX_EMPTY_BIN_FRACTION = 0.1
"""Up to this fraction of empty angle bins is filled by interpolation; more means the sweep is too
sparse for the grid (use fewer bins)."""


@dataclass(frozen=True)
class RippleResult:
    mean_truth_nm: float
    max_error_pct: float
    rms_error_pct: float
    max_binned_error_pct: float
    full_revolution: bool
    angle_grid_rad: np.ndarray
    binned_error_pct: np.ndarray
    orders_per_rev: np.ndarray
    spectrum_pct: np.ndarray
    harmonics_pct: dict[int, float] = field(default_factory=dict)
    dominant_orders: tuple[int | float, ...] = ()


def _binned(angle: np.ndarray, values: np.ndarray, edges: np.ndarray) -> np.ndarray:
    index = np.clip(np.digitize(angle, edges) - 1, 0, edges.size - 2)
    counts = np.bincount(index, minlength=edges.size - 1)
    sums = np.bincount(index, weights=values, minlength=edges.size - 1)
    empty = counts == 0
    if np.mean(empty) > MAX_EMPTY_BIN_FRACTION:
        raise AnalysisInputError(f"{np.count_nonzero(empty)} of {empty.size} rotor-angle bins hold no sample: "
                                 "the sweep is too sparse for the grid (use fewer bins per revolution)")
    mean = np.where(empty, 0.0, sums / np.maximum(counts, 1))
    if np.any(empty):
        centres = 0.5 * (edges[1:] + edges[:-1])
        mean[empty] = np.interp(centres[empty], centres[~empty], mean[~empty])
    return mean


def torque_ripple(angle_rad, estimate_nm, truth_nm, harmonic_orders=(), bins_per_rev: int = 720,
                  dominant: int = 2) -> RippleResult:
    """Estimator error vs rotor angle (module docstring). ``harmonic_orders``: harmonics
    (cycles/rev) to report; ``dominant``: how many of the largest spectral lines to list."""
    angle = finite_signal(angle_rad, "rotor angle", min_samples=16)
    estimate = finite_signal(estimate_nm, "torque estimate", min_samples=16)
    truth = finite_signal(truth_nm, "true torque", min_samples=16)
    same_length(("rotor angle", angle), ("torque estimate", estimate), ("true torque", truth))
    mean = float(np.mean(truth))
    if abs(mean) <= 1e-9 * np.max(np.abs(truth)):
        raise AnalysisInputError("the mean true torque is zero: the ripple is a fraction of the mean, so the run "
                                 "needs a torque of one sign")
    if bins_per_rev < 8:
        raise AnalysisInputError(f"bins_per_rev must be >= 8, got {bins_per_rev}")
    error = (estimate - truth) / mean
    unwrapped = np.unwrap(angle)
    span = float(np.ptp(unwrapped))
    width = 2.0 * np.pi / bins_per_rev
    full = span >= 2.0 * np.pi - width
    if full:
        edges = np.linspace(0.0, 2.0 * np.pi, bins_per_rev + 1)
        grid_angle = np.mod(unwrapped, 2.0 * np.pi)
    else:
        n = int(np.floor(span / width))
        if n < 8:
            raise AnalysisInputError(f"the rotor moves only {np.degrees(span):.3g}°: need at least 8 bins of "
                                     f"{np.degrees(width):.3g}° for a spectrum")
        edges = unwrapped.min() + width * np.arange(n + 1)
        grid_angle = unwrapped
    binned = _binned(grid_angle, error, edges)
    centres = 0.5 * (edges[1:] + edges[:-1])
    window = np.ones(binned.size) if full else np.hanning(binned.size)
    spectrum = 2.0 * np.abs(np.fft.rfft((binned - np.mean(binned)) * window)) / np.sum(window)
    orders = np.fft.rfftfreq(binned.size, d=width / (2.0 * np.pi))     # cycles per revolution
    harmonics = {}
    if len(harmonic_orders):
        columns = [np.ones_like(centres)]
        for n in harmonic_orders:
            columns += [np.cos(n * centres), np.sin(n * centres)]
        coef, *_ = np.linalg.lstsq(np.column_stack(columns), binned, rcond=None)
        harmonics = {int(n): float(100.0 * np.hypot(coef[1 + 2 * i], coef[2 + 2 * i]))
                     for i, n in enumerate(harmonic_orders)}
    # local maxima only, so that the leakage skirt of one line is not listed as another line
    padded = np.concatenate([[np.inf], spectrum[1:], [-np.inf]])
    lines = np.nonzero((padded[1:-1] >= padded[:-2]) & (padded[1:-1] >= padded[2:]))[0] + 1
    peaks = lines[np.argsort(spectrum[lines])[::-1][:dominant]]
    return RippleResult(mean_truth_nm=mean, max_error_pct=float(100.0 * np.max(np.abs(error))),
                        rms_error_pct=float(100.0 * np.sqrt(np.mean(error ** 2))),
                        max_binned_error_pct=float(100.0 * np.max(np.abs(binned))), full_revolution=bool(full),
                        angle_grid_rad=centres, binned_error_pct=100.0 * binned, orders_per_rev=orders,
                        spectrum_pct=100.0 * spectrum, harmonics_pct=harmonics,
                        dominant_orders=tuple(round(float(orders[k]), 3) for k in peaks))
