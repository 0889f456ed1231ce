"""Run one experiment: graph up, run for the simulated duration, record, stop, analyse.

Leaves ``runs/<name>-<time>/`` with the bag, per-node params and logs, one directory per
analysis (metrics.json, PNGs, report.md), and the run's own metrics.json and report.md.
"""
from __future__ import annotations

import json
import os
import re
import subprocess
import time
from collections.abc import Callable
from dataclasses import dataclass
from datetime import UTC, datetime
from pathlib import Path

from ddarm_description import topics as T
from ddarm_tools.analysis import cli as analysis_cli

from .definition import JOINTS, Analysis, Experiment, ExperimentError, arm_name
from .graph import Graph, executable

PROGRESS_PERIOD_S = 5.0
"""Wall period of the simulator's progress lines in a run (the runner reports at least every 10 s)."""
_PROGRESS_LINE = re.compile(rb"progress: ([0-9.]+) s")
Progress = Callable[[float, float], None]
"""``progress(simulated_s, wall_s)``: called while the simulation runs, with its latest figures."""


@dataclass(frozen=True)
class RunResult:
    run_dir: Path
    bag: Path
    metrics: dict
    rows: dict[str, float]


def _lookup(analyses: dict, row: str, source: str) -> float:
    """A row's value: the analysis's thesis entry for it, or an explicit metric path."""
    label, _, path = source.partition(":")
    value = analyses[label]
    keys = path.split(".") if path else ["thesis", row, "ours"]
    for key in keys:
        if not isinstance(value, dict) or key not in value:
            raise KeyError(source)
        value = value[key]
    return float(value)


def _simulated_s(log: Path) -> float | None:
    """The last simulated time the simulator's log reports, or None."""
    try:
        with open(log, "rb") as f:
            f.seek(max(0, f.seek(0, os.SEEK_END) - 4096))
            found = _PROGRESS_LINE.findall(f.read())
    except OSError:
        return None
    return float(found[-1]) if found else None


def _wait_for_sim(sim, timeout: float, started: float, progress: Progress | None) -> int:
    """Wait for the simulator process to end, reporting its progress once a second."""
    deadline = time.monotonic() + timeout
    while True:
        try:
            return sim.process.wait(1.0)
        except subprocess.TimeoutExpired:
            if time.monotonic() > deadline:
                raise
        if progress is not None:
            simulated = _simulated_s(sim.log)
            if simulated is not None:
                progress(simulated, time.monotonic() - started)


DOMAIN_PRESET = "DDARM_DOMAIN_PRESET"
"""Set to 1 by scripts/env.sh when its caller gave ROS_DOMAIN_ID: runs then use that domain."""


def run_experiment(experiment: Experiment, out_root: Path, short: bool = False,
                   env: dict[str, str] | None = None, timeout_factor: float = 30.0,
                   progress: Progress | None = None, composed: bool = False) -> RunResult:
    """Run ``experiment`` (its short form for CI when ``short``) and analyse its bag. ``composed``:
    every node in one process (``composed_graph``) instead of one process each. Without ``env``
    the run holds a free ROS domain of the shared pool, so two runs at once never see each other's
    traffic, unless the caller chose ROS_DOMAIN_ID (scripts/env.sh marks that DDARM_DOMAIN_PRESET=1)."""
    if env is None and os.environ.get(DOMAIN_PRESET) != "1":
        from ddarm_description.testing import held_domain
        with held_domain() as (_, held_env):
            return run_experiment(experiment, out_root, short, held_env, timeout_factor, progress, composed)
    stamp = datetime.now(UTC).strftime("%Y%m%d-%H%M%S")
    run_dir = out_root / f"{experiment.name}{'-short' if short else ''}-{stamp}"
    run_dir.mkdir(parents=True, exist_ok=False)
    env = dict(env or os.environ, ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST")
    duration = experiment.short_duration_s if short else experiment.duration_s
    arm = arm_name(experiment)
    graph = Graph(run_dir, env)

    # every node's parameters, by fully qualified name
    sections = {T.RECORDER_NODE: {"output_dir": str(run_dir), "bag_name": "bag", "qos_depth": 1000}}
    for joint, params in experiment.servos.items():
        # a servo needs no ROS clock (it answers stamps): without use_sim_time it takes /clock once
        sections[T.SERVO_NODE.format(joint=joint)] = {"arm": arm, "joint": joint, **params}
    if experiment.commander is not None:
        commander = dict(experiment.commander)
        if "reference_file" in commander and not Path(commander["reference_file"]).is_absolute():
            commander["reference_file"] = str(Path(experiment.path).parent / commander["reference_file"])
        # nor does the commander (it reads /clock itself): use_sim_time would add a second /clock reader
        sections[T.COMMANDER_NODE] = {"arm": arm, **commander}
    if experiment.estimator is not None:
        # the estimator reads its sensors' gains and its motors from the simulated arm set
        sections[T.ESTIMATOR_NODE] = {"use_sim_time": True, "arm": arm, **calibration_of(arm),
                                      **experiment.estimator}
    # who must hear tick 0 (servos wait for each tick's estimate and reference; the simulator stops
    # waiting for a joint after lockstep_timeout_s)
    listeners = T.startup_wiring(list(sections))
    sections[T.SIM_NODE] = {"expected_joints": [j for j in JOINTS if j in experiment.servos],
                            "progress_period_s": PROGRESS_PERIOD_S, **listeners, **experiment.sim,
                            "duration_s": duration}
    if composed:
        from ddarm_tools.composed import write_params
        (run_dir / "params").mkdir(parents=True, exist_ok=True)
        params_file = write_params(run_dir / "params" / "graph.yaml", sections)
        flags = ["--exit-with-sim", "--joints", *experiment.servos]
        flags += [] if experiment.estimator is not None else ["--no-estimator"]
        sim = graph.add_command("graph", [str(executable("ddarm_tools", "composed_graph")), *flags, "--ros-args",
                                          "--params-file", str(params_file)])
        first, rest = [], []
    else:
        recorder = graph.add("recorder", "ddarm_tools", "recorder_node", sections[T.RECORDER_NODE])
        rest = [graph.add(f"servo_{joint}", "ddarm_control", "servo_node", sections[T.SERVO_NODE.format(joint=joint)],
                          namespace=f"{T.NAMESPACE}/{joint}") for joint in experiment.servos]
        if T.COMMANDER_NODE in sections:
            rest.append(graph.add("commander", "ddarm_control", "commander_node", sections[T.COMMANDER_NODE]))
        if T.ESTIMATOR_NODE in sections:
            rest.append(graph.add("estimator", "ddarm_torque_estimator", "estimator_node",
                                  sections[T.ESTIMATOR_NODE]))
        first = [recorder]
        sim = graph.add("sim", "ddarm_sim", "sim_node", sections[T.SIM_NODE])
    started = time.monotonic()
    try:
        for node in first + rest:
            graph.start(node)
        graph.start(sim)
        timeout = 120.0 + timeout_factor * duration
        try:
            code = _wait_for_sim(sim, timeout, started, progress)
        except subprocess.TimeoutExpired as exc:
            raise RuntimeError(f"{experiment.name}: the simulation did not finish within {timeout:.0f} s; "
                               f"see {sim.log}") from exc
        if code != 0:
            raise RuntimeError(f"{experiment.name}: {sim.name} exited with {code}; see {sim.log}")
        for node in rest:
            graph.stop(node)
        for node in first:
            if graph.stop(node) != 0:
                raise RuntimeError(f"{experiment.name}: the recorder did not stop cleanly; see {node.log}")
    finally:
        graph.stop_all()
    wall_s = time.monotonic() - started

    bag = run_dir / "bag"
    metrics: dict = {"experiment": experiment.name, "arm": arm, "short": short, "duration_s": duration,
                     "wall_s": wall_s, "analyses": {}}
    counts = bag / "counts.json"
    if counts.exists():
        metrics["recorded_messages"] = json.loads(counts.read_text())
    for analysis in experiment.analyses:
        out = run_dir / analysis.name
        args = [*analysis.args, *_arm_argument(analysis, arm)]
        if analysis.package:
            log = run_dir / "logs" / f"{analysis.name}.log"
            with open(log, "w") as stream:
                code = subprocess.run([str(executable(analysis.package, analysis.command)), "--bag", str(bag),
                                       "--out", str(out), *args], stdout=stream, stderr=subprocess.STDOUT,
                                      env=env).returncode
            where = f"; see {log}"
        else:
            code = analysis_cli.main([analysis.command, "--bag", str(bag), "--out", str(out), *args])
            where = ""
        if code != 0:
            raise RuntimeError(f"{experiment.name}: analysis {analysis.name} failed (exit {code}){where}")
        metrics["analyses"][analysis.name] = json.loads((out / "metrics.json").read_text())
    rows = {}
    for row, source in experiment.rows.items():
        try:
            rows[row] = _lookup(metrics["analyses"], row, source)
        except KeyError:
            raise ExperimentError(f"{experiment.path}: rows.{row}: no value for {source!r} in the analyses' "
                                  f"output") from None
    metrics["rows"] = rows
    (run_dir / "metrics.json").write_text(json.dumps(metrics, indent=2))
    _write_report(experiment, run_dir, metrics)
    return RunResult(run_dir, bag, metrics, rows)


def _arm_argument(analysis: Analysis, arm: str) -> list[str]:
    """``--arm ARM`` for an analysis that models the arm (so it uses the simulated set), unless given."""
    if "--arm" in analysis.args:
        return []
    if analysis.package:
        return ["--arm", arm] if (analysis.package, analysis.command) in ARM_AWARE_TOOLS else []
    from ddarm_tools.analysis.registry import ANALYSES
    return ["--arm", arm] if ANALYSES[analysis.command].needs_arm else []


ARM_AWARE_TOOLS = {("ddarm_tools", "calibrate")}
"""Package executables an experiment may run that take ``--arm``."""


def calibration_of(arm: str) -> dict[str, str]:
    """The estimator's shipped calibration for a shipped arm set (calibration_<arm>.yaml), if any;
    else nothing (the node's default, made on mit_3dof: its gains are relative to the sensors'
    nominal gain, so they nearly hold on a set with other sensor gains; `identify` gives its
    candidate sets, which are files, the base set's calibration for that reason)."""
    from ddarm_torque_estimator.estimator_node import resolve_calibration_path
    name = f"calibration_{arm}.yaml"
    return {"calibration_file": name} if os.sep not in arm and resolve_calibration_path(name).exists() else {}


def _write_report(experiment: Experiment, run_dir: Path, metrics: dict) -> None:
    lines = [f"# Experiment {experiment.name}", "", experiment.description, "",
             f"Source: {experiment.source}. Simulated {metrics['duration_s']:g} s in {metrics['wall_s']:.1f} s wall"
             f"{' (short CI form)' if metrics['short'] else ''}. Bag: `bag/`; node logs: `logs/`.", ""]
    if metrics["rows"]:
        lines += ["| quantity | ours |", "|---|---|"]
        lines += [f"| {row} | {value:.4g} |" for row, value in metrics["rows"].items()]
        lines.append("")
    for analysis in experiment.analyses:
        lines.append(f"- [{analysis.name}]({analysis.name}/report.md)")
    (run_dir / "report.md").write_text("\n".join(lines) + "\n")
