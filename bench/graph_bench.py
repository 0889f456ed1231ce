"""Benchmark of the whole graph. Prints ``name: value unit`` lines.

1. floor: rclpy Float64 ping-pong between two processes (EventsExecutor), measured in this run;
2. ``graph_full_separate``: simulator, three servos, estimator, commander and recorder, each its
   own process (scripts/bringup.sh), lockstep, 1 kHz control, default physics, the commander's
   sine on every joint (the arm moving): real-time factor and the simulator's tick percentiles;
3. ``graph_full_composed``: the same nodes in one process (``DDARM_COMPOSED=1``, composed_graph),
   their messages to each other delivered in the process (ddarm_tools.ros_intra_process); and
   ``graph_full_composed_dds``: the same with ``DDARM_INTRA_PROCESS=0`` (every message through DDS),
   run right after it;
4. ``graph_full_separate_loaded_ratio``: (2) with one core kept busy by a CPU hog this benchmark
   starts, divided by (2) unloaded;
5. ``graph_full_realtime``: (2) in real-time mode (``mode:=realtime``): the share of ticks whose
   every servo command answered that tick before the next one was integrated; and
   ``graph_full_composed_realtime``: the same of (3).

    source scripts/env.sh && python -m ddarm_description.testing python bench/graph_bench.py \
        [--sim-seconds 5] [--realtime-seconds 60]
"""
from __future__ import annotations

import argparse
import os
import re
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from ddarm_description.ros_node import QOS

ROOT = Path(__file__).resolve().parents[1]
SINE = "-p profile:=sine -p start:=immediate -p amplitude:=[0.3,0.3,0.3] -p frequency_hz:=0.5 -p duration_s:=100000.0"
ECHO = """
import rclpy
from rclpy.experimental import EventsExecutor
from std_msgs.msg import Float64
from ddarm_description.ros_node import QOS
rclpy.init()
n = rclpy.create_node("bench_echo")
pub = n.create_publisher(Float64, "/bench/pong", QOS)
n.create_subscription(Float64, "/bench/ping", lambda m: pub.publish(m), QOS)
ex = EventsExecutor(); ex.add_node(n)
try:
    while rclpy.ok():
        ex.spin_once(timeout_sec=0.1)
except Exception:
    pass
"""


def ping_pong(round_trips: int) -> dict[str, float]:
    import rclpy
    from rclpy.experimental import EventsExecutor
    from std_msgs.msg import Float64
    echo = subprocess.Popen([sys.executable, "-c", ECHO])
    rclpy.init()
    node = rclpy.create_node("bench_ping")
    got = []
    pub = node.create_publisher(Float64, "/bench/ping", QOS)
    node.create_subscription(Float64, "/bench/pong", lambda m: got.append(m.data), QOS)
    ex = EventsExecutor()
    ex.add_node(node)
    try:
        deadline = time.monotonic() + 30.0
        while not (pub.get_subscription_count() and node.count_publishers("/bench/pong")):
            ex.spin_once(timeout_sec=0.05)
            assert time.monotonic() < deadline, "echo process not discovered"
        rtts = []
        for i in range(round_trips + 100):
            t0 = time.perf_counter()
            pub.publish(Float64(data=float(i)))
            while not got or got[-1] != float(i):
                ex.spin_once(timeout_sec=1.0)
            if i >= 100:                    # the first 100 warm up the path
                rtts.append(time.perf_counter() - t0)
        r = np.array(rtts)
        return {"median": float(np.median(r)), "p99": float(np.percentile(r, 99)), "rate": len(r) / r.sum()}
    finally:
        ex.shutdown()
        node.destroy_node()
        rclpy.shutdown()
        echo.terminate()
        echo.wait()


def graph_run(sim_seconds: float, composed: bool = False, hog: bool = False, realtime: bool = False,
              intra_process: bool = True) -> dict:
    """One full graph run via scripts/bringup.sh; the figures from the simulator's log."""
    run_dir = Path(tempfile.mkdtemp(prefix="ddarm_graph_bench_"))
    sim_args = f"-p duration_s:={sim_seconds}" + (" -p mode:=realtime" if realtime else "")
    env = dict(os.environ, DDARM_RUN_DIR=str(run_dir), DDARM_SIM_ARGS=sim_args, DDARM_COMMANDER_ARGS=SINE,
               DDARM_COMPOSED="1" if composed else "0", DDARM_INTRA_PROCESS="1" if intra_process else "0")
    log = run_dir / ("graph.log" if composed else "sim.log")
    hogs = [subprocess.Popen([sys.executable, "-c", "while True: pass"])] if hog else []
    try:
        subprocess.run(["bash", str(ROOT / "scripts/bringup.sh")], env=env, check=True, capture_output=True)
        deadline = time.monotonic() + 120.0 + 40.0 * sim_seconds
        final = "real time:" if realtime else "lockstep tick wall time"
        while final not in log.read_text():
            assert time.monotonic() < deadline, log.read_text()[-3000:]
            time.sleep(0.2)
    finally:
        for h in hogs:
            h.kill()
        subprocess.run(["bash", str(ROOT / "scripts/stop.sh")], env=env, capture_output=True)
    text = log.read_text()
    stamps = re.findall(r"\[INFO\] \[(\d+\.\d+)\] \[ddarm\.sim\]: (sim running|reached duration_s)", text)
    wall = float(stamps[1][0]) - float(stamps[0][0]) if len(stamps) == 2 else float("nan")
    out = {"rtf": sim_seconds / wall}
    m = re.search(r"p50 ([\d.]+) ms, p90 ([\d.]+) ms, p99 ([\d.]+) ms, max ([\d.]+) ms", text)
    if m:
        out.update(p50=float(m.group(1)), p90=float(m.group(2)), p99=float(m.group(3)), max=float(m.group(4)))
    m = re.search(r"real time: (\d+) of (\d+) ticks", text)
    if m:
        out["in_time"] = int(m.group(1)) / int(m.group(2))
    return out


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--sim-seconds", type=float, default=5.0)
    ap.add_argument("--realtime-seconds", type=float, default=60.0)
    ap.add_argument("--round-trips", type=int, default=2000)
    args = ap.parse_args()
    pp = ping_pong(args.round_trips)
    print(f"pingpong_two_process_median_rtt: {pp['median'] * 1e6:.0f} us")
    print(f"pingpong_two_process_p99_rtt: {pp['p99'] * 1e6:.0f} us")
    separate = graph_run(args.sim_seconds)
    print(f"graph_full_separate_real_time_factor: {separate['rtf']:.3f} x")
    for q in ("p50", "p90", "p99", "max"):
        print(f"graph_full_separate_tick_wall_{q}: {separate[q]:.3f} ms")
    composed = graph_run(args.sim_seconds, composed=True)
    print(f"graph_full_composed_real_time_factor: {composed['rtf']:.3f} x")
    print(f"graph_full_composed_tick_wall_p50: {composed['p50']:.3f} ms")
    dds = graph_run(args.sim_seconds, composed=True, intra_process=False)
    print(f"graph_full_composed_dds_real_time_factor: {dds['rtf']:.3f} x (every message through DDS)")
    print(f"graph_full_composed_intra_process_gain: {composed['rtf'] / dds['rtf']:.3f} ratio")
    loaded = graph_run(args.sim_seconds, hog=True)
    print(f"graph_full_separate_loaded_real_time_factor: {loaded['rtf']:.3f} x (one CPU hog)")
    print(f"graph_full_separate_loaded_ratio: {loaded['rtf'] / separate['rtf']:.3f} ratio")
    realtime = graph_run(args.realtime_seconds, realtime=True)
    print(f"graph_full_realtime_commands_in_time: {100 * realtime['in_time']:.2f} % of ticks "
          f"({args.realtime_seconds:g} s)")
    realtime = graph_run(args.realtime_seconds, composed=True, realtime=True)
    print(f"graph_full_composed_realtime_commands_in_time: {100 * realtime['in_time']:.2f} % of ticks "
          f"({args.realtime_seconds:g} s)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
