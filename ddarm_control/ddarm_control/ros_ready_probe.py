"""Readiness probe of ``scripts/bringup.sh``: wait over DDS until every named topic has a publisher
and every named node exists, while the started processes stay alive (a node that dies at start-up
fails the probe at once instead of after the timeout).

    python -m ddarm_control.ros_ready_probe --timeout 60 --pids 123 124 \
        --publisher /clock /ddarm/joint1/current_command/stamped --node /ddarm_recorder

Exit status 0 when everything is up, 1 on timeout (the missing items are printed), 3 when a
process died. Discovery takes 0.2-4 s here (docs/RUNTIME_NOTES.md §4), so this polls instead of sleeping.
"""
from __future__ import annotations

import argparse
import os
import sys
import time

import rclpy
from rclpy.node import Node

POLL_S = 0.1


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    # a zombie (exited, not yet reaped by the starting shell) is not alive
    try:
        with open(f"/proc/{pid}/stat") as f:
            return f.read().rsplit(")", 1)[1].split()[0] != "Z"
    except OSError:
        return False


def missing(node: Node, publishers: list[str], nodes: list[str]) -> list[str]:
    out = [f"publisher on {t}" for t in publishers if node.count_publishers(t) == 0]
    present = {(ns.rstrip("/") + "/" + name) for name, ns in node.get_node_names_and_namespaces()}
    out += [f"node {n}" for n in nodes if n not in present]
    return out


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--publisher", nargs="*", default=[], help="topics that must have a publisher")
    ap.add_argument("--node", nargs="*", default=[], help="fully qualified node names that must exist")
    ap.add_argument("--pids", nargs="*", type=int, default=[], help="processes that must stay alive")
    ap.add_argument("--timeout", type=float, default=60.0, help="seconds (wall)")
    args = ap.parse_args(argv)
    rclpy.init(args=[])
    node = Node("ddarm_ready_probe")
    t0 = time.monotonic()
    try:
        while True:
            dead = [p for p in args.pids if not _alive(p)]
            if dead:
                print(f"ready_probe: process {dead} exited during start-up", file=sys.stderr)
                return 3
            left = missing(node, args.publisher, args.node)
            if not left:
                print(f"ready_probe: all up after {time.monotonic() - t0:.1f} s")
                return 0
            if time.monotonic() - t0 > args.timeout:
                print(f"ready_probe: still missing after {args.timeout:g} s: {', '.join(left)}", file=sys.stderr)
                return 1
            time.sleep(POLL_S)
    finally:
        node.destroy_node()
        rclpy.shutdown()


if __name__ == "__main__":
    raise SystemExit(main())
