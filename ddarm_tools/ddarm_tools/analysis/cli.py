"""`ddarm-analyze`: analyses of a recorded run (rosbag2 MCAP).

    ddarm-analyze ANALYSIS --bag PATH --out DIR [--joint NAME] [options]     (ddarm-analyze --help lists them)

Each analysis writes metrics.json, PNG plots and report.md into --out. Bad input (missing topic,
unreadable bag, empty or non-finite signal, impossible option) exits with status 2 and one line
naming what is wrong. Progress goes to stderr when it is a terminal, or always with --progress.
The analyses are registered once in ``commands.py`` (``registry.analysis``); definitions:
docs/ANALYSIS.md.
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

from ..design.report import Report
from . import commands as cm
from .registry import ANALYSES, AnalysisCommand


def add_common_arguments(p: argparse.ArgumentParser, command: AnalysisCommand) -> None:
    p.add_argument("--bag", type=Path, required=True, help="rosbag2 directory or .mcap file")
    p.add_argument("--out", type=Path, default=Path("runs") / "analysis" / command.name, help="output directory")
    p.add_argument("--joint", default="joint1", help="joint analysed (default joint1)")
    p.add_argument("--progress", action="store_true", default=None,
                   help="print reading progress to stderr (default: only on a terminal)")
    if command.needs_arm:
        p.add_argument("--arm", default="mit_3dof", help="ddarm_description parameter set or YAML (default mit_3dof)")
    command.arguments(p)


def parser() -> argparse.ArgumentParser:
    top = argparse.ArgumentParser(prog="ddarm-analyze", description=__doc__.split("\n")[0])
    sub = top.add_subparsers(dest="command", required=True)
    for command in ANALYSES.values():
        add_common_arguments(sub.add_parser(command.name, help=command.help.replace("%", "%%")), command)
    return top


def run(args: argparse.Namespace) -> Path:
    command = ANALYSES[args.command]
    ctx = cm.Context(args.bag, args.joint, args.progress)
    arm = None
    if command.needs_arm:
        from ddarm_description import load_arm
        arm = load_arm(args.arm)
    report = Report(args.out, f"{command.title}: {args.bag.name}")
    report.metrics["bag"] = str(args.bag)
    command.run(ctx, report, arm, args, lambda text: cm.Signal.parse(text, args.joint))
    return report.write()


def main(argv: list[str] | None = None) -> int:
    args = parser().parse_args(argv)
    try:
        path = run(args)
    except (ValueError, OSError) as exc:   # AnalysisInputError, ParameterError, unwritable --out
        print(f"ddarm-analyze {args.command}: error: {exc}", file=sys.stderr)
        return 2
    print(f"ddarm-analyze {args.command}: wrote {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
