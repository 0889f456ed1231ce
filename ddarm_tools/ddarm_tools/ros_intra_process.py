"""Intra-process delivery for the composed graph, as rclcpp's ``use_intra_process_comms`` gives a
component container (rclpy has none): a message published by one node of the process reaches the
process's other subscribers through a queue dispatched by the executor's ``spin_once``, without
DDS or rclpy's take path. It is copied once when published (a ``snapshot``: ddarm's publishers
reuse their message objects), the copy shared by all the local readers; a raw reader (the recorder)
gets it serialised, once.

What stays as it was:
- every publisher and subscription is still a DDS endpoint: the graph (``ros2 topic info``, the
  simulator's start-up wait, the match reports) sees the same nodes and topics, and a message from
  another process (``ros2 topic pub``) arrives through DDS as before;
- a publisher whose topic has a reader in another process (``ros2 topic echo``, a test's
  subscriber, a recorder of its own) publishes through DDS instead, for every reader, the local ones
  included, so no reader gets a message twice: a topic is either delivered in the process or through
  DDS, decided at each publish from the matched readers' count;
- a latched publisher (transient local, keep-last 1: on-change values such as ``commander/done``)
  always publishes through DDS, so a late reader in any process gets the current value; a
  transient-local history (the per-tick stamped inputs, keep-last 100) is kept, as snapshots, and
  given to the process's readers that match late, as DDS gives it (a reader in another process that
  matches while the topic is delivered in the process gets the messages from its match on);
- a local reader gets a message only if DDS would have matched it (``qos_check_compatible``).

The local readers of a topic share one message object: they must not change it (ROS's const
contract for a subscription callback; none of ddarm's does).
"""
from __future__ import annotations

import array
import math
import time
from collections import deque
from typing import Any

import numpy as np
from rclpy.experimental import EventsExecutor
from rclpy.node import Node
from rclpy.publisher import Publisher
from rclpy.qos import DurabilityPolicy, QoSCompatibility, qos_check_compatible
from rclpy.serialization import deserialize_message, serialize_message
from rclpy.subscription import Subscription

_PLANS: dict[type, list[tuple[str, str]]] = {}


def _is_message(value: Any) -> bool:
    return hasattr(type(value), "get_fields_and_field_types")


def snapshot(msg: Any) -> Any:
    """A copy of a ROS message that shares nothing mutable with it, slot by slot (rosidl_generator_py
    keeps every field in a ``_<field>`` slot, behind a validating property the copy needn't pass
    through again): nested messages copied the same way, primitive arrays (``array.array``, numpy
    for fixed sizes) copied, sequences of messages element by element. A JointState of three joints
    takes 3-5 µs, against 11-12 µs to deserialise it and 5 µs to serialise it first
    (``bench/delivery_bench.py``: ``delivery_snapshot_joint_state`` and the two beside it)."""
    cls = type(msg)
    plan = _PLANS.get(cls)
    if plan is None:
        prototype = cls()
        plan = []
        for slot in cls.__slots__:
            value = getattr(prototype, slot)
            kind = ("message" if _is_message(value) else "array" if isinstance(value, array.array)
                    else "ndarray" if isinstance(value, np.ndarray) else "list" if isinstance(value, list)
                    else "value")
            plan.append((slot, kind))
        _PLANS[cls] = plan
    copy = cls.__new__(cls)
    for slot, kind in plan:
        value = getattr(msg, slot)
        if kind == "message":
            value = snapshot(value)
        elif kind == "array":
            value = array.array(value.typecode, value)
        elif kind == "ndarray":
            value = value.copy()
        elif kind == "list":
            value = [snapshot(v) if _is_message(v) else v for v in value]
        setattr(copy, slot, value)
    return copy


class IntraProcessBus:
    """The process's local readers by topic and the queue of deliveries not yet dispatched."""

    def __init__(self) -> None:
        self._readers: dict[str, list[Subscription]] = {}
        self._live: set[int] = set()
        self._queue: deque[tuple[Subscription, Any]] = deque()
        self.version = 0            # bumped on every reader added or removed: publishers re-match
        self.delivered = 0          # local deliveries dispatched (for the benchmark and the tests)

    def add_reader(self, sub: Subscription) -> None:
        self._readers.setdefault(sub.topic_name, []).append(sub)
        self._live.add(id(sub))
        self.version += 1

    def remove_reader(self, sub: Subscription) -> None:
        readers = self._readers.get(sub.topic_name, [])
        if sub in readers:
            readers.remove(sub)
            self._live.discard(id(sub))
            self.version += 1

    def readers_for(self, publisher: Publisher) -> list[Subscription]:
        """The local readers DDS would match with ``publisher``: same type, compatible QoS."""
        return [s for s in self._readers.get(publisher.topic_name, [])
                if s.msg_type is publisher.msg_type
                and qos_check_compatible(publisher.qos_profile, s.qos_profile)[0] != QoSCompatibility.ERROR]

    def enqueue(self, readers: list[Subscription], msg: Any, msg_type: type) -> None:
        """Queue a message nobody else holds (a ``snapshot``), or serialised bytes, for ``readers``:
        bytes to the raw readers (the recorder), a message to the others, each made once."""
        data, obj = (msg, None) if isinstance(msg, bytes) else (None, msg)
        for sub in readers:
            if sub.raw:
                data = serialize_message(obj) if data is None else data
                self._queue.append((sub, data))
            else:
                obj = deserialize_message(data, msg_type) if obj is None else obj
                self._queue.append((sub, obj))

    def dispatch(self) -> int:
        """Run every queued delivery, those queued by the callbacks themselves included; the count."""
        n = 0
        queue, live = self._queue, self._live
        while queue:
            sub, msg = queue.popleft()
            if id(sub) not in live:              # destroyed after the message was queued
                continue
            n += 1
            if sub._callback_type is Subscription.CallbackType.WithMessageInfo:
                now = time.time_ns()
                sub.callback(msg, {"source_timestamp": now, "received_timestamp": now,
                                   "publication_sequence_number": None, "reception_sequence_number": None})
            else:
                sub.callback(msg)
        self.delivered += n
        return n


class IntraProcessPublisher(Publisher):
    """A publisher that hands its messages to the process's readers while no other process reads
    the topic (module docstring)."""

    bus: IntraProcessBus | None = None
    _version = -1
    _local: list[Subscription] = []
    _history: deque | None = None
    """A transient-local writer's last ``depth`` messages (snapshots or bytes), for late local readers."""

    def join(self, bus: IntraProcessBus) -> None:
        qos = self.qos_profile
        if qos.durability == DurabilityPolicy.TRANSIENT_LOCAL:
            if qos.depth <= 1:
                return                      # a latched value: DDS keeps it for late readers anywhere
            self._history = deque(maxlen=qos.depth)
        self.bus = bus

    def publish(self, msg) -> None:
        bus = self.bus
        if bus is None:
            super().publish(msg)
            return
        raw = isinstance(msg, bytes)
        if not raw and not isinstance(msg, self.msg_type):
            super().publish(msg)            # rclpy's TypeError
            return
        if self._version != bus.version:
            self._match(bus)
        # every matched reader beyond the local ones lives in another process
        if self.get_subscription_count() > len(self._local):
            super().publish(msg)
            if self._history is not None:
                self._history.clear()       # DDS's own history serves the late readers from here on
            return
        if not self._local and self._history is None:
            return
        # a snapshot: the publisher may change its message object before the queue is dispatched
        # (the commander sends two references from one object in one callback)
        held = msg if raw else snapshot(msg)
        if self._history is not None:
            self._history.append(held)
        bus.enqueue(self._local, held, self.msg_type)

    def _match(self, bus: IntraProcessBus) -> None:
        before = self._local
        self._local, self._version = bus.readers_for(self), bus.version
        late = [s for s in self._local if s not in before]
        if late and self._history:
            # a transient-local writer's history, as DDS gives it to a reader matched late
            for held in self._history:
                bus.enqueue(late, held, self.msg_type)


def intra_process_class(node_class: type[Node], bus: IntraProcessBus) -> type[Node]:
    """``node_class`` whose publishers and subscriptions join ``bus`` (rclcpp: NodeOptions'
    ``use_intra_process_comms``); the node's own code is unchanged."""

    class IntraProcess(node_class):
        def create_publisher(self, *args, **kwargs):
            pub = super().create_publisher(*args, **kwargs, publisher_class=IntraProcessPublisher)
            pub.join(bus)
            return pub

        def create_subscription(self, *args, **kwargs):
            sub = super().create_subscription(*args, **kwargs)
            bus.add_reader(sub)
            return sub

        def destroy_subscription(self, subscription: Subscription) -> bool:
            bus.remove_reader(subscription)
            return super().destroy_subscription(subscription)

    IntraProcess.__name__ = IntraProcess.__qualname__ = f"IntraProcess{node_class.__name__}"
    return IntraProcess


DDS_POLL_S = 0.01
"""While local deliveries keep coming, DDS (timers, services, other processes' messages) is polled
at most this often (wall time): rclpy's EventsExecutor.spin_once costs about 14 µs per node hosted
even when there is nothing to do (95 µs for seven nodes, measured with rclpy 7.1.6), more than the
rest of a tick's dispatch. A timer, a service call (``ros2 param set``) or a message from another
process waits up to this long more (the graph's timers run every 50 ms or slower by default)."""


class IntraProcessExecutor:
    """An EventsExecutor (rclpy's is a native object, not a class to derive from) whose
    ``spin_once`` also dispatches the bus: local deliveries first; DDS events then only if there was
    no local work (waiting up to ``timeout_sec`` as usual) or ``DDS_POLL_S`` has passed since DDS was
    last polled (without waiting); then what those callbacks queued. The queue is empty whenever
    ``spin_once`` returns. Everything else is the wrapped executor's."""

    def __init__(self, bus: IntraProcessBus, context=None) -> None:
        self.bus = bus
        self.executor = EventsExecutor(context=context)
        self._polled = -math.inf

    def spin_once(self, timeout_sec: float | None = None) -> None:
        if self.bus.dispatch():
            if time.monotonic() - self._polled < DDS_POLL_S:
                return
            timeout_sec = 0.0
        self.executor.spin_once(timeout_sec=timeout_sec)
        self._polled = time.monotonic()
        self.bus.dispatch()

    def __getattr__(self, name: str):
        return getattr(self.executor, name)
