"""The calibration run against the simulator (thesis §7.5.1, fig. 7-7/7-8), recorded as a bag.

Every joint is held by the simulator's calibration fixture (``Simulation.set_locked``) at
``positions`` rotor positions spread over its range. At each position the run first records
zero-current samples with the drives disabled (the isolation-amplifier offsets), then holds
constant current requests ``±k/levels · max_current_fraction · I_continuous`` (k = 1..levels) for
``settle_ticks + record_ticks`` ticks each. The known torque is what the fixture reacts: the
simulator's delivered motor torque (``TickSample.motor_torque_nm``, published as the effort of
``/ddarm/sim/true_joint_states``). Positions are reached with ``Simulation.reset`` at the new
configuration (instant, and the same as a slow move followed by locking).

The recording holds what the simulator node publishes on those ticks, on the same topics
(docs/INTERFACES.md), plus the current requests as a servo publishes them:
``/ddarm/phase_currents``, ``/ddarm/joint_states``, ``/ddarm/sim/true_joint_states``,
``/ddarm/<joint>/current_command/stamped``. Stamps run on over the whole run (tick n of the
run is stamped n · tick_ns) although the simulator is reset at every position.

Which samples are settled, zero-current or loaded is derived from the recording alone
(``segment``), so a bag recorded from the real sim node by the same procedure calibrates the same way.

CLI: ``ros2 run ddarm_tools calibration_run --output runs/calibration/seed0 --seed 0``.
"""
from __future__ import annotations

import argparse
import math
import sys
import time
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from ddarm_description import topics as T
from ddarm_description.motors import MotorSpec, SensorSpec

if TYPE_CHECKING:   # the simulator (PyBullet) is imported only by the functions that run it
    from ddarm_sim.simulation import SimConfig

JOINT_STATES = T.JOINT_STATES.name
TRUE_JOINT_STATES = T.TRUE_JOINT_STATES.name
JOINT_STATE_TYPE = "sensor_msgs/msg/JointState"

POSITION_MARGIN_RAD = math.radians(5.0)
"""Grid margin inside each joint limit: the end-stop bumpers act at the limit itself."""
NEW_POSITION_RAD = 1.0e-3
"""A resolver jump larger than this starts a new fixture position (10 resolver counts; the grid
spacing is at least 4x larger, a locked joint creeps by far less)."""


@dataclass(frozen=True)
class RunConfig:
    """How the calibration run is made. Defaults: 120 positions x 10 torque levels (about 33k ticks,
    15 s of simulation on one core)."""
    seed: int = 0
    """Seeds the grid offset and every simulator noise draw (one derived seed per position)."""
    positions: int = 120
    levels: int = 5
    """Torque levels per direction."""
    max_current_fraction: float = 0.8
    """Largest request as a fraction of the motor's continuous current (a locked run stays cool)."""
    settle_ticks: int = 20
    """Ticks after a request change before samples count: the current loop's time constant is about
    2.2 ms, so 20 ms leaves an error of about 1e-4 relative, 20x below the sensor noise."""
    record_ticks: int = 5
    zero_ticks: int = 2
    """Settled zero-current samples per position (240 over the default run)."""
    sim: SimConfig | None = None
    """The simulated arm (default: ``SimConfig()``)."""

    def validate(self) -> None:
        if (self.positions < 8 or self.levels < 1 or self.settle_ticks < 1 or self.record_ticks < 1
                or self.zero_ticks < 1):
            raise ValueError(f"need positions >= 8 and levels, settle, record, zero ticks >= 1; got {self}")
        if not 0.0 < self.max_current_fraction <= 1.0:
            raise ValueError(f"max_current_fraction must be in (0, 1], got {self.max_current_fraction}")


@dataclass
class Recording:
    """One run as arrays, one row per tick. Per joint: ``adc_counts`` (ticks, joints, 3) and
    ``phase_currents_a`` (same, nominal-chain amperes as the sim publishes them)."""
    joint_names: tuple[str, ...]
    tick_ns: int
    stamp_ns: np.ndarray
    position_rad: np.ndarray
    velocity_rad_s: np.ndarray
    adc_counts: np.ndarray
    phase_currents_a: np.ndarray
    true_position_rad: np.ndarray
    true_velocity_rad_s: np.ndarray
    motor_torque_nm: np.ndarray
    request_a: np.ndarray
    seed: int = 0
    notes: dict = field(default_factory=dict)


def position_grid(lower: np.ndarray, upper: np.ndarray, positions: int, rng: np.random.Generator) -> np.ndarray:
    """(positions, joints) configurations: every joint swept linearly over its range minus a margin,
    all joints together, the grid shifted by a random fraction of its spacing so that two seeds
    sample the ripple at different angles."""
    lo, hi = lower + POSITION_MARGIN_RAD, upper - POSITION_MARGIN_RAD
    step = (hi - lo) / positions
    return lo + (np.arange(positions)[:, None] + rng.uniform()) * step


def position_seed(seed: int, k: int) -> int:
    """An independent simulator seed per position k >= -1 (the simulator re-seeds on reset)."""
    return int(np.random.SeedSequence([seed, k + 1]).generate_state(1)[0])


def run(config: RunConfig = RunConfig(), progress: bool = False, grid: np.ndarray | None = None) -> Recording:
    """Simulate the calibration run; returns every tick as arrays. ``grid`` (positions, joints)
    replaces the default position grid (e.g. one electrical period for the fig. 7-7 study)."""
    from ddarm_sim.simulation import SimConfig, Simulation

    config.validate()
    base = config.sim if config.sim is not None else SimConfig()
    rng = np.random.default_rng(config.seed)
    sim = Simulation(replace(base, seed=position_seed(config.seed, -1)))
    try:
        arm, n = sim.arm, sim.arm.n
        if grid is None:
            grid = position_grid(arm.lower, arm.upper, config.positions, rng)
        bad = [np.degrees(q).round(1).tolist() for q in grid if not arm.within_limits(q)]
        if bad:
            raise ValueError(f"calibration grid leaves the joint limits of {arm.name} at {bad[:3]} deg")
        motors = [arm.catalogue.motor(j.motor) for j in arm.params.joints]
        top = np.array([config.max_current_fraction * m.continuous_current_a for m in motors])
        fractions = np.arange(1, config.levels + 1) / config.levels
        # Ascending in each direction, as a rig loads its fixture.
        requests = [f * top for f in fractions] + [-f * top for f in fractions]
        hold = config.settle_ticks + config.record_ticks
        rows: dict[str, list] = {k: [] for k in ("pos", "vel", "adc", "amps", "tpos", "tvel", "tau", "req")}
        start = time.perf_counter()

        def tick(request: np.ndarray) -> None:
            s = sim.sample()
            for key, value in (("pos", s.position_rad), ("vel", s.velocity_rad_s), ("adc", s.phase_adc_counts),
                               ("amps", s.phase_currents_a), ("tpos", s.true_position_rad),
                               ("tvel", s.true_velocity_rad_s), ("tau", s.motor_torque_nm), ("req", request)):
                rows[key].append(np.array(value, dtype=float))
            sim.advance(request)

        for k, q in enumerate(grid):
            # The simulator reads its configuration on reset; replacing it moves the arm to q.
            sim.config = replace(base, seed=position_seed(config.seed, k), initial_positions_rad=tuple(q))
            sim.reset()
            sim.set_locked([True] * n)
            sim.set_enabled([False] * n)        # zero-current samples: bridges open, as on the rig
            zero = np.zeros(n)
            for _ in range(config.settle_ticks + config.zero_ticks):
                tick(zero)
            sim.set_enabled([True] * n)
            for request in requests:
                for _ in range(hold):
                    tick(request)
            if progress and (k + 1) % max(1, len(grid) // 10) == 0:
                print(f"calibration run: {k + 1}/{len(grid)} positions, "
                      f"{time.perf_counter() - start:.1f} s", file=sys.stderr, flush=True)
        tick_ns = round(base.tick_s * 1e9)
        ticks = len(rows["req"])
        return Recording(
            joint_names=tuple(sim.joint_names), tick_ns=tick_ns, stamp_ns=np.arange(ticks, dtype=np.int64) * tick_ns,
            position_rad=np.array(rows["pos"]), velocity_rad_s=np.array(rows["vel"]),
            adc_counts=np.array(rows["adc"]), phase_currents_a=np.array(rows["amps"]),
            true_position_rad=np.array(rows["tpos"]), true_velocity_rad_s=np.array(rows["tvel"]),
            motor_torque_nm=np.array(rows["tau"]), request_a=np.array(rows["req"]), seed=config.seed)
    finally:
        sim.close()


# --- bag I/O -----------------------------------------------------------------------------------------

def _joint_state(stamp_ns: int, names, position=(), velocity=(), effort=()):
    from sensor_msgs.msg import JointState

    msg = JointState()
    msg.header.stamp.sec, msg.header.stamp.nanosec = divmod(int(stamp_ns), 10**9)
    msg.name = list(names)
    msg.position = [float(v) for v in position]
    msg.velocity = [float(v) for v in velocity]
    msg.effort = [float(v) for v in effort]
    return msg


def write_bag(recording: Recording, bag_dir: str | Path) -> dict[str, int]:
    """Write the recording as a rosbag2 MCAP bag (``ddarm_tools.bag.BagWriter``); returns the
    message count per topic. Log time = stamp (the run has no wall clock worth keeping)."""
    from rclpy.serialization import serialize_message

    from ddarm_tools.bag import BagWriter, QosProfileRecord, TopicSpec

    r = recording
    qos = (QosProfileRecord(),)   # reliable, volatile, keep-last 100: the contract's default
    writer = BagWriter(Path(bag_dir))
    try:
        channels = {t: writer.add_topic(TopicSpec(t, JOINT_STATE_TYPE, qos))
                    for t in [JOINT_STATES, TRUE_JOINT_STATES, T.PHASE_CURRENTS.name]
                    + T.CURRENT_COMMAND_STAMPED.names(r.joint_names)}
        phase_names = [n for joint in r.joint_names for n in T.phase_names(joint)]
        names = r.joint_names
        for i, stamp in enumerate(r.stamp_ns.tolist()):
            out = [(JOINT_STATES, _joint_state(stamp, names, r.position_rad[i], r.velocity_rad_s[i])),
                   (TRUE_JOINT_STATES, _joint_state(stamp, names, r.true_position_rad[i], r.true_velocity_rad_s[i],
                                                    r.motor_torque_nm[i])),
                   # effort: measured amperes, position: raw ADC counts, every joint (docs/INTERFACES.md)
                   (T.PHASE_CURRENTS.name, _joint_state(stamp, phase_names, r.adc_counts[i].ravel(), (),
                                                        r.phase_currents_a[i].ravel()))]
            for j, joint in enumerate(names):
                out.append((T.CURRENT_COMMAND_STAMPED.name_for(joint),
                            _joint_state(stamp, [joint], (), (), [r.request_a[i, j]])))
            for topic, msg in out:
                writer.write(channels[topic], serialize_message(msg), stamp)
    finally:
        writer.close()
    return writer.counts()


class RecordingError(ValueError):
    """A bag does not hold a usable calibration run; the message says what is missing."""


def read_bag(bag: str | Path, joints: tuple[str, ...] | None = None) -> Recording:
    """Read a calibration run bag (written by ``write_bag`` or recorded from the sim node with the
    same procedure) into a Recording. Ticks missing on any topic are left out."""
    from ddarm_tools.analysis.bagio import joint_phases
    from ddarm_tools.analysis.bagio import read_bag as read_series
    from ddarm_tools.analysis.errors import AnalysisInputError

    try:
        probe = read_series(bag, [JOINT_STATES])
        names = probe[JOINT_STATES].names
        joints = tuple(names) if joints is None else tuple(joints)
        missing = [j for j in joints if j not in names]
        if missing:
            raise RecordingError(f"{bag}: {JOINT_STATES} has no joint {missing} (names: {list(names)})")
        topics = [JOINT_STATES, TRUE_JOINT_STATES, T.PHASE_CURRENTS.name] \
            + [T.CURRENT_COMMAND_STAMPED.name_for(j) for j in joints]
        series = read_series(bag, topics)
    except AnalysisInputError as exc:
        raise RecordingError(str(exc)) from None
    stamps = {t: np.round(s.time_s * 1e9).astype(np.int64) for t, s in series.items()}
    common = stamps[JOINT_STATES]
    for t in topics[1:]:
        common = np.intersect1d(common, stamps[t])
    if len(common) == 0:
        raise RecordingError(f"{bag}: no tick has a message on every topic {topics}")

    def rows(topic: str) -> np.ndarray:
        return np.searchsorted(stamps[topic], common)

    def column(topic: str, fld: str, name: str) -> np.ndarray:
        s = series[topic]
        try:
            return s.column(fld, name)[rows(topic)]
        except AnalysisInputError as exc:
            raise RecordingError(str(exc)) from None

    for t in topics:
        if np.any(np.diff(stamps[t]) <= 0):
            raise RecordingError(f"{bag}: stamps of {t} are not increasing (one run per bag)")

    def phases(fld: str) -> np.ndarray:
        s = series[T.PHASE_CURRENTS.name]
        try:
            return np.stack([joint_phases(s, joint, fld)[rows(T.PHASE_CURRENTS.name)] for joint in joints], axis=1)
        except AnalysisInputError as exc:
            raise RecordingError(str(exc)) from None

    def per_joint(topic_of, fld: str, width: int) -> np.ndarray:
        out = np.empty((len(common), len(joints), width))
        for j, joint in enumerate(joints):
            values = getattr(series[topic_of(joint)], fld)[rows(topic_of(joint))]
            if values.shape[1] != width:
                raise RecordingError(f"{bag}: {topic_of(joint)} {fld} has {values.shape[1]} entries, expected {width}")
            out[:, j] = values
        return out

    tick = np.diff(common)
    return Recording(
        joint_names=joints, tick_ns=int(np.median(tick)) if len(tick) else 0, stamp_ns=common,
        position_rad=np.stack([column(JOINT_STATES, "position", j) for j in joints], axis=1),
        velocity_rad_s=np.stack([column(JOINT_STATES, "velocity", j) for j in joints], axis=1),
        adc_counts=phases("position"),
        phase_currents_a=phases("effort"),
        true_position_rad=np.stack([column(TRUE_JOINT_STATES, "position", j) for j in joints], axis=1),
        true_velocity_rad_s=np.stack([column(TRUE_JOINT_STATES, "velocity", j) for j in joints], axis=1),
        motor_torque_nm=np.stack([column(TRUE_JOINT_STATES, "effort", j) for j in joints], axis=1),
        request_a=per_joint(T.CURRENT_COMMAND_STAMPED.name_for, "effort", 1)[:, :, 0],
        notes={"dropped_ticks": int(len(stamps[JOINT_STATES]) - len(common))})


# --- segmentation --------------------------------------------------------------------------------------

def segment(recording: Recording, joint: int, settle_ticks: int):
    """(zero, loaded) boolean masks over the ticks for one joint.

    Sample k reflects the requests of ticks k-1, k-2, ... (a request is held over the tick after
    its stamp). It is settled when the joint has been at one fixture position and the request has
    been constant for the last ``settle_ticks`` ticks; settled samples under a zero request are the
    zero-current samples, the others are loaded.
    """
    theta = recording.position_rad[:, joint]
    req = recording.request_a[:, joint]
    n = len(theta)
    jump = np.abs(np.diff(theta)) > NEW_POSITION_RAD
    # index of the first tick of the fixture position each tick belongs to
    start = np.maximum.accumulate(np.where(np.concatenate([[True], jump]), np.arange(n), 0))
    changed = np.concatenate([[True], req[1:] != req[:-1]])
    last_change = np.maximum.accumulate(np.where(changed, np.arange(n), 0))
    # request index k-1 held since last_change[k-1]; settled if that is >= settle ticks before k
    held_since = np.concatenate([[n], last_change[:-1]])
    settled = (np.arange(n) - np.maximum(held_since, start) >= settle_ticks)
    prev_req = np.concatenate([[np.nan], req[:-1]])
    return settled & (prev_req == 0.0), settled & (prev_req != 0.0) & np.isfinite(prev_req)


def calibration_data(recording: Recording, joint: int, settle_ticks: int):
    """The core's CalibrationData for one joint of a recording."""
    from ddarm_torque_estimator.calibration import CalibrationData, CalibrationFitError

    zero, loaded = segment(recording, joint, settle_ticks)
    name = recording.joint_names[joint]
    if loaded.sum() < 20 or zero.sum() < 10:
        raise CalibrationFitError(f"{name}: {int(loaded.sum())} settled loaded and {int(zero.sum())} zero-current "
                                  f"samples; need >= 20 and >= 10 (is settle_ticks={settle_ticks} longer than "
                                  f"the holds of the run?)")
    return CalibrationData(recording.position_rad[loaded, joint], recording.adc_counts[loaded, joint],
                           recording.motor_torque_nm[loaded, joint], recording.adc_counts[zero, joint])


def joint_models(arm_name: str, joints: tuple[str, ...]) -> tuple[dict[str, MotorSpec], SensorSpec]:
    """Catalogue motor of each joint of an arm, and the sensor chain."""
    from ddarm_description import load_arm

    arm = load_arm(arm_name)
    return arm.joint_motors(joints), arm.catalogue.sensors


def main(argv: list[str] | None = None) -> int:
    from ddarm_sim.simulation import SimConfig

    p = argparse.ArgumentParser(prog="calibration_run", description=__doc__.splitlines()[0])
    p.add_argument("--output", required=True, help="bag directory to create (must not exist)")
    p.add_argument("--seed", type=int, default=RunConfig.seed)
    p.add_argument("--positions", type=int, default=RunConfig.positions)
    p.add_argument("--levels", type=int, default=RunConfig.levels)
    p.add_argument("--settle-ticks", type=int, default=RunConfig.settle_ticks)
    p.add_argument("--record-ticks", type=int, default=RunConfig.record_ticks)
    p.add_argument("--arm", default=SimConfig.arm)
    p.add_argument("--phase-sequence", default=SimConfig.phase_sequence, choices=("reversed", "forward"))
    p.add_argument("--commutation-offsets", type=float, nargs="+", default=None, metavar="RAD",
                   help="the simulated drives' commutation offsets, one per joint (default: the sim's)")
    a = p.parse_args(argv)
    if Path(a.output).exists():
        print(f"calibration_run: {a.output} already exists", file=sys.stderr)
        return 2
    sim = SimConfig(arm=a.arm, phase_sequence=a.phase_sequence,
                    commutation_offsets_rad=tuple(a.commutation_offsets) if a.commutation_offsets else None)
    cfg = RunConfig(seed=a.seed, positions=a.positions, levels=a.levels, settle_ticks=a.settle_ticks,
                    record_ticks=a.record_ticks, sim=sim)
    try:
        rec = run(cfg, progress=True)
    except ValueError as exc:
        print(f"calibration_run: {exc}", file=sys.stderr)
        return 2
    counts = write_bag(rec, a.output)
    print(f"calibration_run: {len(rec.stamp_ns)} ticks at {cfg.positions} positions, seed {cfg.seed}, "
          f"{sum(counts.values())} messages -> {a.output}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
