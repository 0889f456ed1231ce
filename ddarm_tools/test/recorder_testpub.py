"""Test publisher for the recorder tests (run as a process): Clock, JointState and Float64 at 1 kHz.

Waits until every topic has a subscriber (the recorder found it), publishes ``--ticks`` ticks on the
base topics, then creates the late topic, waits for the recorder to pick it up and publishes
``--late-ticks`` on it. Waits for every message to be acknowledged, then writes ``--report``:
messages per topic and the wall time of every base tick. Exit 3: no subscriber within the timeout.
"""
from __future__ import annotations

import argparse
import importlib
import json
import sys
import time

import rclpy
from rclpy.duration import Duration
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from recorder_testutil import BASE_TOPICS, IGNORED_TOPIC, LATE_TOPIC, LATE_TYPE, expected_fields

QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=100, reliability=ReliabilityPolicy.RELIABLE,
                 durability=DurabilityPolicy.VOLATILE)
MATCH_TIMEOUT_S = 30.0


def build(cls: type, fields: dict) -> object:
    msg = cls()
    if "clock" in fields:
        msg.clock.sec, msg.clock.nanosec = fields["clock"]
    elif "data" in fields:
        msg.data = fields["data"]
    else:
        msg.header.stamp.sec, msg.header.stamp.nanosec = fields["stamp"]
        msg.header.frame_id = fields["frame_id"]
        msg.name, msg.position, msg.velocity, msg.effort = (fields[k] for k in ("name", "position", "velocity",
                                                                                 "effort"))
    return msg


def cls_of(type_name: str) -> type:
    pkg, kind, name = type_name.split("/")
    return getattr(importlib.import_module(f"{pkg}.{kind}"), name)


def wait_matched(pubs: list, what: str) -> None:
    deadline = time.monotonic() + MATCH_TIMEOUT_S
    while not all(p.get_subscription_count() > 0 for p in pubs):
        if time.monotonic() > deadline:
            print(f"no subscriber for {what} within {MATCH_TIMEOUT_S} s", flush=True)
            sys.exit(3)
        time.sleep(0.005)


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--ticks", type=int, required=True)
    parser.add_argument("--late-ticks", type=int, default=0)
    parser.add_argument("--report", required=True)
    parser.add_argument("--ack-timeout", type=float, default=10.0, help="s to wait for acknowledgements")
    args = parser.parse_args()
    rclpy.init()
    node = rclpy.create_node("recorder_testpub")
    pubs = {t: (node.create_publisher(cls_of(ty), t, QOS), cls_of(ty)) for t, ty in BASE_TOPICS.items()}
    ignored = node.create_publisher(cls_of("std_msgs/msg/Float64"), IGNORED_TOPIC, QOS)
    wait_matched([p for p, _ in pubs.values()], "base topics")
    print("publishing", flush=True)
    counts = dict.fromkeys(BASE_TOPICS, 0)
    tick_wall_ns = []
    start = time.perf_counter()
    for k in range(args.ticks):
        tick_wall_ns.append(time.time_ns())
        for topic, (pub, cls) in pubs.items():
            pub.publish(build(cls, expected_fields(topic, k)))
            counts[topic] += 1
        ignored.publish(cls_of("std_msgs/msg/Float64")(data=float(k)))
        delay = start + (k + 1) * 1e-3 - time.perf_counter()
        if delay > 0:
            time.sleep(delay)
    all_pubs = [p for p, _ in pubs.values()]
    if args.late_ticks:
        late = node.create_publisher(cls_of(LATE_TYPE), LATE_TOPIC, QOS)
        wait_matched([late], LATE_TOPIC)
        for k in range(args.late_ticks):
            late.publish(build(cls_of(LATE_TYPE), expected_fields(LATE_TOPIC, k)))
            time.sleep(1e-3)
        counts[LATE_TOPIC] = args.late_ticks
        all_pubs.append(late)
    acked = all([p.wait_for_all_acked(Duration(seconds=args.ack_timeout)) for p in all_pubs])
    with open(args.report, "w") as f:
        json.dump({"counts": counts, "tick_wall_ns": tick_wall_ns, "all_acked": acked}, f)
    print("done", flush=True)
    node.destroy_node()
    rclpy.shutdown()


if __name__ == "__main__":
    main()
