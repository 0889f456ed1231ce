"""Benchmark of the control graph (issue 4). Prints ``name: value unit`` lines.

1. floor: rclpy Float64 ping-pong between two processes (EventsExecutor), measured in this run;
2. the full graph — sim + 3 servos + commander, separate processes (scripts/bringup.sh), lockstep,
   1 kHz — real-time factor and the simulator's per-tick wall-time percentiles (its own log line);
3. the same nodes composed in one process on one EventsExecutor.

    source scripts/env.sh && python -m ddarm_description.testing python bench/graph_bench.py [--sim-seconds 3]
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

ROOT = Path(__file__).resolve().parents[1]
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

    from ddarm_description.ros_node import QOS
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


def separate_processes(sim_seconds: float) -> dict[str, float]:
    run_dir = Path(tempfile.mkdtemp(prefix="ddarm_graph_bench_"))
    env = dict(os.environ, DDARM_RUN_DIR=str(run_dir), DDARM_RECORD="0", DDARM_ESTIMATOR="0",
               DDARM_SIM_ARGS=f"-p duration_s:={sim_seconds}", DDARM_SERVO_ARGS="-p mode:=position_accel")
    subprocess.run(["bash", str(ROOT / "scripts/bringup.sh")], env=env, check=True, capture_output=True)
    log = run_dir / "sim.log"
    try:
        deadline = time.monotonic() + 60.0 + 20.0 * sim_seconds
        while "lockstep tick wall time" not in log.read_text():
            assert time.monotonic() < deadline, log.read_text()
            time.sleep(0.2)
    finally:
        subprocess.run(["bash", str(ROOT / "scripts/stop.sh")], env=env, check=True, capture_output=True)
    text = log.read_text()
    stamps = re.findall(r"\[INFO\] \[(\d+\.\d+)\] \[ddarm\.sim\]: (sim running|reached duration_s)", text)
    wall = float(stamps[1][0]) - float(stamps[0][0]) if len(stamps) == 2 else float("nan")
    m = re.search(r"p50 ([\d.]+) ms, p90 ([\d.]+) ms, p99 ([\d.]+) ms, max ([\d.]+) ms", text)
    return {"rtf": sim_seconds / wall, "p50": float(m.group(1)), "p90": float(m.group(2)),
            "p99": float(m.group(3)), "max": float(m.group(4))}


def one_process(sim_seconds: float) -> dict[str, float]:
    import rclpy
    from rclpy.experimental import EventsExecutor
    from rclpy.parameter import Parameter

    from ddarm_control.commander_node import CommanderNode
    from ddarm_control.servo_node import ServoNode
    from ddarm_sim.sim_node import SimNode
    rclpy.init(args=["--ros-args", "-p", f"duration_s:={sim_seconds}"])
    ex = EventsExecutor()
    servos = [ServoNode(namespace=f"/ddarm/{j}", parameter_overrides=[Parameter("joint", value=j),
                                                                      Parameter("mode", value="position_accel")])
              for j in ("joint1", "joint2", "joint3")]
    nodes = [CommanderNode(), *servos]
    sim = SimNode()
    for n in (*nodes, sim):
        ex.add_node(n)
    try:
        # the same start-up gates as separate processes: commander, then servos, then the sim
        deadline = time.monotonic() + 30.0
        while not all(s.pub_stamped for s in servos):
            ex.spin_once(timeout_sec=0.05)
            assert time.monotonic() < deadline, "composed nodes not ready"
        sim.wait_for_servos(ex)
        sim._rt_start = time.monotonic()
        ticks = []
        t0 = time.perf_counter()
        while not sim.finished:
            t = time.perf_counter()
            sim.step(ex)
            ticks.append(time.perf_counter() - t)
        wall = time.perf_counter() - t0
    finally:
        for n in (*nodes, sim):
            n.destroy_node()
        rclpy.shutdown()
    w = np.array(ticks) * 1e3
    return {"rtf": sim_seconds / wall, "p50": float(np.median(w)), "p90": float(np.percentile(w, 90)),
            "p99": float(np.percentile(w, 99)), "max": float(w.max())}


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--sim-seconds", type=float, default=3.0)
    ap.add_argument("--round-trips", type=int, default=2000)
    args = ap.parse_args()
    pp = ping_pong(args.round_trips)
    print(f"pingpong_two_process_median_rtt: {pp['median'] * 1e6:.0f} us")
    print(f"pingpong_two_process_p99_rtt: {pp['p99'] * 1e6:.0f} us")
    print(f"pingpong_two_process_rate: {pp['rate']:.0f} round_trips/s")
    for name, result in (("graph_separate_processes", separate_processes(args.sim_seconds)),
                         ("graph_one_process", one_process(args.sim_seconds))):
        print(f"{name}_real_time_factor: {result['rtf']:.3f} x")
        for q in ("p50", "p90", "p99", "max"):
            print(f"{name}_tick_latency_{q}: {result[q]:.3f} ms")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
