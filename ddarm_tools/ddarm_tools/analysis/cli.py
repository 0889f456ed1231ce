"""`ddarm-analyze`: analyses of a recorded run (rosbag2 MCAP).

    ddarm-analyze step|frequency|open-loop|coupling|torque-ripple|tip-profile|stiffness|
                  motor-constant|temperatures --bag PATH --out DIR [--joint NAME] [options]

Each command writes metrics.json, PNG plots and report.md into --out. Bad input (missing topic,
unreadable bag, empty or non-finite signal, impossible option) exits with status 2 and one line
naming what is wrong. Progress goes to stderr when it is a terminal, or always with --progress.
Definitions: docs/ANALYSIS.md.
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

from ..design.report import Report
from . import bagio
from . import commands as cm


def _numbers(count: int):
    def parse(text: str) -> tuple[float, ...]:
        try:
            values = tuple(float(v) for v in text.split(","))
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected {count} numbers separated by commas, got {text!r}") from None
        if len(values) != count or not all(np.isfinite(values)):
            raise argparse.ArgumentTypeError(f"expected {count} finite numbers separated by commas, got {text!r}")
        return values
    return parse


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="ddarm-analyze", description=__doc__.split("\n")[0])
    sub = parser.add_subparsers(dest="command", required=True)

    def command(name: str, help_text: str, arm: bool = False):
        p = sub.add_parser(name, help=help_text.replace("%", "%%"))   # argparse %-formats help
        p.add_argument("--bag", type=Path, required=True, help="rosbag2 directory or .mcap file")
        p.add_argument("--out", type=Path, default=Path("runs") / "analysis" / name, help="output directory")
        p.add_argument("--joint", default="joint1", help="joint analysed (default joint1)")
        p.add_argument("--progress", action="store_true", default=None,
                       help="print reading progress to stderr (default: only on a terminal)")
        if arm:
            p.add_argument("--arm", default="mit_3dof", help="ddarm_description parameter set or YAML (default mit_3dof)")
        return p

    def frf_options(p, segment_help="Welch segment length (s); default a quarter of the record"):
        p.add_argument("--segment-s", type=float, default=None, help=segment_help)
        p.add_argument("--skip-s", type=float, default=0.0, help="drop this much of the start (s)")

    p = command("step", "delay (to 50 %), rise (10-90 %), overshoot, settling (2 %) of a step response")
    p.add_argument("--response", default=f"{bagio.JOINT_STATES}:position", help="TOPIC:FIELD of the response")
    p.add_argument("--reference", default=f"{bagio.REFERENCES}:position",
                   help="TOPIC:FIELD whose largest jump is the step")
    p.add_argument("--step-time", type=float, default=None, help="step time (s); then no reference is read")
    p.add_argument("--pre-window-s", type=float, default=0.5, help="window before the step for the initial value (s)")

    p = command("frequency", "closed-loop Bode plot and -3 dB bandwidth from a chirp or sine sweep")
    p.add_argument("--input", default=f"{bagio.REFERENCES}:position", help="TOPIC:FIELD of the excitation")
    p.add_argument("--output", default=f"{bagio.JOINT_STATES}:position", help="TOPIC:FIELD of the response")
    frf_options(p)

    p = command("open-loop", "amplifier + motor identification: two poles and DC gain", arm=True)
    p.add_argument("--input", default="/ddarm/<joint>/current_command/stamped:effort", help="TOPIC:FIELD")
    p.add_argument("--output", default=f"{bagio.JOINT_STATES}:velocity", help="TOPIC:FIELD")
    p.add_argument("--min-coherence", type=float, default=0.8, help="bins below this coherence are not fitted")
    p.add_argument("--band", type=_numbers(2), default=None, help="fit band LO,HI (Hz)")
    p.add_argument("--load", choices=("arm", "none"), default="arm",
                   help="what the shaft carries: the arm (G_ii at the recorded configuration; the no-load "
                        "poles are inferred) or the rotor only (default arm)")
    frf_options(p)

    p = command("coupling", "Table 7-II: peak-to-peak ratio of passive to active axis (dB)")
    p.add_argument("--active", required=True, help="the driven joint")
    p.add_argument("--passive", action="append", required=True, help="an unservoed joint (repeatable)")
    p.add_argument("--signal", default=f"{bagio.JOINT_STATES}:position", help="TOPIC:FIELD compared")
    p.add_argument("--frequency", type=float, default=None, help="excitation (Hz); default the active axis's peak")
    p.add_argument("--skip-s", type=float, default=0.0, help="drop this much of the start (s)")

    p = command("torque-ripple", "estimator error vs rotor angle, spectrum, ± % of mean", arm=True)
    p.add_argument("--estimate", default=f"{bagio.TORQUE_ESTIMATES}:effort", help="TOPIC:FIELD")
    p.add_argument("--truth", default=f"{bagio.TRUE_JOINT_STATES}:effort", help="TOPIC:FIELD")
    p.add_argument("--angle", default=f"{bagio.JOINT_STATES}:position", help="TOPIC:FIELD of the rotor angle")
    p.add_argument("--bins-per-rev", type=int, default=720, help="angle bins per revolution")
    p.add_argument("--skip-s", type=float, default=0.0,
                   help="drop this much of the start (s), e.g. the servo taking up the load")

    p = command("tip-profile", "tip velocity and acceleration through the arm's kinematics (fig. 7-6)", arm=True)
    p.add_argument("--positions", default=bagio.JOINT_STATES, help="JointState topic of the joint angles")
    p.add_argument("--smooth-s", type=float, default=0.02, help="Savitzky-Golay window (s)")
    p.add_argument("--start", type=float, default=None, help="analyse from (s)")
    p.add_argument("--end", type=float, default=None, help="analyse to (s)")

    p = command("stiffness", "tip servo stiffness (N/mm) from an applied tip force", arm=True)
    p.add_argument("--force", type=_numbers(3), required=True, help="applied tip force FX,FY,FZ (N, world frame)")
    p.add_argument("--load-start", type=float, required=True, help="time the force is applied (s)")
    p.add_argument("--load-end", type=float, default=None, help="time the force is removed (s); default end")
    p.add_argument("--window-s", type=float, default=0.5, help="averaging window before and under load (s)")
    p.add_argument("--positions", default=bagio.JOINT_STATES, help="JointState topic of the joint angles")

    p = command("motor-constant", "k_m from the least-squares line of |torque| vs sqrt(P) (fig. 2-4)", arm=True)
    p.add_argument("--torque", default=f"{bagio.TRUE_JOINT_STATES}:effort", help="TOPIC:FIELD of the torque")
    p.add_argument("--min-torque-fraction", type=float, default=0.15, help="leave out |torque| below this x max")

    command("temperatures", f"winding temperatures from {bagio.DRIVE_STATUS}", arm=True)
    return parser


def _arm(name: str):
    from ddarm_description import load_arm

    return load_arm(name)


def run(args: argparse.Namespace) -> Path:
    ctx = cm.Context(args.bag, args.joint, args.progress)
    sig = lambda text: cm.Signal.parse(text, args.joint)  # noqa: E731
    c = args.command
    arm = _arm(args.arm) if hasattr(args, "arm") else None
    title = {"step": "Step response", "frequency": "Closed-loop frequency response",
             "open-loop": "Open-loop amplifier + motor identification", "coupling": "Axis coupling (Table 7-II)",
             "torque-ripple": "Torque-estimator ripple (fig. 7-8)", "tip-profile": "Tip velocity and acceleration",
             "stiffness": "Tip servo stiffness", "motor-constant": "Motor constant (fig. 2-4)",
             "temperatures": "Winding temperatures"}[c]
    report = Report(args.out, f"{title}: {args.bag.name}")
    report.metrics["bag"] = str(args.bag)
    if c == "step":
        reference = None if args.step_time is not None else sig(args.reference)
        cm.run_step(ctx, report, sig(args.response), reference, args.step_time, args.pre_window_s)
    elif c == "frequency":
        cm.run_frequency(ctx, report, sig(args.input), sig(args.output), args.segment_s, args.skip_s)
    elif c == "open-loop":
        cm.run_open_loop(ctx, report, arm, sig(args.input), sig(args.output), args.segment_s, args.skip_s,
                         args.min_coherence, args.band, args.load)
    elif c == "coupling":
        cm.run_coupling(ctx, report, args.active, args.passive, cm.Signal.parse(args.signal, args.active),
                        args.frequency, args.skip_s)
    elif c == "torque-ripple":
        cm.run_torque_ripple(ctx, report, arm, sig(args.estimate), sig(args.truth), sig(args.angle), args.bins_per_rev,
                             args.skip_s)
    elif c == "tip-profile":
        cm.run_tip_profile(ctx, report, arm, args.positions, args.smooth_s, args.start, args.end)
    elif c == "stiffness":
        cm.run_stiffness(ctx, report, arm, args.positions, args.force, args.load_start, args.load_end, args.window_s)
    elif c == "motor-constant":
        cm.run_motor_constant(ctx, report, arm, sig(args.torque), args.min_torque_fraction)
    else:
        cm.run_temperatures(ctx, report, arm)
    return report.write()


def main(argv: list[str] | None = None) -> int:
    args = _parser().parse_args(argv)
    try:
        path = run(args)
    except (ValueError, OSError) as exc:   # AnalysisInputError, ParameterError, unwritable --out
        print(f"ddarm-analyze {args.command}: error: {exc}", file=sys.stderr)
        return 2
    print(f"ddarm-analyze {args.command}: wrote {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
