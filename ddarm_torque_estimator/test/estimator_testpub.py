"""Test publisher for the estimator node tests (run as a process): the sim's sensor topics at 1 kHz.

Publishes ``/ddarm/joint_states`` (joints 1-3, resolver angles) and ``/ddarm/phase_currents``
(raw ADC counts in ``position``, joints 2 and 3 by name) from ``estimator_testutil.tick_sample``. Waits
until the node subscribes to every topic, publishes ``--ticks`` ticks paced at ``--rate``, waits
until every message is acknowledged, prints ``published N`` and exits. Exit 3: no subscriber.

``--warmup``: first publish ticks one at a time until an estimate comes back, and only then the
``--ticks`` measured ones (printing ``warmup W``: the measured ticks are W .. W + N - 1; the bad
ones are chosen by tick, so W must stay below the first, 100, as it does: a few ticks). Our
writers seeing the node's readers does not mean its readers have matched our writers: a volatile
reader drops what arrives before (one tick lost that way failed CI). An estimate proves that all
of its readers hear us.

Modes: ``good``; ``bad`` = NaN counts on joint2 every NAN_EVERY ticks, the phase currents stamped
half a tick late on ticks [100, 110) (they never match), and only two counts for joint2 on ticks
[200, 205) (malformed).
"""
from __future__ import annotations

import argparse
import sys
import time

import rclpy
from estimator_testutil import ALL_JOINTS, JOINTS, chains, is_nan_tick, tick_sample
from rclpy.duration import Duration
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import JointState

QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=100, reliability=ReliabilityPolicy.RELIABLE,
                 durability=DurabilityPolicy.VOLATILE)
MATCH_TIMEOUT_S = 30.0
UNMATCHED_TICKS = range(100, 110)
MALFORMED_TICKS = range(200, 205)


def joint_state(stamp_ns: int, names, position) -> JointState:
    msg = JointState()
    msg.header.stamp.sec, msg.header.stamp.nanosec = divmod(stamp_ns, 10**9)
    msg.name = list(names)
    msg.position = [float(v) for v in position]
    return msg


def main() -> None:
    p = argparse.ArgumentParser()
    p.add_argument("--ticks", type=int, required=True)
    p.add_argument("--seed", type=int, required=True)
    p.add_argument("--mode", choices=("good", "bad"), required=True)
    p.add_argument("--rate", type=float, default=1000.0)
    p.add_argument("--warmup", action="store_true", help="ticks until an estimate comes back, then --ticks")
    a = p.parse_args()
    rclpy.init()
    node = rclpy.create_node("estimator_testpub")
    states = node.create_publisher(JointState, "/ddarm/joint_states", QOS)
    phases = node.create_publisher(JointState, "/ddarm/phase_currents", QOS)
    pubs = [states, phases]
    estimates = []
    if a.warmup:
        node.create_subscription(JointState, "/ddarm/torque_estimates", estimates.append, QOS)
    deadline = time.monotonic() + MATCH_TIMEOUT_S
    while not all(x.get_subscription_count() > 0 for x in pubs):
        if time.monotonic() > deadline:
            print("no subscriber within the timeout", flush=True)
            sys.exit(3)
        time.sleep(0.005)
    the_chains = chains()
    first = 0
    while a.warmup and not estimates:
        if time.monotonic() > deadline:
            print("no estimate within the timeout", flush=True)
            sys.exit(3)
        publish_tick(states, phases, tick_sample(first, a.seed, the_chains), first, "good")
        first += 1
        end = time.monotonic() + 0.01
        while not estimates and time.monotonic() < end:
            rclpy.spin_once(node, timeout_sec=0.002)
    if a.warmup:
        print(f"warmup {first}", flush=True)
    samples = [tick_sample(k, a.seed, the_chains) for k in range(first, first + a.ticks)]
    period = 1.0 / a.rate
    start = time.perf_counter()
    for k, s in enumerate(samples):
        publish_tick(states, phases, s, first + k, a.mode)
        # pace against the start so that jitter does not accumulate
        delay = start + (k + 1) * period - time.perf_counter()
        if delay > 0:
            time.sleep(delay)
    for x in pubs:
        x.wait_for_all_acked(Duration(seconds=10))
    print(f"published {a.ticks}", flush=True)
    node.destroy_node()
    rclpy.shutdown()


def publish_tick(states, phases, s, k: int, mode: str) -> None:
    """Tick ``k`` of the sensor topics (the bad ones are chosen by it; warm-up ticks are always good)."""
    angles = [s.resolver_rad.get(j, 0.0) for j in ALL_JOINTS]
    states.publish(joint_state(s.stamp_ns, ALL_JOINTS, angles))
    names, counts = [], []
    stamp = s.stamp_ns
    for j in JOINTS:
        joint_counts = list(s.adc_counts[j])
        if mode == "bad":
            if j == "joint2" and is_nan_tick(k):
                joint_counts[1] = float("nan")
            if k in UNMATCHED_TICKS:
                stamp = s.stamp_ns + 500_000
            if j == "joint2" and k in MALFORMED_TICKS:
                joint_counts = joint_counts[:2]
        names += [f"{j}/{phase}" for phase in ("phase_a", "phase_b", "phase_c")[:len(joint_counts)]]
        counts += joint_counts
    phases.publish(joint_state(stamp, names, counts))


if __name__ == "__main__":
    main()
