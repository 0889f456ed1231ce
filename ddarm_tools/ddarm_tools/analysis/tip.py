"""Tip motion (fig. 7-6) and servo stiffness (§7.3.2) through the arm model's kinematics.

- **Tip profile**: p(t) = FK(q(t)) with ``ArmModel.tip_position``; velocity and acceleration are
  the first and second derivatives of p by a Savitzky-Golay filter (cubic, window ``smooth_s``):
  differentiating a 16-bit resolver twice at 1 kHz without smoothing gives ~100 m/s² of noise.
  Peaks are searched away from the first and last half window, where the filter extrapolates
  (1 % error seen at a record edge).
- **Ramp acceleration**: what fig. 7-6's acceleration is "determined by": the slope of the tip
  speed's rise to its peak, a least-squares line through |v|(t) from where it last passes
  ``RAMP_FROM`` of the peak to where it first passes ``RAMP_TO`` (the ramp's ends, where the
  servo's transient bends it, are left out).
- **Servo stiffness**: k = |F| / (d · F/|F|), N/mm, where d = FK(q_loaded) - FK(q_unloaded) is the
  tip displacement from the mean measured joint angles of a window before the force is applied
  and a window at the end of the loaded interval; the stiffness is along the force. One resolver
  count per joint bounds the measurable displacement, reported as ``resolution_mm``.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.signal import savgol_filter

from .errors import AnalysisInputError
from .signals import finite_signal, same_length, sample_rate_hz

STANDARD_GRAVITY = 9.80665
RAMP_FROM, RAMP_TO = 0.2, 0.8
"""Fractions of the peak tip speed between which the speed ramp's slope is fitted."""


@dataclass(frozen=True)
class TipProfile:
    time_s: np.ndarray
    position_m: np.ndarray          # (n, 3), world frame
    velocity_m_s: np.ndarray        # (n, 3)
    acceleration_m_s2: np.ndarray   # (n, 3)
    peak_speed_m_s: float
    peak_speed_time_s: float
    peak_acceleration_m_s2: float
    peak_acceleration_time_s: float
    start_reach_m: float            # horizontal distance of the tip from the base axis at the start
    peak_tangential_acceleration_m_s2: float = 0.0
    """Largest |d|v|/dt|: the acceleration along the path, without the centripetal part. The
    thesis's 52 m/s² at 12.48 rad/s can only be this one (ω²r alone is 117 m/s², SOURCES §3B-13)."""
    ramp_acceleration_m_s2: float | None = None
    """Slope of the tip speed's rise to its peak (module docstring), m/s²: fig. 7-6's measure;
    None when the speed does not rise from below ``RAMP_FROM`` of its peak within the record."""
    ramp_window_s: tuple[float, float] | None = None
    """The times between which ``ramp_acceleration_m_s2`` was fitted."""

    @property
    def speed_m_s(self) -> np.ndarray:
        return np.linalg.norm(self.velocity_m_s, axis=1)

    @property
    def acceleration_norm_m_s2(self) -> np.ndarray:
        return np.linalg.norm(self.acceleration_m_s2, axis=1)

    @property
    def peak_acceleration_g(self) -> float:
        return self.peak_acceleration_m_s2 / STANDARD_GRAVITY


def _joint_matrix(model, q, name: str) -> np.ndarray:
    q = finite_signal(q, name, min_samples=1, ndim=2)
    if q.shape[1] != model.n:
        raise AnalysisInputError(f"{name}: {model.name} has {model.n} joints, the samples have {q.shape[1]}")
    return q


def tip_profile(model, time_s, q, smooth_s: float = 0.02) -> TipProfile:
    """Tip position, velocity and acceleration from joint angles q (n, joints) in rad."""
    time_s = finite_signal(time_s, "time", min_samples=5)
    q = _joint_matrix(model, q, "joint angles")
    same_length(("time", time_s), ("joint angles", q))
    fs = sample_rate_hz(time_s)
    window = int(round(smooth_s * fs)) | 1          # odd
    if window < 5 or window > time_s.size:
        raise AnalysisInputError(f"smoothing window of {window} samples must be 5..{time_s.size} "
                                 f"(smooth_s = {smooth_s} s at {fs:.4g} Hz)")
    position = np.array([model.tip_position(row) for row in q])
    velocity = savgol_filter(position, window, 3, deriv=1, delta=1.0 / fs, axis=0, mode="interp")
    acceleration = savgol_filter(position, window, 3, deriv=2, delta=1.0 / fs, axis=0, mode="interp")
    speed = np.linalg.norm(velocity, axis=1)
    accel = np.linalg.norm(acceleration, axis=1)
    half = window // 2
    if time_s.size <= 2 * half:
        raise AnalysisInputError(f"the record ({time_s.size} samples) is not longer than "
                                 f"the smoothing window ({window})")
    kv, ka = half + int(np.argmax(speed[half:-half])), half + int(np.argmax(accel[half:-half]))
    # a·v/|v|, taken only where the tip moves (at rest the direction of v is noise)
    moving = speed > 0.05 * speed.max() if speed.max() > 0 else np.zeros_like(speed, dtype=bool)
    tangential = np.where(moving, np.einsum("ij,ij->i", acceleration, velocity) / np.where(moving, speed, 1.0), 0.0)
    tangential_peak = float(np.max(np.abs(tangential[half:-half])))
    ramp_slope, ramp_window = _ramp_slope(time_s, speed, kv)
    return TipProfile(time_s=time_s, position_m=position, velocity_m_s=velocity, acceleration_m_s2=acceleration,
                      peak_speed_m_s=float(speed[kv]), peak_speed_time_s=float(time_s[kv]),
                      peak_acceleration_m_s2=float(accel[ka]), peak_acceleration_time_s=float(time_s[ka]),
                      start_reach_m=float(np.hypot(position[0, 0], position[0, 1])),
                      peak_tangential_acceleration_m_s2=tangential_peak,
                      ramp_acceleration_m_s2=ramp_slope, ramp_window_s=ramp_window)


def _ramp_slope(time_s: np.ndarray, speed: np.ndarray,
                peak_index: int) -> tuple[float | None, tuple[float, float] | None]:
    """Least-squares slope of the rise that leads to the speed's peak (module docstring), or
    (None, None) when there is no such rise of at least 4 samples."""
    peak = speed[peak_index]
    below = np.flatnonzero(speed[:peak_index + 1] < RAMP_FROM * peak)
    if peak <= 0.0 or below.size == 0:
        return None, None
    first = int(below[-1]) + 1
    last = first + int(np.flatnonzero(speed[first:peak_index + 1] >= RAMP_TO * peak)[0])
    if last - first < 3:
        return None, None
    slope = np.polyfit(time_s[first:last + 1], speed[first:last + 1], 1)[0]
    return float(slope), (float(time_s[first]), float(time_s[last]))


@dataclass(frozen=True)
class StiffnessResult:
    force_n: np.ndarray
    displacement_mm: np.ndarray
    displacement_along_force_mm: float
    stiffness_n_per_mm: float
    resolution_mm: float | None
    tip_unloaded_m: np.ndarray
    reach_m: float


def servo_stiffness(model, q_unloaded, q_loaded, force_n, resolver_lsb_rad: float | None = None) -> StiffnessResult:
    """Tip stiffness along the applied force (module docstring); q_* are (n, joints) samples."""
    q0 = _joint_matrix(model, q_unloaded, "unloaded joint angles").mean(axis=0)
    q1 = _joint_matrix(model, q_loaded, "loaded joint angles").mean(axis=0)
    force = finite_signal(force_n, "tip force", min_samples=3)
    if force.shape != (3,) or not np.any(force):
        raise AnalysisInputError(f"tip force must be 3 components, not all zero (N); got {force.tolist()}")
    direction = force / np.linalg.norm(force)
    p0 = model.tip_position(q0)
    displacement = 1e3 * (model.tip_position(q1) - p0)
    along = float(displacement @ direction)
    if along <= 0.0:
        raise AnalysisInputError(f"the tip did not yield along the force (displacement {along:.4g} mm along it): "
                                 "check the force direction and the load window")
    resolution = None
    if resolver_lsb_rad is not None:
        resolution = float(1e3 * resolver_lsb_rad * np.sum(np.abs(direction @ model.tip_jacobian(q0))))
    return StiffnessResult(force_n=force, displacement_mm=displacement, displacement_along_force_mm=along,
                           stiffness_n_per_mm=float(np.linalg.norm(force) / along), resolution_mm=resolution,
                           tip_unloaded_m=p0, reach_m=float(np.hypot(p0[0], p0[1])))
