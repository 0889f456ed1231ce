"""Frequency response from a chirp or sine sweep, -3 dB bandwidth, two-pole identification.

- FRF: the H1 estimate ``P_uy / P_uu``, kept only at the bins the input excites (input power
  within ``excitation_floor_db`` of its peak), with the coherence ``|P_uy|² / (P_uu P_yy)``.
  By default (a chirp or sweep run once from rest) the spectra are the whole record's DFTs
  (no window), each bin summed with its neighbours within ±``smoothing`` x f (constant relative
  bandwidth, so the noise averages down most where a log sweep puts the least energy per bin):
  the response to a sweep from rest is the whole convolution, whereas Hann segments cut it
  where the output lags the input by the group delay (-5 % on the bandwidth of a 10 s chirp,
  -1 % on 60 s, against -0.7 % and -0.1 % whole-record). With ``segment_s`` the spectra are
  Welch averages (Hann, 50 % overlap), the better choice for random or repeated excitation.
- **Bandwidth**: the first frequency at which |H| falls 3 dB (half power, 20 log10(1/√2) =
  -3.01 dB) below its low-frequency value and stays below for at least a third of an octave
  (a narrow dip of a rippling response is not the roll-off), interpolated linearly in dB over
  log f. The
  low-frequency value is the median |H| (dB) of the excited bins up to ``low_band_ratio`` times
  the lowest one (a decade by default): the lowest bins sit at the edge of the sweep, where the
  segment windows cut the slowest periods and H1 is biased (+0.1 to +0.4 dB seen in the first
  bins of a log chirp), and the median over a decade is not moved by them. The sweep must
  therefore start a decade below the bandwidth.
- **Two-pole identification**: least-squares fit of ``H(s) = b0 e^{-s tau} / (s² + a1 s + a0)``
  to the measured FRF on the bins with coherence >= ``min_coherence``, minimising the complex
  log error (dB and phase alike, every decade weighted alike). A command held for ``hold_s``
  (zero-order hold) is divided out first (its sinc droop is -0.55 dB at 195 Hz for 1 ms and
  moved the fast pole by 1.5 %), and the delay ``tau`` absorbs the hold's half sample and the
  lockstep delay of a digital loop (one 1 kHz tick is 24° at 68 Hz), which would otherwise bias
  the fast pole. Poles are reported in Hz (magnitudes), DC gain as b0/a0 and dB.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy import optimize, signal

from .errors import AnalysisInputError
from .signals import finite_signal, same_length

HALF_POWER_DB = 10.0 * np.log10(0.5)
HALF_POWER_GAIN = float(10.0 ** (HALF_POWER_DB / 20.0))
"""|H| at the -3 dB bandwidth as this module measures it (1/√2); the seed checks and the
perturbation model take the same point."""


@dataclass(frozen=True)
class FrequencyResponse:
    frequency_hz: np.ndarray
    response: np.ndarray          # complex, output units per input unit
    coherence: np.ndarray

    @property
    def magnitude_db(self) -> np.ndarray:
        return 20.0 * np.log10(np.abs(self.response))

    @property
    def phase_deg(self) -> np.ndarray:
        return np.degrees(np.unwrap(np.angle(self.response)))


def estimate_frf(u, y, sample_rate_hz: float, segment_s: float | None = None, smoothing: float = 0.02,
                 excitation_floor_db: float = -30.0) -> FrequencyResponse:
    """H1 frequency response of ``y`` to ``u`` (same stamps); see the module docstring."""
    u = finite_signal(u, "input", min_samples=16)
    y = finite_signal(y, "output", min_samples=16)
    same_length(("input", u), ("output", y))
    if not np.isfinite(sample_rate_hz) or sample_rate_hz <= 0:
        raise AnalysisInputError(f"sample rate must be > 0, got {sample_rate_hz}")
    if np.ptp(u) == 0.0:
        raise AnalysisInputError("the input is constant: no excitation")
    if segment_s is None:
        if not 0.0 <= smoothing < 1.0:
            raise AnalysisInputError(f"smoothing must be in [0, 1), got {smoothing}")
        f = np.fft.rfftfreq(u.size, 1.0 / sample_rate_hz)
        du, dy = np.fft.rfft(u - u.mean()), np.fft.rfft(y - y.mean())
        # constant relative bandwidth: bin k sums the bins within ±smoothing·f_k of it
        k = np.arange(f.size)
        half = np.floor(smoothing * k).astype(int)
        lo, hi = np.maximum(k - half, 0), np.minimum(k + half + 1, f.size)

        def smooth(x):
            total = np.concatenate([[0.0], np.cumsum(x)])
            return total[hi] - total[lo]
        puu, pyy = smooth(np.abs(du) ** 2), smooth(np.abs(dy) ** 2)
        puy = smooth(du.real * dy.real + du.imag * dy.imag) + 1j * smooth(du.real * dy.imag - du.imag * dy.real)
        coherence = np.abs(puy) ** 2 / np.maximum(puu * pyy, np.finfo(float).tiny)
    else:
        nperseg = int(round(segment_s * sample_rate_hz))
        if not 16 <= nperseg <= u.size:
            raise AnalysisInputError(f"segment of {nperseg} samples does not fit a record of {u.size} "
                                     f"(need 16..{u.size})")
        kwargs = dict(fs=sample_rate_hz, nperseg=nperseg, noverlap=nperseg // 2, window="hann", detrend="constant")
        f, puu = signal.welch(u, **kwargs)
        _, puy = signal.csd(u, y, **kwargs)
        _, coherence = signal.coherence(u, y, **kwargs)
    excited = (f > 0.0) & (puu >= puu.max() * 10.0 ** (excitation_floor_db / 10.0))
    if np.count_nonzero(excited) < 4:
        raise AnalysisInputError(f"the input excites only {np.count_nonzero(excited)} frequency bins (need >= 4): "
                                 "use a longer record, a shorter segment or a wider sweep")
    response = puy[excited] / puu[excited]
    if np.any(response == 0.0):
        raise AnalysisInputError("the output does not respond at some excited frequencies (|H| = 0)")
    return FrequencyResponse(f[excited], response, coherence[excited])


@dataclass(frozen=True)
class Bandwidth:
    bandwidth_hz: float
    low_frequency_gain_db: float
    phase_at_bandwidth_deg: float


SUSTAINED_OCTAVES = 1.0 / 3.0
"""The fall to half power must last this long in frequency: a narrow dip of a rippling response
(a gravity-loaded joint swinging ±0.5 rad) is not the bandwidth, the roll-off is."""


def bandwidth_3db(frf: FrequencyResponse, low_band_ratio: float = 10.0) -> Bandwidth:
    """-3 dB bandwidth (module docstring): the first fall to half power below the low-frequency
    value after which |H| stays below it for at least ``SUSTAINED_OCTAVES`` (for a monotone
    roll-off, simply the first fall)."""
    mag = frf.magnitude_db
    f = frf.frequency_hz
    low = f <= low_band_ratio * f[0]
    if np.count_nonzero(~low) < 1 or low_band_ratio < 1.0:
        raise AnalysisInputError(f"need bins above {low_band_ratio:g} x the lowest excited frequency "
                                 f"({f[0]:.4g} Hz) for a bandwidth")
    reference = float(np.median(mag[low]))
    under = ~low & (mag < reference + HALF_POWER_DB)
    above = np.nonzero(~under)[0]
    candidates = []
    for k in np.nonzero(under)[0]:
        later_above = above[above > k]
        # stays under until the next bin above the level, or to the end of the sweep
        end = f[later_above[0]] if later_above.size else np.inf
        if k > 0 and not under[k - 1] and end >= f[k] * 2.0 ** SUSTAINED_OCTAVES:
            candidates.append(int(k))
    if not candidates:
        raise AnalysisInputError(f"|H| does not fall 3 dB below its low-frequency value ({reference:.2f} dB) "
                                 f"for a third of an octave up to {f[-1]:.4g} Hz: sweep higher")
    k = candidates[0]
    logf = np.log10(f[k - 1:k + 1])
    fraction = (reference + HALF_POWER_DB - mag[k - 1]) / (mag[k] - mag[k - 1])
    f_bw = float(10.0 ** (logf[0] + fraction * (logf[1] - logf[0])))
    phase = float(np.interp(np.log10(f_bw), logf, frf.phase_deg[k - 1:k + 1]))
    return Bandwidth(f_bw, reference, phase)


@dataclass(frozen=True)
class TwoPoleFit:
    gain: float                   # b0
    a1: float                     # s coefficient (rad/s)
    a0: float                     # constant (rad²/s²)
    delay_s: float
    poles_hz: tuple[float, float]  # pole magnitudes, slow first
    real_poles: bool
    damping_ratio: float
    dc_gain: float
    dc_gain_db: float
    rms_error_db: float
    rms_phase_error_deg: float
    fit_band_hz: tuple[float, float]
    bins_used: int

    def response(self, frequency_hz) -> np.ndarray:
        s = 2j * np.pi * np.asarray(frequency_hz, dtype=float)
        return self.gain * np.exp(-s * self.delay_s) / (s * s + self.a1 * s + self.a0)


def _levy(s: np.ndarray, h: np.ndarray, iterations: int = 10) -> np.ndarray:
    """(b0, a1, a0) by Sanathanan-Koerner iterations of Levy's linearised fit
    b0 - a1 s H - a0 H = s² H, each row weighted by 1/|D_previous(s)|."""
    weight = np.ones(s.size)
    for _ in range(iterations):
        a = np.column_stack([np.ones_like(s), -s * h, -h]) * weight[:, None]
        b = s * s * h * weight
        x, *_ = np.linalg.lstsq(np.vstack([a.real, a.imag]), np.concatenate([b.real, b.imag]), rcond=None)
        weight = 1.0 / np.maximum(np.abs(s * s + x[1] * s + x[2]), 1e-12)
    return x


def fit_two_pole(frf: FrequencyResponse, min_coherence: float = 0.8,
                 band_hz: tuple[float, float] | None = None, hold_s: float = 0.0) -> TwoPoleFit:
    """Two-pole (plus delay) model of a measured FRF; see the module docstring."""
    use = frf.coherence >= min_coherence
    if band_hz is not None:
        use &= (frf.frequency_hz >= band_hz[0]) & (frf.frequency_hz <= band_hz[1])
    if np.count_nonzero(use) < 6:
        raise AnalysisInputError(f"only {np.count_nonzero(use)} bins have coherence >= {min_coherence}"
                                 f"{' in the band' if band_hz else ''} (need >= 6 for 4 parameters)")
    f, h = frf.frequency_hz[use], frf.response[use]
    # a command held for hold_s (zero-order hold) scales |H| by sinc(f hold_s): divide it out so
    # that the poles are those of the continuous plant (its half-sample delay goes into tau)
    h = h / np.sinc(f * hold_s)
    s = 2j * np.pi * f
    b0, a1, a0 = np.abs(_levy(s, h))   # signs can come out wrong on noisy data; the refinement fixes magnitudes

    # bins are uniform in f: weighting by 1/√f (per residual, so 1/f per squared error) makes
    # every decade count alike, as on a Bode plot; unweighted, the many high-frequency bins of
    # a whole-record estimate decide the fit (the slow pole came out 3.5 %, the fast 6 % off)
    weight = 1.0 / np.sqrt(f)

    def log_error(x):
        gain, c1, c0 = np.exp(x[:3])
        return np.log(gain * np.exp(-s * x[3]) / (s * s + c1 * s + c0) / h)

    def residual(x):
        e = log_error(x) * weight
        return np.concatenate([e.real, e.imag])

    start = np.array([np.log(b0), np.log(a1), np.log(a0), 0.0])
    upper_delay = 1.0 / f[-1]          # more than one period of the highest bin is not identifiable
    best = optimize.least_squares(residual, start, bounds=([-np.inf] * 3 + [0.0], [np.inf] * 3 + [upper_delay]),
                                  x_scale=np.array([1.0, 1.0, 1.0, upper_delay]), xtol=1e-12, ftol=1e-12)
    gain, c1, c0 = np.exp(best.x[:3])
    roots = np.roots([1.0, c1, c0])
    poles = np.sort(np.abs(roots)) / (2.0 * np.pi)
    e = log_error(best.x)
    e = np.array([e.real, e.imag])
    dc = gain / c0
    return TwoPoleFit(gain=float(gain), a1=float(c1), a0=float(c0), delay_s=float(best.x[3]),
                      poles_hz=(float(poles[0]), float(poles[1])), real_poles=bool(np.all(np.isreal(roots))),
                      damping_ratio=float(c1 / (2.0 * np.sqrt(c0))), dc_gain=float(dc),
                      dc_gain_db=float(20.0 * np.log10(dc)),
                      rms_error_db=float(np.sqrt(np.mean((20.0 / np.log(10.0) * e[0]) ** 2))),
                      rms_phase_error_deg=float(np.degrees(np.sqrt(np.mean(e[1] ** 2)))),
                      fit_band_hz=(float(f[0]), float(f[-1])), bins_used=int(f.size))


def no_load_poles_hz(a1: float, a0: float, total_inertia_kg_m2: float, rotor_inertia_kg_m2: float
                     ) -> tuple[float, float]:
    """The two poles (Hz, slow first) of the same amplifier + motor with only its rotor as inertia,
    from a fit ``s² + a1 s + a0`` measured with ``total_inertia_kg_m2`` on the shaft.

    In fig. 7-3 the inertia enters only a0 = k_t k_b/(J l); a1 = (r + K_i k_a)/l does not depend
    on it, so the unloaded denominator is s² + a1 s + a0 J/J_m. Friction or a spring on the shaft
    would break this; the assembled arm's base joint has neither (no gravity about a vertical axis).
    """
    if not (math.isfinite(total_inertia_kg_m2) and math.isfinite(rotor_inertia_kg_m2)
            and total_inertia_kg_m2 >= rotor_inertia_kg_m2 > 0.0):
        raise AnalysisInputError(f"need total inertia >= rotor inertia > 0, got {total_inertia_kg_m2} and "
                                 f"{rotor_inertia_kg_m2} kg m²")
    roots = np.roots([1.0, a1, a0 * total_inertia_kg_m2 / rotor_inertia_kg_m2])
    slow, fast = np.sort(np.abs(roots)) / (2.0 * np.pi)
    return float(slow), float(fast)
