"""Test process: answers every /ddarm/joint_states tick with a deterministic PD current command
(stamped with the state's stamp) for the given joints, and records every state it received
(stamp, positions, velocities, current amplitudes; it prints `sim_responder: first state` on the
first) and, in ``<output>_phases.npy``, every
``/ddarm/phase_currents`` message (stamp, then the phase currents in A in the message's order).

argv: output.npy, comma-separated joints, ticks to record before exiting (0: until SIGINT),
ticks after which it stops answering (0: never).
"""
import sys

import numpy as np
import rclpy
from rclpy.executors import ExternalShutdownException
from rclpy.experimental import EventsExecutor
from rclpy.node import Node
from rclpy.qos import QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import JointState

QOS = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE)
TARGET = np.radians([5.0, 95.0, -15.0])
KP, KD, KT = np.array([60.0, 60.0, 40.0]), np.array([6.0, 5.0, 3.0]), np.array([13.2, 7.667, 7.667])


class Responder(Node):
    def __init__(self, joints, ticks, answer_limit):
        super().__init__("sim_responder")
        self.joints, self.ticks, self.answer_limit = joints, ticks, answer_limit
        self.index = [["joint1", "joint2", "joint3"].index(j) for j in joints]
        self.pubs = [self.create_publisher(JointState, f"/ddarm/{j}/current_command/stamped", QOS) for j in joints]
        self.records = []
        self.phases = []
        self.create_subscription(JointState, "/ddarm/joint_states", self.on_state, QOS)
        self.create_subscription(JointState, "/ddarm/phase_currents",
                                 lambda m: self.phases.append([self.stamp_ns(m), *m.effort]), QOS)

    @staticmethod
    def stamp_ns(msg):
        return msg.header.stamp.sec * 1_000_000_000 + msg.header.stamp.nanosec

    def on_state(self, msg):
        q, qd = np.array(msg.position), np.array(msg.velocity)
        if not self.records:
            print("sim_responder: first state", flush=True)
        self.records.append(np.concatenate([[self.stamp_ns(msg)], q, qd, msg.effort]))
        if self.answer_limit and len(self.records) > self.answer_limit:
            return
        current = (KP * (TARGET - q) - KD * qd) / KT
        for pub, i, joint in zip(self.pubs, self.index, self.joints):
            pub.publish(JointState(header=msg.header, name=[joint], effort=[float(current[i])]))


def main():
    out, joints, ticks, limit = sys.argv[1], sys.argv[2].split(","), int(sys.argv[3]), int(sys.argv[4])
    rclpy.init()
    node = Responder(joints, ticks, limit)
    executor = EventsExecutor()
    executor.add_node(node)
    try:
        while rclpy.ok() and not (ticks and len(node.records) >= ticks):
            executor.spin_once(timeout_sec=0.1)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        np.save(out, np.array(node.records))
        np.save(out[:-len(".npy")] + "_phases.npy", np.array(node.phases))
        node.destroy_node()
        if rclpy.ok():
            rclpy.shutdown()


if __name__ == "__main__":
    main()
