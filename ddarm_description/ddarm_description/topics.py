"""Every ROS topic and service of ddarm, declared once: name, type, who publishes it, what each
field means (JointState is used as a stamped vector, so its ``position``/``velocity``/``effort``
say different things on different topics), rate and QoS. Pure Python (no rclpy).

Nodes, tools, scripts and tests take names from here (``JOINT_STATES.name``,
``CURRENT_COMMAND.name_for("joint2")``); QoS becomes an rclpy profile in
``ddarm_description.ros_node.qos_profile``; the topic tables of docs/INTERFACES.md are generated
from it (``topic_table_markdown``) and a test keeps them in step. Model: mcap's
``well_known.py`` constants; ros2_controllers documents each controller's topics in one place.
"""
from __future__ import annotations

from dataclasses import dataclass

JOINT_NAMES = ("joint1", "joint2", "joint3")
NAMESPACE = "/ddarm"
PHASES = ("phase_a", "phase_b", "phase_c")


def phase_names(joint: str) -> tuple[str, str, str]:
    """One joint's three entries of ``/ddarm/phase_currents`` (``joint2/phase_a`` ...)."""
    return tuple(f"{joint}/{phase}" for phase in PHASES)


@dataclass(frozen=True)
class Qos:
    """A QoS profile as data: reliability, durability and keep-last depth."""
    durability: str = "volatile"
    depth: int = 100
    reliability: str = "reliable"

    def describe(self) -> str:
        return f"{self.reliability}, {self.durability.replace('_', ' ')}, keep-last {self.depth}"


DEFAULT_QOS = Qos()
"""Reliable, volatile, keep-last 100: absorbs a 0.1 s scheduling stall at the 1 kHz control rate."""
STAMPED_INPUT_QOS = Qos(durability="transient_local")
"""The per-tick inputs a lockstep servo waits for by stamp from another node: a reader matched a
moment after the first ticks (discovery under load) still gets them from the writer's history."""
LATCHED_QOS = Qos(durability="transient_local", depth=1)
"""On-change state: a late subscriber gets the current value."""


@dataclass(frozen=True)
class Topic:
    """One topic; ``{joint}`` in the name makes it one topic per joint."""
    pattern: str
    type: str
    publisher: str
    content: str
    rate: str
    qos: Qos = DEFAULT_QOS

    @property
    def per_joint(self) -> bool:
        return "{joint}" in self.pattern

    @property
    def name(self) -> str:
        """The topic's name (not for per-joint topics: ``name_for``)."""
        if self.per_joint:
            raise ValueError(f"{self.pattern} is one topic per joint: use name_for(joint)")
        return self.pattern

    def name_for(self, joint: str) -> str:
        return self.pattern.format(joint=joint)

    def names(self, joints=JOINT_NAMES) -> list[str]:
        return [self.name_for(j) for j in joints] if self.per_joint else [self.pattern]

    @property
    def per_tick(self) -> bool:
        """Stamped with every simulation tick (its rate says "every tick" or "every matched tick"):
        a stamp missing between two others is a message missing from a recording."""
        return self.rate.startswith(("every tick", "every matched tick"))

    @property
    def documented_name(self) -> str:
        """As docs/INTERFACES.md writes it: ``<joint>`` for the joint."""
        return self.pattern.replace("{joint}", "<joint>")


@dataclass(frozen=True)
class Service:
    pattern: str
    type: str
    server: str
    content: str

    def name_for(self, joint: str | None = None) -> str:
        return self.pattern.format(joint=joint) if joint else self.pattern


SIM_NODE = "/ddarm/sim"
SERVO_NODE = "/ddarm/{joint}/servo"
ESTIMATOR_NODE = "/ddarm/estimator"
COMMANDER_NODE = "/ddarm/commander"
RECORDER_NODE = "/ddarm/recorder"
USER = "user (`ros2 topic pub`)"

JOINT_STATE = "sensor_msgs/msg/JointState"
FLOAT64 = "std_msgs/msg/Float64"
DIAGNOSTICS = "diagnostic_msgs/msg/DiagnosticArray"

CLOCK = Topic("/clock", "rosgraph_msgs/msg/Clock", SIM_NODE, "simulation time", "every tick (1 kHz)")
JOINT_STATES = Topic(
    "/ddarm/joint_states", JOINT_STATE, SIM_NODE,
    "measured: `position` resolver angle (rad, 16-bit), `velocity` tach / 2.2 V/(rad/s) (rad/s), `effort` "
    "phase-current amplitude (A) from the measured phase currents (the servo's own current signal)", "every tick")
PHASE_CURRENTS = Topic(
    "/ddarm/phase_currents", JOINT_STATE, SIM_NODE,
    "every joint's three phases in one message: `name` <joint>/phase_a, <joint>/phase_b, <joint>/phase_c per "
    "joint; `effort` measured A (nominal chain, offsets and gain errors included); `position` raw ADC counts (the "
    "estimator's input)", "every tick")
TRUE_JOINT_STATES = Topic(
    "/ddarm/sim/true_joint_states", JOINT_STATE, SIM_NODE,
    "ground truth: `position` rad, `velocity` rad/s, `effort` delivered motor torque Nm (mean over the last "
    "physics step)", "every tick")
DRIVE_STATUS = Topic(
    "/ddarm/sim/drive_status", JOINT_STATE, SIM_NODE,
    "per joint: `position` winding temperature (°C), `velocity` current-limit derating factor (0..1), `effort` "
    "fault bits (1 over-temperature, 2 invalid request, 4 command timeout, 8 watchdog)", "`status_rate_hz` (100 Hz)")
SIM_STATUS = Topic(
    "/ddarm/sim/status", DIAGNOSTICS, SIM_NODE,
    "one status per joint (enabled, brake, faults, temperature, commands rejected, lockstep timeouts) and one for "
    "the simulator (mode, tick, time)", "10 Hz")
REAL_TIME_FACTOR = Topic("/ddarm/sim/real_time_factor", FLOAT64, SIM_NODE,
                         "simulated seconds per wall second over the last second", "1 Hz wall")
CURRENT_COMMAND_STAMPED = Topic(
    "/ddarm/{joint}/current_command/stamped", JOINT_STATE, SERVO_NODE,
    "`name` [<joint>], `effort` [phase-current amplitude request, A]; stamp = stamp of the joint state it answers "
    "(lockstep)", "every tick")
CURRENT_COMMAND = Topic("/ddarm/{joint}/current_command", FLOAT64, SERVO_NODE,
                        "current request, A, for people (`ros2 topic echo`); the simulator also takes one from "
                        "`ros2 topic pub` (real-time mode, or a joint lockstep does not wait for)",
                        "`monitor_period_s` (100 Hz)")
SERVO_STATE = Topic(
    "/ddarm/{joint}/servo_state", JOINT_STATE, SERVO_NODE,
    "`position` reference (rad), `velocity` position error (rad), `effort` current command (A)",
    "`monitor_period_s` (100 Hz)")
SERVO_STATUS = Topic("/ddarm/{joint}/servo_status", DIAGNOSTICS, SERVO_NODE,
                     "mode, saturation, stale input, refused references; waiting for a silent simulator",
                     "10 Hz (1 Hz wall while the simulator is silent)")
REFERENCE = Topic("/ddarm/{joint}/reference", FLOAT64, USER,
                  "position reference, rad (used with `reference_source: topic`)", "any")
TORQUE_REFERENCE = Topic("/ddarm/{joint}/torque_reference", FLOAT64, USER,
                         "torque demand, Nm (torque and open-loop modes with `torque_source: topic`)", "any")
TORQUE_ESTIMATE = Topic(
    "/ddarm/{joint}/torque_estimate", FLOAT64, ESTIMATOR_NODE,
    "Nm, for people (`ros2 topic echo`); on a faulty sample (NaN input, KCL residual, ADC rail) the last good "
    "estimate again, never NaN", "`monitor_period_s` (100 Hz)")
TORQUE_ESTIMATES = Topic(
    "/ddarm/torque_estimates", JOINT_STATE, ESTIMATOR_NODE,
    "`name` = parameter `joints`, `effort` estimated torque (Nm) per joint (same fault policy), stamp = stamp of "
    "the phase currents it used", "every matched tick", STAMPED_INPUT_QOS)
ESTIMATOR_STATUS = Topic(
    "/ddarm/estimator/status", DIAGNOSTICS, ESTIMATOR_NODE,
    "`/ddarm/estimator`: calibrated / UNCALIBRATED (+ why), published, matched, unmatched_dropped, malformed, "
    "processing time; `/ddarm/estimator/<joint>`: holding, KCL residual and threshold, fault counters",
    "`status_period_s` (0.1 s)")
ESTIMATOR_SUBSCRIPTIONS = Topic(
    "/ddarm/estimator/subscriptions", DIAGNOSTICS, ESTIMATOR_NODE,
    "one status; its values: per input topic (`/ddarm/joint_states`, `/ddarm/phase_currents`), the number of "
    "publishers its reader has matched (a lockstep simulator waits for them before tick 0)", "on change",
    LATCHED_QOS)
COMMANDER_REFERENCES = Topic(
    "/ddarm/commander/references", JOINT_STATE, COMMANDER_NODE,
    "`position` reference (rad), `velocity` (rad/s), `effort` reference acceleration (rad/s²), per joint; stamp = "
    "the tick it is for: published on `/clock` t_k for t_k and t_k+1 (a tick ahead, so the servos never wait "
    "for it)", "every tick", STAMPED_INPUT_QOS)
COMMANDER_TORQUE_REFERENCES = Topic(
    "/ddarm/commander/torque_references", JOINT_STATE, COMMANDER_NODE,
    "`effort` torque demand (Nm) per joint; stamp = the `/clock` tick it answers; only while `torque_profile` is "
    "not `none`", "every tick", STAMPED_INPUT_QOS)
COMMANDER_PROGRESS = Topic("/ddarm/commander/progress", FLOAT64, COMMANDER_NODE,
                           "fraction of the profile (position and torque) done (0..1)", "10 Hz")
COMMANDER_DONE = Topic("/ddarm/commander/done", "std_msgs/msg/Bool", COMMANDER_NODE,
                       "true once the profile has ended", "on change", LATCHED_QOS)
COMMANDER_GOAL = Topic("/ddarm/commander/goal", JOINT_STATE, USER,
                       "`name` joints, `position` their target positions (rad); the others keep their reference",
                       "any")
JOINT_GOAL = Topic("/ddarm/{joint}/goal", FLOAT64, USER, "target position of one joint, rad", "any")
RECORDER_SUBSCRIPTIONS = Topic(
    "/ddarm/recorder/subscriptions", DIAGNOSTICS, RECORDER_NODE,
    "one status; its values: per recorded topic, the number of publishers its reader has matched", "on change",
    LATCHED_QOS)

RECORDER_CLOCK = Topic(
    "/ddarm/recorder/clock", "rosgraph_msgs/msg/Clock", RECORDER_NODE,
    "the newest `/clock` the recorder has written to its bag (a lockstep simulator keeps within "
    "`recorder_window_ticks` of it, so a recorder starved of CPU slows the graph instead of losing messages)",
    "every `clock_every_ticks` ticks (10)")

TOPICS: tuple[Topic, ...] = (
    CLOCK, JOINT_STATES, PHASE_CURRENTS, TRUE_JOINT_STATES, DRIVE_STATUS, SIM_STATUS, REAL_TIME_FACTOR,
    CURRENT_COMMAND_STAMPED, CURRENT_COMMAND, SERVO_STATE, SERVO_STATUS, REFERENCE, TORQUE_REFERENCE,
    TORQUE_ESTIMATE, TORQUE_ESTIMATES, ESTIMATOR_STATUS, ESTIMATOR_SUBSCRIPTIONS, COMMANDER_REFERENCES,
    COMMANDER_TORQUE_REFERENCES, COMMANDER_PROGRESS, COMMANDER_DONE, COMMANDER_GOAL, JOINT_GOAL,
    RECORDER_SUBSCRIPTIONS, RECORDER_CLOCK)

SIM_RESET = Service("/ddarm/sim/reset", "std_srvs/srv/Trigger", SIM_NODE, "back to t = 0, same seed")
SIM_RESET_FAULTS = Service("/ddarm/sim/reset_faults", "std_srvs/srv/Trigger", SIM_NODE, "clear latched faults")
JOINT_ENABLE = Service("/ddarm/{joint}/enable", "std_srvs/srv/SetBool", SIM_NODE,
                       "drive bridge on/off; off engages the brake")
JOINT_RELEASE_BRAKE = Service("/ddarm/{joint}/release_brake", "std_srvs/srv/SetBool", SIM_NODE,
                              "manual brake release of a disabled drive")
SERVICES: tuple[Service, ...] = (SIM_RESET, SIM_RESET_FAULTS, JOINT_ENABLE, JOINT_RELEASE_BRAKE)


STARTUP_WAITS = {
    RECORDER_NODE: "startup_listeners",
    ESTIMATOR_NODE: "startup_sensor_listeners",
    COMMANDER_NODE: "startup_state_listeners",
}
"""Who must hear tick 0, as the simulator's start-up parameter naming them (docs/SIM.md): the
recorder every topic (and it reports its readers' matches); the estimator the joint states and
phase currents (a torque servo waits for each tick's estimate); the commander /clock and the
joint states (servos that follow it wait for each tick's reference)."""


def startup_wiring(nodes) -> dict[str, list[str]]:
    """The simulator's start-up parameters for a graph of ``nodes`` (fully qualified names)."""
    wiring: dict[str, list[str]] = {}
    for node in nodes:
        if node in STARTUP_WAITS:
            wiring.setdefault(STARTUP_WAITS[node], []).append(node)
    return wiring


def by_name(name: str) -> Topic:
    """The topic a concrete name (``/ddarm/joint2/current_command``) belongs to."""
    for topic in TOPICS:
        if name in topic.names():
            return topic
    raise KeyError(f"{name} is not a ddarm topic")


def published_by(node: str) -> tuple[Topic, ...]:
    return tuple(t for t in TOPICS if t.publisher == node)


def topic_table_markdown(topics: tuple[Topic, ...]) -> str:
    """The docs/INTERFACES.md table of ``topics`` (name, type, units / content, rate, QoS)."""
    lines = ["| topic | type | units / content | rate | QoS |", "|---|---|---|---|---|"]
    for t in topics:
        qos = "default" if t.qos == DEFAULT_QOS else t.qos.describe()
        lines.append(f"| `{t.documented_name}` | {t.type.replace('/msg/', '/')} | {t.content} | {t.rate} | {qos} |")
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> int:
    """``python -m ddarm_description.topics startup-args NODE...``: the simulator's ``-p`` arguments
    for a graph of those nodes (scripts/bringup.sh)."""
    import sys
    argv = sys.argv[1:] if argv is None else argv
    if not argv or argv[0] != "startup-args":
        print("usage: python -m ddarm_description.topics startup-args NODE ...", file=sys.stderr)
        return 2
    for parameter, names in startup_wiring(argv[1:]).items():
        print("-p", f"{parameter}:=[{','.join(names)}]")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
