"""Checks and resampling shared by the analyses (pure numpy)."""
from __future__ import annotations

import numpy as np

from .errors import AnalysisInputError

UNIFORM_SAMPLING_TOLERANCE = 0.01
"""Largest relative spread of the sample intervals treated as uniform: spectra and filters assume
one rate; 1 % of jitter shifts a frequency by at most 1 %, below the few-percent claims made."""


def finite_signal(values, name: str, min_samples: int = 2, ndim: int = 1) -> np.ndarray:
    """``values`` as a float array with at least ``min_samples`` rows and no NaN or inf."""
    array = np.asarray(values, dtype=float)
    if array.ndim != ndim:
        raise AnalysisInputError(f"{name}: expected a {ndim}-D array, got shape {array.shape}")
    if array.shape[0] < min_samples:
        raise AnalysisInputError(f"{name}: needs at least {min_samples} samples, got {array.shape[0]}")
    bad = int(np.count_nonzero(~np.isfinite(array)))
    if bad:
        raise AnalysisInputError(f"{name}: {bad} samples are NaN or infinite")
    return array


def same_length(*pairs) -> None:
    """Raise unless all (name, array) pairs have the same number of rows."""
    lengths = {name: len(a) for name, a in pairs}
    if len(set(lengths.values())) > 1:
        raise AnalysisInputError(f"signal lengths differ: {lengths}")


def sample_rate_hz(time_s: np.ndarray, name: str = "time") -> float:
    """The sampling rate of increasing, uniformly spaced stamps."""
    dt = np.diff(finite_signal(time_s, name, min_samples=3))
    if np.any(dt <= 0.0):
        raise AnalysisInputError(f"{name}: stamps must increase "
                                 f"(found {int(np.count_nonzero(dt <= 0))} non-increasing)")
    mean = float(np.mean(dt))
    if np.ptp(dt) > UNIFORM_SAMPLING_TOLERANCE * mean:
        raise AnalysisInputError(f"{name}: sampling is not uniform (intervals {dt.min():.6g}-{dt.max():.6g} s)")
    return 1.0 / mean


def hold(time_src: np.ndarray, values_src: np.ndarray, time_dst: np.ndarray) -> np.ndarray:
    """Zero-order hold of a sampled signal onto other stamps: the latest value at or before each
    destination time (commands and references are piecewise constant). Destination times
    before the first source sample are an error."""
    if time_dst[0] < time_src[0]:
        raise AnalysisInputError(f"signal starts at {time_src[0]:.6g} s, after the first sample it is "
                                 f"needed at ({time_dst[0]:.6g} s)")
    index = np.searchsorted(time_src, time_dst, side="right") - 1
    return values_src[index]


def overlap(time_dst: np.ndarray, *time_srcs: np.ndarray) -> slice:
    """The destination samples inside every source's time span. Topics of one run start and end
    at different ticks (subscriptions come up one by one), and holding a value beyond its
    source's span would invent samples."""
    start, end = max(t[0] for t in time_srcs), min(t[-1] for t in time_srcs)
    first, last = int(np.searchsorted(time_dst, start)), int(np.searchsorted(time_dst, end, side="right"))
    if last - first < 2:
        raise AnalysisInputError(f"the signals do not overlap in time (common span {start:.6g}-{end:.6g} s)")
    return slice(first, last)


def crossing_time(time_s: np.ndarray, values: np.ndarray, level: float, start: int = 0) -> float | None:
    """First time at or after index ``start`` where ``values`` reaches ``level`` from below,
    linearly interpolated between the two samples that bracket it; None if it never does."""
    above = np.nonzero(values[start:] >= level)[0]
    if above.size == 0:
        return None
    k = start + int(above[0])
    if k == 0 or values[k - 1] >= level:
        return float(time_s[k])
    fraction = (level - values[k - 1]) / (values[k] - values[k - 1])
    return float(time_s[k - 1] + fraction * (time_s[k] - time_s[k - 1]))
