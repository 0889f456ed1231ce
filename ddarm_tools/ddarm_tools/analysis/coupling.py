"""Dynamic coupling between axes (thesis §7.4, Table 7-II).

One axis (active) is driven with a sinusoid, the others are left unservoed (passive).
**Coupling** = 20 log10(peak-to-peak of the passive axis / peak-to-peak of the active axis), dB,
each taken on the same whole number of excitation periods at the end of the record (after the
start transient) with its mean removed, as Table 7-II does. Because a peak-to-peak value also
counts any drift or noise of the free-floating passive axis, the ratio of the amplitudes at the
excitation frequency (least-squares sine fit with an offset and a linear drift) is reported
beside it. A passive axis that does not move at all gives no ratio, only a bound: given the
signal's ``resolution`` (one resolver count of the measured angles; the spacing of
double-precision values of the simulator's ground truth), both ratios are that bound,
20 log10(resolution / peak-to-peak active), marked ``upper_bound``; without one it is an error.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import optimize

from .errors import AnalysisInputError
from .signals import finite_signal, same_length, sample_rate_hz


@dataclass(frozen=True)
class CouplingResult:
    frequency_hz: float
    periods: int
    window_s: tuple[float, float]
    active_peak_to_peak: float
    passive_peak_to_peak: float
    ratio_db: float
    fundamental_ratio_db: float
    upper_bound: bool = False
    """The passive axis did not move at all: both ratios are the bound at the signal's resolution."""


def dominant_frequency_hz(time_s, values) -> float:
    """Frequency of the largest spectral line: the FFT peak (Hann window), refined to the
    frequency whose sine fit has the least residual within one bin of it (the FFT alone is off
    by up to 1e-3 relative on ten periods)."""
    fs = sample_rate_hz(time_s)
    x = np.asarray(values, float) - np.mean(values)
    spectrum = np.abs(np.fft.rfft(x * np.hanning(x.size)))
    k = int(np.argmax(spectrum[1:])) + 1
    step = fs / x.size

    def residual(f: float) -> float:
        return float(np.sum((x - _sine_fit(time_s, x, f)[1]) ** 2))

    best = optimize.minimize_scalar(residual, bounds=(max(k - 1, 0.5) * step, (k + 1) * step), method="bounded",
                                    options={"xatol": 1e-9 * k * step})
    return float(best.x)


def _sine_fit(time_s: np.ndarray, values: np.ndarray, frequency_hz: float) -> tuple[float, np.ndarray]:
    """(amplitude, fitted curve) of a sinusoid at ``frequency_hz`` fitted together with an offset
    and a linear drift (a ramp has a sine component at every harmonic of the window: 0.02 of
    creep over 50 periods reads as 1.3e-4 of amplitude without the drift term)."""
    w = 2.0 * np.pi * frequency_hz * time_s
    basis = np.column_stack([np.cos(w), np.sin(w), np.ones_like(w), time_s - time_s.mean()])
    coef, *_ = np.linalg.lstsq(basis, values, rcond=None)
    return float(np.hypot(coef[0], coef[1])), basis @ coef


def coupling_ratio(time_s, active, passive, frequency_hz: float | None = None,
                   skip_s: float = 0.0, resolution: float | None = None) -> CouplingResult:
    """Passive/active coupling in dB (module docstring). ``frequency_hz`` defaults to the dominant
    frequency of the active axis; ``skip_s`` drops the start of the record; ``resolution`` (same
    unit as the signals) bounds a passive axis that does not move at all."""
    time_s = finite_signal(time_s, "time", min_samples=16)
    active = finite_signal(active, "active axis", min_samples=16)
    passive = finite_signal(passive, "passive axis", min_samples=16)
    same_length(("time", time_s), ("active axis", active), ("passive axis", passive))
    keep = time_s >= time_s[0] + skip_s
    time_s, active, passive = time_s[keep], active[keep], passive[keep]
    if time_s.size < 16:
        raise AnalysisInputError(f"fewer than 16 samples remain after skipping {skip_s} s")
    if frequency_hz is None:
        frequency_hz = dominant_frequency_hz(time_s, active)
    if not np.isfinite(frequency_hz) or frequency_hz <= 0:
        raise AnalysisInputError(f"excitation frequency must be > 0, got {frequency_hz}")
    dt = 1.0 / sample_rate_hz(time_s)
    periods = int(np.floor((time_s[-1] - time_s[0] + dt) * frequency_hz + 1e-9))
    if periods < 1:
        raise AnalysisInputError(f"the record ({time_s[-1] - time_s[0]:.4g} s) is shorter than one period "
                                 f"of {frequency_hz:.4g} Hz")
    # the last `periods` whole periods: N samples spanning exactly periods/f (to within a sample)
    n = int(round(periods / frequency_hz / dt))
    t, a, p = time_s[-n:], active[-n:] - np.mean(active[-n:]), passive[-n:] - np.mean(passive[-n:])
    ptp_a, ptp_p = float(np.ptp(a)), float(np.ptp(p))
    if ptp_a == 0.0:
        raise AnalysisInputError("the active axis does not move")
    window = (float(t[0]), float(t[-1]))
    if ptp_p == 0.0:
        if resolution is None or not resolution > 0.0:
            raise AnalysisInputError("the passive axis does not move at all (quantised to one value?): "
                                     "coupling is below the sensor resolution")
        bound = float(20.0 * np.log10(resolution / ptp_a))
        return CouplingResult(float(frequency_hz), periods, window, ptp_a, 0.0, bound, bound, upper_bound=True)
    amp_a, amp_p = _sine_fit(t, a, frequency_hz)[0], _sine_fit(t, p, frequency_hz)[0]
    return CouplingResult(frequency_hz=float(frequency_hz), periods=periods, window_s=window,
                          active_peak_to_peak=ptp_a, passive_peak_to_peak=ptp_p,
                          ratio_db=float(20.0 * np.log10(ptp_p / ptp_a)),
                          fundamental_ratio_db=float(20.0 * np.log10(max(amp_p, 1e-300) / amp_a)))
