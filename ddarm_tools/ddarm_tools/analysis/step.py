"""Step-response metrics.

Definitions (the thesis uses "delay time" without defining it, SOURCES §3B-12):
- initial value: mean of the response before the step (up to ``pre_window_s``); final value:
  mean of the last ``final_fraction`` of the post-step record. The change is final - initial,
  and r(t) = (y - initial)/change is the normalised response.
- **delay time**: from the step to r = 50 %;
- **rise time**: from r = 10 % to r = 90 %;
- **overshoot**: (max r - 1) x 100 %, 0 if r never exceeds 1;
- **settling time**: from the step to the last time |r - 1| > 2 % (the 2 % band), None if the
  response is outside the band at the end of the record.
Crossings are linearly interpolated between samples.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .errors import AnalysisInputError
from .signals import crossing_time, finite_signal, same_length

SETTLING_BAND = 0.02
MIN_CHANGE_TO_NOISE = 10.0
"""The step change must exceed this many standard deviations of the pre-step signal: with less,
the 10 % level sits inside the noise and the crossing times are meaningless."""


@dataclass(frozen=True)
class StepMetrics:
    step_time_s: float
    initial_value: float
    final_value: float
    delay_time_s: float
    rise_time_s: float
    overshoot_pct: float
    peak_time_s: float
    settling_time_s: float | None
    settling_band_pct: float = 100.0 * SETTLING_BAND


def step_time_from_reference(time_s, reference) -> tuple[float, float]:
    """(time of the largest sample-to-sample jump of a reference, size of the jump): the step
    happens at the first sample holding the new value."""
    time_s = finite_signal(time_s, "reference time", min_samples=2)
    reference = finite_signal(reference, "reference", min_samples=2)
    same_length(("reference time", time_s), ("reference", reference))
    jumps = np.diff(reference)
    k = int(np.argmax(np.abs(jumps)))
    if jumps[k] == 0.0:
        raise AnalysisInputError("the reference never changes: no step to analyse")
    return float(time_s[k + 1]), float(jumps[k])


def step_metrics(time_s, response, step_time_s: float, end_time_s: float | None = None,
                 pre_window_s: float = 0.5, final_fraction: float = 0.1) -> StepMetrics:
    """Metrics of the response to a step at ``step_time_s``, using samples up to ``end_time_s``
    (default: all). See the module docstring for the definitions."""
    time_s = finite_signal(time_s, "time", min_samples=3)
    response = finite_signal(response, "response", min_samples=3)
    same_length(("time", time_s), ("response", response))
    if not 0.0 < final_fraction < 1.0:
        raise AnalysisInputError(f"final_fraction must be in (0, 1), got {final_fraction}")
    end = time_s[-1] if end_time_s is None else end_time_s
    before = (time_s < step_time_s) & (time_s >= step_time_s - pre_window_s)
    after = np.nonzero((time_s >= step_time_s) & (time_s <= end))[0]
    if not np.any(before):
        raise AnalysisInputError(f"no samples before the step at {step_time_s:.6g} s to take the initial value from")
    if after.size < 10:
        raise AnalysisInputError(f"only {after.size} samples after the step at {step_time_s:.6g} s (need >= 10)")
    initial = float(np.mean(response[before]))
    tail = after[int(np.floor((1.0 - final_fraction) * after.size)):]
    final = float(np.mean(response[tail]))
    change = final - initial
    noise = float(np.std(response[before]))
    if change == 0.0 or abs(change) < MIN_CHANGE_TO_NOISE * noise:
        raise AnalysisInputError(f"the response changes by {change:.4g}, not clearly above its pre-step noise "
                                 f"({noise:.3g} rms): no step response to analyse")
    t = time_s[after]
    r = (response[after] - initial) / change
    levels = {level: crossing_time(t, r, level) for level in (0.1, 0.5, 0.9)}
    if any(v is None for v in levels.values()):
        raise AnalysisInputError("the response never reaches 90 % of its final change")
    peak = int(np.argmax(r))
    outside = np.nonzero(np.abs(r - 1.0) > SETTLING_BAND)[0]
    settling = None
    if outside.size == 0:
        settling = 0.0
    elif outside[-1] < r.size - 1:
        k = int(outside[-1])
        # interpolate where |r - 1| re-enters the band between samples k and k + 1
        edge = 1.0 + SETTLING_BAND * np.sign(r[k] - 1.0)
        fraction = (edge - r[k]) / (r[k + 1] - r[k])
        settling = float(t[k] + fraction * (t[k + 1] - t[k]) - step_time_s)
    return StepMetrics(step_time_s=float(step_time_s), initial_value=initial, final_value=final,
                       delay_time_s=levels[0.5] - step_time_s, rise_time_s=levels[0.9] - levels[0.1],
                       overshoot_pct=max(0.0, 100.0 * (float(r[peak]) - 1.0)),
                       peak_time_s=float(t[peak]) - step_time_s, settling_time_s=settling)
