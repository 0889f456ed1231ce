"""Where the separate-process graph's CPU goes: each node's CPU time per tick (every thread of its
process, user and system, from ``/proc/<pid>/stat``) over a window of the lockstep run with the
commander's sine on every joint, and how busy the machine was. Prints ``name: value unit`` lines.
Not part of bench/run.sh (graph_bench.py gives the speed; this says what it is spent on).

    source scripts/env.sh && python -m ddarm_description.testing python bench/graph_cpu.py [--window-s 4]
"""
from __future__ import annotations

import argparse
import os
import re
import subprocess
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SINE = "-p profile:=sine -p start:=immediate -p amplitude:=[0.3,0.3,0.3] -p frequency_hz:=0.5 -p duration_s:=100000.0"
CLOCK_TICKS = os.sysconf("SC_CLK_TCK")


def process_cpu_s(pid: int) -> float:
    fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / CLOCK_TICKS       # utime, stime


def machine_busy_idle() -> tuple[int, int]:
    values = [int(v) for v in Path("/proc/stat").read_text().split("\n", 1)[0].split()[1:]]
    idle = values[3] + values[4]                                      # idle, iowait
    return sum(values) - idle, idle


def simulated_s(log: Path) -> list[tuple[float, float]]:
    """(wall stamp, simulated seconds) of the simulator's progress lines."""
    return [(float(w), float(s)) for w, s in re.findall(r"\[INFO\] \[(\d+\.\d+)\] \[ddarm\.sim\]: [^\n]*?([\d.]+) s"
                                                        r"(?: of [\d.]+ s)? simulated", log.read_text())]


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--window-s", type=float, default=4.0)
    args = ap.parse_args()
    run_dir = Path(tempfile.mkdtemp(prefix="ddarm_graph_cpu_"))
    env = dict(os.environ, DDARM_RUN_DIR=str(run_dir), DDARM_COMMANDER_ARGS=SINE,
               DDARM_SIM_ARGS=f"-p duration_s:={2 * args.window_s + 4} -p progress_period_s:=0.2")
    try:
        subprocess.run(["bash", str(ROOT / "scripts/bringup.sh")], env=env, check=True, capture_output=True)
        pids = {p.stem: int(p.read_text()) for p in run_dir.glob("*.pid")}
        time.sleep(2.0)
        start_wall, start_cpu, start_machine = time.time(), {n: process_cpu_s(p) for n, p in pids.items()}, \
            machine_busy_idle()
        time.sleep(args.window_s)
        end_wall, end_cpu, end_machine = time.time(), {n: process_cpu_s(p) for n, p in pids.items()}, \
            machine_busy_idle()
        time.sleep(1.0)
    finally:
        subprocess.run(["bash", str(ROOT / "scripts/stop.sh")], env=env, capture_output=True)
    progress = simulated_s(run_dir / "sim.log")

    def simulated_at(wall: float) -> float:
        before = [s for w, s in progress if w <= wall]
        after = [(w, s) for w, s in progress if w > wall]
        return before[-1] if before else after[0][1]
    ticks = (simulated_at(end_wall) - simulated_at(start_wall)) * 1000.0
    if ticks <= 0:
        raise RuntimeError(f"no simulated progress in the window: {run_dir / 'sim.log'}")
    total = 0.0
    for name in sorted(pids, key=lambda n: start_cpu[n] - end_cpu[n]):
        used = end_cpu[name] - start_cpu[name]
        total += used
        print(f"graph_cpu_{name}_per_tick: {1e3 * used / ticks:.3f} ms")
    print(f"graph_cpu_total_per_tick: {1e3 * total / ticks:.3f} ms ({ticks:.0f} ticks in {args.window_s:g} s)")
    busy = end_machine[0] - start_machine[0]
    print(f"graph_cpu_machine_busy: {100 * busy / (busy + end_machine[1] - start_machine[1]):.0f} %")
    print(f"graph_cpu_wall_per_tick: {1e3 * (end_wall - start_wall) / ticks:.3f} ms")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
