"""Experiment definitions (``ddarm_tools/config/experiments/<name>.yaml``), validated.

A definition names the ROS parameters of every node it starts (sim, servos per joint,
commander, estimator), the simulated duration (and a shorter one for CI), the analyses to run on
the bag (subcommands of ``ddarm-analyze``, or another package's bag tool, with their arguments)
and which metric of which analysis answers which row of the thesis seed-value table.
"""
from __future__ import annotations

import argparse
import difflib
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

from ddarm_description.parameters import parameter_specs
from ddarm_description.paths import config_dir as _description_config

JOINTS = ("joint1", "joint2", "joint3")
ROS_PARAMETERS = {"use_sim_time"}
"""Parameters every ROS node has besides its declared ones."""


def node_parameters() -> dict[str, type]:
    """The declared parameters of each node a definition configures (the same dataclasses the
    nodes declare), so a definition is checked against what the node will accept."""
    from ddarm_control.commander import CommanderParameters
    from ddarm_control.params import ServoNodeParameters
    from ddarm_sim.parameters import SimNodeParameters
    from ddarm_torque_estimator.parameters import EstimatorParameters
    return {"sim": SimNodeParameters, "servos": ServoNodeParameters, "commander": CommanderParameters,
            "estimator": EstimatorParameters}


def _check_parameters(path: Path, where: str, values: dict[str, Any], declared: type) -> None:
    """Every key of ``values`` is a declared parameter of the node, with a value its declaration accepts."""
    specs = {s.name: s for s in parameter_specs(declared)}
    for key, value in values.items():
        if key in ROS_PARAMETERS:
            continue
        if key not in specs:
            close = difflib.get_close_matches(key, specs, n=1)
            hint = f" (did you mean {close[0]!r}?)" if close else ""
            raise ExperimentError(f"{path}: {where}.{key}: not a parameter of this node{hint}")
        reason = specs[key].check(tuple(value) if isinstance(value, list) else value)
        if reason:
            raise ExperimentError(f"{path}: {where}.{key}: {reason}")


class _ArgumentError(Exception):
    pass


class _Parser(argparse.ArgumentParser):
    def error(self, message: str):     # argparse would exit the process
        raise _ArgumentError(message)


def _check_analysis(path: Path, where: str, analysis: Analysis) -> None:
    """A ddarm-analyze analysis is registered and accepts its arguments (another package's tool is
    checked when it runs)."""
    if analysis.package:
        return
    from ddarm_tools.analysis.cli import add_common_arguments
    from ddarm_tools.analysis.registry import ANALYSES
    if analysis.command not in ANALYSES:
        raise ExperimentError(f"{path}: {where}.command: unknown analysis {analysis.command!r} "
                              f"(known: {', '.join(ANALYSES)})")
    parser = _Parser(prog=analysis.command, add_help=False)
    add_common_arguments(parser, ANALYSES[analysis.command])
    try:
        parser.parse_args(["--bag", "bag", "--out", "out", *analysis.args])
    except _ArgumentError as exc:
        raise ExperimentError(f"{path}: {where}.args: {exc}") from None


class ExperimentError(ValueError):
    """A malformed or unknown experiment definition; the message names the file and field."""


@dataclass(frozen=True)
class Analysis:
    command: str                      # ddarm-analyze subcommand, or an executable of ``package``
    args: tuple[str, ...] = ()
    label: str = ""                   # output subdirectory (default: the command)
    package: str = ""
    """Empty: ``command`` is a ddarm-analyze subcommand. Otherwise an installed executable of that
    package taking ``--bag BAG --out DIR`` and writing DIR/metrics.json as ddarm-analyze does (e.g.
    ddarm_tools' ``calibrate``); it runs as its own process."""

    @property
    def name(self) -> str:
        return self.label or self.command


@dataclass(frozen=True)
class Experiment:
    name: str
    description: str
    source: str
    duration_s: float
    short_duration_s: float
    sim: dict[str, Any]
    servos: dict[str, dict[str, Any]]
    commander: dict[str, Any] | None
    estimator: dict[str, Any] | None
    analyses: tuple[Analysis, ...]
    rows: dict[str, str] = field(default_factory=dict)
    """seed row id -> "<analysis>" (the analysis's own value for that thesis row, in seed units)
    or "<analysis>:<dotted.metric.path>" (a metric of that analysis, already in the row's unit)."""
    path: str = ""


def experiments_dir() -> Path:
    here = Path(__file__).resolve().parents[2] / "config" / "experiments"
    if here.is_dir():
        return here
    from ament_index_python.packages import get_package_share_directory
    return Path(get_package_share_directory("ddarm_tools")) / "config" / "experiments"


def list_experiments() -> list[str]:
    return sorted(p.stem for p in experiments_dir().glob("*.yaml"))


def _mapping(value: Any, where: str) -> dict[str, Any]:
    if value is None:
        return {}
    if not isinstance(value, dict):
        raise ExperimentError(f"{where}: must be a mapping, got {value!r}")
    return value


def load_experiment(name_or_path: str | Path) -> Experiment:
    path = Path(name_or_path)
    if path.suffix not in (".yaml", ".yml"):
        path = experiments_dir() / f"{name_or_path}.yaml"
        if not path.exists():
            raise ExperimentError(f"unknown experiment {name_or_path!r} (known: {', '.join(list_experiments())})")
    try:
        data = yaml.safe_load(path.read_text())
    except (OSError, yaml.YAMLError) as exc:
        raise ExperimentError(f"{path}: cannot read: {exc}") from exc
    if not isinstance(data, dict):
        raise ExperimentError(f"{path}: top level must be a mapping")
    allowed = {"name", "description", "source", "duration_s", "short_duration_s", "sim", "servos", "commander",
               "estimator", "analyses", "rows"}
    unknown = sorted(set(data) - allowed)
    if unknown:
        raise ExperimentError(f"{path}: unknown field {unknown[0]!r}")
    durations = []
    for key in ("duration_s", "short_duration_s"):
        value = data.get(key, data.get("duration_s"))
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value) or value <= 0:
            raise ExperimentError(f"{path}: {key} must be a positive number of seconds, got {value!r}")
        durations.append(float(value))
    servos = _mapping(data.get("servos"), f"{path}: servos")
    for joint, params in servos.items():
        if joint not in JOINTS:
            raise ExperimentError(f"{path}: servos: unknown joint {joint!r} (joints: {', '.join(JOINTS)})")
        _mapping(params, f"{path}: servos.{joint}")
    analyses = []
    for i, item in enumerate(data.get("analyses") or []):
        item = _mapping(item, f"{path}: analyses[{i}]")
        if not isinstance(item.get("command"), str):
            raise ExperimentError(f"{path}: analyses[{i}].command must be a ddarm-analyze subcommand")
        args = item.get("args", [])
        if not isinstance(args, list):
            raise ExperimentError(f"{path}: analyses[{i}].args must be a list")
        package = item.get("package", "")
        if not isinstance(package, str) or (package and not package.startswith("ddarm_")):
            raise ExperimentError(f"{path}: analyses[{i}].package must name a ddarm package, got {package!r}")
        analyses.append(Analysis(item["command"], tuple(str(a) for a in args), str(item.get("label", "")), package))
        _check_analysis(path, f"analyses[{i}]", analyses[-1])
    declared = node_parameters()
    _check_parameters(path, "sim", _mapping(data.get("sim"), f"{path}: sim"), declared["sim"])
    for joint, params in servos.items():
        _check_parameters(path, f"servos.{joint}", params or {}, declared["servos"])
    for section in ("commander", "estimator"):
        if section in data:
            _check_parameters(path, section, _mapping(data[section], f"{path}: {section}"), declared[section])
    rows = _mapping(data.get("rows"), f"{path}: rows")
    labels = {a.name for a in analyses}
    for row, metric in rows.items():
        if not isinstance(metric, str) or metric.split(":")[0] not in labels:
            raise ExperimentError(f"{path}: rows.{row} must name a listed analysis ('<analysis>' or "
                                  f"'<analysis>:<metric.path>'), got {metric!r}")
    return Experiment(
        name=str(data.get("name", path.stem)), description=str(data.get("description", "")),
        source=str(data.get("source", "")), duration_s=durations[0], short_duration_s=durations[1],
        sim=_mapping(data.get("sim"), f"{path}: sim"), servos={j: dict(p or {}) for j, p in servos.items()},
        commander=_mapping(data["commander"], f"{path}: commander") if "commander" in data else None,
        estimator=_mapping(data["estimator"], f"{path}: estimator") if "estimator" in data else None,
        analyses=tuple(analyses), rows=dict(rows), path=str(path))


def arm_name(experiment: Experiment) -> str:
    """The parameter set the experiment simulates (so analyses use the same model)."""
    arm = experiment.sim.get("arm", "mit_3dof")
    if not (Path(str(arm)).suffix in (".yaml", ".yml") or (_description_config() / f"{arm}.yaml").exists()):
        raise ExperimentError(f"{experiment.path}: sim.arm {arm!r} is not a known parameter set")
    return str(arm)
