"""``ddarm_description`` console entry point: the arm-model report of a parameter set."""
from __future__ import annotations

import argparse
import json
import math
import sys

import numpy as np

from .decoupling import decoupling_residuals
from .errors import ParameterError
from .model import ArmModel, load_arm
from .params import list_arms
from .urdf import generate_urdf


def sample_configurations(arm: ArmModel, count: int, seed: int = 0) -> np.ndarray:
    """Uniform random joint vectors inside all limits (rejection sampling on the relative limit)."""
    rng = np.random.default_rng(seed)
    out = []
    while len(out) < count:
        q = rng.uniform(arm.lower, arm.upper)
        if arm.within_limits(q):
            out.append(q)
    return np.array(out)


def report_configuration(arm: ArmModel) -> np.ndarray:
    """Where the report evaluates G: the arm's nominal configuration, or (for an arm whose
    mid-ranges break the relative limit, e.g. prototype1_fivebar) a sample inside the limits."""
    try:
        return arm.nominal_configuration()
    except ValueError:
        return sample_configurations(arm, 1, seed=1)[0]


def max_reach_m(arm: ArmModel, samples: np.ndarray) -> float:
    """Largest distance of the tip from the base axis (yaw arms) or the base pivot (planar)."""
    tips = np.array([arm.tip_position(q) for q in samples])
    if arm.params.base_yaw:
        return float(np.max(np.hypot(tips[:, 0], tips[:, 1])))
    return float(np.max(np.linalg.norm(tips[:, :2] if arm.params.plane == "horizontal"
                                       else tips[:, [0, 2]], axis=1)))


def build_report(arm: ArmModel, n_samples: int = 2000) -> dict:
    p = arm.params
    samples = sample_configurations(arm, n_samples)
    g_samples = np.array([arm.inertia_matrix(q) for q in samples])
    diag = np.einsum("kii->ki", g_samples)
    off = np.abs(g_samples - np.einsum("ki,ij->kij", diag, np.eye(arm.n)))
    ratio = float(np.max(off / np.sqrt(np.einsum("ki,kj->kij", diag, diag))))
    configs = {"nominal": report_configuration(arm)}
    configs.update({f"sample_{i}": q for i, q in enumerate(samples[:2])})
    report = {
        "name": p.name, "description": p.description, "kind": p.kind, "plane": p.plane,
        "source": p.source,
        "links": {name: {"role": l.role, "mass_kg": l.mass_kg, "length_m": l.length_m,
                         "com_m": l.com_m, "lateral_m": l.lateral_m} for name, l in p.links.items()},
        "linkage_mass_kg": p.linkage_mass_kg,
        "total_moving_mass_kg": float(sum(b.mass_kg for b in arm.bodies)),
        "max_reach_m": max_reach_m(arm, samples),
        "joints": {},
        "inertia_at": {k: {"q_deg": np.degrees(q).round(3).tolist(),
                           "G_kg_m2": arm.inertia_matrix(q).round(6).tolist(),
                           "gravity_nm": arm.gravity_torque(q).round(4).tolist()} for k, q in configs.items()},
        "inertia_over_workspace": {
            "samples": n_samples,
            "max_offdiag_over_sqrt_diag_product": ratio,
            "diagonal_min_kg_m2": diag.min(axis=0).tolist(),
            "diagonal_max_kg_m2": diag.max(axis=0).tolist(),
        },
    }
    g_nominal = arm.inertia_matrix(configs["nominal"])
    for i, j in enumerate(p.joints):
        entry = {"lower_deg": math.degrees(j.lower_rad), "upper_deg": math.degrees(j.upper_rad)}
        if j.motor is not None:
            drive = arm.catalogue.drive(j.motor)
            m = drive.motor
            load = max(0.0, g_nominal[i, i] - m.rotor_inertia_kg_m2)
            entry.update({
                "motor": j.motor, "kt_nm_per_a": m.kt_nm_per_a, "phase_resistance_ohm": m.phase_resistance_ohm,
                "phase_inductance_h": drive.phase_inductance_h, "pwm_gain_v_per_v": drive.pwm_gain_v_per_v,
                "pole_pairs": m.pole_pairs, "stator_slots": m.stator_slots,
                "open_loop_poles_no_load_hz": drive.open_loop_poles_hz().tolist(),
                "open_loop_poles_with_arm_hz": drive.open_loop_poles_hz(load).tolist(),
            })
        entry["motor_constant_nm_per_sqrt_w"] = float(arm.motor_constants()[i]) if (
            j.motor or j.motor_constant_nm_per_sqrt_w) else None
        report["joints"][j.name] = entry
    if p.kind == "parallel_drive":
        r = decoupling_residuals(p)
        report["decoupling"] = {"c12_kg_m2": r.c12, "c13_kg_m2": r.c13, "c23_kg_m2": r.c23,
                                "ratio_6_5": r.ratio_6_5}
    return report


def format_report(r: dict) -> str:
    lines = [f"arm {r['name']}: {r['description']}", f"  kind {r['kind']}, {r['plane']} plane, from {r['source']}",
             f"  linkage mass {r['linkage_mass_kg']:.3f} kg, moving mass with motors "
             f"{r['total_moving_mass_kg']:.3f} kg, max reach {r['max_reach_m']:.3f} m", "  links:"]
    for name, l in r["links"].items():
        lines.append(f"    {name:8s} {l['role']:16s} m={l['mass_kg']:.3f} kg  l={l['length_m']:.3f} m  "
                     f"g={l['com_m']:.4f} m  lateral={l['lateral_m']:+.5f} m")
    lines.append("  joints:")
    for name, j in r["joints"].items():
        line = f"    {name} [{j['lower_deg']:.1f}, {j['upper_deg']:.1f}] deg"
        if "motor" in j:
            line += (f"  motor {j['motor']}: Kt {j['kt_nm_per_a']:.3f} Nm/A, R {j['phase_resistance_ohm']:.3f} ohm, "
                     f"L {1e3 * j['phase_inductance_h']:.1f} mH, poles no load "
                     f"{j['open_loop_poles_no_load_hz'][0]:.3f}/{j['open_loop_poles_no_load_hz'][1]:.2f} Hz, "
                     f"with arm {j['open_loop_poles_with_arm_hz'][0]:.3f}/{j['open_loop_poles_with_arm_hz'][1]:.2f} Hz")
        elif j["motor_constant_nm_per_sqrt_w"]:
            line += f"  k_m {j['motor_constant_nm_per_sqrt_w']} Nm/sqrt(W)"
        lines.append(line)
    for key, item in r["inertia_at"].items():
        lines.append(f"  G at {key} q={item['q_deg']} deg  (kg m^2); gravity {item['gravity_nm']} Nm")
        lines.extend("    " + " ".join(f"{v:+10.5f}" for v in row) for row in item["G_kg_m2"])
    w = r["inertia_over_workspace"]
    lines.append(f"  over {w['samples']} configurations: max |G_ij|/sqrt(G_ii G_jj) = "
                 f"{w['max_offdiag_over_sqrt_diag_product']:.3e}; diagonal range "
                 + ", ".join(f"[{a:.4f}, {b:.4f}]" for a, b in zip(w["diagonal_min_kg_m2"], w["diagonal_max_kg_m2"])))
    if "decoupling" in r:
        d = r["decoupling"]
        ratio = "n/a" if d["ratio_6_5"] is None else f"{d['ratio_6_5']:.6f} (2 when decoupled)"
        if d["c12_kg_m2"] is None:
            lines.append(f"  decoupling (6.2): c23 {d['c23_kg_m2']:+.3e} kg m^2")
        else:
            lines.append(f"  decoupling (6.4): c12 {d['c12_kg_m2']:+.3e}  c13 {d['c13_kg_m2']:+.3e}  "
                         f"c23 {d['c23_kg_m2']:+.3e} kg m^2; (6.5) ratio {ratio}")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="ddarm_description",
                                     description="Print the arm-model report of parameter sets.")
    parser.add_argument("arms", nargs="*", default=["mit_3dof"],
                        help=f"parameter-set names or YAML paths (shipped: {', '.join(list_arms())})")
    parser.add_argument("--json", action="store_true", help="print JSON instead of text")
    parser.add_argument("--urdf", metavar="PATH", help="also write the URDF of the (single) arm to PATH")
    parser.add_argument("--samples", type=int, default=2000, help="configurations sampled over the workspace")
    args = parser.parse_args(argv)
    if args.urdf and len(args.arms) != 1:
        parser.error("--urdf takes exactly one arm")
    if args.samples < 1:
        parser.error("--samples must be >= 1")
    try:
        reports = []
        for name in args.arms:
            arm = load_arm(name)
            reports.append(build_report(arm, args.samples))
            if args.urdf:
                generate_urdf(arm).write(args.urdf)
    except (ParameterError, OSError) as exc:
        print(f"ddarm_description: error: {exc}", file=sys.stderr)
        return 2
    if args.json:
        print(json.dumps(reports if len(reports) > 1 else reports[0], indent=2))
    else:
        print("\n\n".join(format_report(r) for r in reports))
    return 0


if __name__ == "__main__":
    sys.exit(main())
