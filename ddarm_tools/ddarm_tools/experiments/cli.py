"""``ddarm_tools experiment NAME [--short] [--out DIR]`` and ``ddarm_tools experiment --list``."""
from __future__ import annotations

import argparse
import re
import sys
from pathlib import Path

from . import identify, perturbations, reproduce
from .definition import ExperimentError, list_experiments, load_experiment
from .progress import ProgressReport
from .runner import run_experiment


def add_parser(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("experiment", help="run a named experiment: graph up, record, stop, analyse")
    p.add_argument("name", nargs="?", help="experiment name (see --list) or a definition YAML")
    p.add_argument("--short", action="store_true", help="the short form CI runs")
    p.add_argument("--out", type=Path, default=Path("runs"), help="where the run directory goes (default runs/)")
    p.add_argument("--list", action="store_true", help="list the experiments")
    p.add_argument("--composed", action="store_true",
                   help="every node in one process (composed_graph), as a component container would host them")
    p.set_defaults(func=_run)
    # listed for --help; its arguments go to reproduce.main unparsed (see PASSTHROUGH)
    sub.add_parser("reproduce-thesis", help="run every experiment and write the seed-vs-ours table")
    sub.add_parser("identify", help="fit the arm set's unknowns to the thesis's fit rows (mit_3dof_identified)")
    sub.add_parser("perturb", help="payload and motor-swap runs of the identified arm beside the design model")


PASSTHROUGH = {"reproduce-thesis": reproduce.main, "identify": identify.main, "perturb": perturbations.main}
"""Subcommands with their own argument parser: ``ddarm_tools reproduce-thesis --help`` shows it."""


SUMMARY_CHARS = 100


def listing() -> str:
    """One line per experiment: name, simulated length (full / CI short form), first sentence."""
    lines = []
    for name in list_experiments():
        e = load_experiment(name)
        summary = re.split(r"\.\s+(?=[A-Z])", " ".join(e.description.split()))[0].rstrip(".")
        if len(summary) > SUMMARY_CHARS:
            summary = summary[:SUMMARY_CHARS - 1].rsplit(" ", 1)[0] + " …"
        lines.append(f"{name:38s} {e.duration_s:6g} s ({e.short_duration_s:g} s short)  {summary}")
    return "\n".join(lines)


def _run(args: argparse.Namespace) -> int:
    try:
        if args.list or not args.name:
            print(listing())
            return 0
        experiment = load_experiment(args.name)
        report = ProgressReport(sys.stderr)
        report.start(1, experiment.name, experiment.short_duration_s if args.short else experiment.duration_s)
        result = run_experiment(experiment, args.out, short=args.short, progress=report.update,
                                composed=args.composed)
        report.done()
    except (ExperimentError, RuntimeError, FileNotFoundError, TimeoutError) as exc:
        print(f"ddarm_tools experiment: error: {exc}", file=sys.stderr)
        return 2
    for row, value in result.rows.items():
        print(f"{row}: {value:.4g}")
    print(f"report: {result.run_dir / 'report.md'}")
    return 0
