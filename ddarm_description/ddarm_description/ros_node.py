"""What every ddarm node shares on the ROS side: the process main (``run_node``), the start-up
error, QoS profiles from the topic registry, stamp arithmetic and throttled error logs. With
``ros_parameters`` the modules of ddarm_description that import rclpy.

Shutdown policy (one for all five nodes; the reasons were measured on rclpy 7.1.6 / Fast DDS
2.14.5, docs/RUNTIME_NOTES.md):
- SIGINT and SIGTERM set a stop flag (rclpy's own handlers are not installed: its SIGTERM handler
  chains to nothing, so a node stuck in native code ignored SIGTERM), and restore the default
  action, so a second signal ends the process at once.
- The first signal also arms a C-level watchdog (``faulthandler``): a node that has not exited
  ``exit_budget_s`` later dumps its threads' stacks to its log and exits with status 1. A Python
  timer could not do it: the hang it must end can hold the GIL.
- Teardown happens in ``run_node`` itself, in order: the executor lets go of every handle, the node
  is destroyed, rclpy is shut down, then the process exits with ``os._exit`` (before, the executor
  outlived ``main``, so the node was destroyed inside the interpreter's finalisation, where Fast
  DDS's participant teardown waited on a discovery callback and could spin forever).
- A ``StartupError`` raised while the node is built is one clear log line and exit status 2; any
  other exception keeps its traceback (exit 1), and the teardown still runs.
"""
from __future__ import annotations

import faulthandler
import math
import os
import re
import signal
import sys
import threading
import time
import traceback
from collections.abc import Callable, Sequence

import rclpy
from builtin_interfaces.msg import Time
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from rclpy.clock import Clock, ClockType
from rclpy.executors import ExternalShutdownException
from rclpy.experimental import EventsExecutor
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from rclpy.signals import SignalHandlerOptions

from .topics import DEFAULT_QOS, LATCHED_QOS, STAMPED_INPUT_QOS, Qos

SPIN_TIMEOUT_S = 0.1
"""``spin_once`` timeout of the default loop: how soon a stop is noticed when nothing arrives
(``EventsExecutor.spin()`` itself ignores signals and spins at 100 % CPU in rclpy 7.1.6)."""
EXIT_BUDGET_S = 1.5
"""Seconds from the first SIGINT/SIGTERM to the watchdog's exit (every node exits within 2 s)."""
LOG_EVERY_S = 1.0
"""A repeated bad input is logged at most this often (wall time) per kind, with its running count."""


class StartupError(ValueError):
    """A node cannot start (a bad parameter, a missing file); raised only while it is built."""


def qos_profile(qos: Qos) -> QoSProfile:
    """A ``ddarm_description.topics.Qos`` as an rclpy profile."""
    return QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=qos.depth,
                      reliability=ReliabilityPolicy[qos.reliability.upper()],
                      durability=DurabilityPolicy[qos.durability.upper()])


QOS = qos_profile(DEFAULT_QOS)
STAMPED_INPUT = qos_profile(STAMPED_INPUT_QOS)
LATCHED = qos_profile(LATCHED_QOS)


def stamp_ns(stamp: Time) -> int:
    return stamp.sec * 1_000_000_000 + stamp.nanosec


def to_stamp(ns: int) -> Time:
    return Time(sec=ns // 1_000_000_000, nanosec=ns % 1_000_000_000)


class MatchReport:
    """``<node>/subscriptions``, latched: how many publishers each of a node's readers has matched,
    published whenever that changes (polled on the steady clock, so it works before simulated time
    starts). A lockstep simulator waits for it before tick 0: the graph's view shows a subscription
    before a writer's samples reach its reader, and a volatile reader drops what comes before."""

    def __init__(self, node: Node, topic: str, readers: Callable[[], dict], poll_s: float = 0.05):
        self._node, self._readers, self._reported = node, readers, None
        self.publisher = node.create_publisher(DiagnosticArray, topic, LATCHED)
        node.create_timer(poll_s, self.update, clock=Clock(clock_type=ClockType.STEADY_TIME))

    def update(self) -> None:
        counts = {topic: reader.get_publisher_count() for topic, reader in self._readers().items()}
        if counts == self._reported:
            return
        self._reported = counts
        msg = DiagnosticArray()
        msg.header.stamp = self._node.get_clock().now().to_msg()
        msg.status.append(DiagnosticStatus(level=DiagnosticStatus.OK, name=self._node.get_fully_qualified_name()[1:],
                                           message=f"{len(counts)} readers",
                                           values=[KeyValue(key=t, value=str(n)) for t, n in sorted(counts.items())]))
        self.publisher.publish(msg)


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
        if not throttle or now - self._last.get(kind, -math.inf) >= LOG_EVERY_S:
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


class Stop(threading.Event):
    """Set by SIGINT/SIGTERM (``reason``: the signal's name) or by the node itself."""
    reason: str = ""

    def request(self, reason: str) -> None:
        self.reason = self.reason or reason
        self.set()


Loop = Callable[[Node, EventsExecutor, Stop], None]
"""A node's own main loop: runs until ``stop`` is set (or its work is done), spinning the executor."""


def spin_until_stopped(node: Node, executor: EventsExecutor, stop: Stop) -> None:
    while not stop.is_set() and rclpy.ok():
        executor.spin_once(timeout_sec=SPIN_TIMEOUT_S)


def run_node(make_node: Callable[[], Node], args: Sequence[str] | None = None, *, logger_name: str = "ddarm",
             loop: Loop = spin_until_stopped, exit_budget_s: float = EXIT_BUDGET_S,
             before_teardown: Callable[[], None] | None = None,
             make_executor: Callable[[], object] = EventsExecutor) -> int:
    """The process main of every ddarm node (module docstring: the shutdown policy); the process
    ends here. ``before_teardown`` destroys what else the process made (the composed graph's other
    nodes), after the executor has let go of them; ``make_executor`` builds the executor (the composed
    graph's dispatches its intra-process deliveries too)."""
    rclpy.init(args=args, signal_handler_options=SignalHandlerOptions.NO)
    stop = Stop()

    def on_signal(signum: int, _frame) -> None:
        stop.request(signal.Signals(signum).name)
        faulthandler.dump_traceback_later(exit_budget_s, exit=True)
        signal.signal(signal.SIGINT, signal.SIG_DFL)
        signal.signal(signal.SIGTERM, signal.SIG_DFL)

    signal.signal(signal.SIGINT, on_signal)
    signal.signal(signal.SIGTERM, on_signal)
    node = executor = None
    status = 0
    try:
        node = make_node()
        executor = make_executor()
        executor.add_node(node)
        loop(node, executor, stop)
    except StartupError as exc:
        rclpy.logging.get_logger(logger_name).error(f"not starting: {exc}")
        status = 2
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except Exception:
        traceback.print_exc()
        status = 1
    finally:
        faulthandler.dump_traceback_later(exit_budget_s, exit=True)
        if executor is not None:
            executor.shutdown()
        if before_teardown is not None:
            before_teardown()
        if node is not None:
            node.destroy_node()
        rclpy.try_shutdown()
        executor = node = None
    sys.stdout.flush()
    sys.stderr.flush()
    # no interpreter finalisation: nothing of ours is left to tear down, and Fast DDS's static
    # destructors only add fixed sleeps (0.2 s) to every exit
    os._exit(status)
