"""Throughput of the torque-estimator core: vectorised over a block, one sample per call, and one
tick of three joints as the node estimates it (the three joints' estimators one after another, and
one stacked estimator of the three in one call).

Prints ``name: value unit`` lines. Run from the repo root:
    PYTHONPATH=ddarm_description:ddarm_torque_estimator python bench/estimator_bench.py
"""
from __future__ import annotations

import argparse
import math
import time

import numpy as np

from ddarm_description.motors import RippleHarmonic, load_catalogue
from ddarm_torque_estimator.estimator import TorqueEstimator, uncalibrated


def _best_rate(fn, samples_per_call: int, min_time_s: float) -> float:
    """Best of five timing rounds (least disturbed by the other jobs on the machine), samples/s."""
    best = 0.0
    for _ in range(5):
        calls, start = 0, time.perf_counter()
        while True:
            fn()
            calls += 1
            elapsed = time.perf_counter() - start
            if elapsed >= min_time_s:
                break
        best = max(best, calls * samples_per_call / elapsed)
    return best


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--block", type=int, default=10_000, help="samples per vectorised call")
    parser.add_argument("--min-time", type=float, default=0.2, help="seconds per timing round")
    args = parser.parse_args()

    cat = load_catalogue()
    motor, sensors = cat.motor("bl25"), cat.sensors
    # Two ripple terms as a fitted calibration has, so the benchmark includes the Kt(θ) correction.
    cal = uncalibrated(motor, sensors, "joint2").with_changes(
        ripple=(RippleHarmonic(motor.poles, 0.04, 0.3), RippleHarmonic(motor.stator_slots, 0.03, 1.7)))
    est = TorqueEstimator(cal, sensors)
    rng = np.random.default_rng(0)
    theta = rng.uniform(0, 2 * math.pi, args.block)
    counts = np.round(2048 + 400 * np.sin(9 * theta[:, None] + np.array([0, 2, 4]) * math.pi / 3)
                      + rng.normal(0, 1, (args.block, 3)))

    block = _best_rate(lambda: est.estimate(counts, theta), args.block, args.min_time)
    one_counts, one_theta = counts[0], float(theta[0])
    single = _best_rate(lambda: est.estimate(one_counts, one_theta), 1, args.min_time)
    print(f"estimator_block_size: {args.block} samples")
    print(f"estimator_block_rate: {block:.4g} estimates/s")
    print(f"estimator_per_sample_rate: {single:.4g} estimates/s")
    print(f"estimator_per_sample_latency: {1e6 / single:.2f} us")
    joints = [TorqueEstimator(cal.with_changes(joint=name), sensors) for name in ("joint1", "joint2", "joint3")]
    stacked = TorqueEstimator([j.calibration for j in joints], sensors)
    tick_counts, tick_theta = counts[:3], theta[:3]

    def one_by_one() -> None:
        for k, joint in enumerate(joints):
            joint.estimate(tick_counts[k], tick_theta[k])
    separate = _best_rate(one_by_one, 1, args.min_time)
    together = _best_rate(lambda: stacked.estimate(tick_counts, tick_theta), 1, args.min_time)
    print(f"estimator_tick_three_joints_one_by_one: {1e6 / separate:.1f} us")
    print(f"estimator_tick_three_joints_stacked: {1e6 / together:.1f} us")


if __name__ == "__main__":
    main()
