"""Shares of each node's py-spy samples (raw format, idle excluded), and of the whole graph's.

Buckets: ``publish`` (a stack through rclpy's publisher), ``executor`` (the leaf is the spin loop:
rclpy's native take, conversion and dispatch), ``messages`` (building or reading message
objects), ``rclpy other``, ``own`` (everything else: the node's code). Prints ``name: value unit``.
"""
from __future__ import annotations

import sys
from collections import Counter
from pathlib import Path


def bucket(stack: str) -> str:
    frames = stack.split(";")
    if any("publish (rclpy/publisher.py" in f for f in frames):
        return "publish"
    leaf = frames[-1]
    if ("ros_node.py" in leaf and "spin" in leaf) or "executors.py" in leaf or "rclpy/experimental" in leaf:
        return "executor"
    if any("/msg/_" in f for f in frames):
        return "messages"
    if "rclpy/" in leaf:
        return "rclpy other"
    return "own"


def samples(text: str) -> list[tuple[str, int]]:
    """(stack, count) records of py-spy's raw format; a frame name may hold a newline (py-spy names
    some frames by a docstring line), so a record ends at the first line ending in a count."""
    out, pending = [], ""
    for line in text.splitlines():
        pending = f"{pending}\n{line}" if pending else line
        stack, _, n = pending.rpartition(" ")
        if n.isdigit():
            out.append((stack, int(n)))
            pending = ""
    return out


def main() -> None:
    graph: Counter[str] = Counter()
    per_node: dict[str, int] = {}
    for path in sorted(Path(sys.argv[1]).glob("*.txt")):
        counts: Counter[str] = Counter()
        for stack, n in samples(path.read_text()):
            counts[bucket(stack)] += n
        per_node[path.stem] = sum(counts.values())
        graph += counts
        for name, n in counts.most_common():
            print(f"profile_{path.stem}_{name.replace(' ', '_')}: {100 * n / per_node[path.stem]:.0f} %")
    total = sum(graph.values())
    for name, n in graph.most_common():
        print(f"profile_graph_{name.replace(' ', '_')}: {100 * n / total:.0f} %")
    for node, n in sorted(per_node.items(), key=lambda item: -item[1]):
        print(f"profile_graph_share_{node}: {100 * n / total:.0f} %")


if __name__ == "__main__":
    main()
