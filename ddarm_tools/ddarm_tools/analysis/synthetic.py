"""Synthetic bags with known answers: the end-to-end tests and the benchmark read them, and they
check an installation without a simulator run.

``write_bag`` writes series (bagio's dataclasses) as a rosbag2-style MCAP with ``mcap_ros2``'s
encoder (independent of bagio's vectorised decoder). ``write_demo_bag`` fills every topic of
docs/INTERFACES.md (plus the estimator, commander and drive-status topics) at ``rate_hz`` with
signals whose analysis results follow from ``DemoParameters`` in closed form:

- joint1 reference steps at ``step_time_s``; /ddarm/joint_states position follows a second-order
  response (``step_zeta``, ``step_wn_hz``);
- joint2 reference is a log chirp; the measured position is it through the closed loop
  ``wn² / (s² + 2 ζ wn s + wn²)`` (``loop_zeta``, ``loop_wn_hz``); its current command is a chirp
  and the measured velocity is that through the open loop (poles ``open_loop_poles_hz``, DC gain
  ``open_loop_dc_gain`` rad/s per A), one tick late (lockstep);
- joint3 velocity is a sine at ``coupling_hz`` (active) and joint1 velocity the same sine scaled
  by ``coupling_ratio`` (passive);
- joint3 turns once per record; the true torque is ``ripple_torque_nm`` and the estimate carries
  the bl25 catalogue's pole and slot ripple;
- joint2's true torque is a staircase, its phase currents are the ideal sinusoids of (7.1) for
  that torque (so k_m is the catalogue's);
- the true joint angles hold ``hold_q`` and yield by ``C Jᵀ F`` from ``load_start_s`` on;
- winding temperatures start at ``temperature_start_c`` and rise exponentially
  (``temperature_rise_k``, ``temperature_tau_s``); joint2's stays constant, so its k_m is the
  catalogue's at that temperature.
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
from scipy import signal

from ddarm_description import topics as T

from ..bag.msgdef import ros2msg_definition
from . import bagio
from .bagio import JointStateSeries, ScalarSeries

JOINTS = ("joint1", "joint2", "joint3")


def write_bag(path: str | Path, series: list[JointStateSeries | ScalarSeries], compression: str = "zstd") -> Path:
    """Write series in time order. A path ending in .mcap is the file; any other path becomes a
    rosbag2-style directory holding ``<name>_0.mcap`` (no metadata.yaml: bagio does not need it).
    ``compression``: zstd (rosbag2's default for MCAP), lz4 or none."""
    from mcap.writer import CompressionType
    from mcap_ros2.writer import Writer

    path = Path(path)
    if path.suffix != ".mcap":
        path.mkdir(parents=True, exist_ok=True)
        path = path / f"{path.name}_0.mcap"
    stamps = np.concatenate([np.round(s.time_s * 1e9).astype(np.int64) for s in series])
    which = np.concatenate([np.full(s.time_s.size, i) for i, s in enumerate(series)])
    row = np.concatenate([np.arange(s.time_s.size) for s in series])
    order = np.lexsort((which, stamps))
    with open(path, "wb") as handle:
        writer = Writer(handle, compression=CompressionType[compression.upper()])
        js = writer.register_msgdef(bagio.JOINT_STATE, ros2msg_definition(bagio.JOINT_STATE))
        f64 = writer.register_msgdef(bagio.FLOAT64, ros2msg_definition(bagio.FLOAT64))
        lists = [(s, None) if isinstance(s, ScalarSeries) else
                 (s, [s.position.tolist(), s.velocity.tolist(), s.effort.tolist()]) for s in series]
        for seq, k in enumerate(order):
            s, fields = lists[which[k]]
            ns, r = int(stamps[k]), int(row[k])
            if fields is None:
                writer.write_message(s.topic, f64, {"data": float(s.value[r])}, log_time=ns, publish_time=ns,
                                     sequence=seq)
                continue
            msg = {"header": {"stamp": {"sec": ns // 10**9, "nanosec": ns % 10**9}, "frame_id": ""},
                   "name": list(s.names), "position": fields[0][r], "velocity": fields[1][r], "effort": fields[2][r]}
            writer.write_message(s.topic, js, msg, log_time=ns, publish_time=ns, sequence=seq)
        writer.finish()
    return path


def joint_states(topic: str, names, time_s, position=None, velocity=None, effort=None) -> JointStateSeries:
    """A JointStateSeries; an omitted field is left empty in every message."""
    empty = np.zeros((time_s.size, 0))
    as2d = lambda a: empty if a is None else np.asarray(a, float).reshape(time_s.size, -1)  # noqa: E731
    return JointStateSeries(topic, tuple(names), np.asarray(time_s, float),
                            as2d(position), as2d(velocity), as2d(effort))


@dataclass(frozen=True)
class DemoParameters:
    step_time_s: float = 1.0
    step_rad: float = 0.2
    step_zeta: float = 0.5
    step_wn_hz: float = 5.0
    loop_zeta: float = 0.7
    loop_wn_hz: float = 3.0
    chirp_hz: tuple[float, float] = (0.1, 20.0)
    open_loop_poles_hz: tuple[float, float] = (3.65, 68.0)
    open_loop_dc_gain: float = 20.0
    coupling_hz: float = 5.0
    coupling_ratio: float = 0.01
    ripple_torque_nm: float = 50.0
    hold_q: tuple[float, float, float] = (0.3, 1.2, -0.4)
    compliance_rad_per_nm: tuple[float, float, float] = (2e-6, 3e-6, 3e-6)
    tip_force_n: tuple[float, float, float] = (0.0, 0.0, -100.0)
    load_start_fraction: float = 0.6
    temperature_start_c: tuple[float, float, float] = (25.0, 60.0, 25.0)
    temperature_rise_k: tuple[float, float, float] = (30.0, 0.0, 45.0)
    temperature_tau_s: float = 20.0
    noise_fraction: float = 0.002


def second_order(zeta: float, wn_hz: float) -> tuple[list[float], list[float]]:
    wn = 2.0 * np.pi * wn_hz
    return [wn * wn], [1.0, 2.0 * zeta * wn, wn * wn]


def _through(num, den, u: np.ndarray, dt: float) -> np.ndarray:
    """A continuous transfer function driven by u through a zero-order hold at dt."""
    b, a, _ = signal.cont2discrete((num, den), dt, method="zoh")
    return signal.lfilter(np.ravel(b), a, u)


def write_demo_bag(path: str | Path, duration_s: float = 10.0, rate_hz: float = 1000.0,
                   p: DemoParameters = DemoParameters(), seed: int = 0) -> Path:
    """A bag on which every ddarm-analyze command has a closed-form answer (module docstring)."""
    from ddarm_description import load_arm

    arm = load_arm("mit_3dof")
    motor = arm.catalogue.motor("bl25")
    rng = np.random.default_rng(seed)
    t = np.arange(int(round(duration_s * rate_hz))) / rate_hz
    dt = 1.0 / rate_hz
    n = t.size
    load_start = p.load_start_fraction * duration_s

    # joint1: step; joint2: chirp through the closed loop; joint3: one revolution
    ref = np.zeros((n, 3))
    ref[:, 0] = np.where(t >= p.step_time_s, p.step_rad, 0.0)
    chirp = 0.05 * signal.chirp(t, p.chirp_hz[0], t[-1], p.chirp_hz[1], method="logarithmic")
    ref[:, 1] = 1.2 + chirp
    ref[:, 2] = -np.pi + 2.0 * np.pi * t / duration_s
    wn, z = 2.0 * np.pi * p.step_wn_hz, p.step_zeta
    wd, tau = wn * np.sqrt(1.0 - z * z), np.maximum(t - p.step_time_s, 0.0)
    step = 1.0 - np.exp(-z * wn * tau) * (np.cos(wd * tau) + z / np.sqrt(1.0 - z * z) * np.sin(wd * tau))
    position = ref.copy()
    position[:, 0] = p.step_rad * step
    position[:, 1] = 1.2 + _through(*second_order(p.loop_zeta, p.loop_wn_hz), chirp, dt)
    position += p.noise_fraction * np.array([p.step_rad, 0.05, 0.0]) * rng.standard_normal((n, 3))

    command = np.zeros((n, 3))
    command[:, 1] = signal.chirp(t, 0.2, t[-1], 200.0, method="logarithmic")
    p1, p2 = 2.0 * np.pi * np.array(p.open_loop_poles_hz)
    open_loop = _through([p.open_loop_dc_gain * p1 * p2], [1.0, p1 + p2, p1 * p2], command[:, 1], dt)
    velocity = np.zeros((n, 3))
    velocity[1:, 1] = open_loop[:-1]                       # the lockstep tick of delay
    velocity[:, 1] += p.noise_fraction * np.std(open_loop) * rng.standard_normal(n)
    velocity[:, 2] = np.sin(2.0 * np.pi * p.coupling_hz * t)
    velocity[:, 0] = p.coupling_ratio * np.sin(2.0 * np.pi * p.coupling_hz * t + 0.3)

    # true torques: joint2 staircase (k_m), joint3 constant (ripple)
    truth = np.zeros((n, 3))
    truth[:, 1] = 20.0 + 20.0 * np.floor(5.0 * t / duration_s)
    truth[:, 2] = p.ripple_torque_nm
    estimate = truth.copy()
    ripple = sum(h.amplitude * np.cos(h.per_revolution * position[:, 2] + h.phase_rad) for h in motor.torque_ripple)
    estimate[:, 2] = truth[:, 2] * (1.0 + ripple)

    # true angles: hold, then yield to the tip force through a diagonal joint compliance
    q0 = np.array(p.hold_q)
    dq = np.array(p.compliance_rad_per_nm) * (arm.tip_jacobian(q0).T @ np.array(p.tip_force_n))
    true_q = q0 + np.outer(1.0 - np.exp(-np.maximum(t - load_start, 0.0) / 0.05), dq)

    theta_e = motor.pole_pairs * position[:, 1, None] + np.radians([0.0, 120.0, 240.0])
    amplitude = truth[:, 1] / motor.kt_nm_per_a
    phase_currents = amplitude[:, None] * np.sin(theta_e)

    temperature = np.array(p.temperature_start_c) + np.outer(1.0 - np.exp(-t / p.temperature_tau_s),
                                                             p.temperature_rise_k)
    series = [
        joint_states(bagio.JOINT_STATES, JOINTS, t, position, velocity),
        joint_states(bagio.TRUE_JOINT_STATES, JOINTS, t, true_q, np.zeros((n, 3)), truth),
        joint_states(bagio.REFERENCES, JOINTS, t, ref),
        joint_states(bagio.TORQUE_ESTIMATES, JOINTS, t, effort=estimate),
        joint_states(bagio.DRIVE_STATUS, JOINTS, t, temperature),
    ]
    every_phase = np.concatenate([phase_currents if joint == "joint2" else np.zeros((n, 3)) for joint in JOINTS],
                                 axis=1)
    series.append(joint_states(bagio.PHASE_CURRENTS, tuple(p for joint in JOINTS for p in T.phase_names(joint)), t,
                               2048.0 + 204.8 * 0.3 * every_phase, effort=every_phase))
    for j, joint in enumerate(JOINTS):
        series.append(joint_states(bagio.current_command_topic(joint), (joint,), t, effort=command[:, j]))
    return write_bag(path, series)
