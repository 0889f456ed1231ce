"""``ros2 run ddarm_tools composed_graph``: the whole graph in one process, on one executor, as a
ROS 2 component container hosts nodes (rclpy has no containers: this is its equivalent for ddarm).

    composed_graph [--joints joint1 joint2 joint3] [--no-estimator] [--no-recorder] [--exit-with-sim]
                   [--no-intra-process] --ros-args --params-file graph.yaml

The nodes are the same classes as the separate executables, with the same topics and the same
lockstep: only the DDS hops between processes are gone, and (unless ``--no-intra-process``) the
messages between the process's own nodes do not go through DDS at all (``ros_intra_process``, as
rclcpp's ``use_intra_process_comms``). Parameters: one params file with a section per node's fully
qualified name (``ddarm_tools.composed.write_params``).
"""
from __future__ import annotations

import argparse
import sys

import rclpy
from rclpy.experimental import EventsExecutor
from rclpy.node import Node

from ddarm_description import topics as T
from ddarm_description.ros_node import StartupError, Stop, run_node
from ddarm_tools.ros_intra_process import IntraProcessBus, IntraProcessExecutor, intra_process_class


class ComposedGraph:
    """The nodes of one graph, created in one process."""

    def __init__(self, joints: list[str], estimator: bool, recorder: bool, bus: IntraProcessBus | None = None):
        from ddarm_control.commander_node import CommanderNode
        from ddarm_control.servo_node import ServoNode
        from ddarm_sim.sim_node import SimNode

        def local(node_class):
            return node_class if bus is None else intra_process_class(node_class, bus)
        self.nodes: list[Node] = []
        try:
            if recorder:
                from ddarm_tools.recorder_node import RecorderNode
                self.recorder = local(RecorderNode)()
                self.nodes.append(self.recorder)
            else:
                self.recorder = None
            self.servos = [local(ServoNode)(namespace=f"{T.NAMESPACE}/{j}") for j in joints]
            self.nodes += self.servos
            self.nodes.append(local(CommanderNode)())
            if estimator:
                from ddarm_torque_estimator.estimator_node import EstimatorNode
                self.nodes.append(local(EstimatorNode)())
            self.sim = local(SimNode)()
            self.nodes.append(self.sim)
        except ValueError as exc:        # a node's bad start-up parameter
            for node in self.nodes:
                node.destroy_node()
            raise StartupError(str(exc)) from None



def _run(graph: ComposedGraph, executor, stop: Stop, exit_with_sim: bool) -> None:
    for node in graph.nodes[:-1]:
        executor.add_node(node)          # run_node added the graph itself: the simulator
    graph.sim.run(executor, stop)
    while not exit_with_sim and not stop.is_set() and rclpy.ok():
        executor.spin_once(timeout_sec=0.1)
    if graph.recorder is not None:
        from ddarm_tools.recorder_node import _drain
        _drain(executor, graph.recorder)
        graph.recorder.close(stop.reason or "simulation done")


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    own, ros = (argv[:argv.index("--ros-args")], argv[argv.index("--ros-args"):]) if "--ros-args" in argv else (
        argv, [])
    ap = argparse.ArgumentParser(prog="composed_graph", description=__doc__.split("\n\n")[0])
    ap.add_argument("--joints", nargs="+", default=list(T.JOINT_NAMES))
    ap.add_argument("--no-estimator", action="store_true")
    ap.add_argument("--no-recorder", action="store_true")
    ap.add_argument("--exit-with-sim", action="store_true", help="end when the simulation reaches duration_s")
    ap.add_argument("--no-intra-process", action="store_true",
                    help="every message through DDS, as between separate processes")
    args = ap.parse_args(own)
    holder: dict[str, ComposedGraph] = {}
    bus = None if args.no_intra_process else IntraProcessBus()

    def make() -> Node:
        holder["graph"] = ComposedGraph(args.joints, not args.no_estimator, not args.no_recorder, bus)
        return holder["graph"].sim

    def loop(sim, executor, stop) -> None:
        _run(holder["graph"], executor, stop, args.exit_with_sim)

    def teardown_graph() -> None:
        graph = holder.get("graph")
        if graph is not None:
            for node in graph.nodes[:-1]:
                node.destroy_node()
    return run_node(make, ["composed_graph", *ros], logger_name="ddarm.composed", loop=loop,
                    exit_budget_s=5.0, before_teardown=teardown_graph,
                    make_executor=EventsExecutor if bus is None else lambda: IntraProcessExecutor(bus))


if __name__ == "__main__":
    raise SystemExit(main())
