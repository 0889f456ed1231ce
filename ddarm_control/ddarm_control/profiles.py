"""Trajectory-commander profiles: per-joint references (position rad, velocity rad/s, acceleration
rad/s²) at any time t (s, from the profile's start). Pure numpy, no ROS.

Every profile has ``duration_s``, ``sample(t) -> Sample`` and ``progress(t)`` in [0, 1]; after
``duration_s`` it holds its final position with zero velocity and acceleration (done).
Multi-joint vectors are numpy arrays of one entry per joint.
"""
from __future__ import annotations

import csv
import math
from abc import ABC, abstractmethod
from dataclasses import dataclass
from pathlib import Path
from typing import NamedTuple

import numpy as np

from ddarm_description import ArmModel

# minimum-jerk shape s(u) = 10u³ − 15u⁴ + 6u⁵: peak ds/du = 15/8 at u = 1/2, peak d²s/du² = 10/√3
MIN_JERK_PEAK_VELOCITY = 15.0 / 8.0
MIN_JERK_PEAK_ACCELERATION = 10.0 / math.sqrt(3.0)


class Sample(NamedTuple):
    position: np.ndarray
    velocity: np.ndarray
    acceleration: np.ndarray


class ProfileError(ValueError):
    """A profile or reference file is invalid; the message says which value and why."""


def _vector(name: str, value, n: int | None = None) -> np.ndarray:
    v = np.atleast_1d(np.asarray(value, dtype=float))
    if v.ndim != 1 or (n is not None and v.size != n) or not np.all(np.isfinite(v)):
        raise ProfileError(f"{name} must be a finite vector{'' if n is None else f' of {n}'}, got {value!r}")
    return v


def _positive(name: str, value: float) -> float:
    if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0.0):
        raise ProfileError(f"{name} must be a finite number > 0, got {value!r}")
    return float(value)


class Profile(ABC):
    duration_s: float

    @abstractmethod
    def sample(self, t: float) -> Sample:
        """References at t seconds after the profile's start."""

    def progress(self, t: float) -> float:
        return 1.0 if self.duration_s <= 0.0 else min(1.0, max(0.0, t / self.duration_s))

    def done(self, t: float) -> bool:
        return t >= self.duration_s


class StepProfile(Profile):
    """Jump to ``target`` at t = 0 (zero velocity and acceleration: an ideal step)."""

    def __init__(self, target):
        self.target = _vector("target", target)
        self.duration_s = 0.0

    def sample(self, t: float) -> Sample:
        z = np.zeros_like(self.target)
        return Sample(self.target.copy(), z, z.copy())


class SineProfile(Profile):
    """``centre + amplitude sin(2π f t)`` for ``duration_s``, then ``centre + amplitude sin(2π f T)``."""

    def __init__(self, centre, amplitude, frequency_hz: float, duration_s: float):
        self.centre = _vector("centre", centre)
        self.amplitude = _vector("amplitude", amplitude, self.centre.size)
        self.frequency_hz = _positive("frequency_hz", frequency_hz)
        self.duration_s = _positive("duration_s", duration_s)

    def sample(self, t: float) -> Sample:
        t = min(max(t, 0.0), self.duration_s)
        w = 2.0 * math.pi * self.frequency_hz
        moving = 1.0 if t < self.duration_s else 0.0
        return Sample(self.centre + self.amplitude * math.sin(w * t),
                      moving * self.amplitude * w * math.cos(w * t),
                      -moving * self.amplitude * w * w * math.sin(w * t))


class DelayedStep(Profile):
    """``initial`` until ``delay_s``, then ``final`` (an ideal step, zero derivatives): a step
    with a record of the value before it, for step-response analyses."""

    def __init__(self, initial, final, delay_s: float):
        self.initial = _vector("initial", initial)
        self.final = _vector("final", final, self.initial.size)
        if not (math.isfinite(delay_s) and delay_s >= 0.0):
            raise ProfileError(f"delay_s must be a finite number >= 0, got {delay_s!r}")
        self.duration_s = float(delay_s)

    def sample(self, t: float) -> Sample:
        z = np.zeros_like(self.initial)
        return Sample((self.final if t >= self.duration_s else self.initial).copy(), z, z.copy())


class StaircaseProfile(Profile):
    """Calibration holds: ``offset + amplitude · v`` with v running through 0, 1/L, 2/L, ... 1,
    then 0, −1/L, ... −1 (L = ``levels``: zero, then ascending in each direction, as a rig loads its
    fixture), each value held ``hold_s``; the cycle repeats for ``duration_s``, then ``offset``."""

    def __init__(self, offset, amplitude, levels: int, hold_s: float, duration_s: float):
        self.offset = _vector("offset", offset)
        self.amplitude = _vector("amplitude", amplitude, self.offset.size)
        if not (isinstance(levels, int) and levels >= 1):
            raise ProfileError(f"levels must be an integer >= 1, got {levels!r}")
        self.hold_s = _positive("hold_s", hold_s)
        self.duration_s = _positive("duration_s", duration_s)
        ascending = np.arange(levels + 1) / levels
        self.values = np.concatenate([ascending, -ascending])

    def sample(self, t: float) -> Sample:
        z = np.zeros_like(self.offset)
        if t < 0.0 or t >= self.duration_s:
            return Sample(self.offset.copy(), z, z.copy())
        # the 1e-9 keeps a tick stamped exactly on a hold boundary in the new hold
        k = int(math.floor(t / self.hold_s + 1e-9)) % self.values.size
        return Sample(self.offset + self.amplitude * self.values[k], z, z.copy())


CHIRP_SWEEPS = ("linear", "logarithmic")


class ChirpProfile(Profile):
    """Chirp for frequency responses: ``centre + A sin φ(t)`` with the instantaneous frequency
    φ'/2π sweeping f0 → f1 over T, either linearly, ``f = f0 + (f1 − f0) t/T``, or
    logarithmically, ``f = f0 (f1/f0)^(t/T)`` (equal time per decade: what a plant with poles
    decades apart needs)."""

    def __init__(self, centre, amplitude, f0_hz: float, f1_hz: float, duration_s: float,
                 sweep: str = "linear"):
        self.centre = _vector("centre", centre)
        self.amplitude = _vector("amplitude", amplitude, self.centre.size)
        self.f0_hz = _positive("f0_hz", f0_hz)
        self.f1_hz = _positive("f1_hz", f1_hz)
        self.duration_s = _positive("duration_s", duration_s)
        if sweep not in CHIRP_SWEEPS:
            raise ProfileError(f"sweep must be one of {', '.join(CHIRP_SWEEPS)}, got {sweep!r}")
        if sweep == "logarithmic" and self.f0_hz == self.f1_hz:
            sweep = "linear"          # the same constant frequency, without the 0/0 of the log form
        self.sweep = sweep
        self._rate = (math.log(self.f1_hz / self.f0_hz) if sweep == "logarithmic"
                      else self.f1_hz - self.f0_hz) / self.duration_s

    def frequency_hz(self, t: float) -> float:
        t = min(max(t, 0.0), self.duration_s)
        if self.sweep == "logarithmic":
            return self.f0_hz * math.exp(self._rate * t)
        return self.f0_hz + self._rate * t

    def sample(self, t: float) -> Sample:
        t = min(max(t, 0.0), self.duration_s)
        f = self.frequency_hz(t)
        if self.sweep == "logarithmic":
            phase = 2.0 * math.pi * (f - self.f0_hz) / self._rate
            ddphase = 2.0 * math.pi * f * self._rate
        else:
            phase = 2.0 * math.pi * (self.f0_hz * t + 0.5 * self._rate * t * t)
            ddphase = 2.0 * math.pi * self._rate
        dphase = 2.0 * math.pi * f
        moving = 1.0 if t < self.duration_s else 0.0
        a = self.amplitude
        return Sample(self.centre + a * math.sin(phase), moving * a * dphase * math.cos(phase),
                      moving * a * (ddphase * math.cos(phase) - dphase * dphase * math.sin(phase)))


class TrapezoidalMove(Profile):
    """Point-to-point move with a trapezoidal velocity, |v| ≤ v_max and |a| ≤ a_max per joint.

    All joints share the duration of the slowest one (time-synchronised): each joint keeps the same
    acceleration fraction of its time and its own peak speed, which never exceeds its limits.
    """

    def __init__(self, start, goal, max_velocity, max_acceleration):
        self.start = _vector("start", start)
        n = self.start.size
        self.goal = _vector("goal", goal, n)
        vmax = _vector("max_velocity", np.broadcast_to(max_velocity, (n,)), n)
        amax = _vector("max_acceleration", np.broadcast_to(max_acceleration, (n,)), n)
        if np.any(vmax <= 0.0) or np.any(amax <= 0.0):
            raise ProfileError("max_velocity and max_acceleration must be > 0")
        d = np.abs(self.goal - self.start)
        # fastest time of each joint alone: triangular if it cannot reach vmax
        triangular = d < vmax ** 2 / amax
        t_min = np.where(triangular, 2.0 * np.sqrt(d / amax), d / vmax + vmax / amax)
        self.duration_s = float(t_min.max()) if n else 0.0
        # synchronised: time T, accelerate for ta, with d = v (T − ta), v = a ta and v ≤ vmax, a ≤ amax.
        # Choose ta from the slowest joint's ratio and scale each joint's speed to its distance.
        t = self.duration_s
        self._ta = np.zeros(n)
        self._v = np.zeros(n)
        if t > 0.0:
            for i in range(n):
                if d[i] == 0.0:
                    continue
                # smallest acceleration time that keeps v = d/(T − ta) ≤ vmax and a = v/ta ≤ amax:
                # a = d/(ta (T − ta)) ≤ amax -> ta ≥ the root of amax ta² − amax T ta + d = 0
                disc = max(0.0, t * t - 4.0 * d[i] / amax[i])
                ta = 0.5 * (t - math.sqrt(disc))
                self._ta[i] = ta
                self._v[i] = d[i] / (t - ta)
        self._sign = np.sign(self.goal - self.start)

    def sample(self, t: float) -> Sample:
        t = min(max(t, 0.0), self.duration_s)
        n = self.start.size
        pos, vel, acc = np.empty(n), np.zeros(n), np.zeros(n)
        for i in range(n):
            ta, v, s = self._ta[i], self._v[i], self._sign[i]
            if v == 0.0:
                pos[i] = self.goal[i] if t >= self.duration_s else self.start[i]
                continue
            a = v / ta
            T = self.duration_s
            if t < ta:
                dist, vv, aa = 0.5 * a * t * t, a * t, a
            elif t <= T - ta:
                dist, vv, aa = v * (t - 0.5 * ta), v, 0.0
            else:
                r = T - t
                dist, vv, aa = v * (T - ta) - 0.5 * a * r * r, a * r, -a
            if t >= T:
                vv = aa = 0.0
            pos[i], vel[i], acc[i] = self.start[i] + s * dist, s * vv, s * aa
        return Sample(pos, vel, acc)


class MinimumJerkMove(Profile):
    """Minimum-jerk point-to-point move ``q0 + Δ s(t/T)``, s(u) = 10u³ − 15u⁴ + 6u⁵: zero velocity
    and acceleration at both ends. T is the shortest that respects |v| ≤ v_max and |a| ≤ a_max on
    every joint (peak v = 15/8 Δ/T, peak a = 10/√3 Δ/T²), or ``duration_s`` if given and longer."""

    def __init__(self, start, goal, max_velocity, max_acceleration, duration_s: float | None = None):
        self.start = _vector("start", start)
        n = self.start.size
        self.goal = _vector("goal", goal, n)
        vmax = _vector("max_velocity", np.broadcast_to(max_velocity, (n,)), n)
        amax = _vector("max_acceleration", np.broadcast_to(max_acceleration, (n,)), n)
        if np.any(vmax <= 0.0) or np.any(amax <= 0.0):
            raise ProfileError("max_velocity and max_acceleration must be > 0")
        d = np.abs(self.goal - self.start)
        t_limits = np.maximum(MIN_JERK_PEAK_VELOCITY * d / vmax,
                              np.sqrt(MIN_JERK_PEAK_ACCELERATION * d / amax))
        t = float(t_limits.max()) if n else 0.0
        if duration_s is not None:
            t = max(t, _positive("duration_s", duration_s))
        self.duration_s = t

    def sample(self, t: float) -> Sample:
        delta = self.goal - self.start
        if self.duration_s <= 0.0 or t >= self.duration_s:
            z = np.zeros_like(delta)
            return Sample(self.goal.copy(), z, z.copy())
        T = self.duration_s
        u = max(t, 0.0) / T
        s = u ** 3 * (10.0 - 15.0 * u + 6.0 * u * u)
        ds = 30.0 * u * u * (1.0 - u) ** 2 / T
        dds = 60.0 * u * (1.0 - 3.0 * u + 2.0 * u * u) / (T * T)
        return Sample(self.start + delta * s, delta * ds, delta * dds)


@dataclass(frozen=True)
class ReferenceFile:
    """Joint references read from a CSV (App. C's reference file, in radians, one column per joint)."""
    rows: np.ndarray          # (samples, joints), rad
    source: str


def load_reference_csv(path: str | Path, n_joints: int, arm: ArmModel | None = None) -> ReferenceFile:
    """Read ``q1, q2, ...`` rows (rad). Blank lines and lines starting with ``#`` are skipped.
    Every problem is reported as ``file:line: reason`` (all problems, not only the first)."""
    path = Path(path)
    try:
        text = path.read_text()
    except OSError as exc:
        raise ProfileError(f"{path}: cannot read: {exc.strerror}") from exc
    return parse_reference_csv(text, n_joints, arm, str(path))


def parse_reference_csv(text: str, n_joints: int, arm: ArmModel | None = None,
                        source: str = "<text>") -> ReferenceFile:
    problems, rows = [], []
    for lineno, fields in enumerate(csv.reader(text.splitlines()), start=1):
        if not fields or not "".join(fields).strip() or fields[0].lstrip().startswith("#"):
            continue
        if len(fields) != n_joints:
            problems.append(f"{source}:{lineno}: expected {n_joints} values, got {len(fields)}")
            continue
        try:
            values = [float(f) for f in fields]
        except ValueError:
            problems.append(f"{source}:{lineno}: not a number in {','.join(fields)!r}")
            continue
        if not all(math.isfinite(v) for v in values):
            problems.append(f"{source}:{lineno}: values must be finite")
            continue
        if arm is not None:
            q = np.array(values)
            bad = [i for i in range(n_joints) if not arm.lower[i] <= q[i] <= arm.upper[i]]
            if bad:
                i = bad[0]
                problems.append(f"{source}:{lineno}: {arm.joint_names[i]} = {q[i]:.6g} rad outside "
                                f"[{arm.lower[i]:.6g}, {arm.upper[i]:.6g}]")
                continue
            if not arm.within_limits(q):
                problems.append(f"{source}:{lineno}: configuration violates the arm's relative limits")
                continue
        rows.append(values)
    if problems:
        raise ProfileError("; ".join(problems))
    if not rows:
        raise ProfileError(f"{source}: no reference rows")
    return ReferenceFile(np.array(rows), source)


class FilePlayback(Profile):
    """App. C playback: each row is held for ``dwell_s`` (the listing's TS), the file is played
    ``loops`` times (LOOPS), then the last row is held and the profile is done. Steps between rows
    are ideal (velocity and acceleration 0), as the listing's references were."""

    def __init__(self, reference: ReferenceFile, dwell_s: float, loops: int):
        self.reference = reference
        self.dwell_s = _positive("dwell_s", dwell_s)
        if isinstance(loops, bool) or not isinstance(loops, int) or loops < 1:
            raise ProfileError(f"loops must be an integer >= 1, got {loops!r}")
        self.loops = loops
        self.duration_s = len(reference.rows) * loops * self.dwell_s

    def index(self, t: float) -> tuple[int, int]:
        """(loop, row) being played at t; after the end, the last loop's last row."""
        n = len(self.reference.rows)
        k = min(int(math.floor(max(t, 0.0) / self.dwell_s + 1e-9)), n * self.loops - 1)
        return k // n, k % n

    def sample(self, t: float) -> Sample:
        _, row = self.index(t)
        q = self.reference.rows[row].copy()
        z = np.zeros_like(q)
        return Sample(q, z, z.copy())


def cartesian_target(arm: ArmModel, tip_target, current_q) -> np.ndarray:
    """Joint solution placing the tip at ``tip_target`` (world m) nearest (Euclidean in joint space)
    to ``current_q``; raises UnreachableError when no branch is inside the limits."""
    current = _vector("current_q", current_q, arm.n)
    solutions = arm.inverse_kinematics(_vector("tip_target", tip_target))
    return min(solutions, key=lambda q: float(np.linalg.norm(q - current))).copy()


def cartesian_move(arm: ArmModel, tip_target, current_q, max_velocity, max_acceleration) -> MinimumJerkMove:
    """Minimum-jerk joint move from ``current_q`` to the nearest IK branch of ``tip_target``."""
    return MinimumJerkMove(current_q, cartesian_target(arm, tip_target, current_q),
                           max_velocity, max_acceleration)

