"""`ddarm-design reproduce`: our value for every row of seed_values_design.yaml, compared."""
from __future__ import annotations

from pathlib import Path

import numpy as np

from . import accel_sets as acc
from . import replay as rp
from . import seeds
from . import sizing as sz
from .analyses import KD_TYPE3_MISSING_D11, DrivePair
from .arms import JointInertiaAdded, resolve_arm, tools_config_dir
from .report import Report

KD_TAU, KD_RATE, KD_QD = 30.0, 5.0, (5.0, -5.0)             # KD (2.6), (2.7), Table 2
LAB_Q = (0.0, np.radians(90.0))                                # KD §5.4 and §6
LAB_A_REQUIRED = 3.0                                           # m/s², KD §5.4
LAB_MOTOR = sz.ActuatorMassModel(1.133, valid_range_nm=(0.2, 5.0))
"""Motor 2 mass implied by (2.32) (2.259 - 1.126 kg; '~1.1 kg' in the text), gearing 0.2-5 Nm."""
LAB_QD_IM = (1.0, 0.0)   # relative rates of absolute link rates (1, 1) rad/s (SOURCES §3A)
LAB_RATE_LOCAL = 1.0     # |qd_i| <= 1 rad/s, relative (SOURCES §3A)
YT_ELBOW_DEG = (35.0, 60.0, 90.0, 170.0)
YT_POWER_W = 1000.0


def seed_file() -> Path:
    return tools_config_dir() / "seed_values_design.yaml"


def _kd_values() -> dict:
    ours = {}
    deg = np.radians
    for kind in (1, 2, 3):
        arm = resolve_arm(f"kd_type{kind}")
        models = {"": arm}
        if kind == 3:
            models["+d11"] = JointInertiaAdded(arm, 0, KD_TYPE3_MISSING_D11)
        for table, tau in (("t2", KD_TAU), ("t3", 2 * KD_TAU)):
            values = {}
            for tag, model in models.items():
                for q2 in (45, 90):
                    values[f"su{q2}" + tag] = acc.startup_set(model, (0, deg(q2)), tau).isotropic_margin
                values["im" + tag] = acc.inmotion_set(model, (0, deg(45)), KD_QD, tau).isotropic_margin
                values["local" + tag] = acc.local_set(model, (0, deg(45)), tau, KD_RATE).isotropic_margin
            for key in ("su45", "su90", "im", "local"):
                note = (f"With D11 + {KD_TYPE3_MISSING_D11} kg m²: {values[key + '+d11']:.4g}." if kind == 3 else "")
                if key == "local" and values[key] <= 0:
                    note = f"Ours: no isotropic acceleration exists (signed margin {values[key]:.4g}). " + note
                ours[f"kd.{table}.type{kind}.{key}"] = (values[key], note)
    return ours


def _sizing_values() -> dict:
    from ddarm_description import ArmModel

    lab, printed = resolve_arm("kd_lab_arm"), resolve_arm("kd_lab_arm_2_32")
    ours = {}
    kwargs = {"start-up": {}, "in-motion": {"qd": LAB_QD_IM}, "local": {"rate_max": LAB_RATE_LOCAL}}
    for cond, tag in (("start-up", "su"), ("in-motion", "im"), ("local", "local")):
        direct = acc.minimum_torques(printed, LAB_Q, LAB_A_REQUIRED, cond, **kwargs[cond])
        ours[f"kd.s.{tag}.tau1"] = (direct[0], "")
        ours[f"kd.s.{tag}.tau2"] = (direct[1], "")
        loop = sz.size_actuators(ArmModel.from_params, lab.params, LAB_Q, LAB_A_REQUIRED, cond, LAB_MOTOR,
                                 **kwargs[cond])
        ours[f"kd.s.loop.{tag}.tau1"] = (loop.tau_o_nm[0], f"Converged in {len(loop.iterations)} iterations; "
                                         f"tau2o = {loop.tau_o_nm[1]:.4f} Nm (below the 0.2 Nm gearing range).")
        if cond == "start-up":
            first = loop.iterations[0].tau_o_nm
            ours["kd.s.it1.tau1"], ours["kd.s.it1.tau2"] = (first[0], ""), (first[1], "")
            loaded = loop.iterations[1].arm_links
            ours["kd.s.232.a1"] = (loaded["link1"].com_m, "")
            ours["kd.s.232.I1"] = (loaded["link1"].inertia_kg_m2[1], "")
            ours["kd.s.232.m2"] = (loaded["link2"].mass_kg, "")
    return ours


def _experiment_values(inputs: dict) -> dict:
    printed = resolve_arm("kd_lab_arm_2_32")
    tau = np.array(inputs["kd.s6.torque"])
    a_matrix = acc.acceleration_matrix(printed, LAB_Q)
    a_cal, b_cal = a_matrix @ tau, a_matrix @ (tau * [1, -1])
    ours = {f"kd.t4.cal.{v}.{c}": (vec[i], "") for v, vec in (("A", a_cal), ("B", b_cal)) for i, c in enumerate("xy")}
    a_max, a_iso = rp.startup_measures_from_vertices(inputs["kd.t4.exp.A"], inputs["kd.t4.exp.B"])
    ours["kd.t5.aiso.exp"] = (a_iso, "")
    ours["kd.t5.amax.exp"] = (a_max, "")
    return ours


def _yt_values() -> dict:
    drives = DrivePair(resolve_arm("prototype1_fivebar"))
    ours = {"yt.lambda.parallel": (drives.lambda_m(np.radians(90.0))[0], "")}
    for angle in YT_ELBOW_DEG:
        ours[f"yt.lambda.serial{angle:.0f}"] = (drives.lambda_m(np.radians(angle))[1], "")
    ours["yt.crossover"] = (np.degrees(drives.crossover()),
                            "Joint range starts at 35°, 0.66° below it (SOURCES §3B-3).")
    force, where = drives.weakest_force(YT_POWER_W, 0)
    ours["yt.fmax.1kw"] = (force, f"Reached at elbow {np.degrees(where):.2f}° (input links orthogonal).")
    return ours


def run_reproduce(out_dir: Path, seed_path: Path | None = None) -> list[seeds.Comparison]:
    """Write design.csv and design.md (plus report.md/metrics.json) into out_dir."""
    seed_path = Path(seed_path) if seed_path is not None else seed_file()
    rows = seeds.load_seed_values(seed_path)
    ours = {**_kd_values(), **_sizing_values(), **_experiment_values(seeds.load_seed_inputs(seed_path)), **_yt_values()}
    table = seeds.compare(rows, {k: v for k, v in ours.items() if k in {r.id for r in rows}})
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    seeds.write_csv(table, out_dir / "design.csv")
    counts = {v: sum(r.verdict == v for r in table) for v in ("reproduced", "seed inconsistent", "MISMATCH")}
    summary = ", ".join(f"{n} {v}" for v, n in counts.items())
    markdown = (f"# Design analysis: seed vs ours\n\nSeed values from `{seed_path.name}`; {summary}. A value is "
                f"reproduced when it is within one unit of the last printed digit. 'seed inconsistent' rows are those "
                f"SOURCES §3 shows cannot follow from the seed's own data; ours is printed with a note.\n\n"
                + seeds.markdown_table(table))
    (out_dir / "design.md").write_text(markdown)
    report = Report(out_dir, "Design analysis: seed vs ours")
    report.text(markdown.split("\n", 2)[2])
    report.metrics = {"counts": counts, "rows": [{"id": r.seed.id, "seed": r.seed.seed_value, "ours": r.ours,
                                                  "error_pct": r.error_pct, "verdict": r.verdict} for r in table]}
    report.write()
    return table
