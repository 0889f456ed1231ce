"""Cost of the drive, sensor and thermal core of ddarm_sim (no physics engine, no ROS).

Prints ``name: value unit`` lines. Run from the repo root:
    PYTHONPATH=ddarm_description:ddarm_sim python bench/drive_bench.py [--seconds 2]

Joints: joint1 on the 35 cm motor, joints 2 and 3 on the 25 cm motor (an assumption of this
benchmark only; the thesis does not say which motor drives which joint). Physics step 0.2 ms,
control at 1 kHz (5 physics steps per tick), thermal model updated once per tick.
"""
from __future__ import annotations

import argparse
import time

import numpy as np

from ddarm_description.motors import load_catalogue
from ddarm_sim.drive import DriveBank, JointDriveConfig
from ddarm_sim.sensors import SensorBank
from ddarm_sim.thermal import ThermalBank

PHYSICS_DT_S = 2.0e-4
STEPS_PER_TICK = 5
MOTORS = ("bl35", "bl25", "bl25")


def build(seed: int = 1):
    cat = load_catalogue()
    drives = DriveBank([JointDriveConfig(cat.drive(m)) for m in MOTORS], physics_dt_s=PHYSICS_DT_S)
    sensors = SensorBank(cat.sensors, len(MOTORS), np.random.default_rng(seed))
    thermal = ThermalBank([cat.motor(m) for m in MOTORS])
    return cat, drives, sensors, thermal


def per_call_us(fn, n: int) -> float:
    fn()
    t0 = time.perf_counter()
    for _ in range(n):
        fn()
    return (time.perf_counter() - t0) / n * 1e6


def micro(n: int) -> None:
    cat, drives, sensors, thermal = build()
    angle = np.array([0.1, 0.2, 0.3])
    speed = np.array([2.0, -3.0, 1.0])
    small = np.array([5.0, 3.0, -2.0])
    drives.set_enabled([True] * 3)
    print(f"drive_step_linear: {per_call_us(lambda: drives.step(small, angle, speed), n):.1f} us")
    limit = np.array([cat.motor(m).instantaneous_current_a for m in MOTORS])
    flip = [1.0]

    def rail():
        flip[0] = -flip[0]
        drives.step(flip[0] * limit, angle, speed)
    print(f"drive_step_at_rail: {per_call_us(rail, n // 5):.1f} us")
    print(f"drive_substeps_at_rail: {drives.substeps_at_rail} count")
    drives.set_enabled([False] * 3)
    for _ in range(200):                      # let the open bridges freewheel to zero
        drives.step(small, angle, speed)
    print(f"drive_step_braked: {per_call_us(lambda: drives.step(small, angle, speed), n):.1f} us")
    currents = drives.phase_currents_a()
    print(f"phase_currents: {per_call_us(drives.phase_currents_a, n):.1f} us")
    print(f"sensors_sample: {per_call_us(lambda: sensors.sample(angle, speed, currents), n):.1f} us")

    def thermal_tick():
        drives.set_winding_temperature_c(thermal.step(1e-3, drives.drain_mean_dissipation_w()))
    print(f"thermal_tick: {per_call_us(thermal_tick, n):.1f} us")


def servo_scenario(seconds: float) -> None:
    """PD position servo at 1 kHz on rotor + 1 kg m² per joint, a 0.5 rad step every 0.5 s (the
    first milliseconds of each step put the bridges at the rail). Only the core's calls are timed;
    the rotor integration stands in for the physics engine."""
    cat, drives, sensors, thermal = build()
    drives.set_enabled([True] * 3)
    inertia = np.array([cat.motor(m).rotor_inertia_kg_m2 for m in MOTORS]) + 1.0
    kt = np.array([cat.motor(m).kt_nm_per_a for m in MOTORS])
    limit = np.array([cat.motor(m).instantaneous_current_a for m in MOTORS])
    kp, kd = 2000.0 / kt, 90.0 / kt              # A/rad, A s/rad: ~7 Hz, well damped on 1 kg m²
    angle = np.zeros(3)
    speed = np.zeros(3)
    ticks = int(seconds * 1000)
    core_s = 0.0
    rail_steps = 0
    for k in range(ticks):
        target = 0.5 * ((k // 500) % 2)
        t0 = time.perf_counter()
        reading = sensors.sample(angle, speed, drives.phase_currents_a())
        core_s += time.perf_counter() - t0
        request = np.clip(kp * (target - reading.position_rad) - kd * reading.velocity_rad_s, -limit, limit)
        for _ in range(STEPS_PER_TICK):
            t0 = time.perf_counter()
            torque = drives.step(request, angle, speed).motor_torque_nm
            core_s += time.perf_counter() - t0
            speed = speed + torque / inertia * PHYSICS_DT_S
            angle = angle + speed * PHYSICS_DT_S
        t0 = time.perf_counter()
        drives.set_winding_temperature_c(thermal.step(1e-3, drives.drain_mean_dissipation_w()))
        core_s += time.perf_counter() - t0
        rail_steps += int(np.any(np.abs(request) >= limit))
    tick_us = core_s / ticks * 1e6
    print(f"servo_scenario_sim_time: {seconds:.1f} s")
    print(f"servo_scenario_ticks_at_current_limit: {100.0 * rail_steps / ticks:.1f} %")
    print(f"core_per_control_tick: {tick_us:.1f} us")
    print(f"core_per_physics_step: {tick_us / STEPS_PER_TICK:.1f} us")
    print(f"core_only_real_time_factor: {1000.0 / tick_us:.1f} x")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=2.0, help="simulated time of the servo scenario")
    parser.add_argument("--calls", type=int, default=20000, help="calls per micro-benchmark")
    args = parser.parse_args()
    micro(args.calls)
    servo_scenario(args.seconds)


if __name__ == "__main__":
    main()
