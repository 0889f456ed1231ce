"""`ddarm-design`: design analyses of the ddarm parameter sets (and user YAML).

    ddarm-design power|decoupling|accel-sets|sizing|replay|reproduce [options] --out DIR

Each command writes metrics.json, PNG plots and report.md into --out. Bad input exits with
status 2 and one line naming what is wrong.
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

from . import analyses
from .arms import resolve_arm
from .errors import DesignInputError
from .report import Report
from .sizing import ActuatorMassModel


def _pair(text: str) -> tuple[float, float]:
    try:
        values = tuple(float(v) for v in text.split(","))
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected two numbers 'a,b', got {text!r}") from None
    if len(values) != 2 or not all(np.isfinite(values)):
        raise argparse.ArgumentTypeError(f"expected two finite numbers 'a,b', got {text!r}")
    return values


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="ddarm-design", description=__doc__.split("\n")[0])
    sub = parser.add_subparsers(dest="command", required=True)

    def command(name, help_text, default_arm=None, out="design"):
        p = sub.add_parser(name, help=help_text)
        if default_arm is not None:
            p.add_argument("--arm", default=default_arm,
                           help=f"parameter-set name or YAML path (default {default_arm})")
        p.add_argument("--out", type=Path, default=Path("runs") / out, help="output directory")
        return p

    p = command("power", "force ellipses, lambda_m serial vs parallel, crossover, max force", "prototype1_fivebar",
                "design/power")
    p.add_argument("--power-w", type=float, default=1000.0, help="total dissipation for the ellipses (W)")
    p.add_argument("--theta1-deg", type=_pair, default=(0.0, 90.0), help="link-1 angle range of the grid (deg)")
    p.add_argument("--grid", type=_pair, default=(4, 6), help="grid points: link-1 angles, elbow angles")

    p = command("decoupling", "inertia tensor over the workspace and decoupling residuals", "mit_3dof",
                "design/decoupling")
    p.add_argument("--grid", type=int, default=7, help="grid points per joint")

    p = command("accel-sets", "KD start-up/in-motion/local sets and the type-selection table", out="design/accel_sets")
    p.add_argument("--arm", action="append", help="repeatable (default kd_type1, kd_type2, kd_type3)")
    p.add_argument("--q-deg", type=_pair, action="append",
                   help="configuration (deg), repeatable (default 0,45 and 0,90)")
    p.add_argument("--qd", type=_pair, default=(5.0, -5.0), help="in-motion joint rates (rad/s)")
    p.add_argument("--torque", type=_pair, default=(30.0, 30.0), help="torque limits (Nm)")
    p.add_argument("--rate", type=_pair, default=(5.0, 5.0), help="joint-rate limits of the local set (rad/s)")

    p = command("sizing", "minimum actuator sizes for a required isotropic acceleration (fig. 7 loop)",
                "kd_lab_arm", "design/sizing")
    p.add_argument("--q-deg", type=_pair, default=(0.0, 90.0), help="configuration (deg)")
    p.add_argument("--a-required", type=float, default=3.0, help="required isotropic acceleration (m/s²)")
    p.add_argument("--condition", choices=analyses.CONDITIONS + ("all",), default="all")
    p.add_argument("--qd", type=_pair, default=(1.0, 0.0), help="in-motion joint rates (rad/s)")
    p.add_argument("--rate", type=_pair, default=(1.0, 1.0), help="local joint-rate limits (rad/s)")
    p.add_argument("--motor-mass-kg", type=float, default=1.133, help="actuator mass (kg)")
    p.add_argument("--motor-kg-per-nm", type=float, default=0.0, help="actuator mass per Nm of rating")
    p.add_argument("--torque-range", type=_pair, default=(0.2, 5.0), help="torque range of the mass model (Nm)")
    p.add_argument("--tolerance", type=float, default=1e-3, help="relative convergence tolerance")

    p = command("replay", "KD §6 replay: (2.37) accelerations and vertices from bags", "kd_lab_arm_2_32",
                "design/replay")
    p.add_argument("--bag", type=Path, action="append", required=True, help="MCAP bag, one per torque pair")
    p.add_argument("--torque", type=_pair, action="append",
                   help="applied torque pair per bag (Nm); default: recorded effort")
    p.add_argument("--windows", type=int, default=1, help="(2.37) windows averaged per vertex")

    command("reproduce", "seed-vs-ours table (design.csv, design.md)", out="reproduction")
    return parser


def run(args: argparse.Namespace) -> Path:
    if args.command == "reproduce":
        from .reproduce import run_reproduce
        failed = [r.seed.id for r in run_reproduce(args.out) if r.verdict == "MISMATCH"]
        if failed:
            raise DesignInputError(f"seed rows not reproduced (see {args.out / 'design.md'}): {failed}")
        return args.out / "design.md"
    if args.command == "accel-sets":
        names = args.arm or ["kd_type1", "kd_type2", "kd_type3"]
        report = Report(args.out, "Acceleration sets and type selection (Kim & Desa)")
        configurations = [np.radians(q) for q in (args.q_deg or [(0.0, 45.0), (0.0, 90.0)])]
        analyses.run_accel_sets({n: resolve_arm(n) for n in names}, report, configurations,
                                np.array(args.qd), np.array(args.torque), np.array(args.rate))
        return report.write()
    arm = resolve_arm(args.arm)
    if args.command == "power":
        report = Report(args.out, f"Power dissipation and force ellipses: {arm.name}")
        if args.grid[0] != int(args.grid[0]) or args.grid[1] != int(args.grid[1]):
            raise DesignInputError(f"--grid needs integers, got {args.grid}")
        analyses.run_power(arm, report, args.power_w, args.theta1_deg, int(args.grid[0]), int(args.grid[1]))
    elif args.command == "decoupling":
        report = Report(args.out, f"Inertia decoupling: {arm.name}")
        analyses.run_decoupling(arm, report, args.grid)
    elif args.command == "sizing":
        report = Report(args.out, f"Actuator sizing: {arm.name}")
        conditions = analyses.CONDITIONS if args.condition == "all" else (args.condition,)
        mass_model = ActuatorMassModel(args.motor_mass_kg, args.motor_kg_per_nm, args.torque_range)
        analyses.run_sizing(arm, report, np.radians(args.q_deg), args.a_required, conditions, mass_model,
                            np.array(args.qd), np.array(args.rate), args.tolerance)
    else:
        report = Report(args.out, f"Experiment replay (KD §6): {arm.name}")
        analyses.run_replay(arm, report, args.bag, args.torque or [], args.windows)
    return report.write()


def main(argv: list[str] | None = None) -> int:
    args = _parser().parse_args(argv)
    try:
        path = run(args)
    except ValueError as exc:   # DesignInputError, ParameterError, UnreachableError
        print(f"ddarm-design {args.command}: error: {exc}", file=sys.stderr)
        return 2
    print(f"ddarm-design {args.command}: wrote {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
