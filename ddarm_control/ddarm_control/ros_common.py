"""What the servo and commander nodes share: QoS, stamp arithmetic, throttled error logs and the
process main loop. The one place of ddarm_control, with the nodes, that imports rclpy.
"""
from __future__ import annotations

import re
import sys
import time
from typing import Callable, Sequence

import rclpy
from builtin_interfaces.msg import Time
from rclpy.executors import ExternalShutdownException
from rclpy.experimental import EventsExecutor
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy

QOS = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE)
"""docs/INTERFACES.md default: reliable, volatile, keep-last 100 (absorbs a 0.1 s stall at 1 kHz)."""
STAMPED_INPUT_QOS = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE,
                               durability=DurabilityPolicy.TRANSIENT_LOCAL)
"""The per-tick inputs a lockstep servo waits for by stamp (the commander's references and torque
demands, the estimates): transient local, keep-last 100, so a reader whose match completes a moment
after the first ticks (discovery under load) still gets them from the writer's history instead of
waiting for a stamp that will never come. ``ros2 topic pub`` offers transient local by default."""
LATCHED_QOS = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                         durability=DurabilityPolicy.TRANSIENT_LOCAL)
"""For on-change state (``/ddarm/commander/done``): a late subscriber gets the current value."""
SPIN_TIMEOUT_S = 0.1
"""spin_once timeout of the main loop: how soon SIGINT is noticed when nothing arrives."""
LOG_EVERY_S = 1.0
"""A repeated bad input is logged at most this often (wall time) per kind, with its running count."""


def qos_profile(qos) -> QoSProfile:
    """A ``ddarm_description.topics.Qos`` as an rclpy profile."""
    return QoSProfile(depth=qos.depth, reliability=ReliabilityPolicy[qos.reliability.upper()],
                      durability=DurabilityPolicy[qos.durability.upper()])


def stamp_ns(stamp: Time) -> int:
    return stamp.sec * 1_000_000_000 + stamp.nanosec


def to_stamp(ns: int) -> Time:
    return Time(sec=ns // 1_000_000_000, nanosec=ns % 1_000_000_000)


class ThrottledErrors:
    """Log every bad input as an error and count it per kind. Per-tick streams (``throttle``):
    the first occurrence at once, repeats at most once per ``LOG_EVERY_S`` with the count, so a
    1 kHz stream of bad samples cannot flood the log; user inputs (``throttle=False``) every time."""

    def __init__(self, node: Node):
        self._node = node
        self._last: dict[str, float] = {}
        self.counts: dict[str, int] = {}

    def error(self, kind: str, text: str, throttle: bool = True) -> None:
        self.counts[kind] = self.counts.get(kind, 0) + 1
        now = time.monotonic()
        if not throttle or now - self._last.get(kind, -1e18) >= LOG_EVERY_S:
            self._last[kind] = now
            n = self.counts[kind]
            self._node.get_logger().error(text + (f" ({n} so far)" if n > 1 else ""))

    @property
    def total(self) -> int:
        return sum(self.counts.values())


def default_namespace(argv: Sequence[str], parameter: str, template: str) -> str | None:
    """``template`` filled with the value of ``-p <parameter>:=value`` on the command line, so that
    ``servo_node --ros-args -p joint:=joint2`` is ``/ddarm/joint2/servo`` without a namespace remap
    (an explicit ``-r __ns:=...`` still wins)."""
    for arg in argv:
        m = re.fullmatch(rf"{parameter}:=(\w+)", arg)
        if m:
            return template.format(m.group(1))
    return None


def run(make_node: Callable[[], Node], args: Sequence[str] | None = None) -> int:
    """Process main: init, build the node, spin the EventsExecutor with a ``spin_once(timeout)``
    loop (its ``spin()`` ignores signals in rclpy 7.1.6, docs/RUNTIME_NOTES.md §3), stop cleanly on SIGINT or
    SIGTERM. A start-up parameter error is one clear log line and exit status 2, not a traceback."""
    rclpy.init(args=args)
    node = None
    status = 0
    try:
        node = make_node()
        executor = EventsExecutor()
        executor.add_node(node)
        while rclpy.ok():
            executor.spin_once(timeout_sec=SPIN_TIMEOUT_S)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except ValueError as exc:
        print(f"[ERROR] [ddarm_control]: {exc}", file=sys.stderr, flush=True)
        status = 2
    finally:
        if node is not None:
            node.destroy_node()
        if rclpy.ok():
            rclpy.shutdown()
    return status
