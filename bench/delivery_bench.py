"""What one message costs its publisher, per matched reader: the floor under the lockstep graph.

Prints ``name: value unit`` lines. A JointState of the simulator's joint-state size (three names,
three positions, velocities and efforts) is published 3000 times, 0.5 ms apart, to 1 and then 3
reader processes (EventsExecutor, each taking every message); the publisher times its own
``publish`` call. Then the same with the message serialised once and only its stamp patched
(``publish(bytes)``): what is left is rmw and Fast DDS, not rclpy's message conversion. Beside the
wall time of a call, the CPU time per message of the whole publisher process and of each reader
process (every thread: Fast DDS's receive and event threads, the executor), from the first message
to the last: what one delivery costs a 2-core machine, where every node of the graph competes.
And what the composed graph's intra-process delivery does instead (no DDS): copying the same
JointState (``ros_intra_process.snapshot``), against serialising and deserialising it.

    source scripts/env.sh && python -m ddarm_description.testing python bench/delivery_bench.py
"""
from __future__ import annotations

import struct
import subprocess
import sys
import time

import numpy as np
import rclpy
from rclpy.serialization import serialize_message
from sensor_msgs.msg import JointState

from ddarm_description.ros_node import QOS

TOPIC = "/ddarm_bench/joint_states"
MESSAGES = 3000
READER = f"""
import sys, time
import rclpy
from rclpy.experimental import EventsExecutor
from sensor_msgs.msg import JointState
from ddarm_description.ros_node import QOS
rclpy.init()
node = rclpy.create_node("delivery_reader")
got = []
node.create_subscription(JointState, "{TOPIC}", got.append, QOS)
executor = EventsExecutor()
executor.add_node(node)
end = time.monotonic() + float(sys.argv[1])
first = None
while time.monotonic() < end and len(got) < int(sys.argv[2]):
    executor.spin_once(timeout_sec=0.1)
    if got and first is None:
        first = (len(got), time.process_time())
cpu = (time.process_time() - first[1]) / (len(got) - first[0]) if first and len(got) > first[0] else float("nan")
print(len(got), cpu, flush=True)
"""


def publish_costs(node, publisher, serialised: bool) -> np.ndarray:
    msg = JointState(name=["joint1", "joint2", "joint3"], position=[0.1, 0.2, 0.3], velocity=[0.0] * 3,
                     effort=[0.0] * 3)
    template = bytearray(serialize_message(msg))     # CDR: 4-byte encapsulation, then stamp sec, nanosec
    costs = np.empty(MESSAGES)
    cpu_start = time.process_time()
    for k in range(MESSAGES):
        sec, nanosec = divmod(k * 1_000_000, 10**9)
        start = time.perf_counter()
        if serialised:
            struct.pack_into("<iI", template, 4, sec, nanosec)
            publisher.publish(bytes(template))
        else:
            msg.header.stamp.sec, msg.header.stamp.nanosec = sec, nanosec
            msg.position = [0.1 + 1e-6 * k, 0.2, 0.3]
            publisher.publish(msg)
        costs[k] = time.perf_counter() - start
        time.sleep(0.0005)
    return costs, (time.process_time() - cpu_start) / MESSAGES


def run(readers: int, serialised: bool) -> tuple[float, float, float]:
    """Median publish call (s), publisher CPU per message (s), mean reader CPU per message (s)."""
    procs = [subprocess.Popen([sys.executable, "-c", READER, "30", str(MESSAGES)], stdout=subprocess.PIPE, text=True)
             for _ in range(readers)]
    node = rclpy.create_node("delivery_bench")
    publisher = node.create_publisher(JointState, TOPIC, QOS)
    try:
        deadline = time.monotonic() + 20.0
        while publisher.get_subscription_count() < readers:
            if time.monotonic() > deadline:
                raise RuntimeError("readers not matched within 20 s")
            time.sleep(0.05)
        time.sleep(1.0)                      # our writer matched theirs; let their readers match ours
        costs, publisher_cpu = publish_costs(node, publisher, serialised)
        outputs = [p.communicate(timeout=40)[0].split() for p in procs]
        received = [int(o[0]) if o else 0 for o in outputs]
        if min(received) < MESSAGES:
            print(f"# warning: readers got {received} of {MESSAGES}", file=sys.stderr)
        reader_cpu = float(np.mean([float(o[1]) for o in outputs if len(o) > 1]))
        return float(np.median(costs)), publisher_cpu, reader_cpu
    finally:
        for p in procs:
            if p.poll() is None:
                p.kill()
        node.destroy_node()


def conversion_costs() -> dict[str, float]:
    """Median seconds per call of the in-process conversions of one joint-state-sized JointState."""
    from rclpy.serialization import deserialize_message

    from ddarm_tools.ros_intra_process import snapshot
    msg = JointState(name=["joint1", "joint2", "joint3"], position=[0.1, 0.2, 0.3], velocity=[0.0] * 3,
                     effort=[0.0] * 3)
    data = serialize_message(msg)
    calls = {"snapshot": lambda: snapshot(msg), "serialise": lambda: serialize_message(msg),
             "deserialise": lambda: deserialize_message(data, JointState)}
    out = {}
    for name, call in calls.items():
        rounds = []
        for _ in range(5):
            start = time.perf_counter()
            for _ in range(2000):
                call()
            rounds.append((time.perf_counter() - start) / 2000)
        out[name] = float(np.median(rounds))
    return out


def main() -> None:
    for name, cost in conversion_costs().items():
        print(f"delivery_{name}_joint_state: {1e6 * cost:.1f} us (in the process)")
    rclpy.init()
    try:
        figures = {(readers, serialised): run(readers, serialised) for serialised in (False, True)
                   for readers in (1, 3)}
    finally:
        rclpy.shutdown()
    for (readers, serialised), (cost, publisher_cpu, reader_cpu) in figures.items():
        kind = "serialised_once" if serialised else "message"
        print(f"delivery_publish_{kind}_{readers}_readers: {1e6 * cost:.1f} us (median publish call)")
        print(f"delivery_publisher_cpu_{kind}_{readers}_readers: {1e6 * publisher_cpu:.1f} us per message")
        print(f"delivery_reader_cpu_{kind}_{readers}_readers: {1e6 * reader_cpu:.1f} us per message per reader")
    for serialised in (False, True):
        kind = "serialised_once" if serialised else "message"
        per_reader = (figures[(3, serialised)][0] - figures[(1, serialised)][0]) / 2.0
        print(f"delivery_publish_{kind}_per_extra_reader: {1e6 * per_reader:.1f} us")


if __name__ == "__main__":
    main()
