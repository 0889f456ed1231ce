"""Simulator speed: raw PyBullet steps, the simulation core without ROS, and sim_node in
lockstep with a trivial responder process. Prints ``name: value unit`` lines.

The core's real-time factor is compared with the raw PyBullet step rate measured in the same
run (the ratio says how much of the budget the drives, sensors and Python plumbing take).
``--core-only SECONDS``: only the core, for that long (to profile it:
``py-spy record -r 500 -- python bench/sim_bench.py --core-only 20``).
"""
from __future__ import annotations

import os
import re
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import pybullet

from ddarm_description import load_arm
from ddarm_sim.mechanism import Mechanism
from ddarm_sim.simulation import SimConfig, Simulation

ROOT = Path(__file__).resolve().parents[1]


def raw_pybullet_steps_per_s(steps: int = 20000) -> float:
    with Mechanism(load_arm("mit_3dof")) as m:
        m.reset(np.radians([0.0, 90.0, -10.0]))
        start = time.perf_counter()
        for _ in range(steps):
            pybullet.stepSimulation(physicsClientId=m.client)
        return steps / (time.perf_counter() - start)


def mechanism_step_s(steps: int = 20000) -> float:
    """One physics step of the linkage as the core takes it: torques set, PyBullet stepped, joint
    states read back (``Mechanism.step``), with constant torques."""
    with Mechanism(load_arm("mit_3dof")) as m:
        m.reset(np.radians([0.0, 90.0, -10.0]))
        torques = [0.5, 0.3, -0.2]
        start = time.perf_counter()
        for _ in range(steps):
            m.step(torques)
        return (time.perf_counter() - start) / steps


def core_real_time_factor(config: SimConfig, seconds: float = 2.0) -> tuple[float, float]:
    with Simulation(config) as sim:
        request = np.array([0.5, 0.3, -0.2])
        ticks = round(seconds / config.tick_s)
        start = time.perf_counter()
        for _ in range(ticks):
            sim.sample()
            sim.advance(request)
        wall = time.perf_counter() - start
    return ticks * config.tick_s / wall, wall / ticks


def node_lockstep(seconds: float = 3.0) -> dict[str, float]:
    env = dict(os.environ, ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST")
    with tempfile.TemporaryDirectory() as tmp:
        sim = subprocess.Popen([str(ROOT / "install/ddarm_sim/lib/ddarm_sim/sim_node"), "--ros-args",
                                "-p", f"duration_s:={seconds}"], env=env, stdout=subprocess.PIPE,
                               stderr=subprocess.STDOUT, text=True)
        responder = subprocess.Popen([sys.executable, str(ROOT / "ddarm_sim/test/sim_responder.py"),
                                      f"{tmp}/r.npy", "joint1,joint2,joint3", str(round(seconds * 1000)), "0"],
                                     env=env)
        log, _ = sim.communicate(timeout=600)
        responder.wait(timeout=60)
    running = re.search(r"\[(\d+\.\d+)\] \[ddarm.sim\]: sim running", log)
    done = re.search(r"\[(\d+\.\d+)\] \[ddarm.sim\]: reached duration_s", log)
    walls = re.search(r"p50 ([\d.]+) ms, p90 ([\d.]+) ms, p99 ([\d.]+) ms, max ([\d.]+) ms", log)
    if not (running and done and walls):
        raise RuntimeError(f"sim_node run failed:\n{log}")
    elapsed = float(done.group(1)) - float(running.group(1))
    p50, p90, p99, worst = (float(v) for v in walls.groups())
    return {"rtf": seconds / elapsed, "p50": p50, "p90": p90, "p99": p99, "max": worst}


def main() -> None:
    if len(sys.argv) == 3 and sys.argv[1] == "--core-only":
        rtf, per_tick = core_real_time_factor(SimConfig(), float(sys.argv[2]))
        print(f"sim_core_real_time_factor: {rtf:.2f} x")
        print(f"sim_core_tick_cost: {per_tick * 1e6:.0f} us")
        return
    raw = raw_pybullet_steps_per_s()
    print(f"pybullet_raw_step_rate: {raw:.0f} steps/s")
    default = SimConfig()
    print(f"pybullet_raw_real_time_factor_at_0.2ms: {raw * default.physics_dt_s:.1f} x")
    step = mechanism_step_s()
    print(f"sim_mechanism_step_cost: {step * 1e6:.1f} us per physics step (torques, step, joint states)")
    print(f"sim_core_over_raw_pybullet_ceiling: {1.0 / (step * raw):.3f} ratio (the mechanism's steps alone)")
    rtf, per_tick = core_real_time_factor(default)
    print(f"sim_core_real_time_factor: {rtf:.2f} x (0.2 ms physics, 1 kHz control; target 5 x)")
    print(f"sim_core_tick_cost: {per_tick * 1e6:.0f} us")
    print(f"sim_core_over_raw_pybullet: {rtf / (raw * default.physics_dt_s):.3f} ratio")
    coarse = SimConfig(physics_dt_s=1.0e-3, steps_per_tick=1)
    rtf_coarse, _ = core_real_time_factor(coarse)
    print(f"sim_core_real_time_factor_1ms_physics: {rtf_coarse:.2f} x")
    node = node_lockstep()
    print(f"sim_node_lockstep_real_time_factor: {node['rtf']:.2f} x (one responder process)")
    for key in ("p50", "p90", "p99", "max"):
        print(f"sim_node_lockstep_tick_wall_{key}: {node[key]:.3f} ms")


if __name__ == "__main__":
    main()
