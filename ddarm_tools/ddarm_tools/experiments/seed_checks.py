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
  to the 140° configuration, and the change from 0.5 to 5 Hz.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

MINUS_3_DB = 10 ** (-3 / 20)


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


def slew_against_bandwidth(tip_acceleration_m_s2: float, reach_m: float, bandwidth_hz: float,
                           amplitude_rad: float) -> SlewBandwidthCheck:
    return SlewBandwidthCheck(tip_acceleration_m_s2 / reach_m,
                              MINUS_3_DB * amplitude_rad * (2 * math.pi * bandwidth_hz) ** 2)


@dataclass(frozen=True)
class CouplingTrendCheck:
    configurations_deg: tuple[float, ...]       # α3 - α2 of each configuration (the experiments')
    predicted_change_db: tuple[float, ...]      # 20 log |cos Δ| relative to the first configuration
    thesis_change_db: dict[str, tuple[float, ...]]  # per frequency, relative to the first configuration
    thesis_fast_minus_slow_db: tuple[float, ...]    # 5 Hz row minus 0.5 Hz row, per configuration


def coupling_trend(relative_angles_deg: list[float], thesis_db: dict[str, list[float]]) -> CouplingTrendCheck:
    """``thesis_db`` maps "0.5 Hz" and "5 Hz" to the rows at each configuration, in order."""
    law = np.abs(np.cos(np.radians(relative_angles_deg)))
    predicted = 20 * np.log10(law / law[0])
    change = {f: tuple(float(v - rows[0]) for v in rows) for f, rows in thesis_db.items()}
    fast_minus_slow = tuple(float(b - a) for a, b in zip(thesis_db["0.5 Hz"], thesis_db["5 Hz"]))
    return CouplingTrendCheck(tuple(relative_angles_deg), tuple(float(p) for p in predicted), change,
                              fast_minus_slow)


def markdown(slew: SlewBandwidthCheck, trend: CouplingTrendCheck, slew_inputs: str, trend_inputs: str) -> list[str]:
    """The checks as the report's section (ddarm_tools reproduce-thesis)."""
    lines = ["## Can one arm meet these figures together? (checks of the thesis's own numbers)", "",
             f"**Slew against base bandwidth, read as one torque limit** ({slew_inputs}). The slew reached "
             f"{slew.slew_acceleration_rad_s2:.1f} rad/s² at the base; a sine at the −3 dB bandwidth needs "
             f"{slew.bandwidth_acceleration_rad_s2:.1f} rad/s², {slew.ratio:.2f}× as much (the arm's h11 drops "
             "out of the ratio). Both can hold only if the slew's acceleration was set by its profile, below "
             "the drive's limit; had it been the limit, the bandwidth at that span could not exceed "
             f"{slew.torque_limited_bandwidth_hz_factor:.2f}× the thesis's. The thesis does not say which, so "
             "the rows are not inconsistent: they pin the slew profile below the torque limit.", "",
             f"**Table 7-II (motor 2 → motor 1) against the coupling law (6.1)** ({trend_inputs}). A balance "
             "error gives G23 = c23 cos(α3 − α2): a passive/active ratio that follows |cos(α3 − α2)| and does "
             "not depend on the frequency.", "",
             "| α3 − α2 | (6.1) predicts (dB, vs the first) | thesis 0.5 Hz (dB, vs the first) | "
             "thesis 5 Hz (dB, vs the first) | thesis 5 Hz − 0.5 Hz (dB) |", "|---|---|---|---|---|"]
    for i, angle in enumerate(trend.configurations_deg):
        slow, fast = trend.thesis_change_db["0.5 Hz"][i], trend.thesis_change_db["5 Hz"][i]
        lines.append(f"| {angle:g}° | {trend.predicted_change_db[i]:+.1f} | {slow:+.1f} | {fast:+.1f} | "
                     f"{trend.thesis_fast_minus_slow_db[i]:+.1f} |")
    lines += ["", "The thesis's coupling neither grows with |cos(α3 − α2)| nor stays flat with frequency: "
              f"(6.1) predicts {trend.predicted_change_db[-1]:+.1f} dB from the first to the last configuration "
              f"where the thesis shows {trend.thesis_change_db['0.5 Hz'][-1]:+.1f} / "
              f"{trend.thesis_change_db['5 Hz'][-1]:+.1f} dB, and 0 dB from 0.5 to 5 Hz where it shows "
              f"{min(trend.thesis_fast_minus_slow_db):+.0f} to {max(trend.thesis_fast_minus_slow_db):+.0f} dB. "
              "A mass-balance error alone cannot produce Table 7-II; a mechanism whose effect grows with the "
              "coupling torque's size (H_ij q̈ ∝ ω²), such as dry friction holding the passive axis at 0.5 Hz "
              "and slipping at 5 Hz, or a compliant hold of the passive axis, must be there too. This is what "
              "the coupling fit rows identify (issue 14), not a reason to call the rows inconsistent."]
    return lines
