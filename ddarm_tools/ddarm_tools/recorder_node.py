"""`ddarm_tools recorder_node`: records every ``/ddarm`` topic and ``/clock`` into a rosbag2 MCAP bag.

Thin adapter over :mod:`ddarm_tools.bag`: discovers matching topics on the graph every
``discovery_period_s``, subscribes to each with ``raw=True`` and writes the serialized bytes as
received, with the receive time (wall clock, ns) as log time; the simulation time stays in the
stamps. SIGINT/SIGTERM: drain what is queued, finalise the bag, write ``counts.json`` into the bag
directory and log the counts per topic. Runs on the EventsExecutor (a single-threaded executor takes
only ~5k msg/s), driven by ``spin_once(timeout)``: its ``spin()`` ignores signals in rclpy 7.1.6.
"""
from __future__ import annotations

import importlib
import json
import re
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from rcl_interfaces.msg import FloatingPointRange, IntegerRange, ParameterDescriptor, ParameterType
from rclpy.exceptions import ParameterException
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from rosgraph_msgs.msg import Clock

from ddarm_description import topics as T
from ddarm_description.ros_node import MatchReport, StartupError, run_node

from .bag import BagError, BagWriter, QosDuration, QosProfileRecord, TopicSpec, WriterOptions
from .bag.continuity import STAMPED_TYPES, StampContinuity, per_tick_losses, stamp_ns
from .bag.writer import COMPRESSIONS, MIN_CHUNK_SIZE_BYTES

NODE_NAMESPACE, NODE_NAME = T.RECORDER_NODE.rsplit("/", 1)
COUNTS_FILE = "counts.json"
SPIN_TIMEOUT_S = 0.1
# On stop, keep taking queued messages until one spin finds none (or this much time has passed).
DRAIN_IDLE_S, DRAIN_MAX_S = 0.05, 2.0
EXIT_BUDGET_S = 5.0
"""The recorder's exit budget (ros_node.run_node): the drain (at most DRAIN_MAX_S) and the bag's
summary take longer than the other nodes' 1.5 s; scripts/stop.sh stops the recorder last."""
SUBSCRIPTIONS_TOPIC = T.RECORDER_SUBSCRIPTIONS.name
"""The recorder's readiness: for every topic it records, how many publishers its reader has matched
(DiagnosticArray, one status with a key per topic; transient local, published on change)."""
CLOCK_REPORT_PERIOD_S = 0.05
"""The newest written /clock is also reported this often (wall) when it changed since the last report."""
MATCH_POLL_S = 0.05
"""Period of the check of the readers' matched publishers (what the readiness report says)."""


class RecorderConfigError(ValueError):
    """A recorder parameter is invalid; the message names it."""


@dataclass(frozen=True)
class RecorderConfig:
    """The recorder's parameters (see docs/INTERFACES.md)."""

    topics_regex: re.Pattern[str]
    output_dir: Path
    bag_name: str
    chunk_size_bytes: int
    compression: str
    discovery_period_s: float
    qos_depth: int
    clock_every_ticks: int

    @property
    def bag_dir(self) -> Path:
        return self.output_dir / self.bag_name

    @classmethod
    def declare(cls, node: Node) -> RecorderConfig:
        """Declare the parameters on ``node`` (type, range, description) and validate them."""
        def param(name: str, default: Any, description: str, *, int_range: tuple[int, int] | None = None,
                  float_range: tuple[float, float] | None = None) -> Any:
            kind = {str: ParameterType.PARAMETER_STRING, int: ParameterType.PARAMETER_INTEGER,
                    float: ParameterType.PARAMETER_DOUBLE}[type(default)]
            desc = ParameterDescriptor(name=name, type=kind, description=description, read_only=True)
            if int_range:
                desc.integer_range = [IntegerRange(from_value=int_range[0], to_value=int_range[1], step=1)]
            if float_range:
                desc.floating_point_range = [FloatingPointRange(from_value=float_range[0], to_value=float_range[1],
                                                                step=0.0)]
            try:
                return node.declare_parameter(name, default, desc).value
            except ParameterException as err:
                raise RecorderConfigError(f"parameter {name}: {err}") from None

        regex = param("topics_regex", r"^/ddarm/.*|^/clock$", "topics to record (Python re, matched at the start)")
        output_dir = param("output_dir", "runs/bags", "directory the bag directory is created in")
        bag_name = param("bag_name", "", "bag directory name (default ddarm_YYYY_MM_DD-HH_MM_SS); must not exist")
        chunk = param("chunk_size_bytes", 1024 * 1024,
                      "uncompressed bytes per MCAP chunk; a SIGKILL loses at most the chunk in progress",
                      int_range=(MIN_CHUNK_SIZE_BYTES, 1 << 30))
        compression = param("compression", "zstd", f"chunk compression: {', '.join(sorted(COMPRESSIONS))}")
        period = param("discovery_period_s", 0.5, "period of the graph scan for new topics (s)",
                       float_range=(0.01, 60.0))
        depth = param("qos_depth", 0, "subscription keep-last depth (messages per topic); 0: keep all (a reader "
                      "that keeps the last n loses the oldest while the recorder is starved of CPU)",
                      int_range=(0, 100000))
        clock_every = param("clock_every_ticks", 10, f"publish {T.RECORDER_CLOCK.name} (the newest /clock written) "
                            "every this many /clock messages: a lockstep simulator keeps within its window of it",
                            int_range=(1, 100000))
        try:
            pattern = re.compile(regex)
        except re.error as err:
            raise RecorderConfigError(f"parameter topics_regex: invalid regular expression {regex!r}: {err}") from None
        if compression not in COMPRESSIONS:
            raise RecorderConfigError(
                f"parameter compression: must be one of {sorted(COMPRESSIONS)}, got {compression!r}")
        if "/" in bag_name or bag_name in (".", ".."):
            raise RecorderConfigError(f"parameter bag_name: must be a plain directory name, got {bag_name!r}")
        return cls(pattern, Path(output_dir), bag_name or time.strftime("ddarm_%Y_%m_%d-%H_%M_%S"), chunk,
                   compression, period, depth, clock_every)


def qos_record(profile: QoSProfile) -> QosProfileRecord:
    """An rclpy (graph) QoS profile as the rosbag2 metadata record."""
    def duration(d: Any) -> QosDuration:
        sec, nsec = divmod(d.nanoseconds, 10**9)  # rclpy's Infinite is int64 max ns = rmw's infinite
        return QosDuration(sec, nsec)
    return QosProfileRecord(profile.history.name.lower(), profile.depth, profile.reliability.name.lower(),
                            profile.durability.name.lower(), duration(profile.deadline), duration(profile.lifespan),
                            profile.liveliness.name.lower(), duration(profile.liveliness_lease_duration),
                            profile.avoid_ros_namespace_conventions)


def subscription_qos(offered: list[QoSProfile], depth: int) -> QoSProfile:
    """Reliable/volatile keep-last ``depth`` (0: keep all), unless every publisher offers less (as rosbag2 adapts):
    best effort when all publishers are best effort (a reliable reader would match none of them),
    transient local when all are (so late-joined history is recorded too)."""
    all_best_effort = bool(offered) and all(p.reliability == ReliabilityPolicy.BEST_EFFORT for p in offered)
    all_latched = bool(offered) and all(p.durability == DurabilityPolicy.TRANSIENT_LOCAL for p in offered)
    return QoSProfile(history=HistoryPolicy.KEEP_LAST if depth else HistoryPolicy.KEEP_ALL, depth=depth or 1,
                      reliability=ReliabilityPolicy.BEST_EFFORT if all_best_effort else ReliabilityPolicy.RELIABLE,
                      durability=DurabilityPolicy.TRANSIENT_LOCAL if all_latched else DurabilityPolicy.VOLATILE)


def message_class(type_name: str) -> type:
    """``sensor_msgs/msg/JointState`` → the generated Python class (needed for the type support)."""
    package, kind, name = type_name.split("/")
    return getattr(importlib.import_module(f"{package}.{kind}"), name)


class RecorderNode(Node):
    """Subscribes to the matching topics and writes them to one bag; ``close()`` finalises it."""

    def __init__(self) -> None:
        super().__init__(NODE_NAME, namespace=NODE_NAMESPACE)
        self.config = RecorderConfig.declare(self)
        self.write_error: str | None = None
        self._writer = BagWriter(self.config.bag_dir, WriterOptions(self.config.chunk_size_bytes,
                                                                   self.config.compression))
        self._recorded: dict[str, Any] = {}
        self._rejected: set[str] = set()
        self._closed = False
        self._continuity: dict[str, StampContinuity] = {}
        self.matches = MatchReport(self, SUBSCRIPTIONS_TOPIC, lambda: self._recorded, MATCH_POLL_S)
        self.pub_clock = self.create_publisher(Clock, T.RECORDER_CLOCK.name, QoSProfile(depth=10))
        self._clocks = 0
        self._newest_clock: bytes | None = None
        self._reported_clock: bytes | None = None
        # the last ticks of a run are reported too, not only every clock_every_ticks-th
        self.create_timer(CLOCK_REPORT_PERIOD_S, self._report_clock)
        self.create_timer(self.config.discovery_period_s, self._discover)
        self.get_logger().info(f"recording {self.config.topics_regex.pattern!r} into {self.config.bag_dir}")
        self._discover()

    @property
    def message_count(self) -> int:
        """Messages written so far, all topics."""
        return sum(self._writer.counts().values())

    def _discover(self) -> None:
        for topic, types in self.get_topic_names_and_types():
            if (topic in self._recorded or topic in self._rejected or not self.config.topics_regex.match(topic)
                    or topic in (self.matches.publisher.topic_name, self.pub_clock.topic_name)):
                continue
            if len(types) != 1:
                self._reject(topic, f"has {len(types)} types {types}; a bag topic has one")
                continue
            self._subscribe(topic, types[0])
        self.matches.update()

    def _reject(self, topic: str, reason: str) -> None:
        self._rejected.add(topic)
        self.get_logger().error(f"not recording {topic}: {reason}")

    def _subscribe(self, topic: str, type_name: str) -> None:
        publishers = self.get_publishers_info_by_topic(topic)
        offered = [p.qos_profile for p in publishers]
        type_hash = str(publishers[0].topic_type_hash) if publishers else ""
        try:
            cls = message_class(type_name)
            channel = self._writer.add_topic(TopicSpec(topic, type_name, tuple(qos_record(q) for q in offered),
                                                       type_hash))
        except (ImportError, AttributeError, ValueError) as err:
            self._reject(topic, f"message type {type_name} not importable ({err})")
            return
        except BagError as err:
            self._reject(topic, str(err))
            return
        continuity = self._continuity.setdefault(topic, StampContinuity()) if type_name in STAMPED_TYPES else None
        # no QoS event callbacks (matched, message lost): with the EventsExecutor of rclpy 7.1.6 taking a
        # sample-lost event deadlocks against the reader's lock held by the DDS thread that raised it
        # (a recorder hung at its stop that way); matches are polled instead, losses seen in the stamps
        self._recorded[topic] = self.create_subscription(
            cls, topic, self._callback(channel, topic, continuity), subscription_qos(offered, self.config.qos_depth),
            raw=True)
        self.get_logger().info(f"recording {topic} [{type_name}]")

    def _callback(self, channel: int, topic: str, continuity: StampContinuity | None) -> Callable[[bytes], None]:
        write, now_ns = self._writer.write, time.time_ns
        observe = continuity.observe if continuity is not None else None
        is_clock = topic == T.CLOCK.name

        def on_message(data: bytes) -> None:
            if observe is not None:
                stamp = stamp_ns(data)
                if stamp is not None:
                    observe(stamp)
            try:
                write(channel, data, now_ns())
            except OSError as err:  # disk full, file gone: stop cleanly instead of dying mid-callback
                self.get_logger().error(f"cannot write {topic} to {self.config.bag_dir}: {err}; stopping")
                self.write_error = str(err)
            if is_clock:
                self._clocks += 1
                self._newest_clock = data
                if self._clocks % self.config.clock_every_ticks == 0:
                    self._report_clock()
        return on_message

    def _report_clock(self) -> None:
        if self._newest_clock is not None and self._newest_clock is not self._reported_clock:
            self._reported_clock = self._newest_clock
            self.pub_clock.publish(self._newest_clock)       # the same Clock bytes: what was written

    def close(self, reason: str) -> None:
        """Finalise the bag, write counts.json and log the counts per topic. Idempotent."""
        if self._closed:
            return
        self._closed = True
        for sub in self._recorded.values():
            self.destroy_subscription(sub)
        meta = self._writer.close()
        counts = self._writer.counts()
        per_tick = {name for topic in T.TOPICS if topic.per_tick for name in topic.names()}
        lost, gaps = per_tick_losses(self._continuity, per_tick, T.CLOCK.name)
        report = {"bag": str(self.config.bag_dir), "stopped_by": reason, "message_count": meta.message_count,
                  "duration_s": meta.duration_ns * 1e-9,
                  "topics": {spec.name: {"type": spec.type, "messages": n} for spec, n in meta.topics},
                  "not_recorded": sorted(self._rejected), "lost": lost, "stamp_gaps": gaps}
        (self.config.bag_dir / COUNTS_FILE).write_text(json.dumps(report, indent=2) + "\n", encoding="utf-8")
        if lost:
            self.get_logger().error("per-tick messages missing from the bag (lost, or never published), from their "
                                    "stamps: " + ", ".join(f"{t} {n}" for t, n in lost.items()))
        listing = ", ".join(f"{t}={n}" for t, n in sorted(counts.items())) or "no topics"
        self.get_logger().info(f"stopped ({reason}): {meta.message_count} messages in {self.config.bag_dir}: {listing}")


def _drain(executor: Any, node: RecorderNode) -> None:
    """Take what the subscriptions still hold: spin until a spin adds nothing (bounded)."""
    deadline = time.monotonic() + DRAIN_MAX_S
    before = -1
    while node.message_count != before and time.monotonic() < deadline:
        before = node.message_count
        executor.spin_once(timeout_sec=DRAIN_IDLE_S)


def _record(node: RecorderNode, executor: Any, stop: Any) -> None:
    """Spin until SIGINT/SIGTERM or a write error, take what is still queued, finalise the bag."""
    while not stop.is_set() and node.write_error is None:
        executor.spin_once(timeout_sec=SPIN_TIMEOUT_S)
    _drain(executor, node)
    node.close(stop.reason or "error")


def _make_node() -> RecorderNode:
    try:
        return RecorderNode()
    except (RecorderConfigError, BagError) as err:
        raise StartupError(str(err)) from None


def main(args: list[str] | None = None) -> int:
    """Init, record until SIGINT/SIGTERM (or a write error), drain, finalise, shut down."""
    return run_node(_make_node, args, logger_name=f"{NODE_NAMESPACE[1:]}.{NODE_NAME}", loop=_record,
                    exit_budget_s=EXIT_BUDGET_S)
