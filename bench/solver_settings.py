"""PyBullet constraint-solver settings for the linkage: per-step accuracy against the arm model and
cost, for PyBullet's defaults, the chosen MechanismConfig and a few neighbours. Prints one line per
candidate (about a minute in all). How MechanismConfig's solver defaults were chosen.

- step_err: worst |Δq̇/dt − G⁻¹(τ − τ_g − c)| (rad/s²) over every physics step of 100-step runs
  from rest at half the gravity torque, across the elbow range (relative angle −147° … −33°);
- ends_err: the same at the elbow range's very ends (−149.5°, −30.5°), where the pin's rows
  converge slowest;
- fixture: worst |fixture reading − τ_g| (Nm), every joint locked, from the 5th step to the 500th;
- us_step: Mechanism.step wall time under a gravity-level swing, the candidates interleaved so
  they share the machine's noise (min of 5 chunks of 10000 steps).
"""
from __future__ import annotations

import time

import numpy as np
import pybullet

from ddarm_description import load_arm
from ddarm_sim.mechanism import Mechanism, MechanismConfig

ARM = load_arm("mit_3dof")
DEFAULTS = MechanismConfig()
CANDIDATES = [  # (label, outer sweeps, inner sweeps, residual threshold)
    ("pybullet defaults", 20, 1, 1e-7),
    ("every sweep, 20x1", 20, 1, 0.0),
    ("every sweep, 100x1", 100, 1, 0.0),
    ("every sweep, 10x4", 10, 4, 0.0),
    ("every sweep, 10x5", 10, 5, 0.0),
    ("chosen", DEFAULTS.solver_iterations, DEFAULTS.constraint_inner_iterations,
     DEFAULTS.solver_residual_threshold),
    ("10x5, threshold 1e-12", 10, 5, 1e-12),
]


def mechanism(outer: int, inner: int, threshold: float) -> Mechanism:
    m = Mechanism(ARM, MechanismConfig(solver_iterations=max(outer, 10), constraint_inner_iterations=inner,
                                       solver_residual_threshold=threshold))
    if outer < 10:      # below MechanismConfig's floor: set the engine directly
        pybullet.setPhysicsEngineParameter(numSolverIterations=outer, physicsClientId=m.client)
    return m


def step_error(m: Mechanism, relatives_deg, steps: int) -> float:
    worst = 0.0
    for rel in relatives_deg:
        for j2 in (40.0, 90.0, 130.0):
            q0 = np.radians([20.0, j2, j2 + rel])
            if not (ARM.within_limits(q0) and np.all(q0 > ARM.lower + 0.05) and np.all(q0 < ARM.upper - 0.05)):
                continue
            tau = 0.5 * ARM.gravity_torque(q0)
            m.reset(q0)
            q, qd = m.state()
            for _ in range(steps):
                q1, qd1 = (np.asarray(v) for v in m.step(tau))
                worst = max(worst, float(np.abs((qd1 - qd) / m.config.physics_dt_s
                                                - ARM.forward_dynamics(q, qd, tau)).max()))
                q, qd = q1, qd1
    return worst


def fixture_error(m: Mechanism) -> float:
    worst = 0.0
    for q_deg in ((30, 60, -40), (-50, 120, 20), (0, 90, -10)):
        m.reset(np.radians(q_deg))
        for j in range(3):
            m.set_locked(j, True)
        for k in range(1, 501):
            q, _ = m.step([0.0, 0.0, 0.0])
            if k >= 5:
                worst = max(worst, float(np.abs(m.fixture_torques() - ARM.gravity_torque(q)).max()))
        for j in range(3):
            m.set_locked(j, False)
    return worst


def step_costs(mechs: list[Mechanism], chunks: int = 5, steps: int = 10000) -> list[float]:
    rng = np.random.default_rng(0)
    freqs, phases = rng.uniform(0.3, 3.0, size=(3, 3)), rng.uniform(0, 2 * np.pi, size=(3, 3))
    q0 = np.radians([0.0, 90.0, -10.0])
    swing = 0.1 * np.array([660.0, 230.0, 230.0]) / 3
    dt = DEFAULTS.physics_dt_s
    torques = [(ARM.gravity_torque(q0) + swing * np.sin(2 * np.pi * freqs * k * dt + phases).sum(axis=1)).tolist()
               for k in range(steps)]
    best = [float("inf")] * len(mechs)
    for _ in range(chunks):
        for i, m in enumerate(mechs):
            m.reset(q0)
            start = time.perf_counter()
            for tau in torques:
                m.step(tau)
            best[i] = min(best[i], (time.perf_counter() - start) / steps * 1e6)
    return best


def main() -> None:
    mechs = [mechanism(outer, inner, thr) for _, outer, inner, thr in CANDIDATES]
    costs = step_costs(mechs)
    for (label, outer, inner, thr), m, cost in zip(CANDIDATES, mechs, costs):
        mid = step_error(m, (-147.0, -130.0, -100.0, -70.0, -45.0, -33.0), 100)
        ends = step_error(m, (-149.5, -30.5), 20)
        print(f"{label:22s} {outer:3d}x{inner} thr {thr:<6g}: step_err {mid:8.4f}  ends_err {ends:8.4f}  "
              f"fixture {fixture_error(m):7.4f} Nm  us_step {cost:6.2f}")
        m.close()


if __name__ == "__main__":
    main()
