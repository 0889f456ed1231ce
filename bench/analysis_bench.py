"""Analysis time for a 60 s, 1 kHz bag; prints `name: value unit` lines.

Writes the synthetic demo bag (every topic of docs/INTERFACES.md plus estimator, commander and
drive status: 11 JointState topics, 660 000 messages) to a temporary directory, then times the
reading of all of it and every ddarm-analyze command on it (each command reads its own topics).

Run: PYTHONPATH=ddarm_description:ddarm_tools python bench/analysis_bench.py [--duration-s 60]
"""
from __future__ import annotations

import argparse
import contextlib
import io
import tempfile
import time
from pathlib import Path

from ddarm_tools.analysis import bagio, synthetic
from ddarm_tools.analysis.cli import main

P = synthetic.DemoParameters()


def commands(bag: Path, duration_s: float) -> dict[str, list[str]]:
    force = ",".join(str(f) for f in P.tip_force_n)
    return {
        "step": ["--joint", "joint1"],
        "frequency": ["--joint", "joint2"],
        "open-loop": ["--joint", "joint2"],
        "coupling": ["--active", "joint3", "--passive", "joint1", "--signal", f"{bagio.JOINT_STATES}:velocity"],
        "torque-ripple": ["--joint", "joint3"],
        "tip-profile": [],
        "stiffness": ["--force", force, "--load-start", str(P.load_start_fraction * duration_s),
                      "--positions", bagio.TRUE_JOINT_STATES],
        "motor-constant": ["--joint", "joint2"],
        "temperatures": [],
    }


def bench(duration_s: float) -> None:
    with tempfile.TemporaryDirectory() as tmp:
        start = time.perf_counter()
        bag = synthetic.write_demo_bag(Path(tmp) / "bench", duration_s=duration_s).parent
        print(f"bag write (not analysis): {time.perf_counter() - start:.2f} s")
        size = sum(f.stat().st_size for f in bag.glob("*.mcap"))
        print(f"bag size: {size / 1e6:.1f} MB")
        topics = [bagio.JOINT_STATES, bagio.TRUE_JOINT_STATES, bagio.REFERENCES, bagio.TORQUE_ESTIMATES,
                  bagio.DRIVE_STATUS, bagio.PHASE_CURRENTS] + [bagio.current_command_topic(j) for j in synthetic.JOINTS]
        start = time.perf_counter()
        data = bagio.read_bag(bag, topics, progress=False)
        elapsed = time.perf_counter() - start
        messages = sum(s.time_s.size for s in data.values())
        print(f"read all {len(topics)} topics: {elapsed:.2f} s")
        print(f"read rate: {messages / elapsed / 1e3:.0f} kmsg/s")
        total = 0.0
        for name, argv in commands(bag, duration_s).items():
            start = time.perf_counter()
            with contextlib.redirect_stdout(io.StringIO()):
                status = main([name, "--bag", str(bag), "--out", str(Path(tmp) / name)] + argv)
            if status != 0:
                raise SystemExit(f"{name} failed")
            elapsed = time.perf_counter() - start
            total += elapsed
            print(f"{name}: {elapsed:.2f} s")
        print(f"all commands: {total:.2f} s")


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--duration-s", type=float, default=60.0, help="simulated length of the bag (s)")
    bench(parser.parse_args().duration_s)
