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
