"""One-node winding thermal model per motor, and the temperature laws the drive obeys.

Model (motors.py ``ThermalSpec``): ``C dT/dt = P - (T - T_ambient)/R_th`` with ``R_th`` and ``C`` from
the catalogue (``MotorSpec.thermal_resistance_k_per_w``, ``thermal_capacitance_j_per_k``). With the
copper loss held constant over a step the solution is exact:
``T(t+dt) = T_inf + (T - T_inf) exp(-dt/tau)``, ``T_inf = T_ambient + P R_th``, so any step length
is stable and exact for piecewise-constant power (docs/DRIVE_MODEL.md §4).
"""
from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from ddarm_description.motors import MotorSpec

ABSOLUTE_ZERO_C = -273.15


def derate_factor(temperature_c: float, derate_start_c: float, fault_c: float) -> float:
    """Fraction of the instantaneous current limit allowed: 1 up to ``derate_start_c``, linear to 0 at ``fault_c``."""
    return min(1.0, max(0.0, (fault_c - temperature_c) / (fault_c - derate_start_c)))


class ThermalBank:
    """Winding temperatures of a set of motors (one node each), advanced with exact discretisation."""

    def __init__(self, motors: Sequence[MotorSpec], initial_temperature_c: Sequence[float] | None = None):
        if not motors:
            raise ValueError("ThermalBank needs at least one motor")
        self._ambient_c = np.array([m.thermal.ambient_c for m in motors])
        self._r_th_k_per_w = np.array([m.thermal_resistance_k_per_w for m in motors])
        self._tau_s = np.array([m.thermal.time_constant_s for m in motors])
        self._decay_dt_s = math.nan
        self._decay = np.ones(len(motors))
        self._temperature_c = self._ambient_c.copy()
        if initial_temperature_c is not None:
            self.set_temperature_c(initial_temperature_c)

    @property
    def temperature_c(self) -> np.ndarray:
        """Winding temperatures, °C (a copy)."""
        return self._temperature_c.copy()

    def set_temperature_c(self, temperature_c: Sequence[float] | np.ndarray) -> None:
        """Set the winding temperatures (initial condition or fault injection), °C."""
        t = np.asarray(temperature_c, dtype=float)
        if t.shape != self._temperature_c.shape:
            raise ValueError(f"expected {self._temperature_c.shape[0]} temperatures, got shape {t.shape}")
        if not np.all(np.isfinite(t)) or np.any(t <= ABSOLUTE_ZERO_C):
            raise ValueError(f"temperatures must be finite and above absolute zero, got {t}")
        self._temperature_c = t.copy()

    def steady_state_c(self, power_w: np.ndarray) -> np.ndarray:
        """Temperature reached after a long time at constant copper loss ``power_w`` (W), °C."""
        return self._ambient_c + np.asarray(power_w, dtype=float) * self._r_th_k_per_w

    def step(self, dt_s: float, power_w: Sequence[float] | np.ndarray) -> np.ndarray:
        """Advance by ``dt_s`` seconds with the mean copper loss ``power_w`` (W) over the step; returns °C."""
        if not (math.isfinite(dt_s) and dt_s > 0.0):
            raise ValueError(f"thermal step must be finite and > 0 s, got {dt_s}")
        p = np.asarray(power_w, dtype=float)
        if p.shape != self._temperature_c.shape:
            raise ValueError(f"expected {self._temperature_c.shape[0]} powers, got shape {p.shape}")
        values = p.tolist()         # Python reductions: ~10x cheaper than numpy's on 3 elements
        if not math.isfinite(sum(values)) or min(values) < 0.0:
            raise ValueError(f"copper loss must be finite and >= 0 W, got {p}")
        if dt_s != self._decay_dt_s:
            # the control loop calls with one fixed interval: cache its exponential
            self._decay = np.exp(-dt_s / self._tau_s)
            self._decay_dt_s = dt_s
        t_inf = self.steady_state_c(p)
        self._temperature_c = t_inf + (self._temperature_c - t_inf) * self._decay
        return self._temperature_c.copy()
