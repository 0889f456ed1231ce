"""The thesis reproduction table: run every experiment, compare each row with the seed value.

Seed values come from ``config/seed_values_analysis.yaml`` (one file citing the thesis section
of each figure); a row is "within ±20 %" or "outside ±20 %", and every row outside the band
carries a note in the report: a model choice or a seed inconsistency, never a per-row tuning.
"""
from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

import yaml

from ddarm_tools.design.arms import tools_config_dir
from ddarm_tools.design.seeds import Comparison, load_seed_values, markdown_table, write_csv

from .definition import ExperimentError, list_experiments, load_experiment
from .progress import ProgressReport
from .runner import run_experiment

NOTES_FILE = "thesis_notes.yaml"


def seed_file() -> Path:
    return tools_config_dir() / "seed_values_analysis.yaml"


TABLE_7_II_PREFIX = "yt.t72."
WORST_COUPLING = "yt.coupling.worst"
VARIANT_SUFFIX = ".unbalanced"
"""A row id ``<seed id>.unbalanced`` is that quantity measured on ``mit_3dof_unbalanced``."""


def with_derived_rows(ours: dict[str, float]) -> dict[str, float]:
    """``ours`` plus the rows computed from measured ones: the worst (largest) Table 7-II coupling
    of the decoupled arm, whose runs answer the ``yt.t72.*`` rows."""
    table = [v for k, v in ours.items() if k.startswith(TABLE_7_II_PREFIX) and not k.endswith(VARIANT_SUFFIX)]
    return {**ours, WORST_COUPLING: max(table)} if table and WORST_COUPLING not in ours else dict(ours)


def build_table(ours: dict[str, float], notes: dict[str, str], out_dir: Path,
                failed: dict[str, str] | None = None) -> tuple[list[Comparison], list[str]]:
    """Write thesis.csv and thesis.md; returns the comparisons and the seed rows not measured.
    ``failed`` maps the rows of experiments that failed to the reason: they are rows of the table,
    verdict ``failed``, with the reason as their note."""
    ours = with_derived_rows(ours)
    failed = failed or {}
    if any(row.startswith(TABLE_7_II_PREFIX) and not row.endswith(VARIANT_SUFFIX) for row in failed):
        # the worst coupling is the maximum over every Table 7-II row: with one missing it is not known
        ours.pop(WORST_COUPLING, None)
        failed = {**failed, WORST_COUPLING: "a Table 7-II experiment it is the maximum of failed"}
    seeds = load_seed_values(seed_file())
    rows = [Comparison(s, ours[s.id], notes.get(s.id, "")) if s.id in ours else
            Comparison(s, math.nan, failed[s.id], failed=True)
            for s in seeds if s.id in ours or s.id in failed]
    missing = [s.id for s in seeds if s.id not in ours and s.id not in failed]
    out_dir.mkdir(parents=True, exist_ok=True)
    write_csv(rows, out_dir / "thesis.csv")
    text = ["# Thesis chapter 7: seed vs ours", "",
            f"Seed values: `{seed_file().name}` (thesis section per row). Every value below comes from a "
            "simulated run (`scripts/reproduce_thesis.sh`); nothing is tuned per row.", "", markdown_table(rows)]
    variants = [r for r in rows if r.seed.id + VARIANT_SUFFIX in ours]
    if variants:
        text += ["", "## The same Table 7-II tests on the unbalanced arm (`mit_3dof_unbalanced`)", "",
                 "The decoupling conditions (6.4)/(6.5) broken on purpose (g6 = 0.08 m, m4 ≠ m5); same runs "
                 "otherwise. The difference is what a mass-balance error adds.", "",
                 "| quantity | seed (dB) | decoupled (dB) | unbalanced (dB) | unbalanced − decoupled (dB) |",
                 "|---|---|---|---|---|"]
        for r in variants:
            u = ours[r.seed.id + VARIANT_SUFFIX]
            text.append(f"| {r.seed.quantity} | {r.seed.seed_value:g} | {r.ours:.4g} | {u:.4g} | {u - r.ours:+.1f} |")
    if missing:
        text += ["", "Not measured by any experiment: " + ", ".join(f"`{m}`" for m in missing)]
    (out_dir / "thesis.md").write_text("\n".join(text) + "\n")
    return rows, missing


def load_notes() -> dict[str, str]:
    path = tools_config_dir() / NOTES_FILE
    if not path.exists():
        return {}
    data = yaml.safe_load(path.read_text()) or {}
    if not isinstance(data, dict) or not all(isinstance(v, str) for v in data.values()):
        raise ExperimentError(f"{path}: must map seed row ids to note strings")
    return data


def latest_rows(out_root: Path, names: list[str]) -> tuple[dict[str, float], list[str]]:
    """Rows of the newest full-length run under ``out_root`` of each named experiment (no re-run;
    runs of other or since-deleted experiments are left out). Returns them and the named
    experiments that have no such run."""
    newest: dict[str, Path] = {}
    for path in sorted(out_root.glob("*-[0-9]*/metrics.json")):
        data = json.loads(path.read_text())
        if not data.get("short") and data.get("experiment") in names:
            newest[data["experiment"]] = path        # sorted by time stamp: the last one wins
    rows: dict[str, float] = {}
    for _, path in sorted(newest.items()):
        rows.update(json.loads(path.read_text())["rows"])
    return rows, [n for n in names if n not in newest]


def run_all(names: list[str], out: Path, short: bool,
            report: ProgressReport) -> tuple[dict[str, float], dict[str, str]]:
    """Run every named experiment, going on when one fails. Returns the rows measured and, for each
    row of a failed experiment, the reason."""
    experiments = [load_experiment(name) for name in names]        # a bad definition stops at once
    report.total = len(experiments)
    report.total_simulated_s = sum(e.short_duration_s if short else e.duration_s for e in experiments)
    ours: dict[str, float] = {}
    failed: dict[str, str] = {}
    for i, experiment in enumerate(experiments, 1):
        report.start(i, experiment.name, experiment.short_duration_s if short else experiment.duration_s)
        try:
            result = run_experiment(experiment, out, short=short, progress=report.update)
        except (ExperimentError, RuntimeError, FileNotFoundError, TimeoutError, OSError) as exc:
            reason = " ".join(str(exc).split())
            report.done(ok=False, reason=reason)
            failed.update({row: f"experiment {experiment.name} failed: {reason}" for row in experiment.rows})
            continue
        report.done()
        ours.update(result.rows)
    return ours, failed


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="ddarm_tools reproduce-thesis", description=__doc__.split("\n")[0])
    parser.add_argument("--out", type=Path, default=Path("runs"), help="root of the run directories")
    parser.add_argument("--short", action="store_true", help="short forms (a smoke test, not a reproduction)")
    parser.add_argument("--table-only", action="store_true",
                        help="run nothing: build the table from the newest full run of each experiment in --out")
    parser.add_argument("experiments", nargs="*", help="only these experiments (default: all)")
    args = parser.parse_args(argv)
    names = args.experiments or list_experiments()
    failed: dict[str, str] = {}
    try:
        if args.table_only:
            ours, absent = latest_rows(args.out, names)
            if absent:
                print(f"no full run yet of: {', '.join(absent)}", file=sys.stderr)
        else:
            ours, failed = run_all(names, args.out, args.short, ProgressReport(sys.stderr))
        rows, missing = build_table(ours, load_notes(), args.out / "reproduction", failed)
    except (ExperimentError, RuntimeError, FileNotFoundError, TimeoutError) as exc:
        print(f"ddarm_tools reproduce-thesis: error: {exc}", file=sys.stderr)
        return 2
    print(f"{'quantity':58s} {'seed':>9s} {'ours':>9s} {'error %':>8s}  verdict")
    for r in rows:
        print(f"{r.seed.quantity[:58]:58s} {r.seed.seed_value:9.4g} {r.ours:9.4g} {r.error_pct:+8.1f}  {r.verdict}")
    if missing:
        print(f"not measured: {', '.join(missing)}")
    print(f"table: {args.out / 'reproduction' / 'thesis.md'}")
    if failed:
        experiments = sorted({reason.split()[1] for reason in failed.values() if reason.startswith("experiment ")})
        print(f"ddarm_tools reproduce-thesis: {len(experiments)} experiment(s) failed: {', '.join(experiments)}",
              file=sys.stderr)
        return 1
    return 0
