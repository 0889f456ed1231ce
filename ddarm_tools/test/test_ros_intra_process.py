"""The composed graph's intra-process delivery (ddarm_tools.ros_intra_process) in one rclpy context:
what reaches a local reader, when DDS takes over, and that no reader gets a message twice."""
from __future__ import annotations

import time

import numpy as np
import pytest
import rclpy
from builtin_interfaces.msg import Time
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from rclpy.serialization import deserialize_message, serialize_message
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import Imu, JointState
from std_msgs.msg import Float64

from ddarm_description.testing import held_domain
from ddarm_tools.ros_intra_process import IntraProcessBus, IntraProcessExecutor, intra_process_class, snapshot

pytestmark = pytest.mark.integration
RELIABLE = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE)
BEST_EFFORT = QoSProfile(depth=100, reliability=ReliabilityPolicy.BEST_EFFORT)
HISTORY = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL)
LATCHED = QoSProfile(depth=1, history=HistoryPolicy.KEEP_LAST, reliability=ReliabilityPolicy.RELIABLE,
                     durability=DurabilityPolicy.TRANSIENT_LOCAL)


@pytest.fixture
def graph():
    """A bus, two nodes on it (``a`` publishes, ``b`` reads), a plain node (another process's
    stand-in: it is not on the bus) and the executor."""
    with held_domain() as (domain, _env):
        context = rclpy.Context()
        rclpy.init(context=context, domain_id=domain)
        bus = IntraProcessBus()
        local = intra_process_class(Node, bus)
        a, b = local("a", context=context), local("b", context=context)
        other = Node("other", context=context)
        executor = IntraProcessExecutor(bus, context=context)
        for n in (a, b, other):
            executor.add_node(n)
        try:
            yield bus, a, b, other, executor
        finally:
            executor.shutdown()
            for n in (a, b, other):
                n.destroy_node()
            rclpy.shutdown(context=context)


def spin_until(executor, done, timeout_s: float = 10.0) -> None:
    deadline = time.monotonic() + timeout_s
    while not done():
        assert time.monotonic() < deadline, "timed out"
        executor.spin_once(timeout_sec=0.05)


def joint_state(stamp_ns: int, position: float) -> JointState:
    m = JointState(name=["joint1"], position=[position])
    m.header.stamp.sec, m.header.stamp.nanosec = divmod(stamp_ns, 1_000_000_000)
    return m


def test_a_local_reader_gets_each_message_once_without_dds(graph):
    bus, a, b, _other, executor = graph
    got = []
    b.create_subscription(JointState, "/s", got.append, RELIABLE)
    pub = a.create_publisher(JointState, "/s", RELIABLE)
    spin_until(executor, lambda: pub.get_subscription_count() == 1)
    # one object reused and changed after each publish, as the simulator does: each reader gets
    # what was published, not what the object holds later
    m = joint_state(0, 0.0)
    for k in range(5):
        m.header.stamp.nanosec, m.position = k, [float(k)]
        pub.publish(m)
    executor.spin_once(timeout_sec=0.0)
    assert [(g.header.stamp.nanosec, g.position[0]) for g in got] == [(k, float(k)) for k in range(5)]
    assert bus.delivered == 5
    for _ in range(20):                  # nothing comes through DDS a moment later
        executor.spin_once(timeout_sec=0.01)
    assert len(got) == 5


def test_a_reader_in_another_process_moves_the_topic_to_dds_and_nobody_gets_it_twice(graph):
    bus, a, b, other, executor = graph
    local, remote = [], []
    b.create_subscription(Float64, "/f", lambda m: local.append(m.data), RELIABLE)
    other.create_subscription(Float64, "/f", lambda m: remote.append(m.data), RELIABLE)
    pub = a.create_publisher(Float64, "/f", RELIABLE)
    spin_until(executor, lambda: pub.get_subscription_count() == 2)
    for k in range(10):
        pub.publish(Float64(data=float(k)))
    spin_until(executor, lambda: len(local) == 10 and len(remote) == 10)
    for _ in range(20):
        executor.spin_once(timeout_sec=0.01)
    assert local == remote == [float(k) for k in range(10)]
    assert bus.delivered == 0


def test_a_message_from_outside_the_bus_still_arrives_through_dds(graph):
    _bus, _a, b, other, executor = graph
    got = []
    b.create_subscription(Float64, "/in", lambda m: got.append(m.data), RELIABLE)
    pub = other.create_publisher(Float64, "/in", RELIABLE)     # ros2 topic pub's stand-in
    spin_until(executor, lambda: pub.get_subscription_count() == 1)
    pub.publish(Float64(data=2.5))
    spin_until(executor, lambda: got == [2.5])


def test_a_raw_reader_gets_the_serialised_message(graph):
    _bus, a, b, _other, executor = graph
    got = []
    b.create_subscription(JointState, "/raw", got.append, RELIABLE, raw=True)
    pub = a.create_publisher(JointState, "/raw", RELIABLE)
    spin_until(executor, lambda: pub.get_subscription_count() == 1)
    m = joint_state(7, 1.25)
    pub.publish(m)
    executor.spin_once(timeout_sec=0.0)
    assert got == [serialize_message(m)]
    assert deserialize_message(got[0], JointState).position[0] == 1.25


def test_only_readers_dds_would_match_get_a_message(graph):
    bus, a, b, _other, executor = graph
    reliable, best_effort = [], []
    b.create_subscription(Float64, "/q", reliable.append, RELIABLE)     # incompatible with best effort
    b.create_subscription(Float64, "/q", best_effort.append, BEST_EFFORT)
    pub = a.create_publisher(Float64, "/q", BEST_EFFORT)
    pub.publish(Float64(data=1.0))
    for _ in range(20):
        executor.spin_once(timeout_sec=0.01)
    assert reliable == [] and [m.data for m in best_effort] == [1.0] and bus.delivered == 1
    with pytest.raises(TypeError):
        pub.publish(JointState())


def test_a_late_local_reader_gets_the_transient_local_history(graph):
    _bus, a, b, _other, executor = graph
    pub = a.create_publisher(JointState, "/h", HISTORY)
    early = []
    b.create_subscription(JointState, "/h", early.append, HISTORY)
    for k in range(3):
        pub.publish(joint_state(k, float(k)))
    late = []
    b.create_subscription(JointState, "/h", late.append, HISTORY)
    pub.publish(joint_state(3, 3.0))
    executor.spin_once(timeout_sec=0.0)
    assert [m.header.stamp.nanosec for m in early] == [0, 1, 2, 3]
    assert [m.header.stamp.nanosec for m in late] == [0, 1, 2, 3]     # as DDS gives a late reader


def test_a_latched_value_stays_on_dds_for_late_readers_anywhere(graph):
    bus, a, _b, other, executor = graph
    pub = a.create_publisher(Float64, "/latched", LATCHED)
    pub.publish(Float64(data=4.0))
    got = []
    other.create_subscription(Float64, "/latched", lambda m: got.append(m.data), LATCHED)
    spin_until(executor, lambda: got == [4.0])
    assert bus.delivered == 0


def test_a_destroyed_reader_gets_nothing_more(graph):
    _bus, a, b, _other, executor = graph
    got = []
    sub = b.create_subscription(Float64, "/d", lambda m: got.append(m.data), RELIABLE)
    pub = a.create_publisher(Float64, "/d", RELIABLE)
    pub.publish(Float64(data=1.0))
    b.destroy_subscription(sub)             # the message was queued before
    pub.publish(Float64(data=2.0))
    executor.spin_once(timeout_sec=0.0)
    assert got == []


@pytest.mark.parametrize("msg", [
    joint_state(1_500_000_000, 0.25),
    Float64(data=-3.5),
    Clock(clock=Time(sec=3, nanosec=7)),
    DiagnosticArray(status=[DiagnosticStatus(name="a", values=[KeyValue(key="k", value="v")])] * 2),
    Imu(orientation_covariance=np.arange(9.0)),
], ids=["JointState", "Float64", "Clock", "DiagnosticArray", "Imu"])
def test_a_snapshot_equals_its_message_and_shares_nothing_mutable(msg):
    copy = snapshot(msg)
    assert copy == msg and serialize_message(copy) == serialize_message(msg)
    before = serialize_message(msg)
    if isinstance(msg, JointState):
        copy.header.stamp.sec += 1
        copy.position[0] = 9.0
        copy.name.append("x")
    elif isinstance(msg, DiagnosticArray):
        copy.status[0].values[0].value = "changed"
        copy.status.append(DiagnosticStatus())
    elif isinstance(msg, Imu):
        copy.orientation_covariance[0] = 99.0
    elif isinstance(msg, Clock):
        copy.clock.nanosec = 8
    else:
        copy.data = 0.0
    assert serialize_message(msg) == before
