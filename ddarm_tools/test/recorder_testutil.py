"""Helpers of the recorder tests: domain ids, processes, and the messages the test publisher sends.

Message content is a pure function of (topic, tick), so a test recomputes what was published
instead of shipping it between processes.
"""
from __future__ import annotations

import json
import subprocess
import sys
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest

from ddarm_description.testing import LoggedProcess as Proc
from ddarm_description.testing import RosDomain, held_domain

ROOT = Path(__file__).resolve().parents[2]
RECORDER_EXE = ROOT / "install/ddarm_tools/lib/ddarm_tools/recorder_node"
TOOLS_EXE = ROOT / "install/ddarm_tools/lib/ddarm_tools/ddarm_tools"
PUBLISHER = Path(__file__).with_name("recorder_testpub.py")
TICK_NS = 1_000_000  # simulated 1 kHz tick

# topic -> type; the base set published every tick, the late topic appears mid-run.
BASE_TOPICS = {
    "/clock": "rosgraph_msgs/msg/Clock",
    "/ddarm/joint_states": "sensor_msgs/msg/JointState",
    "/ddarm/phase_currents": "sensor_msgs/msg/JointState",
    "/ddarm/joint1/current_command": "std_msgs/msg/Float64",
}
LATE_TOPIC = "/ddarm/joint2/current_command/stamped"
LATE_TYPE = "sensor_msgs/msg/JointState"
# Not matched by the default regex: must not be recorded.
IGNORED_TOPIC = "/other/chatter"


def expected_fields(topic: str, tick: int) -> dict[str, Any]:
    """The message published on ``topic`` at ``tick`` as plain fields (stamp = tick × 1 ms)."""
    sec, nanosec = divmod(tick * TICK_NS, 10**9)
    if topic == "/clock":
        return {"clock": (sec, nanosec)}
    if topic.endswith("/current_command"):
        return {"data": 0.001 * tick - 3.5}
    names = (["joint1/phase_a", "joint1/phase_b", "joint1/phase_c"] if topic.endswith("phase_currents")
             else ["joint1", "joint2", "joint3"])
    return {"stamp": (sec, nanosec), "frame_id": "", "name": names,
            "position": [tick * 1e-3, -tick * 2e-3, 0.5], "velocity": [1.0, 2.0, float(tick % 7)],
            "effort": [] if topic == LATE_TOPIC else [0.25 * tick, 0.0, -1.0]}


def fields_of(msg: Any) -> dict[str, Any]:
    """The same plain fields from a deserialised message (rosbags or rclpy object)."""
    if hasattr(msg, "clock"):
        return {"clock": (msg.clock.sec, msg.clock.nanosec)}
    if hasattr(msg, "data"):
        return {"data": float(msg.data)}
    return {"stamp": (msg.header.stamp.sec, msg.header.stamp.nanosec), "frame_id": msg.header.frame_id,
            "name": list(msg.name), "position": [float(v) for v in msg.position],
            "velocity": [float(v) for v in msg.velocity], "effort": [float(v) for v in msg.effort]}


def tick_of(fields: dict[str, Any]) -> int:
    """Recover the tick from a message's fields (stamp, clock or data)."""
    if "data" in fields:
        return round((fields["data"] + 3.5) * 1000)
    sec, nanosec = fields.get("clock") or fields["stamp"]
    return (sec * 10**9 + nanosec) // TICK_NS


@pytest.fixture
def ros_domain() -> Iterator[RosDomain]:
    """An unused domain id of the shared pool (ddarm_description.testing), held for the test."""
    with held_domain() as (domain, env):
        yield RosDomain(domain, env)


def start_recorder(domain: RosDomain, out_dir: Path, bag_name: str, **params: Any) -> Proc:
    """The installed recorder executable, its bag at ``out_dir/bag_name``."""
    assert RECORDER_EXE.exists(), f"{RECORDER_EXE} missing: run scripts/setup.sh (scripts/test.sh does)"
    args = [str(RECORDER_EXE), "--ros-args", "-p", f"output_dir:={out_dir}", "-p", f"bag_name:={bag_name}"]
    for key, value in params.items():
        args += ["-p", f"{key}:={value}"]
    return Proc(args, domain.env, out_dir.parent / f"{bag_name}.recorder.log")


def start_publisher(domain: RosDomain, report: Path, ticks: int, late_ticks: int = 0,
                    ack_timeout_s: float = 10.0) -> Proc:
    """The test publisher: base topics for ``ticks`` ticks at 1 kHz, then the late topic."""
    args = [sys.executable, str(PUBLISHER), "--ticks", str(ticks), "--late-ticks", str(late_ticks),
            "--report", str(report), "--ack-timeout", str(ack_timeout_s)]
    return Proc(args, domain.env, report.with_suffix(".log"))


def read_report(path: Path) -> dict[str, Any]:
    return json.loads(path.read_text())


def run_tool(domain: RosDomain, *args: str, timeout: float = 60.0) -> subprocess.CompletedProcess[str]:
    """``ddarm_tools <args>`` as installed."""
    return subprocess.run([str(TOOLS_EXE), *args], env=domain.env, capture_output=True, text=True, timeout=timeout)
