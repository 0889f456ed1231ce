"""Timing of the arm model's per-tick calls, G(q) and the gravity torque, which every servo makes
on every control tick; prints `name: value unit` lines (best of 7 repeats of 500 calls).

Run: PYTHONPATH=ddarm_description python bench/model_bench.py
"""
from __future__ import annotations

import dataclasses
import math
import timeit

import numpy as np

from ddarm_description import ArmModel, load_arm_parameters

Q = np.radians([10.0, 90.0, -5.0])


def _best_us(call) -> float:
    return min(timeit.repeat(call, number=500, repeat=7)) / 500 * 1e6


def bench() -> None:
    params = load_arm_parameters("mit_3dof_identified")
    for label, p in (("identified", params),
                     ("identified, shoulder tilted 3 deg",
                      dataclasses.replace(params, shoulder_axis_tilt_rad=math.radians(3.0)))):
        arm = ArmModel(p)
        print(f"inertia_matrix, {label}: {_best_us(lambda arm=arm: arm.inertia_matrix(Q)):.1f} us")
        print(f"gravity_torque, {label}: {_best_us(lambda arm=arm: arm.gravity_torque(Q)):.1f} us")


if __name__ == "__main__":
    bench()
