"""Recorder throughput: the bag writer alone, and the installed recorder node fed over DDS.

Prints ``name: value unit`` lines. Run from the repo root after setup (the node part starts
``install/ddarm_tools/lib/ddarm_tools/recorder_node``):
    source scripts/env.sh && python bench/recorder_bench.py

Writer: raw CDR JointState (3 joints) bytes into a bag, per compression. Node: a publisher in this
process floods ``--topics`` JointState topics at rising aggregate rates for ``--seconds`` each (one
fresh recorder per rate, reliable keep-last 100 as in INTERFACES.md); a rate is sustained when the
recorder's counts.json equals what was published. Takes a free ROS domain of the shared pool
(``ddarm_description.testing.held_domain``).
"""
from __future__ import annotations

import argparse
import json
import os
import shutil
import signal
import subprocess
import tempfile
import time
from pathlib import Path

from ddarm_description.testing import held_domain

ROOT = Path(__file__).resolve().parents[1]
RECORDER_EXE = ROOT / "install/ddarm_tools/lib/ddarm_tools/recorder_node"


def joint_state_cdr(k: int) -> bytes:
    from rclpy.serialization import serialize_message
    from sensor_msgs.msg import JointState
    msg = JointState(name=["joint1", "joint2", "joint3"], position=[0.1 * k, 0.2, 0.3], velocity=[1.0, 2.0, 3.0],
                     effort=[0.5, 0.6, 0.7])
    msg.header.stamp.sec, msg.header.stamp.nanosec = divmod(k * 10**6, 10**9)
    return serialize_message(msg)


def bench_writer(n: int, out: Path) -> None:
    from ddarm_tools.bag import BagWriter, TopicSpec, WriterOptions
    payloads = [joint_state_cdr(k) for k in range(1000)]
    for compression in ("zstd", "lz4", "none"):
        best = 0.0
        for rnd in range(3):
            bag = out / f"writer_{compression}_{rnd}"
            writer = BagWriter(bag, WriterOptions(compression=compression))
            channels = [writer.add_topic(TopicSpec(f"/ddarm/t{i}", "sensor_msgs/msg/JointState")) for i in range(10)]
            start = time.perf_counter()
            for k in range(n):
                writer.write(channels[k % 10], payloads[k % 1000], 1_700_000_000_000_000_000 + k * 100_000)
            writer.close()
            best = max(best, n / (time.perf_counter() - start))
            size = (bag / f"{bag.name}_0.mcap").stat().st_size
            shutil.rmtree(bag)
        print(f"recorder_writer_{compression}_rate: {best:.4g} msg/s")
        print(f"recorder_writer_{compression}_throughput: {best * len(payloads[0]) / 1e6:.3g} MB/s")
        print(f"recorder_writer_{compression}_file_size_per_100k: {size / n * 1e5 / 1e6:.3g} MB")


def cpu_seconds(pid: int) -> float:
    fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


def bench_node_rate(node, topics: int, rate: float, seconds: float, out: Path, env: dict,
                    depth: int) -> tuple[int, int, float]:
    """Publish ``rate`` msg/s over ``topics`` topics for ``seconds``; returns (published, recorded, cpu %)."""
    import rclpy
    from rclpy.duration import Duration
    from rclpy.qos import QoSProfile, ReliabilityPolicy
    from sensor_msgs.msg import JointState
    tag = f"r{int(rate)}"
    qos = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE)
    pubs = [node.create_publisher(JointState, f"/ddarm/bench_{tag}/t{i}", qos) for i in range(topics)]
    log = open(out / f"{tag}.log", "w")
    proc = subprocess.Popen([str(RECORDER_EXE), "--ros-args", "-p", f"output_dir:={out}", "-p", f"bag_name:={tag}",
                             "-p", f"topics_regex:=^/ddarm/bench_{tag}/",
                             "-p", f"qos_depth:={depth}"],
                            env=env, stdout=log, stderr=subprocess.STDOUT)
    try:
        deadline = time.monotonic() + 60
        while not all(p.get_subscription_count() for p in pubs):
            if time.monotonic() > deadline or proc.poll() is not None:
                raise SystemExit(f"recorder did not subscribe (see {out / tag}.log)")
            rclpy.spin_once(node, timeout_sec=0.01)
        payload = joint_state_cdr(1)
        per_ms = rate / 1000.0
        sent, cpu0, start = 0, cpu_seconds(proc.pid), time.perf_counter()
        ticks = int(seconds * 1000)
        for k in range(ticks):
            due = int((k + 1) * per_ms) - sent  # messages owed by the end of this millisecond
            for j in range(due):
                pubs[(sent + j) % topics].publish(payload)
            sent += due
            delay = start + (k + 1) * 1e-3 - time.perf_counter()
            if delay > 0:
                time.sleep(delay)
        for p in pubs:
            p.wait_for_all_acked(Duration(seconds=10))
        elapsed = time.perf_counter() - start
        cpu = 100.0 * (cpu_seconds(proc.pid) - cpu0) / elapsed
        proc.send_signal(signal.SIGINT)
        proc.wait(30)
    finally:
        if proc.poll() is None:
            proc.kill()
        log.close()
        for p in pubs:
            node.destroy_publisher(p)
    recorded = json.loads((out / tag / "counts.json").read_text())["message_count"]
    shutil.rmtree(out / tag)
    return sent, recorded, cpu


def bench_node(topics: int, rates: list[float], seconds: float, out: Path, depth: int) -> None:
    import rclpy
    held = held_domain()
    _, env = held.__enter__()
    os.environ.update(env)
    rclpy.init()
    node = rclpy.create_node("recorder_bench")
    payload_bytes = len(joint_state_cdr(1))
    sustained = 0.0
    try:
        for rate in rates:
            sent, recorded, cpu = bench_node_rate(node, topics, rate, seconds, out, dict(os.environ), depth)
            achieved = sent / seconds
            print(f"recorder_node_{int(rate)}_published: {sent} msg")
            print(f"recorder_node_{int(rate)}_lost: {sent - recorded} msg")
            print(f"recorder_node_{int(rate)}_recorder_cpu: {cpu:.0f} %")
            if recorded == sent:
                sustained = max(sustained, achieved)
    finally:
        node.destroy_node()
        rclpy.shutdown()
        held.__exit__(None, None, None)
    print(f"recorder_node_topics: {topics} topics")
    print(f"recorder_node_qos_depth: {depth} messages")
    print(f"recorder_node_message_size: {payload_bytes} bytes")
    print(f"recorder_node_lossless_rate: {sustained:.4g} msg/s")
    print(f"recorder_node_lossless_throughput: {sustained * payload_bytes / 1e6:.3g} MB/s")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--writer-messages", type=int, default=100_000, help="messages per writer round")
    parser.add_argument("--topics", type=int, default=10, help="topics the node bench publishes on")
    parser.add_argument("--rates", default="5000,10000,20000,30000,40000", help="aggregate msg/s, comma separated")
    parser.add_argument("--seconds", type=float, default=2.0, help="publishing time per rate (s)")
    parser.add_argument("--qos-depth", type=int, default=100, help="recorder qos_depth parameter")
    parser.add_argument("--skip-node", action="store_true", help="writer only (no ROS processes)")
    args = parser.parse_args()
    out = Path(tempfile.mkdtemp(prefix="recorder_bench_"))
    try:
        bench_writer(args.writer_messages, out)
        if not args.skip_node:
            bench_node(args.topics, [float(r) for r in args.rates.split(",")], args.seconds, out, args.qos_depth)
    finally:
        shutil.rmtree(out, ignore_errors=True)


if __name__ == "__main__":
    main()
