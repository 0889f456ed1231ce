"""The five design analyses as functions that fill a Report (metrics.json, PNGs, report.md)."""
from __future__ import annotations

import numpy as np
from matplotlib.patches import Circle, Ellipse, Polygon
from scipy.optimize import brentq, minimize_scalar

from . import accel_sets as acc
from . import decoupling as dec
from . import power as pw
from . import replay as rp
from . import sizing as sz
from .arms import JointInertiaAdded, link_angle_transform, require_planar
from .errors import DesignInputError
from .report import Report, fmt, new_figure, vec

CONDITIONS = ("start-up", "in-motion", "local")
KD_TYPE3_MISSING_D11 = 0.104
"""kg m² that SOURCES §3A finds missing from KD's printed type-3 D11 (≈ I2, a pulley or a
link-2-sized inertia at joint 1): with it Table 2's type-3 column is reproduced."""
DECOUPLED_COUPLING = 1e-9
"""|h_ij|/sqrt(h_ii h_jj) below this counts as decoupled: rounding in H is ~1e-16 relative, and
any real mass imbalance of a physical arm gives 1e-4 or more."""


# ------------------------------------------------------------------------------------ power
class DrivePair:
    """Parallel- and serial-drive Jacobians (m/rad) of one planar arm's tip kinematics."""

    def __init__(self, arm):
        require_planar(arm)
        self.arm = arm
        self.t = link_angle_transform(arm)
        self.km = arm.motor_constants()

    def q_from_angles(self, theta1: float, relative: float) -> np.ndarray:
        return np.linalg.solve(self.t, [theta1, theta1 + relative])

    def jacobians(self, q) -> tuple[np.ndarray, np.ndarray]:
        parallel = self.arm.tip_jacobian_planar(q) @ np.linalg.inv(self.t)
        return parallel, parallel @ pw.SERIAL_FROM_PARALLEL

    def lambda_m(self, elbow_interior: float) -> tuple[float, float]:
        """(parallel, serial) lambda_m (W/N²) at an interior elbow angle (rad)."""
        return tuple(pw.mean_dissipation_ratio(pw.dissipation_matrix(j, self.km))
                     for j in self.jacobians(self.q_from_angles(0.0, np.pi - elbow_interior)))

    def link_lengths(self) -> np.ndarray:
        return np.linalg.norm(self.jacobians(self.q_from_angles(0.0, 1.0))[0], axis=0)

    def crossover(self) -> float | None:
        """Interior elbow angle (rad) where both drives dissipate alike, found numerically."""
        gap = lambda a: self.lambda_m(a)[1] - self.lambda_m(a)[0]  # noqa: E731
        lo, hi = 1e-3, np.pi - 1e-3
        return float(brentq(gap, lo, hi, xtol=1e-12)) if gap(lo) * gap(hi) < 0 else None

    def relative_limits(self) -> tuple[float, float]:
        rel = self.arm.params.relative_limits_rad
        return rel if rel is not None else (np.radians(-170.0), np.radians(170.0))

    def weakest_force(self, power_w: float, drive: int) -> tuple[float, float]:
        """Smallest major-axis force (N) over the relative-angle range and where (interior, rad)."""
        lo, hi = self.relative_limits()
        force = lambda r: pw.force_ellipse(pw.dissipation_matrix(  # noqa: E731
            self.jacobians(self.q_from_angles(0.0, r))[drive], self.km), power_w).max_force_n
        grid = np.linspace(lo, hi, 181)
        start = grid[int(np.argmin([force(r) for r in grid]))]
        step = grid[1] - grid[0]
        best = minimize_scalar(force, bounds=(max(lo, start - step), min(hi, start + step)),
                               method="bounded", options={"xatol": 1e-10})
        return float(best.fun), float(np.pi - abs(best.x))


def run_power(arm, report: Report, power_w: float = 1000.0, theta1_deg=(0.0, 90.0),
              theta1_points: int = 4, relative_points: int = 6) -> dict:
    """Force ellipses over a grid (fig. 2-6), lambda_m of both drives (fig. 2-7), crossover and
    the maximum tip force at ``power_w`` total dissipation."""
    drives = DrivePair(arm)
    if theta1_points < 1 or relative_points < 2:
        raise DesignInputError("power grid needs >= 1 theta1 point and >= 2 relative-angle points")
    lo, hi = drives.relative_limits()
    cells = []
    fig, ax = new_figure(f"{arm.name}: force ellipses at {power_w:g} W (parallel drive)",
                         "tip x (m)", "tip height / y (m)", equal=True)
    scale = None
    for theta1 in np.radians(np.linspace(*theta1_deg, theta1_points)):
        for rel in np.linspace(lo, hi, relative_points):
            q = drives.q_from_angles(theta1, rel)
            j_par, j_ser = drives.jacobians(q)
            ell = [pw.force_ellipse(pw.dissipation_matrix(j, drives.km), power_w, f"q = {np.degrees(q)}")
                   for j in (j_par, j_ser)]
            tip = arm.tip_position_planar(q)
            cells.append({"q_deg": np.degrees(q), "tip_m": tip, "elbow_interior_deg": np.degrees(np.pi - abs(rel)),
                          "parallel_semi_axes_n": ell[0].semi_axes_n, "serial_semi_axes_n": ell[1].semi_axes_n,
                          "parallel_lambda_m": float(np.mean(ell[0].eigenvalues_w_per_n2)),
                          "serial_lambda_m": float(np.mean(ell[1].eigenvalues_w_per_n2))})
            # one common scale: the largest ellipse spans ~1/6 of the link-length sum
            scale = scale or drives.link_lengths().sum() / 6.0 / ell[0].max_force_n
            ax.add_patch(Ellipse(tip, 2 * scale * ell[0].semi_axes_n[0], 2 * scale * ell[0].semi_axes_n[1],
                                 angle=np.degrees(ell[0].major_axis_angle_rad), fill=False, color="C0"))
            ax.plot(*tip, "k.", ms=3)
    ax.plot(0, 0, "ks")
    ax.autoscale_view()
    ax.text(0.02, 0.02, f"ellipse scale: 1 N = {1000 * scale:.3g} mm", transform=ax.transAxes)
    report.figure(fig, "force_ellipses", "Force ellipses over the workspace, parallel drive (thesis fig. 2-6)")

    interior = np.radians(np.linspace(1.0, 179.0, 357))
    curves = np.array([drives.lambda_m(a) for a in interior])
    crossover = drives.crossover()
    lengths = drives.link_lengths()
    closed = pw.crossover_elbow_angle(*lengths)
    fig, ax = new_figure(f"{arm.name}: mean power-dissipation ratio", "interior elbow angle (deg)",
                         "lambda_m (W/N²)")
    ax.plot(np.degrees(interior), curves[:, 0], label="parallel drive (2.7)")
    ax.plot(np.degrees(interior), curves[:, 1], label="serial drive (2.8)")
    band = np.pi - np.abs(np.array([lo, hi]))
    ax.axvspan(np.degrees(band.min()), np.degrees(band.max()), alpha=0.1, color="g", label="joint range")
    if crossover is not None:
        ax.axvline(np.degrees(crossover), color="k", ls="--", label=f"crossover {np.degrees(crossover):.2f}°")
    ax.legend()
    report.figure(fig, "lambda_m", "Mean power-dissipation ratio vs interior elbow angle (thesis fig. 2-7)")

    weakest = [drives.weakest_force(power_w, d) for d in (0, 1)]
    metrics = {
        "arm": arm.name, "power_w": power_w, "motor_constants_nm_per_sqrt_w": drives.km,
        "link_lengths_m": lengths,
        "lambda_m_parallel_w_per_n2": {"min": float(curves[:, 0].min()), "max": float(curves[:, 0].max())},
        "crossover_elbow_deg": None if crossover is None else float(np.degrees(crossover)),
        "crossover_closed_form_deg": None if closed is None else float(np.degrees(closed)),
        "weakest_major_axis_force_n": {"parallel": weakest[0][0], "serial": weakest[1][0],
                                       "parallel_at_elbow_deg": float(np.degrees(weakest[0][1]))},
        "grid": cells,
    }
    report.text(f"Arm **{arm.name}**, motor constants {drives.km.tolist()} Nm/√W, link lengths "
                f"{np.round(lengths, 4).tolist()} m (from the Jacobian). L = J diag(1/km²) Jᵀ (2.4); the "
                f"serial drive is the same linkage with motor 2 on the relative elbow angle.")
    report.table(["quantity", "value"], [
        ["λm parallel (W/N²), min..max over elbow angle",
         f"{fmt(curves[:, 0].min())} .. {fmt(curves[:, 0].max())}"],
        ["λm serial (W/N²), min..max over the joint range",
         " .. ".join(fmt(drives.lambda_m(a)[1]) for a in sorted(band))],
        ["crossover (numeric / acos(l4/2l1)), deg",
         f"{fmt(metrics['crossover_elbow_deg'])} / {fmt(metrics['crossover_closed_form_deg'])}"],
        [f"weakest major-axis force at {power_w:g} W, parallel (N)",
         f"{weakest[0][0]:.1f} at elbow {np.degrees(weakest[0][1]):.1f}°"],
        [f"weakest major-axis force at {power_w:g} W, serial (N)", f"{weakest[1][0]:.1f}"],
    ])
    if crossover is not None and band.min() < crossover:
        report.text(f"Note: the joint range starts at {np.degrees(band.min()):.2f}°, below the crossover "
                    f"{np.degrees(crossover):.2f}°: there the serial drive dissipates marginally less, so "
                    f"the thesis's 'parallel is better for all configurations within the limit' is off "
                    f"by {np.degrees(crossover - band.min()):.2f}° (SOURCES §3B-3).")
    report.metrics.update(metrics)
    return metrics


# ------------------------------------------------------------------------------- decoupling
def _survey_rows(name, survey):
    n = survey.inertia.shape[1]
    rng = survey.diagonal_range
    return [[name, f"h{i + 1}{i + 1}", f"{rng[i, 0]:.6g} .. {rng[i, 1]:.6g}", f"{survey.diagonal_variation[i]:.3g}"]
            for i in range(n)] + [[name, "max |h_ij|/√(h_ii h_jj)", fmt(survey.max_coupling, 3), ""]]


def run_decoupling(arm, report: Report, points_per_joint: int = 7) -> dict:
    """Inertia tensor over the workspace, (6.4) residuals and, if needed, the redistribution."""
    from ddarm_description import ArmModel, decoupling_residuals

    survey = dec.survey_inertia(arm, points_per_joint)
    metrics = {"arm": arm.name, "grid_points": len(survey.configurations),
               "max_coupling": survey.max_coupling, "diagonal_range_kg_m2": survey.diagonal_range,
               "diagonal_variation": survey.diagonal_variation,
               "decoupled": survey.max_coupling < DECOUPLED_COUPLING}
    rows = _survey_rows(arm.name, survey)
    surveys = [(arm.name, survey)]
    report.text(f"Joint-space inertia H(q) of **{arm.name}** on {len(survey.configurations)} configurations "
                f"({points_per_joint} per joint inside the limits). Coupling is |h_ij|/√(h_ii h_jj); "
                f"variation is (max − min)/mean of each diagonal term.")
    if arm.params.kind == "parallel_drive":
        res = decoupling_residuals(arm.params)
        metrics["residuals_kg_m2"] = {"c12": res.c12, "c13": res.c13, "c23": res.c23, "ratio_6_5": res.ratio_6_5}
        report.table(["(6.4) coefficient", "kg m²"],
                     [[k, fmt(v)] for k, v in metrics["residuals_kg_m2"].items() if v is not None])
        if not metrics["decoupled"]:
            fixed, changes = dec.thesis_redistribution(arm.params)
            fixed_arm = ArmModel.from_params(fixed)
            fixed_survey = dec.survey_inertia(fixed_arm, points_per_joint)
            fixed_res = decoupling_residuals(fixed)
            changes = [c for c in changes if not np.isclose(c[2], c[3], rtol=1e-12, atol=1e-15)]
            metrics["redistribution"] = {
                "changes": [{"link": c[0], "field": c[1], "old": c[2], "new": c[3]} for c in changes],
                "max_coupling_after": fixed_survey.max_coupling,
                "residuals_after_kg_m2": {"c12": fixed_res.c12, "c13": fixed_res.c13, "c23": fixed_res.c23}}
            report.text("Mass redistribution of thesis (6.3)/(6.5) that decouples this set:")
            report.table(["link", "field", "old", "new"], [[c[0], c[1], f"{c[2]:.6g}", f"{c[3]:.6g}"] for c in changes])
            rows += _survey_rows(fixed.name, fixed_survey)
            surveys.append((fixed.name, fixed_survey))
    report.table(["set", "term", "range (kg m²)", "variation"], rows)
    fig, ax = new_figure(f"{arm.name}: inertia coupling over the workspace", "grid configuration index",
                         "|h_ij| / sqrt(h_ii h_jj)")
    for name, s in surveys:
        n = s.inertia.shape[1]
        for i in range(n):
            for j in range(i + 1, n):
                ax.semilogy(np.maximum(s.coupling[:, i, j], 1e-18), ".", ms=3, label=f"{name} h{i + 1}{j + 1}")
    ax.legend(fontsize=7)
    report.figure(fig, "coupling", "Off-diagonal inertia terms relative to the diagonal (floor 1e-18)")
    report.metrics.update(metrics)
    return metrics


# ---------------------------------------------------------------------- acceleration sets
def set_metrics(s: acc.AccelerationSet) -> dict:
    return {"kind": s.kind, "q_deg": np.degrees(s.q), "isotropic_m_s2": s.isotropic,
            "isotropic_exists": s.isotropic is not None, "isotropic_margin_m_s2": s.isotropic_margin,
            "binding_actuator": s.binding_side, "maximum_m_s2": s.maximum, "vertices_m_s2": s.vertices,
            "worst_rates_rad_s": s.worst_rates, "empty": s.empty}


def evaluate_sets(model, q, qd, tau_max, rate_max) -> dict[str, acc.AccelerationSet]:
    return {"start-up": acc.startup_set(model, q, tau_max),
            "in-motion": acc.inmotion_set(model, q, qd, tau_max),
            "local": acc.local_set(model, q, tau_max, rate_max)}


def _draw_set(ax, s: acc.AccelerationSet, style: str, color: str, label: str):
    if not s.empty:
        ax.add_patch(Polygon(s.vertices, closed=True, fill=False, ls=style, color=color, label=label))
    if s.isotropic is not None:
        ax.add_patch(Circle((0, 0), s.isotropic, fill=False, color=color, ls=style, alpha=0.5))


def run_accel_sets(models: dict, report: Report, configurations, qd, tau_max, rate_max) -> dict:
    """Start-up, in-motion and local sets for each model at each configuration (rad), the
    type-selection table (KD Tables 2/3) and a fig. 10-style plot per model."""
    results = {}
    for name, model in models.items():
        results[name] = [evaluate_sets(model, q, qd, tau_max, rate_max) for q in configurations]
    header = ["condition", "q (deg)"] + list(models)
    rows = []
    for ci, q in enumerate(configurations):
        rows.append(["start-up", np.round(np.degrees(q), 1).tolist()]
                    + [fmt(results[m][ci]["start-up"].isotropic) for m in models])
    q0 = configurations[0]
    for cond in ("in-motion", "local"):
        rows.append([cond + (f", qd = {vec(qd)} rad/s" if cond == "in-motion"
                             else f", |qd_i| <= {vec(rate_max)} rad/s"),
                     np.round(np.degrees(q0), 1).tolist()]
                    + [fmt(results[m][0][cond].isotropic) + ("" if results[m][0][cond].isotropic is not None else
                       f" (margin {results[m][0][cond].isotropic_margin:.3g})") for m in models])
    report.text(f"Torque limits τo = {vec(tau_max)} Nm, joint-rate limits q̇o = {vec(rate_max)} rad/s, "
                f"in-motion rates q̇ = {vec(qd)} rad/s (each arm's own joint coordinates). Isotropic "
                f"acceleration in m/s²; 'does not exist' means the origin is outside the set "
                f"(signed margin shown).")
    report.table(header, rows)
    for cond in CONDITIONS:
        ranked = sorted(((results[m][0][cond].isotropic_margin, m) for m in models), reverse=True)
        report.text(f"Best type by {cond} isotropic acceleration at q = "
                    f"{np.round(np.degrees(q0), 1).tolist()}°: **{ranked[0][1]}**.")
    for name, model in models.items():
        if getattr(model, "name", None) == "kd_type3":
            padded = JointInertiaAdded(model, 0, KD_TYPE3_MISSING_D11)
            alt = [evaluate_sets(padded, q, qd, tau_max, rate_max) for q in configurations]
            report.text(f"Note on {name}: KD's Table 2 type-3 values do not follow from their printed Appendix D "
                        f"(used above). With D11 + {KD_TYPE3_MISSING_D11} kg m² (SOURCES §3A) this gives start-up "
                        + ", ".join(fmt(a["start-up"].isotropic) for a in alt)
                        + f", in-motion {fmt(alt[0]['in-motion'].isotropic)}, "
                          f"local {fmt(alt[0]['local'].isotropic)} m/s².")
    for name, model in models.items():
        sets = results[name][0]
        fig, ax = new_figure(f"{name}: acceleration sets at q = {np.round(np.degrees(q0), 1).tolist()}°",
                             "tip acceleration x (m/s²)", "tip acceleration y (m/s²)", equal=True)
        for (cond, s), style, color in zip(sets.items(), ("-", "--", ":"), ("C0", "C1", "C2")):
            _draw_set(ax, s, style, color, cond)
        pts = acc.velocity_induced_points(model, q0, rate_max)
        ax.plot(pts[:, 0], pts[:, 1], ".", ms=1.5, color="C3", label="velocity term k over F")
        ax.plot(0, 0, "k+")
        ax.autoscale_view()
        ax.legend(fontsize=8)
        report.figure(fig, f"sets_{name}", f"{name}: start-up (solid), in-motion (dashed), local (dotted) "
                      f"sets with isotropic circles (KD fig. 10 style)")
    metrics = {"tau_max_nm": tau_max, "rate_max_rad_s": rate_max, "qd_rad_s": qd,
               "arms": {m: [{c: set_metrics(s) for c, s in r.items()} for r in results[m]] for m in models}}
    report.metrics.update(metrics)
    return metrics


# --------------------------------------------------------------------------------- sizing
def run_sizing(arm, report: Report, q, a_required: float, conditions, mass_model: sz.ActuatorMassModel,
               qd, rate_max, tolerance: float = 1e-3) -> dict:
    """Fig. 7 loop for each requested condition with the iteration log."""
    from ddarm_description import ArmModel

    require_planar(arm)
    metrics = {"arm": arm.name, "q_deg": np.degrees(q), "a_required_m_s2": a_required,
               "actuator_mass_model": {"fixed_kg": mass_model.fixed_kg, "kg_per_nm": mass_model.kg_per_nm,
                                       "valid_range_nm": mass_model.valid_range_nm},
               "tolerance": tolerance, "results": {}}
    fig, ax = new_figure(f"{arm.name}: actuator sizing iterations (fig. 7 loop)", "iteration",
                         "minimum torque rating (Nm)")
    report.text(f"Required isotropic acceleration {a_required:g} m/s² at q = {np.round(np.degrees(q), 2).tolist()}°; "
                f"actuator mass {mass_model.fixed_kg:g} kg + {mass_model.kg_per_nm:g} kg/Nm; convergence "
                f"when both torques change by ≤ {tolerance:g} (relative).")
    for ci, cond in enumerate(conditions):
        result = sz.size_actuators(ArmModel.from_params, arm.params, q, a_required, cond, mass_model,
                                   qd=qd, rate_max=rate_max, tolerance=tolerance)
        log = [{"iteration": it.iteration, "tau_o_nm": it.tau_o_nm, "relative_change": it.relative_change,
                "links": {n: {"mass_kg": l.mass_kg, "com_m": l.com_m, "inertia_about_joint_kg_m2": l.inertia_kg_m2[1]}
                          for n, l in it.arm_links.items()}} for it in result.iterations]
        metrics["results"][cond] = {"tau_o_nm": result.tau_o_nm, "converged": result.converged,
                                    "out_of_range_actuators": result.out_of_range, "iterations": log}
        detail = {"in-motion": f", q̇ = {vec(qd)} rad/s", "local": f", |q̇_i| ≤ {vec(rate_max)} rad/s"}.get(cond, "")
        report.text(f"**{cond}**{detail}: τo,min = {np.round(result.tau_o_nm, 4).tolist()} Nm, "
                    f"{'converged' if result.converged else 'NOT converged'} after {len(result.iterations)} iterations"
                    + (f"; actuator(s) {result.out_of_range} outside the mass model's range "
                       f"{list(mass_model.valid_range_nm)} Nm" if result.out_of_range else "") + ".")
        report.table(["iteration", "τ1o (Nm)", "τ2o (Nm)", "relative change", "link masses (kg)"],
                     [[e["iteration"], f"{e['tau_o_nm'][0]:.4f}", f"{e['tau_o_nm'][1]:.4f}",
                       "—" if e["relative_change"] is None else np.round(e["relative_change"], 5).tolist(),
                       [round(v["mass_kg"], 4) for v in e["links"].values()]] for e in log])
        taus = np.array([it.tau_o_nm for it in result.iterations])
        ax.plot(range(1, len(taus) + 1), taus[:, 0], "o-", color=f"C{ci}", label=f"{cond} τ1o")
        ax.plot(range(1, len(taus) + 1), taus[:, 1], "s--", color=f"C{ci}", label=f"{cond} τ2o")
    ax.legend(fontsize=8)
    report.figure(fig, "sizing_iterations", "Minimum actuator torques per iteration of the fig. 7 loop")
    report.metrics.update(metrics)
    return metrics


# --------------------------------------------------------------------------------- replay
def run_replay(arm, report: Report, bags, torques, windows: int = 1) -> dict:
    """KD §6 replay of one bag per torque pair: (2.37) accelerations and measured vs computed vertices."""
    require_planar(arm)
    if torques and len(torques) != len(bags):
        raise DesignInputError(f"give one torque pair per bag ({len(bags)} bags, {len(torques)} pairs) or none")
    runs = [rp.measure_vertex(arm, rp.read_joint_states(bag, arm.joint_names),
                              torques[i] if torques else None, windows) for i, bag in enumerate(bags)]
    rows, entries = [], []
    fig_t, ax_t = new_figure(f"{arm.name}: tip acceleration from (2.37)", "time (s)", "tip acceleration (m/s²)")
    fig_s, ax_s = new_figure(f"{arm.name}: start-up set, computed vs measured", "tip acceleration x (m/s²)",
                             "tip acceleration y (m/s²)", equal=True)
    for i, (bag, run) in enumerate(zip(bags, runs)):
        ax_t.plot(run.times_s, run.tip_accel[:, 0], "-", color=f"C{i}", label=f"run {i + 1} x")
        ax_t.plot(run.times_s, run.tip_accel[:, 1], "--", color=f"C{i}", label=f"run {i + 1} y")
        entries.append({"bag": str(bag), "torque_nm": run.torque_nm, "q0_deg": np.degrees(run.q0), "dt_s": run.dt_s,
                        "measured_m_s2": run.measured, "computed_m_s2": run.computed,
                        "norm_error": run.norm_error, "vector_error": run.vector_error,
                        "first_windows_m_s2": run.tip_accel[:5]})
        rows.append([i + 1, np.round(run.torque_nm, 4).tolist(), np.round(run.measured, 3).tolist(),
                     np.round(run.computed, 3).tolist(), f"{100 * run.norm_error:.1f}",
                     f"{100 * run.vector_error:.1f}"])
        ax_s.plot(*run.measured, "o", color=f"C{i}", label=f"measured run {i + 1}")
    tau_box = np.max(np.abs([r.torque_nm for r in runs]), axis=0)
    computed = acc.startup_set(arm, runs[0].q0, tau_box)
    ax_s.add_patch(Polygon(computed.vertices, closed=True, fill=False, color="k", label="computed S_tau"))
    metrics = {"arm": arm.name, "windows": windows, "runs": entries}
    if len(runs) == 2:
        a_max, a_iso = rp.startup_measures_from_vertices(runs[0].measured, runs[1].measured)
        pts = np.array([runs[0].measured, runs[1].measured, -runs[0].measured, -runs[1].measured])
        ax_s.add_patch(Polygon(pts, closed=True, fill=False, ls=":", color="C3", label="measured S_tau"))
        metrics["table5"] = {"a_max_su": {"measured": a_max, "computed": computed.maximum},
                             "a_iso_su": {"measured": a_iso, "computed": computed.isotropic}}
    ax_t.legend(fontsize=8)
    ax_s.autoscale_view()
    ax_s.legend(fontsize=8)
    report.text(f"Arm **{arm.name}**; accelerations from (2.37) with Δt from the header stamps, tip acceleration "
                f"(2.38) = J q̈ + J̇ q̇; measured vertex = mean of the first {windows} window(s). "
                f"Errors: KD's norm error and the vector error.")
    report.table(["run", "τ (Nm)", "measured (m/s²)", "computed A(q0)τ (m/s²)", "norm error %", "vector error %"], rows)
    if "table5" in metrics:
        t5 = metrics["table5"]
        report.table(["measure", "measured", "computed"],
                     [["a_max,su (m/s²)", fmt(t5["a_max_su"]["measured"]), fmt(t5["a_max_su"]["computed"])],
                      ["a_iso,su (m/s²)", fmt(t5["a_iso_su"]["measured"]), fmt(t5["a_iso_su"]["computed"])]])
    report.figure(fig_t, "replay_accel", "Tip acceleration per (2.37) window")
    report.figure(fig_s, "replay_vertices", "Computed start-up set and measured vertices (KD fig. 10)")
    report.metrics.update(metrics)
    return metrics
