"""Perturbations of the identified arm (issue 14 item 6): does it move like a physical arm?

    ddarm_tools perturb [--arm mit_3dof_identified] [--short] [--composed] [--out runs/perturb]

Two changes a design model can predict: a 5 kg point payload at the tip (the simulator's
``payload_kg``; the servos' model does not know it, as a real servo would not), and the motors of
joints 1 and 2 swapped (the 25 cm motor on the base, the 35 cm one on joint 2; the servos design
their gains on the swapped arm, as they would after a rebuild). For each, the base's bandwidth and
stiffness experiments run on the identified arm and on the perturbed one, and the measured ratio
is printed beside the design model's:

- stiffness = K_p / r² of the base's hold (PVA) law, K_p from the servo's design on the arm it
  knows (``JointServo.torque_gains_nm``): a payload the servo does not know leaves K_p, so the
  model predicts no change; swapped motors change J and the current lag τ in K_p = x³ J / τ²,
  and when the load's torque F r exceeds what the drive gives the hold gives way: stiffness 0.
- bandwidth at about 90° span: the design model's -3 dB point is the linear loop's (the PV law's
  gains on the true inertia, ``closed_loop_polynomial``, with the zero K_v s when the law feeds the
  reference's velocity forward) or the torque-limited one, where the output's swing A/√2 at ω
  needs J (A/√2) ω² = τ_max (τ_max: the drive's torque at the current clamp at rest, k_t g I_inst).
  The torque-limited point is taken when it is the lower, and also when it is the higher if the
  linear point's error |1 − H| A exceeds the law's e_lin = τ_max / K_p: beyond it the braking
  curve's slope, 1/t_r, is several times K_p/K_v, and the law drives the joint to its torque limit
  (joint 3 of the identified arm at 90° span: 3.48 Hz measured, 2.91 Hz with the braking curve
  patched out, linear point 3.06 Hz).
- coupling (the 95° motor 2 -> motor 1 rows, joint 2 passive in its velocity loop; compared also
  as the true coupling's ratio, the run's ``coupling_truth``, which is what the model predicts,
  where the row's resolver counts add noise to a small swing): the passive
  joint's linearised motion J22 q̈2 + K_v q̇2 = −G23 q̈3 gives |q2/q3| = |G23| ω / √((J22 ω)² + K_v²),
  G from the plant (a payload moves G23 and J22) at the configuration the active joint holds (the
  PV law's static error against the plant's gravity, which a payload the servo does not know makes
  7°), K_v from the servo's design on the arm it knows; dry friction on the passive joint as its
  describing function, which holds the joint still when the coupling torque is at most 4F/π.
"""
from __future__ import annotations

import argparse
import copy
import math
import sys
from collections.abc import Callable
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from ..analysis.frequency import HALF_POWER_GAIN
from .seed_checks import minus_3_db_bandwidth_hz

EXPERIMENTS = {"bandwidth_base": "yt.bw.base", "stiffness_base": "yt.stiffness.base",
               "coupling_m2m1_95_0p5hz": "yt.t72.m2m1.95.0p5hz", "coupling_m2m1_95_5hz": "yt.t72.m2m1.95.5hz"}
"""Experiment -> its row; the coupling rows are in dB and compare as amplitude ratios."""


@dataclass(frozen=True)
class Perturbation:
    name: str
    description: str
    payload_kg: float = 0.0
    change_arm: Callable[[dict[str, Any]], None] | None = None


def _swap_motors_1_2(data: dict[str, Any]) -> None:
    j1, j2 = data["joints"]["joint1"], data["joints"]["joint2"]
    j1["motor"], j2["motor"] = j2["motor"], j1["motor"]


PERTURBATIONS = (
    Perturbation("payload_5kg", "a 5 kg point payload at the tip (unknown to the servos)", payload_kg=5.0),
    Perturbation("motors_1_2_swapped", "the motors of joints 1 and 2 swapped (bl25 on the base, bl35 on joint 2)",
                 change_arm=_swap_motors_1_2),
)


# ---------------------------------------------------------------- the design model's predictions
def _servo(arm, joint: str):
    from ddarm_control.laws import JointServo
    from ddarm_control.params import ServoParameters
    return JointServo(ServoParameters(arm=str(arm.params.source), joint=joint), arm)


def _torque_max_nm(servo) -> float:
    """The servo's drive at its current clamp, at rest: k_t g I_clamp (docs/DRIVE_MODEL.md). The
    servo's arm has the plant's motors (a payload is the only difference the servo does not know)."""
    return servo.loop.kt_nm_per_a * servo.loop.dc_gain * servo.current_limit_a


def predicted_stiffness_n_per_mm(servo_arm, q: np.ndarray, reach_m: float, force_n: float) -> float:
    """K_p / r² of joint 1's hold (PVA) law at ``q``, on the arm the servo designs on; 0 when the
    load's torque F r exceeds what joint 1's drive gives (the hold saturates and gives way)."""
    from ddarm_control.params import Mode
    servo = _servo(servo_arm, "joint1")
    servo.set_configuration(q)
    if force_n * reach_m > _torque_max_nm(servo):
        return 0.0
    return servo.torque_gains_nm(Mode.POSITION_ACCEL)[0] / reach_m ** 2 / 1000.0


def predicted_bandwidth_hz(servo_arm, plant_arm, q: np.ndarray, amplitude_rad: float,
                           joint: str = "joint1") -> float:
    """The PV law's -3 dB point (Hz) for a chirp of ``amplitude_rad`` on ``joint``: the linear loop's
    on the plant's true inertia, or the torque-limited one, where J (A/√2) ω² = τ_max (module docstring)."""
    import scipy.optimize

    from ddarm_control.design import NormalisedGains, closed_loop_polynomial
    from ddarm_control.params import Mode
    servo = _servo(servo_arm, joint)
    servo.set_configuration(q)
    kp, kv, _ = servo.torque_gains_nm(Mode.POSITION)
    j = float(plant_arm.inertia_matrix(q)[servo.index, servo.index])
    # the servo's gains (for the inertia it knows) on the true inertia j
    poly = closed_loop_polynomial(NormalisedGains(kp / j, kv / j, 0.0), servo.tau_s)
    # a fed-forward reference velocity adds the zero K_v s to the position reference's path
    numerator = poly[2:] if servo.pv_velocity_feedforward else poly[3:]
    response = lambda w: np.polyval(numerator, 1j * w) / np.polyval(poly, 1j * w)  # noqa: E731
    w_linear = scipy.optimize.brentq(lambda w: abs(response(w)) - HALF_POWER_GAIN, 1e-3, 1e5)
    torque_max = _torque_max_nm(servo)
    limited = minus_3_db_bandwidth_hz(torque_max / j, amplitude_rad)
    braking = abs(1.0 - response(w_linear)) * amplitude_rad > torque_max / kp
    return limited if braking else min(w_linear / (2.0 * math.pi), limited)


def held_configuration(servo_arm, plant_arm, q: np.ndarray, joint: int) -> np.ndarray:
    """Where a PV-servoed joint sits about its reference ``q``: the law feeds no gravity forward, so
    it holds the plant's gravity torque with a static error, q_j = q_ref,j − τ_g,j(q) / K_p
    (fixed point; K_p from the servo's design on the arm it knows)."""
    from ddarm_control.params import Mode
    servo = _servo(servo_arm, servo_arm.joint_names[joint])
    held = np.array(q, float)
    for _ in range(50):
        servo.set_configuration(held)
        new = q[joint] - plant_arm.gravity_torque(held)[joint] / servo.torque_gains_nm(Mode.POSITION)[0]
        if abs(new - held[joint]) < 1e-12:
            break
        held[joint] = new
    return held


def predicted_coupling_ratio(servo_arm, plant_arm, q: np.ndarray, active: int, passive: int,
                             frequency_hz: float, amplitude_rad: float) -> float:
    """Passive/active amplitude ratio of a coupling run (module docstring), dimensionless, about the
    configuration the PV-driven active joint holds (``held_configuration``: a payload the servo does
    not know sags it, which moves G23 where cos(α3 − α2) is near its zero), for the active joint's
    sine of ``amplitude_rad`` (rad). Dry friction F on the passive joint (the plant's
    ``coulomb_friction_nm``) enters as its describing function, a damping 4F/(π u) at the velocity
    amplitude u: (J22 ω u)² + (K_v u + 4F/π)² = T², T = |G23| A ω² the coupling torque's amplitude;
    a joint whose T is at most 4F/π is held still (0)."""
    from ddarm_control.params import Mode
    if not (math.isfinite(amplitude_rad) and amplitude_rad > 0.0):
        raise ValueError(f"the active joint's amplitude must be a positive finite angle (rad), got {amplitude_rad}")
    q = held_configuration(servo_arm, plant_arm, q, active)
    servo = _servo(servo_arm, servo_arm.joint_names[passive])
    servo.set_configuration(q)
    kv = servo.torque_gains_nm(Mode.POSITION)[1]
    g = plant_arm.inertia_matrix(q)
    w = 2.0 * math.pi * frequency_hz
    torque = abs(g[passive, active]) * amplitude_rad * w * w
    friction = 4.0 * plant_arm.params.joints[passive].coulomb_friction_nm / math.pi
    if torque <= friction:
        return 0.0
    inertia = g[passive, passive] * w
    a = inertia * inertia + kv * kv
    velocity = (-kv * friction + math.sqrt(a * torque * torque - (inertia * friction) ** 2)) / a
    return velocity / (w * amplitude_rad)


def _is_db(row: str) -> bool:
    from .reproduce import TABLE_7_II_PREFIX
    return row.startswith(TABLE_7_II_PREFIX)


def _ratio(row: str, perturbed: float, unperturbed: float) -> float:
    return 10.0 ** ((perturbed - unperturbed) / 20.0) if _is_db(row) else perturbed / unperturbed


def _true_coupling_db(result) -> float:
    """A coupling run's true coupling (``coupling_truth``: sine fit on the ground truth), dB: what
    the design model predicts, where the row (Table 7-II's reading) also carries resolver counts."""
    (passive,) = result.metrics["analyses"]["coupling_truth"]["passive"].values()
    return float(passive["fundamental_ratio_db"])


# ---------------------------------------------------------------- runs
COUPLING_ACTIVE, COUPLING_PASSIVE = 2, 1
"""Joint indices of the coupling experiments: joint 3 (motor 2) drives, joint 2 (motor 1) is passive."""


def _predicted(name: str, row: str, experiment, servo_arm, plant_arm, reference) -> float:
    """The design model's value of ``experiment``'s row on ``plant_arm`` servoed as ``servo_arm``
    (the stiffness test's reach taken on ``reference``: a payload or a motor swap leaves the geometry)."""
    q = np.radians(experiment.sim["initial_positions_deg"])
    if name == "stiffness_base":
        reach = float(np.hypot(*reference.tip_position(q)[:2]))
        return predicted_stiffness_n_per_mm(servo_arm, q, reach, float(np.linalg.norm(experiment.sim["tip_force_n"])))
    if _is_db(row):
        return predicted_coupling_ratio(servo_arm, plant_arm, q, COUPLING_ACTIVE, COUPLING_PASSIVE,
                                        float(experiment.commander["frequency_hz"]),
                                        float(experiment.commander["amplitude"][COUPLING_ACTIVE]))
    return predicted_bandwidth_hz(servo_arm, plant_arm, q, float(experiment.commander["amplitude"][0]))


def perturbed_set(base: dict[str, Any], p: Perturbation) -> dict[str, Any]:
    data = copy.deepcopy(base)
    data["name"] = f"{base['name']}_{p.name}"
    data.pop("provenance", None)
    if p.change_arm is not None:
        p.change_arm(data)
    return data


def run(arm: str, out_root: Path, short: bool, composed: bool,
        log: Callable[[str], None] = print) -> list[dict[str, Any]]:
    """Every perturbation × experiment: measured and predicted ratio to the unperturbed arm."""
    from ddarm_description import load_arm
    from ddarm_description.params import resolve_arm_path

    from .definition import load_experiment
    from .identify import write_set
    from .runner import run_experiment
    base = yaml.safe_load(resolve_arm_path(arm).read_text())
    sets_dir = out_root / "sets"
    reference = load_arm(arm)
    experiments = {name: load_experiment(name) for name in EXPERIMENTS}
    unperturbed: dict[str, Any] = {}
    predicted = {name: _predicted(name, row, experiments[name], reference, reference, reference)
                 for name, row in EXPERIMENTS.items()}
    results = []
    for name, row in EXPERIMENTS.items():
        experiment = experiments[name]
        exp = replace(experiment, sim={**experiment.sim, "arm": arm})
        unperturbed[name] = run_experiment(exp, out_root, short=short, composed=composed)
        log(f"perturb: {name} on {arm}: {row} = {unperturbed[name].rows[row]:.4g}")
    for p in PERTURBATIONS:
        path = write_set(perturbed_set(base, p), sets_dir / f"{p.name}.yaml")
        servo_arm = load_arm(path)                               # what the servos design on
        plant_arm = load_arm(path, payload_kg=p.payload_kg)      # what the simulator moves
        for name, row in EXPERIMENTS.items():
            experiment = experiments[name]
            sim = {**experiment.sim, "arm": str(path), "payload_kg": p.payload_kg}
            result = run_experiment(replace(experiment, sim=sim), out_root, short=short, composed=composed)
            before, after = predicted[name], _predicted(name, row, experiment, servo_arm, plant_arm, reference)
            base_row = unperturbed[name].rows[row]
            entry = {"perturbation": p.name, "description": p.description, "experiment": name, "row": row,
                     "unperturbed": base_row, "perturbed": result.rows[row],
                     "measured_ratio": _ratio(row, result.rows[row], base_row),
                     "predicted_unperturbed": before, "predicted_perturbed": after,
                     # a model that holds the unperturbed joint still predicts no ratio
                     "predicted_ratio": after / before if before > 0.0 else math.nan,
                     "run": str(result.run_dir)}
            if _is_db(row):
                entry["true_ratio"] = _ratio(row, _true_coupling_db(result), _true_coupling_db(unperturbed[name]))
            results.append(entry)
            log(f"perturb: {p.name}, {row}: measured × {entry['measured_ratio']:.3f}, "
                f"design model × {entry['predicted_ratio']:.3f}")
    return results


def markdown(results: list[dict[str, Any]], arm: str) -> str:
    lines = [f"| perturbation of `{arm}` | row | unperturbed | perturbed | measured ratio | true coupling's ratio "
             "| design model's ratio |", "|---|---|---|---|---|---|---|"]
    for r in results:
        true = f"× {r['true_ratio']:.3f}" if "true_ratio" in r else "—"
        lines.append(f"| {r['description']} | `{r['row']}` | {r['unperturbed']:.4g} | {r['perturbed']:.4g} | "
                     f"× {r['measured_ratio']:.3f} | {true} | × {r['predicted_ratio']:.3f} |")
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="ddarm_tools perturb", description=__doc__.split("\n")[0])
    p.add_argument("--arm", default="mit_3dof_identified", help="the parameter set to perturb")
    p.add_argument("--short", action="store_true", help="the experiments' short CI forms")
    p.add_argument("--composed", action="store_true", help="every node in one process (faster)")
    p.add_argument("--out", type=Path, default=Path("runs/perturb"), help="run directories and the report go here")
    a = p.parse_args(argv)
    try:
        from ddarm_description import load_arm_parameters
        load_arm_parameters(a.arm)
        results = run(a.arm, a.out, a.short, a.composed)
    except (ValueError, RuntimeError) as exc:
        print(f"ddarm_tools perturb: error: {exc}", file=sys.stderr)
        return 1
    import json
    (a.out / "perturbations.json").write_text(json.dumps(results, indent=2))
    (a.out / "perturbations.md").write_text(markdown(results, a.arm))
    print(markdown(results, a.arm), end="")
    return 0
