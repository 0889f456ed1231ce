"""The thesis reproduction table: run every experiment, compare each row with the seed value.

Seed values come from ``config/seed_values_analysis.yaml`` (one file citing the thesis section
of each figure); each row's role (fit, validation, envelope, design target, seed inconsistent)
and the acceptance of each role come from ``config/thesis_roles.yaml`` (``roles``), declared
before any fit. Every row outside its band carries a note in the report: a model choice or a
seed inconsistency, never a per-row tuning. The Table 7-II rows are also checked as the table
states them: all at or below the envelope, and each 5 Hz row above its 0.5 Hz row.
"""
from __future__ import annotations

import argparse
import json
import math
import sys
from dataclasses import replace
from pathlib import Path

import numpy as np
import yaml

from ddarm_description import ParameterError, load_arm_parameters
from ddarm_tools.design.arms import tools_config_dir
from ddarm_tools.design.report import cell
from ddarm_tools.design.seeds import Comparison, footnoted_table, format_value, load_seed_values, write_table_csv

from . import seed_checks
from .definition import Experiment, ExperimentError, arm_name, list_experiments, load_experiment
from .progress import ProgressReport
from .roles import ROLES_FILE, ThesisRow, load_roles
from .runner import run_experiment

NOTES_FILE = "thesis_notes.yaml"


def seed_file() -> Path:
    return tools_config_dir() / "seed_values_analysis.yaml"


DEFAULT_ARM = "mit_3dof_identified"
"""The main parameter set of the chapter-7 experiments: the arm fitted by ``ddarm_tools identify``."""
IDEAL_ARM = "mit_3dof"
"""The design-rule arm it was fitted on (exactly balanced, rigid, frictionless, gains by the rule)."""
TABLE_7_II_PREFIX = "yt.t72."
WORST_COUPLING = "yt.coupling.worst"
VARIANT_SUFFIX = ".unbalanced"
"""A row id ``<seed id>.unbalanced`` is that quantity measured on ``mit_3dof_unbalanced``."""
FRICTION_SUFFIX = ".friction"
"""A row id ``<seed id>.friction``: measured on ``mit_3dof_unbalanced_friction`` (the unbalanced arm
with dry friction on joint 2, a trial value: what friction does to Table 7-II, not an identification)."""
VARIANT_SUFFIXES = (VARIANT_SUFFIX, FRICTION_SUFFIX)


def is_variant(row_id: str) -> bool:
    """A row measured on another arm than the table's own: shown beside the seed row, not compared."""
    return row_id.endswith(VARIANT_SUFFIXES)


def with_derived_rows(ours: dict[str, float]) -> dict[str, float]:
    """``ours`` plus the rows computed from measured ones: the worst (largest) Table 7-II coupling
    of the table's arm, whose runs answer the ``yt.t72.*`` rows."""
    table = [v for k, v in ours.items() if k.startswith(TABLE_7_II_PREFIX) and not is_variant(k)]
    return {**ours, WORST_COUPLING: max(table)} if table and WORST_COUPLING not in ours else dict(ours)


CSV_COLUMNS = ("quantity", "unit", "seed_value", "ours", "error_pct", "error_db", "role", "verdict", "source")


def write_csv(rows: list[ThesisRow], path: Path) -> None:
    write_table_csv(path, CSV_COLUMNS, [[r.seed.quantity, r.seed.unit, repr(r.seed.seed_value), format_value(r.ours),
                                         f"{r.error_pct:.2f}" if math.isfinite(r.error_pct) else "",
                                         f"{r.error_db:.2f}" if math.isfinite(r.error_db) else "",
                                         r.role.role, r.verdict, r.seed.source] for r in rows])


def markdown_table(rows: list[ThesisRow]) -> str:
    return footnoted_table(
        ["quantity", "unit", "seed", "ours", "error", "role", "verdict", "source"],
        [([cell(r.seed.quantity), r.seed.unit, f"{r.seed.seed_value:g}", format_value(r.ours), r.error_text,
           r.role.role, r.verdict, r.seed.source], " ".join(t for t in (r.seed.note, r.note) if t)) for r in rows])


def table_7_ii_checks(values: dict[str, float], envelope_db: float) -> dict[str, tuple[int, int]]:
    """Table 7-II as the thesis states it, on one arm's rows (``yt.t72.*`` id -> dB): how many rows
    are at or below the envelope, and at how many configurations the 5 Hz coupling is above the
    0.5 Hz one (the table's trend), each as (count, out of)."""
    rows = {k: v for k, v in values.items() if k.startswith(TABLE_7_II_PREFIX)}
    pairs = [(rows[k], rows[k[:-len("0p5hz")] + "5hz"]) for k in rows
             if k.endswith(".0p5hz") and k[:-len("0p5hz")] + "5hz" in rows]
    return {"envelope": (sum(v <= envelope_db for v in rows.values()), len(rows)),
            "trend": (sum(fast > slow for slow, fast in pairs), len(pairs))}


SLEW_REACH_M = 0.75
"""The slew's tip reach, §7.3.2 ("at 0.75 m"), as the seed row's quantity says."""
BANDWIDTH_AMPLITUDE_RAD = math.pi / 4
"""Half of the bandwidth test's "about 90 degrees span" (§7.3.2)."""
BANDWIDTH_EXPERIMENTS = {"joint1": "bandwidth_base", "joint2": "bandwidth_joint2", "joint3": "bandwidth_joint3"}
"""The experiments of §7.3.2's bandwidth rows, by joint (each has one row)."""
TREND_CONFIGURATIONS = (95, 110, 130, 140)
"""The Table 7-II motor 2 → motor 1 configurations (thesis naming), in the experiments' order."""


def consistency_checks(thesis: dict[str, float]) -> list[str]:
    """The report section of seed_checks, from the seed rows and the experiments' configurations."""
    slew = seed_checks.slew_against_bandwidth(thesis["yt.tip.accel"], SLEW_REACH_M, thesis["yt.bw.base"],
                                              BANDWIDTH_AMPLITUDE_RAD)
    relative = []
    for angle in TREND_CONFIGURATIONS:
        q_deg = load_experiment(f"coupling_m2m1_{angle}_0p5hz").sim["initial_positions_deg"]
        relative.append(q_deg[2] - q_deg[1])
    rows = {f: [thesis[f"yt.t72.m2m1.{a}.{tag}"] for a in TREND_CONFIGURATIONS]
            for f, tag in (("0.5 Hz", "0p5hz"), ("5 Hz", "5hz"))}
    trend = seed_checks.coupling_trend(relative, rows)
    from ddarm_control.params import ServoParameters
    from ddarm_description import load_arm
    step = load_experiment("torque_step")
    joint = step.sim["locked_joints"][0]                     # the torque experiments' joint, on its fixture
    arm = load_arm(step.sim["arm"])
    drive = arm.catalogue.drive(arm.joint_motors([joint])[joint].name)
    torque = seed_checks.torque_loop(thesis["yt.torque.delay"] / 1e3, thesis["yt.torque.settling"] / 1e3,
                                     thesis["yt.torque.bandwidth"], drive.current_loop_time_constant_s,
                                     ServoParameters().period_s)
    bandwidths = {joint: load_experiment(name) for joint, name in BANDWIDTH_EXPERIMENTS.items()}
    (plant_name,) = {e.sim["arm"] for e in bandwidths.values()}
    plant = load_arm(plant_name)
    inertia = []
    for joint, bandwidth in bandwidths.items():
        (row,) = bandwidth.rows
        motor = plant.joint_motors([joint])[joint]
        index = plant.joint_names.index(joint)
        g = plant.inertia_matrix(np.radians(bandwidth.sim["initial_positions_deg"]))[index, index]
        inertia.append(seed_checks.inertia_bound(joint, motor.name, motor.peak_torque_nm, thesis[row],
                                                 float(bandwidth.commander["amplitude"][index]), float(g)))
    return seed_checks.markdown(
        slew, trend, torque, f"{thesis['yt.tip.accel']:g} m/s² at {SLEW_REACH_M:g} m, {thesis['yt.bw.base']:g} Hz at "
                     f"±{math.degrees(BANDWIDTH_AMPLITUDE_RAD):g}°",
        "α3 − α2 of the coupling_m2m1 experiments, the thesis's rows", inertia, plant.name)


def build_table(ours: dict[str, float], notes: dict[str, str], out_dir: Path,
                failed: dict[str, str] | None = None,
                ideal: dict[str, float] | None = None) -> tuple[list[ThesisRow], list[str]]:
    """Write thesis.csv and thesis.md; returns the rows judged by their roles and the seed rows not
    measured. ``failed`` maps the rows of experiments that failed to the reason: they are rows of
    the table, verdict ``failed``, with the reason as their note. ``ideal``: the same rows measured on
    the design-rule arm, shown beside (what the identification changed)."""
    ours = with_derived_rows(ours)
    failed = failed or {}
    if any(row.startswith(TABLE_7_II_PREFIX) and not is_variant(row) for row in failed):
        # the worst coupling is the maximum over every Table 7-II row: with one missing it is not known
        ours.pop(WORST_COUPLING, None)
        failed = {**failed, WORST_COUPLING: "a Table 7-II experiment it is the maximum of failed"}
    seeds = load_seed_values(seed_file())
    roles, acceptance = load_roles(tools_config_dir() / ROLES_FILE, [s.id for s in seeds])
    rows = [ThesisRow(Comparison(s, ours[s.id], notes.get(s.id, "")) if s.id in ours else
                      Comparison(s, math.nan, failed[s.id], failed=True), roles[s.id], acceptance)
            for s in seeds if s.id in ours or s.id in failed]
    missing = [s.id for s in seeds if s.id not in ours and s.id not in failed]
    out_dir.mkdir(parents=True, exist_ok=True)
    write_csv(rows, out_dir / "thesis.csv")
    counts = {role: sum(r.role.role == role for r in rows) for role in ("fit", "validation")}
    met = {role: sum(bool(r.met) for r in rows if r.role.role == role) for role in counts}
    text = ["# Thesis chapter 7: seed vs ours", "",
            f"Seed values: `{seed_file().name}` (thesis section per row); roles and their acceptance: "
            f"`{ROLES_FILE}` (fit ±{acceptance.fit_pct:g} %, validation ±{acceptance.validation_pct:g} %, "
            f"rows in dB ±{acceptance.db:g} dB), declared before any fit. Every value below comes from a "
            "simulated run (`scripts/reproduce_thesis.sh`); nothing is tuned per row.", "",
            f"Fit rows within their band: {met['fit']} of {counts['fit']}; validation rows: "
            f"{met['validation']} of {counts['validation']}.", "", markdown_table(rows)]
    envelope = roles[WORST_COUPLING].at_most
    ideal = {k: v for k, v in with_derived_rows(ideal or {}).items() if not is_variant(k)}
    simulated = {k: v for k, v in ours.items() if not is_variant(k)}
    unbalanced = {k[:-len(VARIANT_SUFFIX)]: v for k, v in ours.items() if k.endswith(VARIANT_SUFFIX)}
    friction = {k[:-len(FRICTION_SUFFIX)]: v for k, v in ours.items() if k.endswith(FRICTION_SUFFIX)}
    thesis = {s.id: s.seed_value for s in seeds}
    checks = [(name, table_7_ii_checks(values, envelope)) for name, values in
              (("thesis", thesis), ("ours (this table's arm)", simulated), ("unbalanced", unbalanced),
               ("unbalanced with friction", friction))]
    checks = [(name, c) for name, c in checks if c["envelope"][1]]
    if len(checks) > 1:
        text += ["", "## Table 7-II as the thesis states it", "",
                 f"Envelope: rows at or below {envelope:g} dB. Trend: configurations (same axes and angle) "
                 "whose 5 Hz coupling is above their 0.5 Hz one.", "",
                 "| rows of | within the envelope | 5 Hz above 0.5 Hz |", "|---|---|---|"]
        text += [f"| {name} | {c['envelope'][0]} of {c['envelope'][1]} | {c['trend'][0]} of {c['trend'][1]} |"
                 for name, c in checks]
    beside = [r for r in rows if r.seed.id in ideal]
    if beside:
        text += ["", f"## The ideal arm beside the identified one (`{IDEAL_ARM}`)", "",
                 f"The same experiments on the design-rule arm (`ddarm_tools reproduce-thesis --arm {IDEAL_ARM}`, "
                 "its newest full runs): what the identification changed, row by row.", "",
                 f"| quantity | unit | seed | {IDEAL_ARM} | error | identified | error | role |",
                 "|---|---|---|---|---|---|---|---|"]
        for r in beside:
            on_ideal = replace(r, comparison=replace(r.comparison, ours=ideal[r.seed.id]))
            text.append(f"| {r.seed.quantity} | {r.seed.unit} | {r.seed.seed_value:g} | "
                        f"{format_value(on_ideal.ours)} | {on_ideal.error_text} | {format_value(r.ours)} | "
                        f"{r.error_text} | {r.role.role} |")
    text += [""] + consistency_checks(thesis)
    variants = [r for r in rows if r.seed.id + VARIANT_SUFFIX in ours]
    if variants:
        # the variants are the design-rule arm with one imperfection: compared with that arm's rows
        base = {r.seed.id: ideal.get(r.seed.id, r.ours) for r in variants}
        base_name = f"decoupled, {IDEAL_ARM}" if all(r.seed.id in ideal for r in variants) else "decoupled"
        text += ["", "## The same Table 7-II tests on the unbalanced arm (`mit_3dof_unbalanced`)", "",
                 f"The decoupling conditions (6.4)/(6.5) broken on purpose (g6 = 0.08 m, m4 ≠ m5) on the design-rule "
                 f"arm (`{IDEAL_ARM}`); same runs otherwise. The difference is what a mass-balance error adds.", "",
                 f"| quantity | seed (dB) | {base_name} (dB) | unbalanced (dB) | unbalanced − decoupled (dB) |",
                 "|---|---|---|---|---|"]
        for r in variants:
            u, d = ours[r.seed.id + VARIANT_SUFFIX], base[r.seed.id]
            text.append(f"| {r.seed.quantity} | {r.seed.seed_value:g} | {d:.4g} | {u:.4g} | {u - d:+.1f} |")
    with_friction = [r for r in rows if r.seed.id + FRICTION_SUFFIX in ours]
    if with_friction:
        text += ["", "## Dry friction on the passive joint (`mit_3dof_unbalanced_friction`)", "",
                 "The unbalanced arm with 0.5 Nm of dry friction on joint 2, a trial value (not identified): "
                 "at 0.5 Hz the coupling torque stays below the friction and the passive joint does not move "
                 "(the bound at one resolver count); at 5 Hz it is 80 times larger (A ω², 0.08 rad against "
                 "0.1 rad) and the joint slips, "
                 "the direction of Table 7-II's frequency trend, which a balance error alone does not give.", "",
                 "| quantity | seed (dB) | unbalanced (dB) | unbalanced with friction (dB) |", "|---|---|---|---|"]
        for r in with_friction:
            u = ours.get(r.seed.id + VARIANT_SUFFIX, math.nan)
            text.append(f"| {r.seed.quantity} | {r.seed.seed_value:g} | {format_value(u)} | "
                        f"{format_value(ours[r.seed.id + FRICTION_SUFFIX])} |")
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


def with_arm(experiment: Experiment, arm: str | None) -> Experiment:
    """``experiment`` on ``arm`` instead of the main set (``DEFAULT_ARM``); a variant's own set is kept."""
    if arm is None or arm_name(experiment) != DEFAULT_ARM:
        return experiment
    return replace(experiment, sim={**experiment.sim, "arm": arm})


def latest_rows(out_root: Path, names: list[str], arm: str | None = None) -> tuple[dict[str, float], list[str]]:
    """Rows of the newest full-length run under ``out_root`` of each named experiment (no re-run;
    runs of other or since-deleted experiments are left out), on the arm set the experiment names
    or, with ``arm``, on that set where it names the main one (``with_arm``). Returns them and the
    named experiments that have no such run."""
    wanted = {name: arm_name(with_arm(load_experiment(name), arm)) for name in names}
    newest: dict[str, Path] = {}
    for path in sorted(out_root.glob("*-[0-9]*/metrics.json")):
        data = json.loads(path.read_text())
        name = data.get("experiment")
        if not data.get("short") and name in wanted and data.get("arm") == wanted[name]:
            newest[name] = path        # sorted by time stamp: the last one wins
    rows: dict[str, float] = {}
    for _, path in sorted(newest.items()):
        rows.update(json.loads(path.read_text())["rows"])
    return rows, [n for n in names if n not in newest]


def run_all(names: list[str], out: Path, short: bool, report: ProgressReport,
            arm: str | None = None, composed: bool = False) -> tuple[dict[str, float], dict[str, str]]:
    """Run every named experiment (on ``arm`` where it names the main set; every node of each in one
    process when ``composed``), going on when one fails. Returns the rows measured and, for each row
    of a failed experiment, the reason."""
    experiments = [with_arm(load_experiment(name), arm) for name in names]   # a bad definition stops at once
    report.total = len(experiments)
    report.total_simulated_s = sum(e.short_duration_s if short else e.duration_s for e in experiments)
    ours: dict[str, float] = {}
    failed: dict[str, str] = {}
    for i, experiment in enumerate(experiments, 1):
        report.start(i, experiment.name, experiment.short_duration_s if short else experiment.duration_s)
        try:
            result = run_experiment(experiment, out, short=short, progress=report.update, composed=composed)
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
    parser.add_argument("--arm", default=None,
                        help=f"run the experiments that simulate {DEFAULT_ARM} on this set instead (e.g. "
                             f"{IDEAL_ARM}, the design-rule arm); the table of the main set shows the newest "
                             f"full runs on {IDEAL_ARM} beside it")
    parser.add_argument("--composed", action="store_true",
                        help="every experiment's nodes in one process (composed_graph, intra-process delivery): "
                             "the same rows, in less time")
    parser.add_argument("experiments", nargs="*", help="only these experiments (default: all)")
    args = parser.parse_args(argv)
    names = args.experiments or list_experiments()
    failed: dict[str, str] = {}
    try:
        if args.arm is not None:
            load_arm_parameters(args.arm)                 # an unknown set stops before anything runs
        if args.table_only:
            ours, absent = latest_rows(args.out, names, args.arm)
            if absent:
                print(f"no full run yet of: {', '.join(absent)}", file=sys.stderr)
        else:
            ours, failed = run_all(names, args.out, args.short, ProgressReport(sys.stderr), args.arm, args.composed)
        ideal = latest_rows(args.out, names, IDEAL_ARM)[0] if args.arm is None else None
        table_dir = args.out / ("reproduction" if args.arm is None else f"reproduction_{Path(args.arm).stem}")
        rows, missing = build_table(ours, load_notes(), table_dir, failed, ideal)
    except (ExperimentError, ParameterError, RuntimeError, FileNotFoundError, TimeoutError) as exc:
        print(f"ddarm_tools reproduce-thesis: error: {exc}", file=sys.stderr)
        return 2
    print(f"{'quantity':58s} {'seed':>9s} {'ours':>9s} {'error':>9s}  {'role':12s} verdict")
    for r in rows:
        print(f"{r.seed.quantity[:58]:58s} {r.seed.seed_value:9.4g} {r.ours:9.4g} {r.error_text:>9s}  "
              f"{r.role.role:12s} {r.verdict}")
    if missing:
        print(f"not measured: {', '.join(missing)}")
    print(f"table: {table_dir / 'thesis.md'}")
    if failed:
        experiments = sorted({reason.split()[1] for reason in failed.values() if reason.startswith("experiment ")})
        print(f"ddarm_tools reproduce-thesis: {len(experiments)} experiment(s) failed: {', '.join(experiments)}",
              file=sys.stderr)
        return 1
    return 0
