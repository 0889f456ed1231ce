"""The estimator against the simulator's ground truth: fig. 7-8 (constant torque swept over rotor
positions) and the fig. 7-7 CW/CCW slope asymmetry (docs/TORQUE_ESTIMATOR.md §7).

fig. 7-8: every joint is locked by the fixture at each position of a grid. In each direction the
current request is regulated until the *delivered* torque (ground truth) equals the constant
``±torque_fraction · kt · I_continuous``: it is a torque loop on the fixture's measurement, as on
a rig. Two corrections of ``I ← I · τ0/τ`` suffice because at a locked position the torque is
linear in the request; the ground truth is then constant to about 1e-4 relative. The statistic is
``variation_pct_of_mean`` of the estimate, without (``ripple_compensation=False``) and with the
Kt(θ) correction, and the error against the ground truth.

fig. 7-7: at positions covering one electrical period, ±torques are applied and the App. B sum
(volts) is regressed on the applied torque per direction, for the calibrated estimator and for
variants with a misadjusted commutation offset and/or the isolation offsets not removed.

CLI: ``ros2 run ddarm_torque_estimator sim_acceptance --calibration FILE [--positions 520] [--seed 1]``.
"""
from __future__ import annotations

import argparse
import math
import sys
from dataclasses import dataclass, replace
from typing import TYPE_CHECKING

import numpy as np

from ddarm_torque_estimator.calibration import CalibrationData, direction_sensitivities_v_per_nm, variation_pct_of_mean
from ddarm_torque_estimator.estimator import Calibration, TorqueEstimator, load_calibrations

from .run import RunConfig, joint_models, position_grid, position_seed, run, segment

if TYPE_CHECKING:
    from ddarm_sim.simulation import SimConfig

REGULATION_PASSES = 3
"""Request, measure, correct: the first pass uses the catalogue kt, the next two correct it."""


@dataclass(frozen=True)
class SweepConfig:
    seed: int = 1
    """Different from the calibration run's seed (0): other noise and other rotor angles."""
    positions: int = 520
    """Full sweep: 0.25 deg steps over the 130 deg grid of joints 2 and 3 (0.63 deg on joint 1)."""
    torque_fraction: float = 0.6
    """Constant torque as a fraction of kt · I_continuous (46 Nm on bl25, 118 Nm on bl35)."""
    settle_ticks: int = RunConfig.settle_ticks
    sim: SimConfig | None = None


@dataclass(frozen=True)
class Fig78Direction:
    direction: str
    torque_nm: float
    rotor_angle_rad: np.ndarray
    true_nm: np.ndarray
    uncorrected_nm: np.ndarray
    corrected_nm: np.ndarray

    @property
    def uncorrected_pct(self) -> float:
        return variation_pct_of_mean(self.uncorrected_nm)

    @property
    def corrected_pct(self) -> float:
        return variation_pct_of_mean(self.corrected_nm)

    @property
    def truth_pct(self) -> float:
        return variation_pct_of_mean(self.true_nm)

    @property
    def corrected_error_pct(self) -> float:
        """max |τ̂ - τ| / |τ0|: includes any scale error, which the variation statistic hides."""
        return float(100 * np.max(np.abs(self.corrected_nm - self.true_nm)) / abs(self.torque_nm))

    def line(self, joint: str) -> str:
        return (f"fig78 {joint} {self.direction:8s} tau={self.torque_nm:8.2f} Nm n={len(self.true_nm):4d} "
                f"uncorrected ±{self.uncorrected_pct:.2f} % corrected ±{self.corrected_pct:.2f} % of mean; "
                f"max|err| vs truth {self.corrected_error_pct:.2f} %; truth ±{self.truth_pct:.3f} %")


def fig78_sweep(calibrations: dict[str, Calibration],
                config: SweepConfig = SweepConfig()) -> dict[str, tuple[Fig78Direction, ...]]:
    """The fig. 7-8 experiment on every joint that has a calibration."""
    from ddarm_sim.simulation import SimConfig, Simulation

    base = config.sim if config.sim is not None else SimConfig()
    rng = np.random.default_rng(config.seed)
    sim = Simulation(replace(base, seed=position_seed(config.seed, -1)))
    try:
        arm, n = sim.arm, sim.arm.n
        names = list(sim.joint_names)
        joints = [j for j in names if j in calibrations]
        motors, sensors = joint_models(base.arm, tuple(names))
        tau0 = np.array([config.torque_fraction * motors[j].kt_nm_per_a * motors[j].continuous_current_a
                         for j in names])
        grid = position_grid(arm.lower, arm.upper, config.positions, rng)
        samples = {d: {k: [] for k in ("theta", "adc", "true")} for d in (1, -1)}
        for k, q in enumerate(grid):
            sim.config = replace(base, seed=position_seed(config.seed, k), initial_positions_rad=tuple(q))
            sim.reset()
            sim.set_locked([True] * n)
            for d in (1, -1):
                target = d * tau0
                request = target / np.array([motors[j].kt_nm_per_a for j in names])
                for _ in range(REGULATION_PASSES):
                    for _ in range(config.settle_ticks):
                        sim.advance(request)
                    delivered = sim.sample().motor_torque_nm
                    request = request * target / delivered
                for _ in range(config.settle_ticks):
                    sim.advance(request)
                s = sim.sample()
                samples[d]["theta"].append(s.position_rad)
                samples[d]["adc"].append(s.phase_adc_counts)
                samples[d]["true"].append(s.motor_torque_nm)
    finally:
        sim.close()
    out = {}
    for joint in joints:
        j = names.index(joint)
        est_u = TorqueEstimator(calibrations[joint], sensors, ripple_compensation=False)
        est_c = TorqueEstimator(calibrations[joint], sensors)
        rows = []
        for d, label in ((1, "positive"), (-1, "negative")):
            theta = np.array(samples[d]["theta"])[:, j]
            adc = np.array(samples[d]["adc"])[:, j]
            rows.append(Fig78Direction(label, float(d * tau0[j]), theta, np.array(samples[d]["true"])[:, j],
                                       est_u.estimate(adc, theta).torque_nm, est_c.estimate(adc, theta).torque_nm))
        out[joint] = tuple(rows)
    return out


@dataclass(frozen=True)
class AsymmetryRow:
    variant: str
    ratios: np.ndarray
    """CCW/CW (negative/positive direction) sensitivity ratio at each rotor position."""
    positive_v_per_nm: np.ndarray
    negative_v_per_nm: np.ndarray

    def line(self) -> str:
        r = self.ratios
        return (f"fig77 {self.variant:42s} CW {np.mean(self.positive_v_per_nm):.4f} CCW "
                f"{np.mean(self.negative_v_per_nm):.4f} V/Nm; CCW/CW ratio {r.min():.3f} … {r.max():.3f} "
                f"(mean {r.mean():.3f})")


def asymmetry_variants(cal: Calibration) -> dict[str, tuple[Calibration, bool]]:
    """Estimator variants of the fig. 7-7 study: (calibration, flow correction)."""
    zero = (0.0, 0.0, 0.0)
    out = {}
    for flow in (True, False):
        tag = "with (A.i)" if flow else "without (A.i)"
        out[f"calibrated, {tag}"] = (cal, flow)
        for eps in (10.0, 30.0):
            out[f"commutation +{eps:.0f} deg el, {tag}"] = (
                cal.with_changes(commutation_offset_rad=cal.commutation_offset_rad + math.radians(eps)), flow)
        out[f"offsets not removed, {tag}"] = (cal.with_changes(offsets_v=zero), flow)
        out[f"offsets not removed + 30 deg el, {tag}"] = (
            cal.with_changes(offsets_v=zero, commutation_offset_rad=cal.commutation_offset_rad + math.radians(30)),
            flow)
    return out


def fig77_asymmetry(calibration: Calibration, joint: str, *, seed: int = 2, positions: int = 40, levels: int = 10,
                    sim: SimConfig | None = None) -> list[AsymmetryRow]:
    """Direction sensitivities at ``positions`` rotor angles 1 electrical period / positions apart."""
    from ddarm_description import load_arm
    from ddarm_sim.simulation import SimConfig

    base = sim if sim is not None else SimConfig()
    arm = load_arm(base.arm)
    names = list(arm.joint_names)
    j = names.index(joint)
    motors, sensors = joint_models(base.arm, tuple(names))
    period = 2 * math.pi / motors[joint].pole_pairs
    mid = 0.5 * (arm.lower + arm.upper)
    grid = np.tile(mid, (positions, 1))
    # Only the studied joint moves; the other joints stay locked at mid-range. The positions sit half
    # a resolver count off the count grid: a rotor held exactly on a count boundary (mid-range 90° is
    # one) reads either count, tick by tick, as the fixture's nanoradian residual motion goes, and
    # so does the drive's commutation ROM index, which would mix a third effect into the study.
    half_count = math.pi / 2 ** sensors.resolver_bits
    grid[:, j] = mid[j] + half_count + (np.arange(positions) - positions / 2) * period / positions
    cfg = RunConfig(seed=seed, positions=positions, levels=levels, zero_ticks=10, sim=base)
    rec = run(cfg, grid=grid)
    zero, loaded = segment(rec, j, cfg.settle_ticks)
    theta, adc, tau = rec.position_rad[:, j], rec.adc_counts[:, j], rec.motor_torque_nm[:, j]
    groups = np.round((rec.true_position_rad[:, j] - mid[j]) / (period / positions)).astype(int)
    rows = []
    for variant, (cal, flow) in asymmetry_variants(calibration).items():
        est = TorqueEstimator(cal, sensors, flow_correction=flow)
        pos, neg = [], []
        for g in np.unique(groups[loaded]):
            sel = loaded & (groups == g)
            data = CalibrationData(theta[sel], adc[sel], tau[sel], adc[zero & (groups == g)])
            p, n = direction_sensitivities_v_per_nm(est, data, np.ones(int(sel.sum()), dtype=bool))
            pos.append(p)
            neg.append(n)
        pos, neg = np.array(pos), np.array(neg)
        rows.append(AsymmetryRow(variant, neg / pos, pos, neg))
    return rows


def main(argv: list[str] | None = None) -> int:
    from ddarm_sim.simulation import SimConfig

    p = argparse.ArgumentParser(prog="sim_acceptance", description=__doc__.splitlines()[0])
    p.add_argument("--calibration", required=True, help="calibration YAML (from `calibrate`)")
    p.add_argument("--positions", type=int, default=SweepConfig.positions)
    p.add_argument("--seed", type=int, default=SweepConfig.seed)
    p.add_argument("--asymmetry-joint", default="joint2")
    p.add_argument("--phase-sequence", default=SimConfig.phase_sequence, choices=("reversed", "forward"))
    p.add_argument("--commutation-offsets", type=float, nargs="+", default=None, metavar="RAD")
    a = p.parse_args(argv)
    try:
        cals = load_calibrations(a.calibration)
    except ValueError as exc:
        print(f"sim_acceptance: {exc}", file=sys.stderr)
        return 2
    sim = SimConfig(phase_sequence=a.phase_sequence,
                    commutation_offsets_rad=tuple(a.commutation_offsets) if a.commutation_offsets else None)
    result = fig78_sweep(cals, SweepConfig(seed=a.seed, positions=a.positions, sim=sim))
    for joint, rows in result.items():
        for row in rows:
            print(row.line(joint))
    if a.asymmetry_joint in cals:
        for row in fig77_asymmetry(cals[a.asymmetry_joint], a.asymmetry_joint, sim=sim):
            print(row.line())
    return 0


if __name__ == "__main__":
    sys.exit(main())
