"""The bag analyses as functions that read a bag and fill a Report (metrics.json, PNGs, report.md).

Signals are named ``TOPIC:FIELD`` (``FIELD`` one of position, velocity, effort of a JointState,
or ``data`` of a Float64); ``<joint>`` in a topic is replaced by the joint analysed, and the
JointState entry taken is the one named after that joint.
"""
from __future__ import annotations

import argparse
from dataclasses import asdict, dataclass
from functools import lru_cache
from pathlib import Path

import numpy as np

from ddarm_description import topics as T

from ..design import seeds
from ..design.arms import tools_config_dir
from ..design.report import Report, fmt, new_figure, plt, vec
from . import bagio
from . import coupling as cp
from . import frequency as fr
from . import motor as mo
from . import ripple as rp
from . import step as st
from . import tip as tp
from .errors import AnalysisInputError
from .registry import analysis
from .signals import hold, overlap, sample_rate_hz

REFERENCE_CHANGE_FRACTION = 0.01
"""A later reference change larger than this fraction of the step ends the step's window."""


@dataclass(frozen=True)
class Signal:
    topic: str
    field: str

    @classmethod
    def parse(cls, text: str, joint: str) -> Signal:
        topic, sep, field = text.rpartition(":")
        if not sep or not topic or field not in bagio.FIELDS + ("data",):
            raise AnalysisInputError(f"signal {text!r} must be TOPIC:FIELD with FIELD one of "
                                     f"{', '.join(bagio.FIELDS + ('data',))}")
        return cls(topic.replace("<joint>", joint), field)

    def __str__(self) -> str:
        return f"{self.topic}:{self.field}"


@dataclass(frozen=True)
class Context:
    """What every command gets: the bag, the joint analysed and how to report progress."""
    bag: Path
    joint: str
    progress: bool | None

    def read(self, topics, optional=()) -> dict[str, bagio.Series]:
        return bagio.read_bag(self.bag, topics, optional, progress=self.progress)

    def samples(self, data, signal: Signal, joint: str | None = None) -> tuple[np.ndarray, np.ndarray]:
        series = data[signal.topic]
        if isinstance(series, bagio.ScalarSeries):
            if signal.field != "data":
                raise AnalysisInputError(f"{signal.topic} is a Float64 topic: use field 'data'")
            return series.time_s, series.value
        if signal.field == "data":
            raise AnalysisInputError(f"{signal.topic} is a JointState topic: use position, velocity or effort")
        return series.time_s, series.column(signal.field, joint or self.joint)


@lru_cache(maxsize=1)
def _thesis_rows() -> dict[str, seeds.SeedValue]:
    return {s.id: s for s in seeds.load_seed_values(tools_config_dir() / "seed_values_analysis.yaml")}


def thesis_table(report: Report, values: list[tuple[str, float]]) -> None:
    """Our value beside each named thesis figure (difference in %; no verdict: SOURCES §2A
    figures are measurements of the real arm, the acceptance belongs to the experiment)."""
    rows = seeds.compare([_thesis_rows()[i] for i, _ in values], {i: (v, "") for i, v in values})
    report.text("### Thesis figures")
    report.table(["quantity", "unit", "thesis", "ours", "difference %", "source"],
                 [[r.seed.quantity, r.seed.unit, f"{r.seed.seed_value:g}", fmt(r.ours), f"{r.error_pct:+.1f}",
                   r.seed.source] for r in rows])
    report.metrics["thesis"] = {r.seed.id: {"thesis": r.seed.seed_value, "ours": r.ours, "unit": r.seed.unit}
                                for r in rows}


def _motor(arm, joint: str):
    names = list(arm.joint_names)
    if joint not in names:
        raise AnalysisInputError(f"{arm.name} has no joint {joint!r} (joints: {names})")
    motor_name = arm.params.joints[names.index(joint)].motor
    if motor_name is None:
        raise AnalysisInputError(f"{arm.name}: joint {joint} has no catalogue motor")
    return arm.catalogue.motor(motor_name), arm.catalogue.drive(motor_name)


def _metrics(obj) -> dict:
    """A result dataclass as JSON-ready metrics, without its per-sample arrays."""
    return {k: v for k, v in asdict(obj).items() if not (isinstance(v, np.ndarray) and v.size > 3)}


def _window(time_s: np.ndarray, start: float | None, end: float | None) -> np.ndarray:
    keep = np.ones(time_s.size, bool)
    if start is not None:
        keep &= time_s >= start
    if end is not None:
        keep &= time_s <= end
    if np.count_nonzero(keep) < 5:
        raise AnalysisInputError(f"fewer than 5 samples between {start} and {end} s")
    return keep


# ------------------------------------------------------------------------------------- step
def run_step(ctx: Context, report: Report, response: Signal, reference: Signal | None,
             step_time_s: float | None, pre_window_s: float) -> st.StepMetrics:
    data = ctx.read([response.topic] + ([reference.topic] if step_time_s is None else []))
    t, y = ctx.samples(data, response)
    end = None
    if step_time_s is None:
        tr, r = ctx.samples(data, reference)
        step_time_s, jump = st.step_time_from_reference(tr, r)
        later = np.nonzero((tr > step_time_s) & (np.abs(np.diff(r, prepend=r[0])) > REFERENCE_CHANGE_FRACTION
                                                 * abs(jump)))[0]
        end = float(tr[later[0]]) if later.size else None
    m = st.step_metrics(t, y, step_time_s, end, pre_window_s=pre_window_s)
    report.metrics.update(_metrics(m), response=str(response), joint=ctx.joint,
                          reference=None if reference is None else str(reference))
    origin = "as given" if reference is None else f"the largest jump of `{reference}`"
    report.text(f"Response `{response}` of `{ctx.joint}` to the step at {m.step_time_s:.4f} s ({origin}). "
                "Delay time = step to 50 % of the final change (the thesis does not define it, SOURCES §3B-12); "
                "rise time 10-90 %; overshoot above the final value; settling into the ±2 % band.")
    report.table(["metric", "value"], [
        ["initial → final", f"{m.initial_value:.6g} → {m.final_value:.6g}"],
        ["delay time (to 50 %)", f"{1e3 * m.delay_time_s:.2f} ms"],
        ["rise time (10-90 %)", f"{1e3 * m.rise_time_s:.2f} ms"],
        ["overshoot", f"{m.overshoot_pct:.2f} % (peak at {1e3 * m.peak_time_s:.1f} ms)"],
        ["settling time (±2 %)", "not settled in the record" if m.settling_time_s is None
         else f"{1e3 * m.settling_time_s:.1f} ms"]])
    if response.field == "effort":
        rows = [("yt.torque.delay", 1e3 * m.delay_time_s)]
        if m.settling_time_s is not None:
            rows.append(("yt.torque.settling", 1e3 * m.settling_time_s))
    else:
        rows = [("yt.step.delay.pv", 1e3 * m.delay_time_s), ("yt.step.delay.pva", 1e3 * m.delay_time_s)]
    thesis_table(report, rows)
    # from a little before the step to three settling times (or ten delay times) after it
    span = 3.0 * m.settling_time_s if m.settling_time_s else 10.0 * m.delay_time_s
    last = m.step_time_s + max(span, 10.0 * m.delay_time_s)
    shown = _window(t, m.step_time_s - 0.1 * span, last if end is None else min(end, last))
    fig, ax = new_figure(f"Step response, {ctx.joint}", "time since step (ms)", f"{response.field} ({_unit(response)})")
    ax.plot(1e3 * (t[shown] - m.step_time_s), y[shown], label="response")
    change = m.final_value - m.initial_value
    for level, style in ((0.1, ":"), (0.5, "--"), (0.9, ":")):
        ax.axhline(m.initial_value + level * change, color="grey", ls=style, lw=0.8)
    ax.axhspan(m.final_value - 0.02 * abs(change), m.final_value + 0.02 * abs(change), color="green", alpha=0.15,
               label="±2 % band")
    ax.axvline(1e3 * m.delay_time_s, color="red", lw=0.8, label=f"delay {1e3 * m.delay_time_s:.1f} ms")
    if m.settling_time_s is not None:
        ax.axvline(1e3 * m.settling_time_s, color="green", lw=0.8, label=f"settled {1e3 * m.settling_time_s:.0f} ms")
    ax.legend()
    report.figure(fig, "step_response", "Step response with the 10/50/90 % levels, the delay time and the ±2 % band")
    return m


def _unit(signal: Signal) -> str:
    units = {"position": "rad", "velocity": "rad/s", "effort": "Nm"}
    if signal.topic.endswith("/current_command/stamped") or signal.topic == bagio.PHASE_CURRENTS:
        return "A"
    return units.get(signal.field, "")


# -------------------------------------------------------------------------------- frequency
def _frf(ctx: Context, data, u_signal: Signal, y_signal: Signal, segment_s, skip_s: float):
    t, y = ctx.samples(data, y_signal)
    tu, u = ctx.samples(data, u_signal)
    span = overlap(t, tu)
    t, y = t[span], y[span]
    keep = _window(t, t[0] + skip_s, None)
    t, y = t[keep], y[keep]
    u = hold(tu, u, t)
    fs = sample_rate_hz(t, str(y_signal))
    return fr.estimate_frf(u, y, fs, segment_s), fs


def _bode(report: Report, frf: fr.FrequencyResponse, title: str, unit: str, name: str, fit=None) -> None:
    fig, axes = plt.subplots(3, 1, figsize=(7.0, 8.0), sharex=True, gridspec_kw={"height_ratios": [3, 3, 1.5]})
    axes[0].set_title(title)
    axes[0].semilogx(frf.frequency_hz, frf.magnitude_db, label="measured (H1)")
    axes[1].semilogx(frf.frequency_hz, frf.phase_deg, label="measured (H1)")
    if fit is not None:
        model = fit.response(frf.frequency_hz)
        axes[0].semilogx(frf.frequency_hz, 20 * np.log10(np.abs(model)), "--", label="two-pole fit")
        axes[1].semilogx(frf.frequency_hz, np.degrees(np.unwrap(np.angle(model))), "--", label="two-pole fit")
    axes[2].semilogx(frf.frequency_hz, frf.coherence)
    axes[0].set_ylabel(f"magnitude (dB {unit})" if unit else "magnitude (dB)")
    axes[1].set_ylabel("phase (deg)")
    axes[2].set_ylabel("coherence (-)")
    axes[2].set_xlabel("frequency (Hz)")
    axes[2].set_ylim(0, 1.05)
    for ax in axes:
        ax.grid(True, which="both", alpha=0.3)
    axes[0].legend()
    report.figure(fig, name, f"{title}: magnitude, phase and coherence")


BANDWIDTH_ROWS = {"joint1": "yt.bw.base", "joint2": "yt.bw.other", "joint3": "yt.bw.joint3"}
"""The thesis row each joint's closed-loop bandwidth answers (§7.3.2: the base and "the other motors")."""


def run_frequency(ctx: Context, report: Report, u_signal: Signal, y_signal: Signal, segment_s, skip_s: float):
    data = ctx.read([u_signal.topic, y_signal.topic])
    frf, _ = _frf(ctx, data, u_signal, y_signal, segment_s, skip_s)
    bw = fr.bandwidth_3db(frf)
    report.metrics.update(_metrics(bw), input=str(u_signal), output=str(y_signal), joint=ctx.joint,
                          band_hz=[float(frf.frequency_hz[0]), float(frf.frequency_hz[-1])])
    report.text(f"Closed-loop response of `{y_signal}` to `{u_signal}` for `{ctx.joint}` (H1 estimate, "
                f"{frf.frequency_hz.size} excited bins, {frf.frequency_hz[0]:.3g}-{frf.frequency_hz[-1]:.4g} Hz). "
                "Bandwidth = first frequency where |H| falls 3 dB below its low-frequency value (the median "
                "|H| of the excited bins up to ten times the lowest) and stays below it for a third of an octave.")
    report.table(["metric", "value"], [["low-frequency gain", f"{bw.low_frequency_gain_db:.2f} dB"],
                                       ["-3 dB bandwidth", f"{bw.bandwidth_hz:.3f} Hz"],
                                       ["phase at the bandwidth", f"{bw.phase_at_bandwidth_deg:.1f}°"]])
    if y_signal.field == "effort":
        thesis_table(report, [("yt.torque.bandwidth", bw.bandwidth_hz)])
    elif ctx.joint in BANDWIDTH_ROWS:
        thesis_table(report, [(BANDWIDTH_ROWS[ctx.joint], bw.bandwidth_hz)])
    _bode(report, frf, f"Closed-loop frequency response, {ctx.joint}", "", "bode")
    return bw


def run_open_loop(ctx: Context, report: Report, arm, u_signal: Signal, y_signal: Signal, segment_s,
                  skip_s: float, min_coherence: float, band_hz, load: str = "arm"):
    motor, drive = _motor(arm, ctx.joint)          # before the bag is read: a wrong joint fails fast
    topics = [u_signal.topic, y_signal.topic] + ([bagio.JOINT_STATES] if load == "arm" else [])
    data = ctx.read(list(dict.fromkeys(topics)))
    frf, fs = _frf(ctx, data, u_signal, y_signal, segment_s, skip_s)
    # the servo's command is held for one tick (lockstep), a zero-order hold at the sample rate
    fit = fr.fit_two_pole(frf, min_coherence, band_hz, hold_s=1.0 / fs)
    report.metrics.update(_metrics(fit), input=str(u_signal), output=str(y_signal), joint=ctx.joint, load=load)
    units = f"{_unit(y_signal)}/{_unit(u_signal)}"
    rows = [["poles", f"{fit.poles_hz[0]:.3f} Hz, {fit.poles_hz[1]:.2f} Hz ({'real' if fit.real_poles else 'complex'}, "
                      f"ζ = {fit.damping_ratio:.3g})"],
            ["DC gain", f"{fit.dc_gain:.4g} {units} = {fit.dc_gain_db:.2f} dB"],
            ["fitted delay", f"{1e3 * fit.delay_s:.2f} ms"],
            ["fit error (rms)", f"{fit.rms_error_db:.2f} dB, {fit.rms_phase_error_deg:.1f}° over "
                                f"{fit.fit_band_hz[0]:.3g}-{fit.fit_band_hz[1]:.4g} Hz ({fit.bins_used} bins)"]]
    model_poles = drive.open_loop_poles_hz()
    rows.append(["catalogue no-load poles", f"{model_poles[0]:.3f} Hz, {model_poles[1]:.2f} Hz ({motor.name})"])
    no_load = fit.poles_hz
    if load == "arm":
        # the shaft carries the arm: J = G_ii at the recorded configuration (rotor included)
        names = list(arm.joint_names)
        q = np.array([np.median(ctx.samples(data, Signal(bagio.JOINT_STATES, "position"), n)[1]) for n in names])
        total = float(arm.inertia_matrix(q)[names.index(ctx.joint), names.index(ctx.joint)])
        rotor = motor.rotor_inertia_kg_m2
        predicted = drive.open_loop_poles_hz(total - rotor)
        no_load = fr.no_load_poles_hz(fit.a1, fit.a0, total, rotor)
        report.metrics.update(load_inertia_kg_m2=total, rotor_inertia_kg_m2=rotor, configuration_rad=q.tolist(),
                              model_poles_with_load_hz=[float(v) for v in predicted], no_load_poles_hz=list(no_load))
        rows += [["inertia on the shaft", f"{total:.4g} kg m² = G_ii at the median configuration "
                                          f"{np.round(q, 3).tolist()} rad (rotor {rotor:g} kg m²)"],
                 ["catalogue poles with this load", f"{predicted[0]:.3f} Hz, {predicted[1]:.2f} Hz"],
                 ["no-load poles inferred from the fit", f"{no_load[0]:.3f} Hz, {no_load[1]:.2f} Hz "
                                                         f"(a0 × J/J_m, a1 unchanged)"]]
    thesis = [("yt.ol.slow", no_load[0]), ("yt.ol.fast", no_load[1])]
    if u_signal.topic.endswith("/current_command/stamped") and y_signal.field == "velocity":
        # ω/I_cmd → tach volts per command volt (the analyser's V/V): × tach gain × amperes per command volt
        volts = fit.dc_gain * arm.catalogue.sensors.tach_gain_v_per_rad_s * drive.current_demand_a_per_v
        report.metrics["dc_gain_tach_v_per_command_v_db"] = float(20 * np.log10(volts))
        rows.append(["DC gain in the thesis's units", f"{20 * np.log10(volts):.2f} dB tach V per command V "
                     f"(× {arm.catalogue.sensors.tach_gain_v_per_rad_s} V/(rad/s), "
                     f"× {drive.current_demand_a_per_v:.4g} A per command V)"])
        thesis.append(("yt.ol.dc", 20 * np.log10(volts)))
    report.text(f"Open-loop response of `{y_signal}` to `{u_signal}` for `{ctx.joint}`, least-squares fit of "
                "b0 e^(-sτ)/(s² + a1 s + a0) on the bins with coherence ≥ "
                f"{min_coherence:g} (complex log error, every decade weighted alike), after dividing out the "
                "one-tick zero-order hold of the command; the delay τ absorbs the hold's half tick and the "
                "lockstep delay."
                + (" The shaft carries the arm (`--load arm`): in fig. 7-3 the inertia enters only "
                   "a0 = k_t k_b/(J l), so the thesis's no-load poles are those of s² + a1 s + a0 J/J_m "
                   "(the DC gain k1 k_a/k_b does not depend on the inertia)." if load == "arm" else
                   " The shaft carries the rotor only (`--load none`): the fitted poles are the no-load poles."))
    report.table(["metric", "value"], rows)
    thesis_table(report, thesis)
    _bode(report, frf, f"Open-loop amplifier + motor response, {ctx.joint}", units, "bode_open_loop", fit)
    return fit


# --------------------------------------------------------------------------------- coupling
def run_coupling(ctx: Context, report: Report, active: str, passive: list[str], signal: Signal,
                 frequency_hz, skip_s: float, resolver_count_rad: float | None = None) -> dict[str, cp.CouplingResult]:
    """``resolver_count_rad``: one count of the measured angles (``JOINT_STATES``), the bound of a
    passive axis stuck on one count; the ground truth's bound is its double spacing."""
    if active in passive:
        raise AnalysisInputError(f"joint {active} cannot be both active and passive")
    data = ctx.read([signal.topic])
    t, a = ctx.samples(data, signal, active)
    results = {}
    for p in passive:
        values = ctx.samples(data, signal, p)[1]
        # an axis that does not move is still below the signal's step: a double's spacing, a count
        if signal.topic == bagio.TRUE_JOINT_STATES:
            resolution = float(np.spacing(np.max(np.abs(values))))
        else:
            measured_angle = signal.topic == bagio.JOINT_STATES and signal.field == "position"
            resolution = resolver_count_rad if measured_angle else None
        results[p] = cp.coupling_ratio(t, a, values, frequency_hz, skip_s, resolution)
    report.metrics.update(active=active, signal=str(signal), passive={p: _metrics(r) for p, r in results.items()})
    first = next(iter(results.values()))
    report.text(f"Active axis `{active}` driven at {first.frequency_hz:.4g} Hz; `{signal}` on {first.periods} whole "
                f"periods ({first.window_s[0]:.3f}-{first.window_s[1]:.3f} s), mean removed. Coupling = "
                "20 log10(peak-to-peak passive / peak-to-peak active), as Table 7-II. The ratio at the excitation "
                "frequency (sine fit) ignores drift and noise of the free passive axis.")
    bound = "< " if any(r.upper_bound for r in results.values()) else ""
    report.table(["passive axis", "peak-to-peak", "coupling (p-p)", "coupling at f"],
                 [[p, f"{r.passive_peak_to_peak:.4g}", f"{'< ' if r.upper_bound else ''}{r.ratio_db:.1f} dB",
                   f"{'< ' if r.upper_bound else ''}{r.fundamental_ratio_db:.1f} dB"] for p, r in results.items()])
    if bound:
        report.text("A passive axis marked < did not move at all over the analysed periods: its coupling is "
                    "below the bound at the signal's resolution (one resolver count of the measured angles, the "
                    "spacing of double-precision values of the ground truth).")
    thesis_table(report, [("yt.coupling.worst", max(r.ratio_db for r in results.values()))])
    keep = (t >= first.window_s[0]) & (t <= first.window_s[1])
    fig, axes = plt.subplots(len(results) + 1, 1, figsize=(7.0, 2.4 * (len(results) + 1)), sharex=True)
    axes[0].set_title(f"Coupling test: {active} active at {first.frequency_hz:.3g} Hz")
    for ax, (name, values, label) in zip(axes, [(active, a, "active")] +
                                         [(p, ctx.samples(data, signal, p)[1], "passive") for p in results]):
        ax.plot(t[keep], values[keep] - np.mean(values[keep]))
        ax.set_ylabel(f"{name} {label}\n({_unit(signal)})")
        ax.grid(True, alpha=0.3)
    axes[-1].set_xlabel("time (s)")
    report.figure(fig, "coupling", "Active and passive axes over the analysed whole periods (means removed)")
    return results


# ---------------------------------------------------------------------------- torque ripple
def run_torque_ripple(ctx: Context, report: Report, arm, estimate: Signal, truth: Signal, angle: Signal,
                      bins_per_rev: int, skip_s: float = 0.0) -> rp.RippleResult:
    motor, _ = _motor(arm, ctx.joint)
    data = ctx.read([estimate.topic, truth.topic, angle.topic])
    t, est = ctx.samples(data, estimate)
    tt, tau = ctx.samples(data, truth)
    ta, theta = ctx.samples(data, angle)
    orders = (motor.poles, motor.stator_slots)
    span = overlap(t, tt, ta)
    t, est = t[span], est[span]
    keep = _window(t, t[0] + skip_s, None)
    t, est = t[keep], est[keep]
    result = rp.torque_ripple(hold(ta, theta, t), est, hold(tt, tau, t), orders, bins_per_rev)
    report.metrics.update(_metrics(result), joint=ctx.joint, estimate=str(estimate), truth=str(truth),
                          harmonics_pct={str(k): v for k, v in result.harmonics_pct.items()})
    report.text(f"Error of `{estimate}` against `{truth}` for `{ctx.joint}` ({motor.name}: {motor.poles} poles, "
                f"{motor.stator_slots} slots), as a fraction of the mean true torque "
                f"{result.mean_truth_nm:.4g} Nm; rotor angle from `{angle}` "
                f"({'one full revolution, folded' if result.full_revolution else 'partial sweep, Hann window'}).")
    report.table(["metric", "value"], [
        ["max |error| per sample", f"±{result.max_error_pct:.2f} % of mean"],
        ["rms error", f"{result.rms_error_pct:.2f} % of mean"],
        ["max |error| of the angle-binned curve", f"±{result.max_binned_error_pct:.2f} % of mean"],
        ["dominant orders", ", ".join(f"{o:g}/rev" for o in result.dominant_orders)]]
        + [[f"harmonic {n}/rev ({'poles' if n == motor.poles else 'slots'})", f"{a:.3f} % of mean"]
           for n, a in result.harmonics_pct.items()])
    thesis_table(report, [("yt.ripple.raw", result.max_binned_error_pct),
                          ("yt.ripple.corrected", result.max_binned_error_pct)])
    fig, ax = new_figure(f"Torque-estimate error vs rotor angle, {ctx.joint}", "rotor angle (deg)", "error (% of mean)")
    ax.plot(np.degrees(result.angle_grid_rad), result.binned_error_pct)
    report.figure(fig, "ripple_vs_angle", f"Estimator error averaged in {360 / bins_per_rev:g}° bins (fig. 7-8)")
    fig, ax = new_figure(f"Spectrum of the error vs rotor angle, {ctx.joint}", "order (cycles per revolution)",
                         "amplitude (% of mean)")
    shown = result.orders_per_rev <= 4 * max(orders)
    for n in orders:
        ax.axvline(n, color="red", ls="--", lw=0.8, alpha=0.5)
    ax.stem(result.orders_per_rev[shown], result.spectrum_pct[shown], markerfmt="C0.", basefmt=" ")
    report.figure(fig, "ripple_spectrum",
                  f"Error spectrum; dashed: pole ({motor.poles}) and slot ({motor.stator_slots}) orders")
    return result


# ----------------------------------------------------------------------------- tip profile
def run_tip_profile(ctx: Context, report: Report, arm, positions: str, smooth_s: float,
                    start_s: float | None, end_s: float | None) -> tp.TipProfile:
    data = ctx.read([positions])
    series = data[positions]
    if not isinstance(series, bagio.JointStateSeries):
        raise AnalysisInputError(f"{positions} must be a JointState topic")
    q = np.column_stack([series.column("position", j) for j in arm.joint_names])
    keep = _window(series.time_s, start_s, end_s)
    profile = tp.tip_profile(arm, series.time_s[keep], q[keep], smooth_s)
    report.metrics.update(_metrics(profile), peak_acceleration_g=profile.peak_acceleration_g, arm=arm.name,
                          positions=positions)
    report.text(f"Tip of `{arm.name}` from the forward kinematics of `{positions}`; velocity and acceleration by a "
                f"cubic Savitzky-Golay derivative over {1e3 * smooth_s:g} ms. Reach at the start "
                f"{profile.start_reach_m:.3f} m (the thesis's slew has the tip at 0.75 m).")
    report.table(["metric", "value"], [
        ["peak tip speed", f"{profile.peak_speed_m_s:.3f} m/s at {profile.peak_speed_time_s:.3f} s"],
        ["peak tip acceleration", f"{profile.peak_acceleration_m_s2:.2f} m/s² ({profile.peak_acceleration_g:.2f} G) "
                                  f"at {profile.peak_acceleration_time_s:.3f} s"],
        ["peak tangential acceleration", f"{profile.peak_tangential_acceleration_m_s2:.2f} m/s² (along the path)"],
        ["speed-ramp acceleration",
         "none: the tip speed does not rise from rest to its peak within the record"
         if profile.ramp_window_s is None else
         f"{profile.ramp_acceleration_m_s2:.2f} m/s² (slope of the tip speed from {profile.ramp_window_s[0]:.3f} "
         f"to {profile.ramp_window_s[1]:.3f} s; fig. 7-6's measure, compared with the thesis)"]])
    thesis_table(report, [("yt.tip.speed", profile.peak_speed_m_s)] +
                 ([] if profile.ramp_acceleration_m_s2 is None else [("yt.tip.accel", profile.ramp_acceleration_m_s2)]))
    fig, axes = plt.subplots(2, 1, figsize=(7.0, 6.0), sharex=True)
    axes[0].set_title(f"Tip velocity and acceleration, {arm.name} (fig. 7-6)")
    axes[0].plot(profile.time_s, profile.speed_m_s)
    axes[0].set_ylabel("tip speed (m/s)")
    axes[1].plot(profile.time_s, profile.acceleration_norm_m_s2)
    axes[1].set_ylabel("tip acceleration (m/s²)")
    axes[1].set_xlabel("time (s)")
    for ax in axes:
        ax.grid(True, alpha=0.3)
    report.figure(fig, "tip_profile", "Tip speed and acceleration magnitude")
    return profile


# ------------------------------------------------------------------------------- stiffness
def run_stiffness(ctx: Context, report: Report, arm, positions: str, force_n, load_start_s: float,
                  load_end_s: float | None, window_s: float) -> tp.StiffnessResult:
    data = ctx.read([positions])
    series = data[positions]
    if not isinstance(series, bagio.JointStateSeries):
        raise AnalysisInputError(f"{positions} must be a JointState topic")
    t = series.time_s
    q = np.column_stack([series.column("position", j) for j in arm.joint_names])
    end = t[-1] if load_end_s is None else load_end_s
    if window_s <= 0 or not t[0] < load_start_s < end:
        raise AnalysisInputError(f"need window > 0 and record start < load start < load end; got window {window_s} s, "
                                 f"load {load_start_s}-{end} s, record {t[0]:.4g}-{t[-1]:.4g} s")
    before = _window(t, load_start_s - window_s, load_start_s - 1e-12)
    loaded = _window(t, end - window_s, end)
    if np.any(before & loaded) or t[loaded][0] < load_start_s:
        raise AnalysisInputError("the loaded window overlaps the unloaded one or starts before the load: "
                                 "shorten --window-s")
    lsb = arm.catalogue.sensors.resolver_count_rad if positions == bagio.JOINT_STATES else None
    result = tp.servo_stiffness(arm, q[before], q[loaded], force_n, lsb)
    report.metrics.update(_metrics(result), arm=arm.name, positions=positions,
                          windows_s={"unloaded": [load_start_s - window_s, load_start_s],
                                     "loaded": [end - window_s, end]})
    report.text(f"Tip force {vec(result.force_n)} N applied at {load_start_s:g} s; joint angles `{positions}` "
                f"averaged over {window_s:g} s before it and at the end of the loaded interval, tip displacement from "
                f"the FK of `{arm.name}`; stiffness = |F| / (displacement along F). Reach {result.reach_m:.3f} m "
                "(the thesis does not state its reach, SOURCES §3B-12).")
    rows = [["tip displacement",
             f"{vec(result.displacement_mm)} mm ({result.displacement_along_force_mm:.4g} mm along F)"],
            ["stiffness along F", f"{result.stiffness_n_per_mm:.1f} N/mm"]]
    if result.resolution_mm is not None:
        rows.append(["one resolver count per joint", f"{result.resolution_mm:.4f} mm along F "
                     f"({100 * result.resolution_mm / result.displacement_along_force_mm:.1f} % of the displacement)"])
    report.table(["metric", "value"], rows)
    thesis_table(report, [("yt.stiffness.base", result.stiffness_n_per_mm),
                          ("yt.stiffness.other", result.stiffness_n_per_mm)])
    p0 = arm.tip_position(q[before].mean(axis=0))
    direction = result.force_n / np.linalg.norm(result.force_n)
    shown = _window(t, load_start_s - 2 * window_s, end)
    along = np.array([(arm.tip_position(row) - p0) @ direction for row in q[shown]]) * 1e3
    fig, ax = new_figure("Tip displacement along the applied force", "time (s)", "displacement (mm)")
    ax.plot(t[shown], along)
    ax.axvspan(load_start_s - window_s, load_start_s, color="grey", alpha=0.2, label="unloaded window")
    ax.axvspan(end - window_s, end, color="orange", alpha=0.2, label="loaded window")
    ax.legend()
    report.figure(fig, "stiffness", "Tip displacement along the force (FK of the measured joint angles)")
    return result


# -------------------------------------------------------------------------- motor constant
def run_motor_constant(ctx: Context, report: Report, arm, torque: Signal, min_torque_fraction: float):
    motor, _ = _motor(arm, ctx.joint)
    currents_topic = bagio.PHASE_CURRENTS
    data = ctx.read([currents_topic, torque.topic], optional=[bagio.DRIVE_STATUS])
    currents = data[currents_topic]
    if not isinstance(currents, bagio.JointStateSeries):
        raise AnalysisInputError(f"{currents_topic} must be a JointState with the phase currents in effort")
    tt, tau = ctx.samples(data, torque)
    sources = [tt] + ([data[bagio.DRIVE_STATUS].time_s] if bagio.DRIVE_STATUS in data else [])
    span = overlap(currents.time_s, *sources)
    t, phase_currents = currents.time_s[span], bagio.joint_phases(currents, ctx.joint, "effort")[span]
    resistance = motor.phase_resistance_ohm
    source = f"catalogue {motor.name} at ambient ({resistance:.4g} Ω)"
    if bagio.DRIVE_STATUS in data:
        ts, temp = ctx.samples(data, Signal(bagio.DRIVE_STATUS, "position"))
        resistance = motor.winding_resistance_ohm(hold(ts, temp, t))
        source = (f"catalogue {motor.name} at the winding temperature of {bagio.DRIVE_STATUS} "
                  f"({np.min(resistance):.4g}-{np.max(resistance):.4g} Ω)")
    power = mo.dissipation_w(phase_currents, resistance)
    fit = mo.fit_motor_constant(hold(tt, tau, t), power, min_torque_fraction)
    report.metrics.update(_metrics(fit), joint=ctx.joint, torque=str(torque), resistance=source)
    report.text(f"P = Σ R i_p² from the flow-corrected currents of `{currents_topic}` (R: {source}); torque "
                f"`{torque}`. k_m = slope of the least-squares line |τ| = k_m √P + c over the samples with "
                f"|τ| ≥ {100 * min_torque_fraction:g} % of the largest ({fit.samples_used} samples).")
    report.table(["metric", "value"], [
        ["k_m (slope)", f"{fit.motor_constant_nm_per_sqrt_w:.4f} Nm/√W"],
        ["intercept", f"{fit.intercept_nm:.4g} Nm"],
        ["k_m through the origin", f"{fit.through_origin_nm_per_sqrt_w:.4f} Nm/√W"],
        ["r²", f"{fit.r_squared:.5f}"],
        ["catalogue rated k_m", f"{motor.motor_constant_nm_per_sqrt_w:g} Nm/√W ({motor.name})"]])
    thesis_table(report, [("yt.km", fit.motor_constant_nm_per_sqrt_w)])
    fig, ax = new_figure(f"Motor constant, {ctx.joint} (fig. 2-4)", "√P (√W)", "|torque| (Nm)")
    step = max(1, fit.sqrt_power.size // 5000)     # a scatter of 60 000 points says no more than 5 000
    ax.plot(fit.sqrt_power[::step], fit.torque_nm[::step], ".", ms=2, label="samples")
    x = np.array([0.0, fit.sqrt_power.max()])
    ax.plot(x, fit.motor_constant_nm_per_sqrt_w * x + fit.intercept_nm, "r-",
            label=f"fit, k_m = {fit.motor_constant_nm_per_sqrt_w:.3f} Nm/√W")
    ax.legend()
    report.figure(fig, "motor_constant", "Torque against the square root of the dissipated power, with the fit")
    return fit


# ----------------------------------------------------------------------------- temperature
def run_temperatures(ctx: Context, report: Report, arm) -> dict[str, mo.TemperatureSummary]:
    data = ctx.read([bagio.DRIVE_STATUS])
    series = data[bagio.DRIVE_STATUS]
    if not isinstance(series, bagio.JointStateSeries):
        raise AnalysisInputError(f"{bagio.DRIVE_STATUS} must be a JointState topic")
    joints = [j for j in arm.joint_names if j in series.names]
    if not joints:
        raise AnalysisInputError(f"{bagio.DRIVE_STATUS} names none of {list(arm.joint_names)} "
                                 f"(has {list(series.names)})")
    out = {}
    fig, ax = new_figure("Winding temperatures", "time (s)", "winding temperature (°C)")
    for j in joints:
        motor, _ = _motor(arm, j)
        temp = series.column("position", j)
        out[j] = mo.temperature_summary(series.time_s, temp, motor.thermal.derate_start_c, motor.thermal.fault_c)
        ax.plot(series.time_s, temp, label=f"{j} ({motor.name})")
    limits = sorted({(s.derate_start_c, s.fault_c) for s in out.values()})
    for derate, fault in limits:
        ax.axhline(derate, color="orange", ls="--", lw=0.8)
        ax.axhline(fault, color="red", ls="--", lw=0.8)
    ax.legend()
    report.metrics.update(arm=arm.name, joints={j: _metrics(s) for j, s in out.items()})
    report.text(f"Winding temperatures from the `position` field of `{bagio.DRIVE_STATUS}` (°C per joint); "
                f"derating start and fault from the catalogue thermal model.")
    report.table(["joint", "initial °C", "max °C (at s)", "final °C", "rise K", "time ≥ derate start", "fault reached"],
                 [[j, f"{s.initial_c:.1f}", f"{s.max_c:.1f} ({s.time_of_max_s:.1f})", f"{s.final_c:.1f}",
                   f"{s.rise_k:.1f}", f"{s.time_at_or_above_derate_s:.1f} s (≥ {s.derate_start_c:g} °C)",
                   "yes" if s.reached_fault else "no"] for j, s in out.items()])
    report.figure(fig, "temperatures", "Winding temperatures; dashed: derating start (orange) and fault (red)")
    return out


# ---------------------------------------------------------------------------------------------------
# The analyses as ``ddarm-analyze`` commands: each registered once with its options (registry.py).

def numbers(count: int):
    """An argparse type: ``count`` finite numbers separated by commas."""
    def parse(text: str) -> tuple[float, ...]:
        try:
            values = tuple(float(v) for v in text.split(","))
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected {count} numbers separated by commas, got {text!r}") from None
        if len(values) != count or not all(np.isfinite(values)):
            raise argparse.ArgumentTypeError(f"expected {count} finite numbers separated by commas, got {text!r}")
        return values
    return parse


def _frf_options(p, segment_help="Welch segment length (s); default a quarter of the record"):
    p.add_argument("--segment-s", type=float, default=None, help=segment_help)
    p.add_argument("--skip-s", type=float, default=0.0, help="drop this much of the start (s)")


def _step_options(p):
    p.add_argument("--response", default=f"{bagio.JOINT_STATES}:position", help="TOPIC:FIELD of the response")
    p.add_argument("--reference", default=f"{bagio.REFERENCES}:position",
                   help="TOPIC:FIELD whose largest jump is the step")
    p.add_argument("--step-time", type=float, default=None, help="step time (s); then no reference is read")
    p.add_argument("--pre-window-s", type=float, default=0.5, help="window before the step for the initial value (s)")


@analysis("step", "Step response", "delay (to 50 %), rise (10-90 %), overshoot, settling (2 %) of a step response",
          arguments=_step_options)
def _step(ctx, report, arm, args, sig):
    reference = None if args.step_time is not None else sig(args.reference)
    run_step(ctx, report, sig(args.response), reference, args.step_time, args.pre_window_s)


def _frequency_options(p):
    p.add_argument("--input", default=f"{bagio.REFERENCES}:position", help="TOPIC:FIELD of the excitation")
    p.add_argument("--output", default=f"{bagio.JOINT_STATES}:position", help="TOPIC:FIELD of the response")
    _frf_options(p)


@analysis("frequency", "Closed-loop frequency response",
          "closed-loop Bode plot and -3 dB bandwidth from a chirp or sine sweep", arguments=_frequency_options)
def _frequency(ctx, report, arm, args, sig):
    run_frequency(ctx, report, sig(args.input), sig(args.output), args.segment_s, args.skip_s)


def _open_loop_options(p):
    p.add_argument("--input", default=f"{T.CURRENT_COMMAND_STAMPED.documented_name}:effort", help="TOPIC:FIELD")
    p.add_argument("--output", default=f"{bagio.JOINT_STATES}:velocity", help="TOPIC:FIELD")
    p.add_argument("--min-coherence", type=float, default=0.8, help="bins below this coherence are not fitted")
    p.add_argument("--band", type=numbers(2), default=None, help="fit band LO,HI (Hz)")
    p.add_argument("--load", choices=("arm", "none"), default="arm",
                   help="what the shaft carries: the arm (G_ii at the recorded configuration; the no-load "
                        "poles are inferred) or the rotor only (default arm)")
    _frf_options(p)


@analysis("open-loop", "Open-loop amplifier + motor identification",
          "amplifier + motor identification: two poles and DC gain", arm=True, arguments=_open_loop_options)
def _open_loop(ctx, report, arm, args, sig):
    run_open_loop(ctx, report, arm, sig(args.input), sig(args.output), args.segment_s, args.skip_s,
                  args.min_coherence, args.band, args.load)


def _coupling_options(p):
    p.add_argument("--active", required=True, help="the driven joint")
    p.add_argument("--passive", action="append", required=True, help="an unservoed joint (repeatable)")
    p.add_argument("--signal", default=f"{bagio.JOINT_STATES}:position", help="TOPIC:FIELD compared")
    p.add_argument("--frequency", type=float, default=None, help="excitation (Hz); default the active axis's peak")
    p.add_argument("--skip-s", type=float, default=0.0, help="drop this much of the start (s)")


@analysis("coupling", "Axis coupling (Table 7-II)", "Table 7-II: peak-to-peak ratio of passive to active axis (dB)",
          arm=True, arguments=_coupling_options)
def _coupling(ctx, report, arm, args, sig):
    run_coupling(ctx, report, args.active, args.passive, Signal.parse(args.signal, args.active), args.frequency,
                 args.skip_s, arm.catalogue.sensors.resolver_count_rad)


def _ripple_options(p):
    p.add_argument("--estimate", default=f"{bagio.TORQUE_ESTIMATES}:effort", help="TOPIC:FIELD")
    p.add_argument("--truth", default=f"{bagio.TRUE_JOINT_STATES}:effort", help="TOPIC:FIELD")
    p.add_argument("--angle", default=f"{bagio.JOINT_STATES}:position", help="TOPIC:FIELD of the rotor angle")
    p.add_argument("--bins-per-rev", type=int, default=720, help="angle bins per revolution")
    p.add_argument("--skip-s", type=float, default=0.0,
                   help="drop this much of the start (s), e.g. the servo taking up the load")


@analysis("torque-ripple", "Torque-estimator ripple (fig. 7-8)",
          "estimator error vs rotor angle, spectrum, ± % of mean",
          arm=True, arguments=_ripple_options)
def _torque_ripple(ctx, report, arm, args, sig):
    run_torque_ripple(ctx, report, arm, sig(args.estimate), sig(args.truth), sig(args.angle), args.bins_per_rev,
                      args.skip_s)


def _tip_options(p):
    p.add_argument("--positions", default=bagio.JOINT_STATES, help="JointState topic of the joint angles")
    p.add_argument("--smooth-s", type=float, default=0.02, help="Savitzky-Golay window (s)")
    p.add_argument("--start", type=float, default=None, help="analyse from (s)")
    p.add_argument("--end", type=float, default=None, help="analyse to (s)")


@analysis("tip-profile", "Tip velocity and acceleration",
          "tip velocity and acceleration through the arm's kinematics (fig. 7-6)", arm=True, arguments=_tip_options)
def _tip_profile(ctx, report, arm, args, sig):
    run_tip_profile(ctx, report, arm, args.positions, args.smooth_s, args.start, args.end)


def _stiffness_options(p):
    p.add_argument("--force", type=numbers(3), required=True, help="applied tip force FX,FY,FZ (N, world frame)")
    p.add_argument("--load-start", type=float, required=True, help="time the force is applied (s)")
    p.add_argument("--load-end", type=float, default=None, help="time the force is removed (s); default end")
    p.add_argument("--window-s", type=float, default=0.5, help="averaging window before and under load (s)")
    p.add_argument("--positions", default=bagio.JOINT_STATES, help="JointState topic of the joint angles")


@analysis("stiffness", "Tip servo stiffness", "tip servo stiffness (N/mm) from an applied tip force", arm=True,
          arguments=_stiffness_options)
def _stiffness(ctx, report, arm, args, sig):
    run_stiffness(ctx, report, arm, args.positions, args.force, args.load_start, args.load_end, args.window_s)


def _motor_constant_options(p):
    p.add_argument("--torque", default=f"{bagio.TRUE_JOINT_STATES}:effort", help="TOPIC:FIELD of the torque")
    p.add_argument("--min-torque-fraction", type=float, default=0.15, help="leave out |torque| below this x max")


@analysis("motor-constant", "Motor constant (fig. 2-4)",
          "k_m from the least-squares line of |torque| vs sqrt(P) (fig. 2-4)", arm=True,
          arguments=_motor_constant_options)
def _motor_constant(ctx, report, arm, args, sig):
    run_motor_constant(ctx, report, arm, sig(args.torque), args.min_torque_fraction)


@analysis("temperatures", "Winding temperatures", f"winding temperatures from {bagio.DRIVE_STATUS}", arm=True)
def _temperatures(ctx, report, arm, args, sig):
    run_temperatures(ctx, report, arm)
