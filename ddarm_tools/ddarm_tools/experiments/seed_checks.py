"""Consistency checks among the thesis's chapter-7 figures: can one physical arm meet them together?

Issue 14 names candidates to check, not to assume. Each check here is computed from the seed
values (``config/seed_values_analysis.yaml``) and, where a ratio needs them, from the configurations
the experiments run at; none depends on the arm's masses, which the thesis does not give.

- **Slew against base bandwidth, read as one torque limit.** A sine of amplitude A at the -3 dB
  frequency f has the output amplitude 10^(-3/20) A and needs the peak acceleration
  10^(-3/20) A (2π f)²; the slew reached a / r along its path. If both were set by the base drive's
  torque limit (the same h11 multiplies both, so it drops out), their ratio would be 1.
- **Table 7-II against the coupling law (6.1).** On the six-bar, G23 = c23 cos(α3 - α2) (a
  balance error makes c23 ≠ 0); with the passive joint held only against gravity, H22 q̈2 = -H23 q̈3,
  so the passive/active ratio is |G23| / G22: it scales with |cos(α3 - α2)| and does not depend on
  the frequency. The thesis's rows are compared with both predictions: the change from the 95°
  to the 140° configuration, and the change from 0.5 to 5 Hz. A mass offset in any direction of the
  link's plane adds s23 sin(α3 - α2), so G23 = R cos(α3 - α2 - φ), which passes zero at one
  configuration: the zero that puts every row nearest the thesis's (one level per frequency, worst
  row minimised) says whether one such offset can give the table's shape with configuration.
- **Bandwidth at about 90° span against the drives' peak torques (Table 7-I).** The -3 dB output
  sine needs J 10^(-3/20) A (2π f)² of torque, so a joint whose drive gives at most τ_peak reaches
  the thesis's f only if J ≤ τ_peak / (10^(-3/20) A (2π f)²): a bound on the inertias the thesis
  does not give, printed beside the arm's own (an upper bound: at speed a drive gives less).
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache

import numpy as np
from scipy.optimize import brentq, least_squares

from ddarm_tools.analysis.frequency import HALF_POWER_GAIN
from ddarm_tools.analysis.step import step_metrics


@dataclass(frozen=True)
class SlewBandwidthCheck:
    slew_acceleration_rad_s2: float
    bandwidth_acceleration_rad_s2: float

    @property
    def ratio(self) -> float:
        """Acceleration the bandwidth test needs over what the slew reached."""
        return self.bandwidth_acceleration_rad_s2 / self.slew_acceleration_rad_s2

    @property
    def torque_limited_bandwidth_hz_factor(self) -> float:
        """The bandwidth the slew's acceleration would allow, as a fraction of the thesis's: 1/√ratio."""
        return 1.0 / math.sqrt(self.ratio)


def minus_3_db_acceleration(bandwidth_hz: float, amplitude_rad: float) -> float:
    """Peak acceleration (rad/s²) of the output sine at a bandwidth test's -3 dB point, for a
    reference sine of ``amplitude_rad`` (rad)."""
    return HALF_POWER_GAIN * amplitude_rad * (2 * math.pi * bandwidth_hz) ** 2


def minus_3_db_bandwidth_hz(acceleration_rad_s2: float, amplitude_rad: float) -> float:
    """The bandwidth (Hz) at which the -3 dB output sine of a reference sine of ``amplitude_rad``
    peaks at ``acceleration_rad_s2``: the inverse of :func:`minus_3_db_acceleration`."""
    return math.sqrt(acceleration_rad_s2 / (HALF_POWER_GAIN * amplitude_rad)) / (2 * math.pi)


def slew_against_bandwidth(tip_acceleration_m_s2: float, reach_m: float, bandwidth_hz: float,
                           amplitude_rad: float) -> SlewBandwidthCheck:
    return SlewBandwidthCheck(tip_acceleration_m_s2 / reach_m, minus_3_db_acceleration(bandwidth_hz, amplitude_rad))


@dataclass(frozen=True)
class InertiaBound:
    joint: str
    motor: str
    peak_torque_nm: float
    bandwidth_hz: float
    amplitude_rad: float
    max_inertia_kg_m2: float
    """The largest inertia whose drive, at its peak torque, swings the -3 dB output at ``bandwidth_hz``."""
    arm_inertia_kg_m2: float
    """The arm's own G_ii at the bandwidth experiment's configuration."""


def inertia_bound(joint: str, motor: str, peak_torque_nm: float, bandwidth_hz: float, amplitude_rad: float,
                  arm_inertia_kg_m2: float) -> InertiaBound:
    return InertiaBound(joint, motor, peak_torque_nm, bandwidth_hz, amplitude_rad,
                        peak_torque_nm / minus_3_db_acceleration(bandwidth_hz, amplitude_rad),
                        arm_inertia_kg_m2)


@dataclass(frozen=True)
class CouplingTrendCheck:
    configurations_deg: tuple[float, ...]       # α3 - α2 of each configuration (the experiments')
    predicted_change_db: tuple[float, ...]      # 20 log |cos Δ| relative to the first configuration
    thesis_change_db: dict[str, tuple[float, ...]]  # per frequency, relative to the first configuration
    thesis_fast_minus_slow_db: tuple[float, ...]    # 5 Hz row minus 0.5 Hz row, per configuration
    offset_zero_deg: float                      # α3 - α2 where G23 = R cos(α3 - α2 - φ) of the best offset is 0
    offset_change_db: tuple[float, ...]         # that G23's 20 log |G23| relative to the first configuration
    offset_worst_db: float                      # its worst row against the thesis's, one level per frequency


def _worst_row_db(law_db: np.ndarray, rows_db: np.ndarray) -> np.ndarray:
    """Per candidate law (one per row of ``law_db``): the worst |row - law - level| with the level that
    minimises it (the middle of the residuals' range), over the rows of one frequency."""
    residual = rows_db[None, :] - law_db
    return (residual.max(axis=1) - residual.min(axis=1)) / 2.0


def coupling_trend(relative_angles_deg: list[float], thesis_db: dict[str, list[float]],
                   zero_step_deg: float = 0.05) -> CouplingTrendCheck:
    """``thesis_db`` maps "0.5 Hz" and "5 Hz" to the rows at each configuration, in order. The offset's
    zero is searched on a ``zero_step_deg`` grid over a half turn (G23's magnitude repeats after it)."""
    if not (math.isfinite(zero_step_deg) and 0.0 < zero_step_deg <= 90.0):
        raise ValueError(f"the offset's zero needs a grid step in (0, 90] degrees, got {zero_step_deg}")
    angles = np.radians(relative_angles_deg)
    law = np.abs(np.cos(angles))
    predicted = 20 * np.log10(law / law[0])
    change = {f: tuple(float(v - rows[0]) for v in rows) for f, rows in thesis_db.items()}
    fast_minus_slow = tuple(float(b - a) for a, b in zip(thesis_db["0.5 Hz"], thesis_db["5 Hz"]))
    zeros_deg = np.round(np.arange(-180.0, 0.0, zero_step_deg), 9)     # the grid's own degrees, not float drift
    zeros = np.radians(zeros_deg)
    with np.errstate(divide="ignore", invalid="ignore"):     # a zero on a configuration: -inf, never chosen
        offset_db = 20 * np.log10(np.abs(np.sin(angles[None, :] - zeros[:, None])))
        worst = np.max([_worst_row_db(offset_db, np.asarray(rows, dtype=float)) for rows in thesis_db.values()],
                       axis=0)
    best = int(np.nanargmin(np.where(np.isfinite(worst), worst, np.nan)))
    return CouplingTrendCheck(tuple(relative_angles_deg), tuple(float(p) for p in predicted), change,
                              fast_minus_slow, float(zeros_deg[best]),
                              tuple(float(v - offset_db[best, 0]) for v in offset_db[best]), float(worst[best]))


@dataclass(frozen=True)
class SecondOrderStep:
    damping_ratio: float
    natural_frequency_rad_s: float
    delay_time_s: float
    settling_time_s: float
    overshoot_pct: float


def _second_order_step(zeta: float, wn: float, t: np.ndarray) -> np.ndarray:
    """Closed-form unit step of ω_n²/(s² + 2ζω_n s + ω_n²)."""
    if abs(zeta - 1.0) < 1e-9:
        return 1.0 - np.exp(-wn * t) * (1.0 + wn * t)
    if zeta < 1.0:
        wd = wn * math.sqrt(1.0 - zeta**2)
        return 1.0 - np.exp(-zeta * wn * t) * (np.cos(wd * t) + zeta * wn / wd * np.sin(wd * t))
    root = wn * math.sqrt(zeta**2 - 1.0)
    p1, p2 = -zeta * wn + root, -zeta * wn - root          # both real, negative
    return 1.0 + (p2 * np.exp(p1 * t) - p1 * np.exp(p2 * t)) / (p1 - p2)


def second_order_steps(bandwidth_hz: float, damping_ratios) -> list[SecondOrderStep]:
    """The step of each standard second-order loop with that -3 dB bandwidth (10 µs samples, to
    12 time constants of its slowest mode)."""
    out = []
    for zeta in damping_ratios:
        # |H(jω)| = 1/√2 at ω = ω_n √(1 - 2ζ² + √(4ζ⁴ - 4ζ² + 2))
        wn = 2 * math.pi * bandwidth_hz / math.sqrt(1 - 2 * zeta**2 + math.sqrt(4 * zeta**4 - 4 * zeta**2 + 2))
        slowest = zeta * wn if zeta <= 1.0 else wn * (zeta - math.sqrt(zeta**2 - 1.0))
        t = np.arange(0.0, 12.0 / slowest, 1e-5)
        before = np.arange(-200, 0) * 1e-5
        m = step_metrics(np.concatenate([before, t]), np.concatenate([np.zeros(before.size),
                                                                      _second_order_step(zeta, wn, t)]), 0.0,
                         pre_window_s=1e-3, final_fraction=0.02)
        out.append(SecondOrderStep(float(zeta), wn, m.delay_time_s, m.settling_time_s, m.overshoot_pct))
    return out


def first_order_settling_s(bandwidth_hz: float, band: float = 0.02) -> float:
    """2 % settling of the first-order loop with that bandwidth: τ ln(1/band), τ = 1/(2π f)."""
    return math.log(1.0 / band) / (2 * math.pi * bandwidth_hz)


@dataclass(frozen=True)
class TailedLoop:
    """(1 - b)/(1 + s τ_f) + b/(1 + s τ_s), delayed by T_d: its fit to the three figures."""
    dead_time_s: float
    fast_time_constant_s: float
    tail_fraction: float
    slow_time_constant_s: float
    delay_time_s: float
    settling_time_s: float
    bandwidth_hz: float
    exact: bool


def _tailed_metrics(x, dead_time_s: float) -> tuple[float, float, float]:
    fast, tail, slow = x
    t = np.arange(0.0, 0.5, 1e-5)
    late = np.clip(t - dead_time_s, 0.0, None)
    y = 1.0 - (1.0 - tail) * np.exp(-late / fast) - tail * np.exp(-late / slow)
    before = np.arange(-200, 0) * 1e-5
    m = step_metrics(np.concatenate([before, t]), np.concatenate([np.zeros(before.size), y]), 0.0,
                     pre_window_s=1e-3, final_fraction=0.02)
    gain = lambda w: abs((1.0 - tail) / (1.0 + 1j * w * fast) + tail / (1.0 + 1j * w * slow))  # noqa: E731
    bandwidth = brentq(lambda w: gain(w) - HALF_POWER_GAIN, 1e-3, 1e6) / (2 * math.pi)
    return m.delay_time_s, m.settling_time_s or math.inf, bandwidth


@lru_cache(maxsize=8)
def fit_tailed_loop(delay_s: float, settling_s: float, bandwidth_hz: float) -> TailedLoop:
    """The smallest dead time (0 to 5 ms, 0.5 ms steps) at which the tailed loop meets the three
    figures to 1e-6 relative, with its parameters; the last, best, fit when none does."""
    target = (delay_s, settling_s, bandwidth_hz)
    best = None
    for dead in np.arange(0.0, 5.0001e-3, 0.5e-3):
        fit = least_squares(lambda x, dead=dead: [(a - b) / b for a, b in zip(_tailed_metrics(x, dead), target)],
                            [0.5 * delay_s, 0.2, 0.4 * settling_s], bounds=([1e-5, 0.0, 1e-4], [1.0, 0.95, 10.0]))
        got = _tailed_metrics(fit.x, dead)
        exact = max(abs(a - b) / b for a, b in zip(got, target)) < 1e-6
        best = TailedLoop(float(dead), *(float(v) for v in fit.x), *got, exact)
        if exact:
            break
    return best


@dataclass(frozen=True)
class PiLoopScan:
    """The servo's torque law (a PI on the estimate, no feedforward) on the drive's current loop,
    discrete at the servo period with one tick of loop delay (plus ``extra_delay_ticks``): which
    gains and integral times give the delay and bandwidth within ``match`` (relative), and the
    longest settling time among them."""
    current_lag_s: float
    period_s: float
    scanned: int
    matching: int
    longest_settling_s: float
    """Among the matching points (nan when none match)."""
    at: tuple[float, float, int] | None
    """(gain, integral time in lags, extra delay ticks) of that point."""


def _pi_loop_metrics(gain: np.ndarray, integral_s: np.ndarray, lag_s: float, period_s: float, extra: int,
                     steps: int = 600) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(delay s, 2 % settling s, -3 dB bandwidth Hz) of the PI loop for every (gain, integral time)
    pair; inf where the step does not settle within ``steps`` periods (unstable or too slow)."""
    a = math.exp(-period_s / lag_s)
    y = np.zeros((steps + 1,) + gain.shape)
    integral = np.zeros(gain.shape)
    for k in range(steps):
        seen = y[k - extra] if k >= extra else 0.0
        error = 1.0 - seen
        u = gain * (error + integral / integral_s)
        integral = integral + error * period_s
        y[k + 1] = a * y[k] + (1.0 - a) * u
    y = y[:steps]
    with np.errstate(invalid="ignore"):
        crossed = y >= 0.5
        i = np.argmax(crossed, axis=0)
        prev = np.take_along_axis(y, np.maximum(i - 1, 0)[None], 0)[0]
        here = np.take_along_axis(y, i[None], 0)[0]
        delay = (i - 1 + (0.5 - prev) / np.where(here > prev, here - prev, 1.0)) * period_s
        outside = np.abs(y - 1.0) > 0.02
        last = steps - 1 - np.argmax(outside[::-1], axis=0)
        settling = np.where(outside.any(axis=0), (last + 1) * period_s, 0.0)
    settled = np.all(np.isfinite(y), axis=0) & ~outside[-50:].any(axis=0) & crossed.any(axis=0)
    w = 2 * math.pi * np.logspace(0, math.log10(0.5 / period_s), 600)
    z = np.exp(1j * w * period_s)[:, None, None] if gain.ndim == 2 else np.exp(1j * w * period_s)[:, None]
    plant = (1.0 - a) / (z - a)
    controller = gain * (1.0 + period_s / (integral_s * (z - 1.0)))
    response = np.abs(controller * plant / (1.0 + controller * plant * z ** (-extra)))
    below = response < HALF_POWER_GAIN
    bandwidth = np.where(below.any(axis=0), w[np.argmax(below, axis=0)] / (2 * math.pi), np.inf)
    return (np.where(settled, delay, np.inf), np.where(settled, settling, np.inf), np.where(settled, bandwidth, np.inf))


@lru_cache(maxsize=8)
def pi_loop_scan(delay_s: float, bandwidth_hz: float, current_lag_s: float, period_s: float,
                 match: float = 0.1, extra_delays: tuple[int, ...] = (0, 1, 2, 3, 4)) -> PiLoopScan:
    """Gains 0.02-2 (Nm per Nm of error) and integral times 0.2-60 lags, on a log grid, for each
    extra delay."""
    gains, integrals = np.meshgrid(np.logspace(math.log10(0.02), math.log10(2.0), 60),
                                   np.logspace(math.log10(0.2), math.log10(60.0), 60), indexing="ij")
    lag = current_lag_s + 0.5 * period_s
    matching, longest, at = 0, math.nan, None
    for extra in extra_delays:
        delay, settling, bandwidth = _pi_loop_metrics(gains, integrals * lag, current_lag_s, period_s, extra)
        ok = (np.abs(delay / delay_s - 1.0) <= match) & (np.abs(bandwidth / bandwidth_hz - 1.0) <= match)
        matching += int(ok.sum())
        if ok.any():
            i = np.unravel_index(np.argmax(np.where(ok, settling, -1.0)), ok.shape)
            if not settling[i] <= longest:
                longest, at = float(settling[i]), (float(gains[i]), float(integrals[i]), extra)
    return PiLoopScan(current_lag_s, period_s, gains.size * len(extra_delays), matching, longest, at)


@dataclass(frozen=True)
class TorqueLoopCheck:
    delay_s: float
    settling_s: float
    bandwidth_hz: float
    loops: list[SecondOrderStep]
    tailed: TailedLoop
    pi: PiLoopScan

    def closest(self, attribute: str, target: float) -> SecondOrderStep:
        return min(self.loops, key=lambda loop: abs(getattr(loop, attribute) - target))


def torque_loop(delay_s: float, settling_s: float, bandwidth_hz: float, current_lag_s: float,
                period_s: float) -> TorqueLoopCheck:
    """``current_lag_s``: the drive's current-loop time constant; ``period_s``: the servo's."""
    return TorqueLoopCheck(delay_s, settling_s, bandwidth_hz,
                           second_order_steps(bandwidth_hz, np.round(np.arange(0.2, 1.501, 0.01), 2)),
                           fit_tailed_loop(delay_s, settling_s, bandwidth_hz),
                           pi_loop_scan(delay_s, bandwidth_hz, current_lag_s, period_s))


def _inertia_lines(inertia: list[InertiaBound], arm: str) -> list[str]:
    over = [b.joint for b in inertia if b.arm_inertia_kg_m2 > b.max_inertia_kg_m2]
    return [f"**Bandwidth at ±{math.degrees(inertia[0].amplitude_rad):.0f}° against the drives' peak torques "
            "(Table 7-I)**, read as a torque limit: the −3 dB output sine needs J 10^(−3/20) A (2π f)², so the "
            "thesis's bandwidth bounds each joint's inertia (the motors on the joints as this project assigns "
            "them, docs/ARM_MODEL.md; at speed a drive gives less than its peak torque, so these are upper "
            "bounds).", "",
            f"| joint (motor, peak torque) | thesis bandwidth | largest inertia | `{arm}` at the experiment's "
            "configuration |", "|---|---|---|---|",
            *(f"| {b.joint} ({b.motor}, {b.peak_torque_nm:g} Nm) | {b.bandwidth_hz:g} Hz | "
              f"{b.max_inertia_kg_m2:.2f} kg m² | {b.arm_inertia_kg_m2:.2f} kg m² |" for b in inertia), "",
            (f"Above its bound ({', '.join(over)}) a joint is torque-limited below the thesis's figure whatever "
             "its gains (docs/IDENTIFICATION.md: our rows at this span follow the torque limit). "
             if over else "Every joint is within its bound. ")
            + "The thesis gives no masses, so the rows are not inconsistent: they bound the inertias of its arm.",
            ""]


def markdown(slew: SlewBandwidthCheck, trend: CouplingTrendCheck, torque: TorqueLoopCheck,
             slew_inputs: str, trend_inputs: str, inertia: list[InertiaBound], arm: str) -> list[str]:
    """The checks as the report's section (ddarm_tools reproduce-thesis)."""
    lines = ["## Can one arm meet these figures together? (checks of the thesis's own numbers)", "",
             f"**Slew against base bandwidth, read as one torque limit** ({slew_inputs}). The slew reached "
             f"{slew.slew_acceleration_rad_s2:.1f} rad/s² at the base; a sine at the −3 dB bandwidth needs "
             f"{slew.bandwidth_acceleration_rad_s2:.1f} rad/s², {slew.ratio:.2f}× as much (the arm's h11 drops "
             "out of the ratio). Both can hold only if the slew's acceleration was set by its profile, below "
             "the drive's limit; had it been the limit, the bandwidth at that span could not exceed "
             f"{slew.torque_limited_bandwidth_hz_factor:.2f}× the thesis's. The thesis does not say which, so "
             "the rows are not inconsistent: they pin the slew profile below the torque limit.", "",
             *_inertia_lines(inertia, arm),
             f"**Table 7-II (motor 2 → motor 1) against the coupling law (6.1)** ({trend_inputs}). A balance "
             "error gives G23 = c23 cos(α3 − α2): a passive/active ratio that follows |cos(α3 − α2)| and does "
             "not depend on the frequency.", "",
             "| α3 − α2 | (6.1) predicts (dB, vs the first) | an offset with G23 = 0 at "
             f"{trend.offset_zero_deg:.1f}° (dB, vs the first) | thesis 0.5 Hz (dB, vs the first) | "
             "thesis 5 Hz (dB, vs the first) | thesis 5 Hz − 0.5 Hz (dB) |", "|---|---|---|---|---|---|"]
    for i, angle in enumerate(trend.configurations_deg):
        slow, fast = trend.thesis_change_db["0.5 Hz"][i], trend.thesis_change_db["5 Hz"][i]
        lines.append(f"| {angle:g}° | {trend.predicted_change_db[i]:+.1f} | {trend.offset_change_db[i]:+.1f} | "
                     f"{slow:+.1f} | {fast:+.1f} | {trend.thesis_fast_minus_slow_db[i]:+.1f} |")
    lines += ["", "The thesis's coupling neither grows with |cos(α3 − α2)| nor stays flat with frequency: "
              f"(6.1) predicts {trend.predicted_change_db[-1]:+.1f} dB from the first to the last configuration "
              f"where the thesis shows {trend.thesis_change_db['0.5 Hz'][-1]:+.1f} / "
              f"{trend.thesis_change_db['5 Hz'][-1]:+.1f} dB, and 0 dB from 0.5 to 5 Hz where it shows "
              f"{min(trend.thesis_fast_minus_slow_db):+.0f} to {max(trend.thesis_fast_minus_slow_db):+.0f} dB. "
              "So (6.1)'s balance error, along the links' axes, cannot produce Table 7-II. A mass centre off "
              "its link's axis adds s23 sin(α3 − α2), and one mass offset in any direction of the plane gives "
              "G23 = R cos(α3 − α2 − φ), zero at one configuration: with its zero at "
              f"{trend.offset_zero_deg:.1f}° it puts every row within ±{trend.offset_worst_db:.1f} dB of the "
              "thesis's (one level per frequency), the dip at the second configuration included. A passive "
              "joint damped by a velocity loop reads an inertial coupling rising with frequency below the "
              "loop's crossover: the identified arm has both, its offset's direction fixed by the 110° 5 Hz "
              "row (docs/IDENTIFICATION.md)."]
    by_settling = torque.closest("settling_time_s", torque.settling_s)
    by_delay = torque.closest("delay_time_s", torque.delay_s)
    lines += ["", f"**The torque loop's figures** ({1e3 * torque.delay_s:g} ms delay, {1e3 * torque.settling_s:g} ms "
              f"settling, {torque.bandwidth_hz:g} Hz bandwidth, §7.5.2) against second-order loops of that bandwidth "
              f"(ζ from {torque.loops[0].damping_ratio:g} to {torque.loops[-1].damping_ratio:g}): the settling time "
              f"needs ζ = {by_settling.damping_ratio:.2f} ({by_settling.overshoot_pct:.0f} % overshoot), and then "
              f"the delay is {1e3 * by_settling.delay_time_s:.1f} ms; the delay needs "
              f"ζ = {by_delay.damping_ratio:.2f}, and then the loop settles in "
              f"{1e3 * by_delay.settling_time_s:.1f} ms. No second-order loop (nor a "
              f"first-order one, which settles in {1e3 * first_order_settling_s(torque.bandwidth_hz):.1f} ms at "
              f"{torque.bandwidth_hz:g} Hz) meets the three."]
    tl = torque.tailed
    if tl.exact:
        lines[-1] += (f" A fast loop with a slow tail, [(1 − b)/(1 + s τ_f) + b/(1 + s τ_s)] e^(−s T_d), does, "
                      f"with a dead time T_d of {1e3 * tl.dead_time_s:g} ms (the smallest on a 0.5 ms grid at "
                      "which the fit is exact; the digital loop's sample and computation delay, which the thesis "
                      f"does not give): τ_f = {1e3 * tl.fast_time_constant_s:.2f} ms, b = {tl.tail_fraction:.3f}, "
                      f"τ_s = {1e3 * tl.slow_time_constant_s:.1f} ms.")
    else:
        lines[-1] += (f" Nor does a fast loop with a slow tail with up to {1e3 * tl.dead_time_s:g} ms of dead time "
                      f"(best: {1e3 * tl.delay_time_s:.2f} ms, {1e3 * tl.settling_time_s:.1f} ms, "
                      f"{tl.bandwidth_hz:.1f} Hz).")
    pi = torque.pi
    lines += ["", f"**The servo's torque law against the three figures**: a PI on the estimate without feedforward, "
              f"on the drive's current loop ({1e3 * pi.current_lag_s:.2f} ms) at the servo's {1e3 * pi.period_s:g} ms "
              f"period with one tick of loop delay plus 0-4 more, gains 0.02-2 and integral times 0.2-60 lags "
              f"({pi.scanned} loops): {pi.matching} give the delay and the bandwidth within ±10 %"]
    if pi.at is None:
        lines[-1] += ", so the law cannot meet both."
    else:
        gain, integral, extra = pi.at
        lines[-1] += (f"; the longest settling among them is {1e3 * pi.longest_settling_s:.0f} ms (gain {gain:.3f}, "
                      f"integral time {integral:.2f} lags, {extra} extra ticks), against the thesis's "
                      f"{1e3 * torque.settling_s:g} ms. The slow tail is not a gain of this law: the identified arm "
                      "fits its gain and integral time to the delay and the bandwidth and leaves the settling row "
                      "as the check of what the law lacks (docs/IDENTIFICATION.md).")
    return lines
