"""`ddarm_tools calibrate`: fit the torque-estimator calibration from a recorded run.

    ros2 run ddarm_tools calibrate BAG --output calibration.yaml [--joints joint2 ...]
    ros2 run ddarm_tools calibrate --bag BAG --out DIR      # also metrics, plots, report

BAG is a calibration run in the rosbag2 MCAP layout: ``calibration_run`` writes one (see its
docstring for the topics and the procedure), and the ``torque_calibration`` experiment records one
from the ROS graph (a turning fixture, docs/EXPERIMENTS.md). For each joint the settled
zero-current and loaded samples are selected (``ddarm_tools.calibration.run.segment``),
``calibration.fit_calibration`` fits offsets, gains, phase order, commutation offset, Kt per
direction and the ripple harmonics, and the before/after error statistics are printed. All joints
are written to one YAML file, which the estimator node loads (parameter ``calibration_file``).
With ``--out DIR`` the YAML goes to DIR/calibration.yaml (unless ``--output`` names another) and
DIR also gets metrics.json, report.md and its plots, as a ``ddarm-analyze`` command writes them,
with the fig. 7-7 sensitivities of the calibrated estimator beside the thesis's. Exit status 2 on
any error, with the reason.
"""
from __future__ import annotations

import argparse
import math
import sys
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ddarm_torque_estimator.calibration import (
    CalibrationData,
    CalibrationFitError,
    CalibrationResult,
    app_b_sum_v,
    direction_sensitivities_v_per_nm,
    fit_calibration,
    loaded_mask,
)
from ddarm_torque_estimator.estimator import CalibrationError, TorqueEstimator, save_calibrations

from .run import RecordingError, RunConfig, calibration_data, joint_models, read_bag

FIG77_JOINT = "joint2"
"""The thesis rows of fig. 7-7 come from the 25 cm motor with App. B's 9 pole pairs."""


@dataclass(frozen=True)
class JointFit:
    result: CalibrationResult
    data: CalibrationData
    loaded: np.ndarray
    """The loaded samples the fit used (outside the isolation dead band)."""


def calibrate(bag: str | Path, arm: str, joints: tuple[str, ...] | None = None,
              settle_ticks: int = RunConfig.settle_ticks,
              min_torque_fraction: float = 0.15) -> dict[str, JointFit]:
    """Fit every requested joint (default: all joints of the bag's joint states)."""
    recording = read_bag(bag, joints)
    motors, sensors = joint_models(arm, recording.joint_names)
    fits = {}
    for j, name in enumerate(recording.joint_names):
        data = calibration_data(recording, j, settle_ticks)
        try:
            res = fit_calibration(data, motors[name], sensors, name, min_torque_fraction=min_torque_fraction)
        except CalibrationFitError as exc:
            raise CalibrationFitError(f"{name}: {exc}") from None
        cal = res.calibration.with_changes(note=f"{res.calibration.note}; run {Path(bag).name}, arm {arm}")
        fits[name] = JointFit(CalibrationResult(cal, res.before, res.after, res.coherence), data,
                              loaded_mask(data.applied_torque_nm, min_torque_fraction))
    return fits


def write_report(fits: dict[str, JointFit], arm: str, bag: Path, out_dir: Path, yaml_path: Path) -> Path:
    """metrics.json, report.md and plots of a calibration, in the layout of a ddarm-analyze command."""
    from ddarm_tools.analysis.commands import thesis_table
    from ddarm_tools.design.report import Report, new_figure

    _, sensors = joint_models(arm, tuple(fits))
    report = Report(out_dir, f"Torque-estimator calibration (fig. 7-7): {bag.name}")
    report.metrics.update(bag=str(bag), calibration_file=str(yaml_path), joints={})
    report.text(f"Fitted from `{bag}` for arm `{arm}`; written to `{yaml_path}`. Error of the estimate against "
                f"the torque the fixture reacts (the delivered motor torque), in % of the mean |torque| of "
                f"each direction, before (catalogue kt, App. B alignment, no offsets) and after the fit. "
                f"Sensitivity: the App. B sum (V, offsets removed, flow-corrected, before kt) regressed on "
                f"the applied torque through the origin per direction (fig. 7-7).")
    rows = []
    fig_error, ax_error = new_figure("Estimate error after calibration vs rotor angle", "rotor angle (deg)",
                                     "error (% of mean |torque|)")
    fig_sum, ax_sum = new_figure("App. B sum vs applied torque (fig. 7-7), calibrated", "applied torque (Nm)",
                                 "App. B sum (V)")
    for name, fit in fits.items():
        c, data, loaded = fit.result.calibration, fit.data, fit.loaded
        estimator = TorqueEstimator(c, sensors)
        cw, ccw = direction_sensitivities_v_per_nm(estimator, data, loaded)
        rows += [[name, label, s.direction, s.samples, f"{s.mean_applied_nm:.2f}", f"±{s.max_abs_error_pct:.2f} %",
                  f"{s.rms_error_pct:.2f} %", f"{s.sensitivity:.4f}"]
                 for label, stats in (("before", fit.result.before), ("after", fit.result.after)) for s in stats]
        report.metrics["joints"][name] = {
            "motor": c.motor, "phase_order": c.phase_order,
            "commutation_offset_deg_el": math.degrees(c.commutation_offset_rad),
            "kt_positive_nm_per_a": c.kt_positive_nm_per_a, "kt_negative_nm_per_a": c.kt_negative_nm_per_a,
            "even_torque_nm_per_a2": c.even_torque_nm_per_a2,
            "ripple_pct": {str(h.per_revolution): 100 * h.amplitude for h in c.ripple},
            "sensitivity_v_per_nm": {"cw": cw, "ccw": ccw}, "ccw_cw_ratio": ccw / cw,
            "after_max_error_pct": max(s.max_abs_error_pct for s in fit.result.after),
            "before_max_error_pct": max(s.max_abs_error_pct for s in fit.result.before)}
        tau = data.applied_torque_nm[loaded]
        estimate = estimator.estimate(data.adc_counts[loaded], data.rotor_angle_rad[loaded]).torque_nm
        ax_error.plot(np.degrees(data.rotor_angle_rad[loaded]), 100 * (estimate - tau) / np.mean(np.abs(tau)),
                      ".", ms=2, label=name)
        volts = app_b_sum_v(estimator, data.adc_counts[loaded], data.rotor_angle_rad[loaded])
        ax_sum.plot(tau, volts, ".", ms=2, label=f"{name}: {cw:.4f} / {ccw:.4f} V/Nm")
    report.table(["joint", "fit", "direction", "samples", "mean |τ| (Nm)", "max |error|", "rms error", "slope"], rows)
    report.table(["joint", "motor", "phase order", "commutation offset", "kt+ / kt− (Nm/A)", "ripple",
                  "sensitivity CW / CCW (V/Nm)"],
                 [[n, m["motor"], f"{m['phase_order']:+d}", f"{m['commutation_offset_deg_el']:.2f}° el",
                   f"{m['kt_positive_nm_per_a']:.4f} / {m['kt_negative_nm_per_a']:.4f}",
                   ", ".join(f"{k}/rev {v:.2f} %" for k, v in m["ripple_pct"].items()),
                   f"{m['sensitivity_v_per_nm']['cw']:.4f} / {m['sensitivity_v_per_nm']['ccw']:.4f}"]
                  for n, m in report.metrics["joints"].items()])
    if FIG77_JOINT in fits:
        s = report.metrics["joints"][FIG77_JOINT]["sensitivity_v_per_nm"]
        thesis_table(report, [("yt.cal.cw", s["cw"]), ("yt.cal.ccw", s["ccw"])])
    ax_error.legend()
    ax_sum.legend()
    report.figure(fig_error, "error_vs_angle", "Estimate error of the fitted calibration over the loaded samples")
    report.figure(fig_sum, "app_b_sum", "Fig. 7-7: the App. B sum against the applied torque, slopes per direction")
    return report.write()


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="calibrate", description=__doc__.splitlines()[0])
    p.add_argument("bag", nargs="?", help="calibration run bag directory (or .mcap file)")
    p.add_argument("--bag", dest="bag_option", type=Path, default=None, help="the bag, as ddarm-analyze takes it")
    p.add_argument("--output", type=Path, default=None,
                   help="calibration YAML to write (default with --out: DIR/calibration.yaml)")
    p.add_argument("--out", type=Path, default=None, help="also write metrics.json, report.md and plots here")
    p.add_argument("--arm", default="mit_3dof", help="arm parameter set: gives each joint's catalogue motor")
    p.add_argument("--joints", nargs="+", default=None, help="joints to calibrate (default: all in the bag)")
    p.add_argument("--settle-ticks", type=int, default=RunConfig.settle_ticks,
                   help="ticks a request must be held before its samples count")
    p.add_argument("--min-torque-fraction", type=float, default=0.15,
                   help="samples below this fraction of the largest torque are left out (isolation dead band)")
    a = p.parse_args(argv)
    bag = a.bag_option if a.bag_option is not None else a.bag
    output = a.output if a.output is not None else (a.out / "calibration.yaml" if a.out is not None else None)
    if bag is None or (a.bag is not None and a.bag_option is not None) or output is None:
        print("calibrate: give one bag (BAG or --bag) and --output or --out", file=sys.stderr)
        return 2
    if a.settle_ticks < 1 or not 0.0 <= a.min_torque_fraction < 1.0:
        print("calibrate: --settle-ticks must be >= 1 and --min-torque-fraction in [0, 1)", file=sys.stderr)
        return 2
    try:
        fits = calibrate(bag, a.arm, tuple(a.joints) if a.joints else None, a.settle_ticks, a.min_torque_fraction)
        if a.out is not None:
            a.out.mkdir(parents=True, exist_ok=True)
        save_calibrations(output, {name: f.result.calibration for name, f in fits.items()})
        report = write_report(fits, a.arm, Path(bag), a.out, output) if a.out is not None else None
    except (RecordingError, CalibrationFitError, CalibrationError, ValueError, OSError) as exc:
        print(f"calibrate: {exc}", file=sys.stderr)
        return 2
    for name, fit in fits.items():
        print(f"== {name} ({fit.result.calibration.motor})")
        print(fit.result.report())
    print(f"calibrate: wrote {output} ({', '.join(fits)})" + (f"; report {report}" if report else ""))
    return 0


if __name__ == "__main__":
    sys.exit(main())
