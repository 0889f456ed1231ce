"""The composed graph's parameters (pure: no rclpy). The process itself: ``composed_node``.

``ros2 run ddarm_tools composed_graph``: the whole graph in one process, on one executor, as a
ROS 2 component container hosts nodes (rclpy has no containers: this is its equivalent for ddarm).

    composed_graph [--joints joint1 joint2 joint3] [--no-estimator] [--no-recorder] [--exit-with-sim]
                   --ros-args --params-file graph.yaml

The nodes are the same classes as the separate executables (the simulator, one servo per joint in
``/ddarm/<joint>``, the commander, the estimator, the recorder), with the same topics and the same
lockstep: only the DDS hops between processes are gone. Their parameters come from one params
file with a section per node's fully qualified name (``/ddarm/sim``, ``/ddarm/joint2/servo``, ...),
as ``ros2 run`` takes them; ``write_params`` writes one. The simulator's loop drives the executor;
with ``--exit-with-sim`` the process ends when the simulation reaches its ``duration_s`` (the
recorder's bag is finalised first), otherwise on SIGINT/SIGTERM like any node.
"""
from __future__ import annotations

import shlex
import sys
from pathlib import Path
from typing import Any

import yaml

from ddarm_description import topics as T


def servo_node_name(joint: str) -> str:
    return T.SERVO_NODE.format(joint=joint)


def write_params(path: Path, sections: dict[str, dict[str, Any]]) -> Path:
    """One params file for the composed graph: ``{fully qualified node name: {parameter: value}}``."""
    path.write_text(yaml.safe_dump({node: {"ros__parameters": params} for node, params in sections.items()},
                                   sort_keys=False))
    return path


def _value(text: str) -> Any:
    return yaml.safe_load(text)


def sections_from_args(**node_args: str) -> dict[str, dict[str, Any]]:
    """Sections from ``-p name:=value`` words per node (the words of scripts/bringup.sh's
    ``DDARM_*_ARGS``); ``servo`` words go to every servo's section as ``servo:<joint>``."""
    sections: dict[str, dict[str, Any]] = {}
    for node, words in node_args.items():
        items = shlex.split(words or "")
        params: dict[str, Any] = {}
        for i, word in enumerate(items):
            if word == "-p" and i + 1 < len(items):
                name, _, value = items[i + 1].partition(":=")
                params[name] = _value(value)
        sections[node] = params
    return sections


def bringup_sections(env: dict[str, str]) -> dict[str, dict[str, Any]]:
    """The composed graph's sections from scripts/bringup.sh's environment (``DDARM_*_ARGS``,
    ``DDARM_SERVO_MODE``, ``DDARM_JOINTS``, ``DDARM_RECORD``, ``DDARM_ESTIMATOR``, ``DDARM_RUN_DIR``),
    with what bringup.sh gives the separate processes: sim time on for the estimator, the servos' mode, who must hear
    tick 0."""
    joints = env.get("DDARM_JOINTS", " ".join(T.JOINT_NAMES)).split()
    given = sections_from_args(sim=env.get("DDARM_SIM_ARGS", ""), servo=env.get("DDARM_SERVO_ARGS", ""),
                               commander=env.get("DDARM_COMMANDER_ARGS", ""),
                               recorder=env.get("DDARM_RECORDER_ARGS", ""))
    present = [T.COMMANDER_NODE]
    sections = {T.COMMANDER_NODE: dict(given["commander"])}
    for joint in joints:
        sections[servo_node_name(joint)] = {"joint": joint,
                                            "mode": env.get("DDARM_SERVO_MODE", "position_accel"), **given["servo"]}
    if env.get("DDARM_ESTIMATOR", "1") == "1":
        sections[T.ESTIMATOR_NODE] = {"use_sim_time": True}
        present.append(T.ESTIMATOR_NODE)
    if env.get("DDARM_RECORD", "1") == "1":
        sections[T.RECORDER_NODE] = {"output_dir": str(Path(env.get("DDARM_RUN_DIR", "runs/current")) / "bags"),
                                     **given["recorder"]}
        present.append(T.RECORDER_NODE)
    sections[T.SIM_NODE] = {**T.startup_wiring(present), **given["sim"]}
    return sections


def main(argv: list[str] | None = None) -> int:
    """``python -m ddarm_tools.composed bringup-params FILE``: scripts/bringup.sh's params file."""
    import os
    argv = sys.argv[1:] if argv is None else argv
    if len(argv) != 2 or argv[0] != "bringup-params":
        print("usage: python -m ddarm_tools.composed bringup-params FILE", file=sys.stderr)
        return 2
    print(write_params(Path(argv[1]), bringup_sections(dict(os.environ))))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
