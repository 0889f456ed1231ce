"""Test kit of the ddarm_control node tests: DDS isolation, node processes, a parameter client and
``FakeSim``, a small lockstep simulator run tick by tick from the test.

FakeSim follows the lockstep contract of docs/INTERFACES.md: tick k publishes /clock = t_k, the
joint states and the phase currents stamped t_k (and, optionally, commander references stamped
t_k), then waits for a stamped command t_k from every expected servo before integrating the
single-joint plants of ``ddarm_control.plant`` to t_k+1. It records every answer, so a test sees
duplicates, stamp mismatches and the exact command sequence.
"""
from __future__ import annotations

import math
import os
import signal
import subprocess
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import rclpy
from rcl_interfaces.msg import Parameter as ParameterMsg
from rcl_interfaces.srv import GetParameters, SetParameters
from rclpy.experimental import EventsExecutor
from rclpy.node import Node
from rclpy.parameter import Parameter
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64

from ddarm_control.plant import SensorOptions, SingleJointPlant
from ddarm_description import load_arm
from ddarm_description.ros_node import QOS, stamp_ns, to_stamp
from ddarm_description.ros_node import STAMPED_INPUT as STAMPED_INPUT_QOS
from ddarm_description.testing import reserved_domain  # noqa: F401  (the test modules' domains)

ROOT = Path(__file__).resolve().parents[2]
INSTALL = ROOT / "install"
TICK_NS = 1_000_000
DISCOVERY_TIMEOUT_S = 30.0
"""Discovery takes 0.2-4 s on this machine (docs/RUNTIME_NOTES.md §4); 30 s only bounds a broken run."""


def ros_env(domain: int) -> dict[str, str]:
    env = dict(os.environ, ROS_DOMAIN_ID=str(domain), ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST",
               PYTHONUNBUFFERED="1")
    return env


def exe(package: str, name: str) -> str:
    return str(INSTALL / package / "lib" / package / name)


class NodeProcess:
    """An installed node started as its own process, output to a log file."""

    def __init__(self, cmd: list[str], log: Path, domain: int):
        self.log = log
        self._f = open(log, "w")
        self.proc = subprocess.Popen(cmd, stdout=self._f, stderr=subprocess.STDOUT, env=ros_env(domain))

    def text(self) -> str:
        self._f.flush()
        return self.log.read_text()

    def wait_for_log(self, needle: str, timeout_s: float = 10.0) -> bool:
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline:
            if needle in self.text():
                return True
            time.sleep(0.05)
        return False

    def stop(self, timeout_s: float = 10.0) -> int:
        """SIGINT, then the exit status (None-safe: a process still running after the timeout is
        killed and reported as -9, which the SIGINT tests treat as a failure)."""
        if self.proc.poll() is None:
            self.proc.send_signal(signal.SIGINT)
            try:
                self.proc.wait(timeout_s)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait()
        self._f.close()
        return self.proc.returncode


def servo_process(tmp: Path, domain: int, joint: str, **params) -> NodeProcess:
    args = [exe("ddarm_control", "servo_node"), "--ros-args", "-p", f"joint:={joint}"]
    for k, v in params.items():
        args += ["-p", f"{k}:={v}"]
    return NodeProcess(args, tmp / f"servo_{joint}.log", domain)


def commander_process(tmp: Path, domain: int, **params) -> NodeProcess:
    args = [exe("ddarm_control", "commander_node"), "--ros-args"]
    for k, v in params.items():
        args += ["-p", f"{k}:={v}"]
    return NodeProcess(args, tmp / "commander.log", domain)


class RosSide:
    """rclpy context, EventsExecutor and one node for the test's side of the graph."""

    def __init__(self, domain: int, name: str = "ddarm_test"):
        self.context = rclpy.Context()
        rclpy.init(context=self.context, domain_id=domain)
        self.executor = EventsExecutor(context=self.context)
        self.node = Node(name, context=self.context)
        self.executor.add_node(self.node)

    def spin_until(self, predicate: Callable[[], bool], timeout_s: float) -> bool:
        deadline = time.monotonic() + timeout_s
        while not predicate():
            if time.monotonic() > deadline:
                return False
            self.executor.spin_once(timeout_sec=0.01)
        return True

    def call(self, client, request, timeout_s: float = 10.0):
        assert self.spin_until(client.service_is_ready, DISCOVERY_TIMEOUT_S), f"{client.srv_name} not up"
        future = client.call_async(request)
        assert self.spin_until(future.done, timeout_s), f"{client.srv_name} did not answer"
        return future.result()

    def set_parameter(self, node_name: str, name: str, value) -> tuple[bool, str]:
        client = self.node.create_client(SetParameters, f"{node_name}/set_parameters")
        req = SetParameters.Request(parameters=[Parameter(name, value=value).to_parameter_msg()])
        result = self.call(client, req).results[0]
        self.node.destroy_client(client)
        return result.successful, result.reason

    def get_parameter(self, node_name: str, name: str):
        client = self.node.create_client(GetParameters, f"{node_name}/get_parameters")
        value = self.call(client, GetParameters.Request(names=[name])).values[0]
        self.node.destroy_client(client)
        return Parameter.from_parameter_msg(ParameterMsg(name=name, value=value)).value

    def close(self) -> None:
        self.executor.shutdown()
        self.node.destroy_node()
        rclpy.shutdown(context=self.context)


@dataclass
class Answer:
    stamp_ns: int
    value: float


@dataclass
class Tick:
    k: int
    commands: dict[str, float]
    angles: dict[str, float]
    answered: set[str] = field(default_factory=set)


class FakeSim:
    """Lockstep fake simulator on a RosSide (see the module docstring).

    Joints in ``joints`` are simulated on a SingleJointPlant with J = G_ii(nominal) from the
    nominal configuration; the others are published at their nominal angle, at rest.
    ``references(t)``, if given, returns per-joint (position, velocity, acceleration) arrays
    published as /ddarm/commander/references stamped t_k. ``torque_references(k)``, if given,
    returns the per-joint torque demand (Nm) published as /ddarm/commander/torque_references
    stamped t_k (None: nothing published that tick); ``torque_estimates(k)`` likewise the
    per-joint estimates on /ddarm/torque_estimates, as the estimator publishes them.
    """

    def __init__(self, graph: RosSide, joints: list[str], *,
                 references: Callable[[float], tuple[np.ndarray, np.ndarray, np.ndarray]] | None = None,
                 sensors: SensorOptions = SensorOptions(False, False, False), timeout_s: float = 5.0,
                 await_references: bool = False,
                 torque_references: Callable[[int], np.ndarray | None] | None = None,
                 torque_estimates: Callable[[int], np.ndarray | None] | None = None):
        from ddarm_control.laws import JointServo
        from ddarm_control.params import ServoParameters
        self.g = graph
        self.arm = load_arm("mit_3dof")
        self.names = list(self.arm.joint_names)
        self.q0 = self.arm.nominal_configuration()
        self.joints = joints
        self.expected = set(joints)
        self.plants = {}
        for j in joints:
            s = JointServo(ServoParameters(joint=j), self.arm)
            self.plants[j] = SingleJointPlant(s.drive, s.inertia_kg_m2, angle_rad=float(self.q0[s.index]),
                                              sensors=sensors, rng=np.random.default_rng(1))
        self.references = references
        self.timeout_s = timeout_s
        self.k = 0
        self.ticks: list[Tick] = []
        self.answers: dict[str, list[Answer]] = {j: [] for j in self.names}
        self.floats: dict[str, int] = {j: 0 for j in self.names}
        self.timeouts = 0
        n = graph.node
        self.pub_clock = n.create_publisher(Clock, "/clock", QOS)
        self.pub_js = n.create_publisher(JointState, "/ddarm/joint_states", QOS)
        self.pub_refs = n.create_publisher(JointState, "/ddarm/commander/references", STAMPED_INPUT_QOS)
        self.torque_references = torque_references
        self.pub_torque_refs = (n.create_publisher(JointState, "/ddarm/commander/torque_references", STAMPED_INPUT_QOS)
                                if torque_references is not None else None)
        self.torque_estimates = torque_estimates
        self.pub_estimates = (n.create_publisher(JointState, "/ddarm/torque_estimates", STAMPED_INPUT_QOS)
                              if torque_estimates is not None else None)
        for j in self.names:
            n.create_subscription(JointState, f"/ddarm/{j}/current_command/stamped",
                                  lambda m, j=j: self._on_command(j, m), QOS)
            n.create_subscription(Float64, f"/ddarm/{j}/current_command", lambda m, j=j: self._count(j), QOS)
        # lockstep on the commander instead of (or besides) servos: wait for its references t_k
        self.await_references = await_references
        self.received_references: dict[int, JointState] = {}
        self.sub_refs = n.create_subscription(JointState, "/ddarm/commander/references", self._on_references,
                                              STAMPED_INPUT_QOS)
        self._current: Tick | None = None
        # hooks: mutate the joint-state message of tick k, or skip publishing it (return False)
        self.joint_state_hook: Callable[[int, JointState], bool] | None = None

    def _count(self, j: str) -> None:
        self.floats[j] += 1

    def _on_command(self, j: str, m: JointState) -> None:
        a = Answer(stamp_ns(m.header.stamp), float(m.effort[0]))
        self.answers[j].append(a)
        t = self._current
        if t is not None and a.stamp_ns == t.k * TICK_NS and j not in t.answered:
            t.answered.add(j)
            t.commands[j] = a.value

    def _on_references(self, m: JointState) -> None:
        if self.references is None:           # not our own publication
            self.received_references[stamp_ns(m.header.stamp)] = m

    def wait_ready(self) -> None:
        """Until every expected servo's stamped publisher is up and hears our joint states."""
        ok = self.g.spin_until(lambda: all(self.g.node.count_publishers(f"/ddarm/{j}/current_command/stamped")
                                           for j in self.expected)
                               and self.pub_js.get_subscription_count() >= len(self.expected),
                               DISCOVERY_TIMEOUT_S)
        assert ok, "servos not discovered"
        if self.await_references:
            assert self.g.spin_until(lambda: self.sub_refs.get_publisher_count()
                                     and self.pub_clock.get_subscription_count()
                                     and self.pub_js.get_subscription_count(), DISCOVERY_TIMEOUT_S)

    def restart(self) -> None:
        """Simulated time starts over at tick 0 (as /ddarm/sim/reset does); the plants stay put."""
        self.k = 0

    def step(self, ticks: int = 1) -> None:
        for _ in range(ticks):
            self._tick()

    def _tick(self) -> None:
        k = self.k
        t = k * TICK_NS
        stamp = to_stamp(t)
        q = self.q0.copy()
        v = np.zeros_like(q)
        currents = {}
        for j, p in self.plants.items():
            i = self.names.index(j)
            q[i], v[i], currents[j], _ = p.measure()
        tick = Tick(k, {}, {j: p.angle_rad for j, p in self.plants.items()})
        self._current = tick
        self.pub_clock.publish(Clock(clock=stamp))
        amplitudes = [abs(currents.get(j, 0.0)) for j in self.names]     # the servo's current signal
        js = JointState(name=self.names, position=q.tolist(), velocity=v.tolist(), effort=amplitudes)
        js.header.stamp = stamp
        if self.joint_state_hook is None or self.joint_state_hook(k, js):
            self.pub_js.publish(js)
        references = None if self.references is None else self.references(t * 1e-9)
        if references is not None:
            r, rd, rdd = references
            m = JointState(name=self.names, position=list(map(float, r)), velocity=list(map(float, rd)),
                           effort=list(map(float, rdd)))
            m.header.stamp = stamp
            self.pub_refs.publish(m)
        demand = None if self.torque_references is None else self.torque_references(k)
        if demand is not None:
            m = JointState(name=self.names, effort=list(map(float, demand)))
            m.header.stamp = stamp
            self.pub_torque_refs.publish(m)
        estimate = None if self.torque_estimates is None else self.torque_estimates(k)
        if estimate is not None:
            m = JointState(name=self.names, effort=list(map(float, estimate)))
            m.header.stamp = stamp
            self.pub_estimates.publish(m)
        if not self.g.spin_until(lambda: tick.answered >= self.expected and (
                not self.await_references or t in self.received_references), self.timeout_s):
            self.timeouts += 1
        for j, p in self.plants.items():
            p.advance(tick.commands.get(j, self._last_command(j)), TICK_NS * 1e-9)
        self.ticks.append(tick)
        self.k += 1

    def _last_command(self, j: str) -> float:
        for t in reversed(self.ticks):
            if j in t.commands:
                return t.commands[j]
        return 0.0

    def series(self, j: str) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(t s, true angle at t_k, command answering t_k, NaN when unanswered)."""
        t = np.array([x.k * TICK_NS * 1e-9 for x in self.ticks])
        a = np.array([x.angles.get(j, math.nan) for x in self.ticks])
        c = np.array([x.commands.get(j, math.nan) for x in self.ticks])
        return t, a, c
