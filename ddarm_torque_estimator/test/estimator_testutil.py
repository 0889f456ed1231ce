"""Helpers of the estimator node tests: domain ids, processes, and the synthetic samples the test
publisher sends.

A sample is a pure function of (tick, seed), so a test recomputes what was published instead of
shipping it between processes. Joints 2 and 3 (both bl25) are driven by the test-only synthetic
chain (``estimator_synthetic``) with different commutation offsets.
"""
from __future__ import annotations

import math
import sys
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

import estimator_synthetic as synthetic
import numpy as np
import pytest

from ddarm_description.motors import load_catalogue
from ddarm_description.testing import LoggedProcess as Proc
from ddarm_description.testing import RosDomain, held_domain

ROOT = Path(__file__).resolve().parents[2]
NODE_EXE = ROOT / "install/ddarm_torque_estimator/lib/ddarm_torque_estimator/estimator_node"
PUBLISHER = Path(__file__).with_name("estimator_testpub.py")
TICK_NS = 1_000_000
JOINTS = ("joint2", "joint3")
ALL_JOINTS = ("joint1", "joint2", "joint3")
COMMUTATION_OFFSETS = {"joint2": 0.7, "joint3": -1.3}
MAX_TORQUE_NM = 60.0
NAN_EVERY = 10
"""In the bad-input run, joint2's ADC counts are NaN on every tick k with k % NAN_EVERY == 5."""


def chains() -> dict[str, synthetic.Chain]:
    cat = load_catalogue()
    motor = cat.motor("bl25")
    return {j: synthetic.Chain(motor, cat.sensors, commutation_offset_rad=COMMUTATION_OFFSETS[j]) for j in JOINTS}


def true_torque_nm(joint: str, tick: int) -> float:
    """Known torque: slow sines, out of phase between the joints, through zero in both directions."""
    phase = 0.0 if joint == "joint2" else 1.0
    return MAX_TORQUE_NM * math.sin(2 * math.pi * tick / 400 + phase)


def rotor_angle_rad(joint: str, tick: int) -> float:
    """True rotor angle: a slow sweep over more than an electrical period (40 deg) within the limits."""
    centre = math.radians(90.0) if joint == "joint2" else math.radians(-10.0)
    return centre + math.radians(30.0) * math.sin(2 * math.pi * tick / 1000)


@dataclass(frozen=True)
class TickSample:
    stamp_ns: int
    resolver_rad: dict[str, float]
    adc_counts: dict[str, np.ndarray]
    torque_nm: dict[str, float]


def tick_sample(tick: int, seed: int, the_chains: dict[str, synthetic.Chain]) -> TickSample:
    """What the publisher sends on ``tick`` (noise from a generator seeded by (seed, tick))."""
    rng = np.random.default_rng([seed, tick])
    resolver, counts, torque = {}, {}, {}
    for j in JOINTS:
        c = the_chains[j]
        theta, tau = rotor_angle_rad(j, tick), true_torque_nm(j, tick)
        counts[j] = c.adc(c.phase_currents(np.array(tau), np.array(theta)), rng)
        resolver[j] = float(c.resolver(np.array(theta)))
        torque[j] = tau
    return TickSample(tick * TICK_NS, resolver, counts, torque)


def is_nan_tick(tick: int) -> bool:
    return tick % NAN_EVERY == 5


@pytest.fixture
def ros_domain() -> Iterator[RosDomain]:
    """An unused domain id of the shared pool (ddarm_description.testing), held for the test."""
    with held_domain() as (domain, env):
        yield RosDomain(domain, env)


NODE_QOS_DEPTH = 1000
"""The tests share the machine with other suites: a 0.1 s stall of the node process would overflow
the contract's keep-last 100 at 3 kHz of input and lose messages the tests count exactly."""


def start_node(domain: RosDomain, log: Path, **params) -> Proc:
    assert NODE_EXE.exists(), f"{NODE_EXE} missing: run scripts/setup.sh (scripts/test.sh does)"
    params.setdefault("qos_depth", NODE_QOS_DEPTH)
    args = [str(NODE_EXE), "--ros-args"]
    for key, value in params.items():
        args += ["-p", f"{key}:={value}"]
    return Proc(args, domain.env, log)


def start_publisher(domain: RosDomain, log: Path, ticks: int, seed: int, mode: str, rate_hz: float = 1000.0,
                    warmup: bool = False) -> Proc:
    args = [sys.executable, str(PUBLISHER), "--ticks", str(ticks), "--seed", str(seed), "--mode", mode,
            "--rate", str(rate_hz), *(["--warmup"] if warmup else [])]
    return Proc(args, domain.env, log)
