"""Design model of one joint and the gain design rule of the PV, PVA and torque laws.

Design model (docs/CONTROL.md §2): the joint is a rigid inertia ``J = G_ii(q)`` (arm model, rotor
included) driven through the fig. 7-3 current loop, which for a current request ``i_cmd`` is the
first-order lag ``i = g/(τ_e s + 1) i_cmd`` with

    τ_e = L / (r + K_i k_a)          (= 1/(2π·71.6 Hz), the fast pole of fig. 7-3)
    g   = K_i k_a / (r + K_i k_a)    (the proportional current loop's DC gain, < 1)

(back-emf damping k_t k_b/(r + K_i k_a) ≈ 0.56 Nm s/rad is neglected: it is < 1 % of the designed
K_v). The zero-order hold of the sampled servo adds about half a period of delay, lumped into the
lag: ``τ = τ_e + T/2``. The servo commands ``i_cmd = τ_demand / (k_t g)``.

With torque feedback ``u = K_p e + K_v ė + K_a (r̈ − α)`` the closed loop is

    τ J s³ + (J + K_a) s² + K_v s + K_p = 0.

Rule (stated once, every joint, every period):
- PV (no acceleration feedback): the s² coefficient is fixed, so the pole sum is stuck at −1/τ.
  The gains are the cascade "technical optimum" the thesis's analog velocity loop stands for:
  velocity loop ζ = 1/√2 on the lag (K_v = J/(2τ)), position loop the same rule on the closed
  velocity loop (K_p = K_v/(4τ) = J/(8τ²)). Poles: −1/(2τ) and a pair ω_n = 1/(2τ), ζ = 0.5.
- PVA: acceleration feedback frees the s² coefficient, so all three poles are placed: a triple real
  pole at ``ω_c = x/τ`` (x = ``pva_pole_ratio``, default 1: the loop as fast as the sampled current
  lag). ``K_a = (3x − 1) J``, ``K_v = 3x² J/τ``, ``K_p = x³ J/τ²``; x < 1/3 would need K_a < 0.
- Torque: PI on the estimate error with its zero on the lag (integral time τ) and gain K_τ, so the
  loop is ``K_τ/(τ s)``: crossover ``K_τ/τ``.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

from ddarm_description.motors import DriveModel

PVA_MIN_POLE_RATIO = 1.0 / 3.0
"""Below this ω_c τ the triple pole needs negative acceleration feedback (K_a = (3x − 1) J)."""


@dataclass(frozen=True)
class CurrentLoop:
    """The fig. 7-3 current loop as seen from the current request (see module docstring)."""
    kt_nm_per_a: float
    time_constant_s: float
    dc_gain: float

    @classmethod
    def from_drive(cls, drive: DriveModel) -> CurrentLoop:
        return cls(drive.kt_nm_per_a, drive.current_loop_time_constant_s, drive.current_loop_dc_gain)

    @property
    def amps_per_nm(self) -> float:
        """Current request per Nm of torque demand in steady state, 1/(k_t g)."""
        return 1.0 / (self.kt_nm_per_a * self.dc_gain)


@dataclass(frozen=True)
class NormalisedGains:
    """Gains per unit inertia: torque = J (kp e + kv ė + ka (r̈ − α̂)); kp 1/s², kv 1/s, ka —."""
    kp_per_s2: float
    kv_per_s: float
    ka: float


def design_lag_s(loop: CurrentLoop, period_s: float) -> float:
    """τ = τ_e + T/2: the current lag plus the zero-order hold's half-period delay."""
    return loop.time_constant_s + 0.5 * period_s


def pv_gains(tau_s: float) -> NormalisedGains:
    """Cascade technical optimum on the lag τ (module docstring)."""
    return NormalisedGains(1.0 / (8.0 * tau_s ** 2), 1.0 / (2.0 * tau_s), 0.0)


def pva_gains(tau_s: float, pole_ratio: float) -> NormalisedGains:
    """Triple pole at −pole_ratio/τ (module docstring)."""
    if not pole_ratio >= PVA_MIN_POLE_RATIO:
        raise ValueError(f"pva_pole_ratio must be >= 1/3 (else K_a < 0), got {pole_ratio}")
    x = pole_ratio
    return NormalisedGains(x ** 3 / tau_s ** 2, 3.0 * x * x / tau_s, 3.0 * x - 1.0)


def closed_loop_polynomial(gains: NormalisedGains, tau_s: float) -> tuple[float, float, float, float]:
    """Monic characteristic polynomial of the design loop, highest power first."""
    return (1.0, (1.0 + gains.ka) / tau_s, gains.kv_per_s / tau_s, gains.kp_per_s2 / tau_s)


def torque_integral_time_s(tau_s: float) -> float:
    """PI zero on the lag: integral time τ."""
    return tau_s


def torque_crossover_hz(loop_gain: float, tau_s: float) -> float:
    return loop_gain / tau_s / (2.0 * math.pi)
