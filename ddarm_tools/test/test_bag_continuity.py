"""Stamp gaps from the serialized bytes (the recorder's loss count), against known sequences."""
from __future__ import annotations

import struct

import pytest
from rosbags.typesys import Stores, get_typestore

from ddarm_tools.bag.continuity import StampContinuity, stamp_ns

TYPESTORE = get_typestore(Stores.ROS2_JAZZY)


def _joint_state_cdr(sec: int, nanosec: int) -> bytes:
    JointState = TYPESTORE.types["sensor_msgs/msg/JointState"]
    Header = TYPESTORE.types["std_msgs/msg/Header"]
    Time = TYPESTORE.types["builtin_interfaces/msg/Time"]
    import numpy as np
    msg = JointState(header=Header(stamp=Time(sec=sec, nanosec=nanosec), frame_id=""), name=["a"],
                     position=np.array([1.0]), velocity=np.array([]), effort=np.array([]))
    return bytes(TYPESTORE.serialize_cdr(msg, "sensor_msgs/msg/JointState"))


def test_stamp_of_real_cdr_messages():
    assert stamp_ns(_joint_state_cdr(3, 7_000_000)) == 3_007_000_000
    clock = TYPESTORE.types["rosgraph_msgs/msg/Clock"]
    Time = TYPESTORE.types["builtin_interfaces/msg/Time"]
    data = bytes(TYPESTORE.serialize_cdr(clock(clock=Time(sec=1, nanosec=5)), "rosgraph_msgs/msg/Clock"))
    assert stamp_ns(data) == 1_000_000_005
    big_endian = b"\x00\x00\x00\x00" + struct.pack(">iI", 2, 9)
    assert stamp_ns(big_endian) == 2_000_000_009
    assert stamp_ns(b"\x00\x01\x00\x00") is None


@pytest.mark.parametrize("ticks, missing, gaps", [
    (list(range(100)), 0, 0),
    ([0, 1, 2, 5, 6, 7, 20, 21], 2 + 12, 2),              # 3-4 and 8-19 are not there
    ([0, 10, 20, 40, 50], 1, 1),                           # every 10th tick (a 100 Hz topic at 1 kHz)
    ([0, 1, 2, 3, 0, 1, 3], 1, 1),                         # a reset to t = 0, then tick 2 missing
])
def test_missing_stamps_are_counted(ticks, missing, gaps):
    c = StampContinuity()
    for k in ticks:
        c.observe(k * 1_000_000)
    assert (c.missing, c.gaps) == (missing, gaps)


def _observed(ticks, period_ms=1):
    c = StampContinuity()
    for k in ticks:
        c.observe(k * period_ms * 1_000_000)
    return c


def test_losses_count_only_per_tick_topics_against_the_clock():
    """The one-hour soak's false alarms: a timer-driven diagnostic whose stamps were once a tick
    apart (then 100 ticks) is not per-tick; the commander's references, stamped a tick ahead of
    the clock, are not behind it, so no other topic is 'one tick short'; a servo that fell silent
    is short by the ticks since its last message."""
    from ddarm_tools.bag.continuity import per_tick_losses
    continuity = {"/clock": _observed(range(1000)), "/ddarm/joint_states": _observed(range(1000)),
                  "/ddarm/commander/references": _observed(range(1001)),
                  "/ddarm/estimator/status": _observed([0, 1] + list(range(100, 1000, 100))),
                  "/ddarm/joint2/current_command/stamped": _observed(list(range(500)) + list(range(510, 990)))}
    per_tick = {"/clock", "/ddarm/joint_states", "/ddarm/commander/references",
                "/ddarm/joint2/current_command/stamped"}
    lost, gaps = per_tick_losses(continuity, per_tick, "/clock")
    assert lost == {"/ddarm/joint2/current_command/stamped": 10 + 10}
    assert gaps == {"/ddarm/joint2/current_command/stamped": {"missing": 10, "gaps": 1}}


def test_the_registry_marks_the_per_tick_topics():
    from ddarm_description import topics as T
    per_tick = {name for topic in T.TOPICS if topic.per_tick for name in topic.names()}
    assert {"/clock", "/ddarm/joint_states", "/ddarm/phase_currents", "/ddarm/torque_estimates",
            "/ddarm/commander/references", "/ddarm/joint3/current_command/stamped"} <= per_tick
    assert not per_tick & {"/ddarm/estimator/status", "/ddarm/sim/drive_status", "/ddarm/joint1/servo_state"}
