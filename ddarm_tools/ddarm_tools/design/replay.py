"""Experiment replay (Kim & Desa §6): start-up acceleration vertices measured from a bag.

A constant torque pair is applied from rest and the joint angles are sampled every dt. The
joint accelerations come from KD's forward second difference (2.37),
``qdd(k) = (q(k+2) - 2 q(k+1) + q(k)) / dt²``, which is centred on sample k+1; the tip
acceleration from (2.38) as it should read, ``xdd = J qdd + Jdot qd`` (the print has J twice),
with qd at k+1 from the central difference. From rest the first window measures the start-up
set's image of the torque pair, A(q0) tau, to O(dt²): at rest d(qdd)/dt = -D^-1 Ddot qdd = 0.
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ddarm_description import topics as T

from .accel_sets import PlanarDynamics, acceleration_matrix
from .errors import DesignInputError

JOINT_STATES_TOPIC = T.JOINT_STATES.name
UNIFORM_SAMPLING_TOLERANCE = 1e-3
"""Largest relative spread of the sample intervals accepted for (2.37): a 0.1 % jitter of dt
changes the second difference by ~0.2 %, below the few-percent agreement being tested."""


@dataclass(frozen=True)
class JointSamples:
    """Joint states of one run: stamps (s, from the header), positions (rad), efforts (Nm or None)."""
    time_s: np.ndarray
    position: np.ndarray
    effort: np.ndarray | None


def read_joint_states(bag: str | Path, joint_names, topic: str = JOINT_STATES_TOPIC) -> JointSamples:
    """Read sensor_msgs/JointState from a rosbag2 MCAP bag (one .mcap or a bag directory, split
    files in order) through the analysis's bag reader."""
    from ddarm_tools.analysis.bagio import read_bag
    from ddarm_tools.analysis.errors import AnalysisInputError

    try:
        series = read_bag(bag, [topic], progress=False)[topic]
    except AnalysisInputError as exc:
        raise DesignInputError(str(exc)) from exc
    missing = [j for j in joint_names if j not in series.names]
    if missing:
        raise DesignInputError(f"{bag}: {topic} message lacks joints {missing} (has {list(series.names)})")
    if len(series.time_s) < 3:
        raise DesignInputError(f"{bag}: need at least 3 {topic} messages for (2.37), found {len(series.time_s)}")
    index = [series.names.index(j) for j in joint_names]
    effort = series.effort[:, index] if series.effort.shape[1] == len(series.names) else None
    return JointSamples(series.time_s, series.position[:, index], effort)


@dataclass(frozen=True)
class VertexMeasurement:
    """Measured vs computed start-up image of one torque pair (m/s², tip plane)."""
    torque_nm: np.ndarray
    q0: np.ndarray
    dt_s: float
    times_s: np.ndarray            # centre time of each (2.37) window
    joint_accel: np.ndarray        # (2.37), rad/s²
    tip_accel: np.ndarray          # (2.38), m/s²
    tip_accel_static: np.ndarray   # (2.39), J qdd only
    measured: np.ndarray           # mean of the first `windows` tip accelerations
    computed: np.ndarray           # A(q0) tau

    @property
    def norm_error(self) -> float:
        """KD Table 4's error: | |measured| - |computed| | / |computed|."""
        return abs(np.linalg.norm(self.measured) - np.linalg.norm(self.computed)) / np.linalg.norm(self.computed)

    @property
    def vector_error(self) -> float:
        """|measured - computed| / |computed| (direction errors count too)."""
        return float(np.linalg.norm(self.measured - self.computed) / np.linalg.norm(self.computed))


def measure_vertex(model: PlanarDynamics, samples: JointSamples, torque_nm=None,
                   windows: int = 1) -> VertexMeasurement:
    """Finite-difference replay of one constant-torque run from rest.

    ``torque_nm`` defaults to the mean recorded effort; ``windows`` (>= 1) averages the first
    (2.37) windows (KD use one).
    """
    dt = np.diff(samples.time_s)
    if np.any(dt <= 0.0) or np.ptp(dt) > UNIFORM_SAMPLING_TOLERANCE * np.mean(dt):
        raise DesignInputError(f"(2.37) needs uniform sampling; intervals range {dt.min():.6g}-{dt.max():.6g} s")
    dt_s = float(np.mean(dt))
    if torque_nm is None:
        if samples.effort is None:
            raise DesignInputError("the bag records no effort; give the applied torque pair")
        torque_nm = samples.effort.mean(axis=0)
    torque_nm = np.asarray(torque_nm, dtype=float)
    if torque_nm.shape != (2,) or not np.all(np.isfinite(torque_nm)) or not np.any(torque_nm):
        raise DesignInputError(f"torque pair must be 2 finite values, not both zero; got {torque_nm.tolist()}")
    q = samples.position
    if not 1 <= windows <= len(q) - 2:
        raise DesignInputError(f"windows must be in 1..{len(q) - 2}, got {windows}")
    qdd = (q[2:] - 2.0 * q[1:-1] + q[:-2]) / dt_s**2
    qd = (q[2:] - q[:-2]) / (2.0 * dt_s)
    static = np.array([model.tip_jacobian_planar(qc) @ a for qc, a in zip(q[1:-1], qdd)])
    tip = static + np.array([model.tip_bias_acceleration_planar(qc, v) for qc, v in zip(q[1:-1], qd)])
    return VertexMeasurement(torque_nm, q[0], dt_s, samples.time_s[1:-1], qdd, tip, static,
                             tip[:windows].mean(axis=0), acceleration_matrix(model, q[0]) @ torque_nm)


def startup_measures_from_vertices(a_vertex, b_vertex) -> tuple[float, float]:
    """(a_max, a_iso) in m/s² of the origin-centred parallelogram with vertices ±A', ±B'.

    Sides A'B' and B'(-A') lie at distances |A' x B'| / |A' - B'| and |A' x B'| / |A' + B'|.
    """
    a_vertex, b_vertex = np.asarray(a_vertex, float), np.asarray(b_vertex, float)
    area = abs(a_vertex[0] * b_vertex[1] - a_vertex[1] * b_vertex[0])
    if area == 0.0:
        raise DesignInputError("vertices A' and B' are collinear with the origin: no parallelogram")
    a_max = max(np.linalg.norm(a_vertex), np.linalg.norm(b_vertex))
    return float(a_max), float(area / max(np.linalg.norm(a_vertex - b_vertex), np.linalg.norm(a_vertex + b_vertex)))
