"""`ddarm_torque_estimator calibrate`: fit the torque-estimator calibration from a recorded run.

    ros2 run ddarm_torque_estimator calibrate BAG --output calibration.yaml [--joints joint2 ...]

BAG is a calibration run in the rosbag2 MCAP layout (``calibration_run`` writes one; see its
docstring for the topics and the procedure). For each joint the settled zero-current and loaded
samples are selected (``calibration_run.segment``), ``calibration.fit_calibration`` fits offsets,
gains, phase order, commutation offset, Kt per direction and the ripple harmonics, and the
before/after error statistics are printed. All joints are written to one YAML file, which the
estimator node loads (parameter ``calibration_file``). Exit status 2 on any error, with the reason.
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

from .calibration import CalibrationFitError, CalibrationResult, fit_calibration
from .calibration_run import RecordingError, RunConfig, calibration_data, joint_models, read_bag
from .estimator import CalibrationError, save_calibrations


def calibrate(bag: str | Path, arm: str, joints: tuple[str, ...] | None = None,
              settle_ticks: int = RunConfig.settle_ticks,
              min_torque_fraction: float = 0.15) -> dict[str, CalibrationResult]:
    """Fit every requested joint (default: all joints of the bag's joint states)."""
    recording = read_bag(bag, joints)
    motors, sensors = joint_models(arm, recording.joint_names)
    results = {}
    for j, name in enumerate(recording.joint_names):
        data = calibration_data(recording, j, settle_ticks)
        try:
            res = fit_calibration(data, motors[name], sensors, name, min_torque_fraction=min_torque_fraction)
        except CalibrationFitError as exc:
            raise CalibrationFitError(f"{name}: {exc}") from None
        cal = res.calibration.with_changes(note=f"{res.calibration.note}; run {Path(bag).name}, arm {arm}")
        results[name] = CalibrationResult(cal, res.before, res.after, res.coherence)
    return results


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="calibrate", description=__doc__.splitlines()[0])
    p.add_argument("bag", help="calibration run bag directory (or .mcap file)")
    p.add_argument("--output", required=True, help="calibration YAML to write")
    p.add_argument("--arm", default="mit_3dof", help="arm parameter set: gives each joint's catalogue motor")
    p.add_argument("--joints", nargs="+", default=None, help="joints to calibrate (default: all in the bag)")
    p.add_argument("--settle-ticks", type=int, default=RunConfig.settle_ticks,
                   help="ticks a request must be held before its samples count")
    p.add_argument("--min-torque-fraction", type=float, default=0.15,
                   help="samples below this fraction of the largest torque are left out (isolation dead band)")
    a = p.parse_args(argv)
    if a.settle_ticks < 1 or not 0.0 <= a.min_torque_fraction < 1.0:
        print("calibrate: --settle-ticks must be >= 1 and --min-torque-fraction in [0, 1)", file=sys.stderr)
        return 2
    try:
        results = calibrate(a.bag, a.arm, tuple(a.joints) if a.joints else None, a.settle_ticks,
                            a.min_torque_fraction)
        save_calibrations(a.output, {name: r.calibration for name, r in results.items()})
    except (RecordingError, CalibrationFitError, CalibrationError, ValueError, OSError) as exc:
        print(f"calibrate: {exc}", file=sys.stderr)
        return 2
    for name, res in results.items():
        print(f"== {name} ({res.calibration.motor})")
        print(res.report())
    print(f"calibrate: wrote {a.output} ({', '.join(results)})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
