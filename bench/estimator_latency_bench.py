"""Torque estimator: core throughput as the node uses it, and end-to-end latency through the node.

Prints ``name: value unit`` lines. Run from the repo root after ``bash scripts/setup.sh``:
    source scripts/env.sh && python bench/estimator_latency_bench.py

- core: estimates per second of ``TorqueEstimator.estimate`` for one sample per call (what the node
  does per joint and tick) and for a block of samples;
- end to end: the installed ``estimator_node`` (3 joints, the shipped calibration) in its own
  process; this process publishes ``/ddarm/joint_states`` and ``/ddarm/phase_currents`` of a tick,
  waits for ``/ddarm/torque_estimates`` with that stamp (lockstep, as a torque-mode servo waits),
  then sends the next tick. Latency = last phase-current publication -> estimate received here, so
  it includes one DDS hop back; the node's own processing time is read from its status.
"""
from __future__ import annotations

import argparse
import math
import os
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

from ddarm_description.testing import held_domain

ROOT = Path(__file__).resolve().parents[1]
NODE_EXE = ROOT / "install/ddarm_torque_estimator/lib/ddarm_torque_estimator/estimator_node"
JOINTS = ("joint1", "joint2", "joint3")


def core_rates(block: int) -> tuple[float, float]:
    from ddarm_description.motors import load_catalogue
    from ddarm_torque_estimator.estimator import TorqueEstimator, load_calibrations

    cal = load_calibrations(ROOT / "ddarm_torque_estimator/config/calibration_mit_3dof.yaml")["joint2"]
    est = TorqueEstimator(cal, load_catalogue().sensors)
    rng = np.random.default_rng(0)
    theta = rng.uniform(0.4, 2.7, block)
    counts = np.round(2048 + 400 * np.sin(-9 * theta[:, None] + np.array([0, 2, 4]) * math.pi / 3))

    def rate(fn, per_call: int) -> float:
        best = 0.0
        for _ in range(5):        # best of five: least disturbed by other jobs on the machine
            calls, start = 0, time.perf_counter()
            while time.perf_counter() - start < 0.2:
                fn()
                calls += 1
            best = max(best, calls * per_call / (time.perf_counter() - start))
        return best

    one_counts, one_theta = counts[0], np.asarray(theta[0])
    return rate(lambda: est.estimate(one_counts, one_theta), 1), rate(lambda: est.estimate(counts, theta), block)


def end_to_end(ticks: int, domain: int) -> dict[str, float]:
    import rclpy
    from diagnostic_msgs.msg import DiagnosticArray
    from rclpy.experimental import EventsExecutor
    from rclpy.qos import QoSProfile, ReliabilityPolicy
    from sensor_msgs.msg import JointState

    env = dict(os.environ, ROS_DOMAIN_ID=str(domain), ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST")
    node_proc = subprocess.Popen([str(NODE_EXE)], env=env, stdout=subprocess.DEVNULL, stderr=subprocess.STDOUT)
    ctx = rclpy.Context()
    rclpy.init(context=ctx, domain_id=domain)
    node = rclpy.create_node("estimator_latency_bench", context=ctx)
    ex = EventsExecutor(context=ctx)
    ex.add_node(node)
    qos = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE)
    received: dict[int, float] = {}
    status: list[DiagnosticArray] = []

    def on_estimate(msg: JointState) -> None:
        received[msg.header.stamp.sec * 10**9 + msg.header.stamp.nanosec] = time.perf_counter()
    node.create_subscription(JointState, "/ddarm/torque_estimates", on_estimate, qos)
    node.create_subscription(DiagnosticArray, "/ddarm/estimator/status", status.append, qos)
    states = node.create_publisher(JointState, "/ddarm/joint_states", qos)
    phases = [node.create_publisher(JointState, "/ddarm/phase_currents", qos)]
    try:
        deadline = time.monotonic() + 30.0
        while not (all(p.get_subscription_count() for p in [states, *phases])
                   and node.count_publishers("/ddarm/torque_estimates")):
            if time.monotonic() > deadline or node_proc.poll() is not None:
                raise RuntimeError("estimator node not discovered within 30 s (or it exited)")
            ex.spin_once(timeout_sec=0.01)
        rng = np.random.default_rng(1)
        latency = []
        start = time.perf_counter()
        for k in range(ticks):
            stamp = k * 1_000_000
            theta = [0.3, 1.5, -0.2]
            msg = JointState()
            msg.header.stamp.sec, msg.header.stamp.nanosec = divmod(stamp, 10**9)
            msg.name, msg.position = list(JOINTS), theta
            states.publish(msg)
            m = JointState()
            m.header.stamp = msg.header.stamp
            m.name = [f"{j}/{p}" for j in JOINTS for p in ("phase_a", "phase_b", "phase_c")]
            m.position = [float(v) for _ in JOINTS
                          for v in np.round(2048 + 300 * np.sin(k / 50 + np.array([0, 2, 4]) * math.pi / 3)
                                            + rng.normal(0, 1, 3))]
            phases[0].publish(m)
            sent = time.perf_counter()
            wait_until = time.monotonic() + 5.0
            while stamp not in received:
                if time.monotonic() > wait_until:
                    raise RuntimeError(f"no estimate for tick {k} within 5 s")
                ex.spin_once(timeout_sec=0.005)
            latency.append(received[stamp] - sent)
        elapsed = time.perf_counter() - start
        n = len(status)
        wait_until = time.monotonic() + 2.0
        while len(status) == n and time.monotonic() < wait_until:
            ex.spin_once(timeout_sec=0.01)
        processing = float("nan")
        if status:
            values = {kv.key: kv.value for kv in status[-1].status[0].values}
            processing = float(values["mean_processing_us"]) if values.get("mean_processing_us") else float("nan")
        lat = np.array(latency[min(100, ticks // 10):]) * 1e6     # the first ticks include warm-up
        return {"median": float(np.median(lat)), "p99": float(np.percentile(lat, 99)), "max": float(lat.max()),
                "rate": ticks / elapsed, "processing": processing}
    finally:
        ex.shutdown()
        node.destroy_node()
        rclpy.shutdown(context=ctx)
        node_proc.send_signal(2)
        try:
            node_proc.wait(10)
        except subprocess.TimeoutExpired:
            node_proc.kill()


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--block", type=int, default=10_000)
    p.add_argument("--ticks", type=int, default=3000)
    p.add_argument("--domain", type=int, default=int(os.environ.get("ROS_DOMAIN_ID", "0")) or None,
                   help="ROS domain id for the node and this process (default: $ROS_DOMAIN_ID, else a free one)")
    a = p.parse_args()
    one, block = core_rates(a.block)
    print(f"core_estimates_per_s_one_sample_per_call: {one:.0f} 1/s")
    print(f"core_estimates_per_s_block_{a.block}: {block:.0f} 1/s")
    print(f"core_ticks_per_s_3_joints_one_call_each: {one / 3:.0f} 1/s")
    if not NODE_EXE.exists():
        print(f"{NODE_EXE} missing: run scripts/setup.sh", file=sys.stderr)
        return 2
    if a.domain is None:
        with held_domain() as (domain, _):
            r = end_to_end(a.ticks, domain)
    else:
        r = end_to_end(a.ticks, a.domain)
    print(f"e2e_latency_median_phase_currents_to_estimate_received: {r['median']:.0f} us")
    print(f"e2e_latency_p99: {r['p99']:.0f} us")
    print(f"e2e_latency_max: {r['max']:.0f} us")
    print(f"e2e_lockstep_ticks_per_s: {r['rate']:.0f} 1/s")
    print(f"node_processing_per_tick_mean_last_status_period: {r['processing']:.1f} us")
    return 0


if __name__ == "__main__":
    sys.exit(main())
