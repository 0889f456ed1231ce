"""`ddarm_tools identify`: fit the arm set's unknowns to the thesis's fit rows, write the identified set.

    ddarm_tools identify [--base mit_3dof] [--name mit_3dof_identified] [--only pv_speed ...]
                         [--short] [--composed] [--tolerance-pct 2] [--tolerance-db 0.5] [--max-runs 10]
                         [--passes 2]

Each unknown is one scalar of the parameter set, fixed by one fit row of
``config/thesis_roles.yaml`` (declared before any fit ran; a row declared ``validation`` is never
fitted, and the command refuses to fit one). For each, the row's experiment runs through the graph
on a candidate set and the scalar is moved by a secant step in log-log space until the row is
within the tolerance of the thesis's value (a dB row: within ``--tolerance-db``, since Table 7-II's
peak-to-peak of resolver counts moves in steps of a count), or the runs are spent. Values that move each other's
rows strongly are a ``Coupled`` group, fitted at once by a Newton step in log-log space on as many
rows (the torque PI's gain and integral time on the torque step's delay and the torque loop's
bandwidth; the forearm's mass offset, across and along its axis, and joint 2's dry friction on the
95° and 110° 5 Hz motor 2 -> motor 1 rows).
The unknowns are fitted one after another in the order of ``UNKNOWNS``, each on the set
with every earlier value; a later value can move an earlier row a little (docs/IDENTIFICATION.md:
the ripple moves the joints 2-3 stiffness by 3 %), and a second pass (``--passes 2``, the default,
or ``--base`` the identified set) refits from there. The defaults are the shipped set's recipe: two
passes, and ten runs per unknown, which the coupled forearm group needs from its starts (with six it
ends outside its tolerance). The result is written
as a parameter set of ddarm_description (the base set plus ``servo_design`` /
``catalogue_overrides``) with a ``provenance`` section: which row fixed which value, from which
runs, with what residual.
"""
from __future__ import annotations

import argparse
import copy
import functools
import math
import sys
from collections.abc import Callable
from dataclasses import dataclass, field, replace
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

import yaml

from ddarm_description.paths import config_dir

from .definition import JOINTS, load_experiment
from .reproduce import load_seed_values, seed_file, tools_config_dir
from .roles import ROLES_FILE, load_roles

Apply = Callable[[dict[str, Any], float], None]
"""``apply(arm_data, value)``: set the unknown's value in a parameter-set mapping (in place)."""


@dataclass(frozen=True)
class Unknown:
    """One scalar fitted to one row."""
    name: str
    row: str
    experiment: str
    exponent: float
    """Expected d log(row) / d log(value): the first secant step's slope (the design model's)."""
    bounds: tuple[float, float]
    apply: Apply
    describes: str
    also: tuple[tuple[str, str], ...] = ()
    """More (row, experiment) pairs the value fits together with ``row``: one value, several rows,
    fitted on their geometric mean (least squares in log, i.e. in dB: a value that scales every row
    alike, as a linear coupling does, meets their mean exactly and splits the rest)."""
    db: bool = False
    """The rows are in dB: fitted as the amplitude ratios 10^(dB/20)."""
    start: float = 1.0
    """First value tried when the base set has none fitted (a factor on the catalogue: 1)."""

    @property
    def pairs(self) -> tuple[tuple[str, str], ...]:
        return ((self.row, self.experiment),) + self.also

    def combined(self, rows: dict[str, float]) -> float:
        """The one number fitted: the row, or the geometric mean of the rows (as ratios if in dB)."""
        values = [10.0 ** (rows[r] / 20.0) if self.db else rows[r] for r, _ in self.pairs]
        return math.exp(sum(math.log(v) for v in values) / len(values))


@dataclass(frozen=True)
class Coupled:
    """Values fitted together to as many rows (``fit_vector``): each value moves every row."""
    name: str
    parts: tuple[Unknown, ...]
    jacobian: tuple[tuple[float, ...], ...]
    """d log(row i) / d log(value j) expected at the start (the design model's)."""


Fit = Unknown | Coupled


@dataclass
class FitResult:
    value: float
    measured: float
    target: float
    converged: bool
    history: list[tuple[float, float]] = field(default_factory=list)
    """(value, measured row) of every run, in order."""

    @property
    def residual_pct(self) -> float:
        return 100.0 * (self.measured / self.target - 1.0)


class FitError(RuntimeError):
    pass


DEFAULT_MAX_RUNS = 10
"""``--max-runs``: what the coupled forearm group needs from its starts (docs/IDENTIFICATION.md)."""
DEFAULT_PASSES = 2
"""``--passes``: the second pass refits the rows the forearm's offset moved (the base's PVA pole, the ripple)."""


def _check_row(target: float, start: float, bounds: tuple[float, float]) -> None:
    if not (target > 0.0 and math.isfinite(target)):
        raise FitError(f"target must be a positive finite number, got {target}")
    lo, hi = bounds
    if not (0.0 < lo <= start <= hi):
        raise FitError(f"start {start} must lie within the bounds {bounds} (> 0)")


def fit_scalar(measure: Callable[[float], float], target: float, start: float, exponent: float,
               bounds: tuple[float, float], tolerance: float = 0.02, max_runs: int = DEFAULT_MAX_RUNS) -> FitResult:
    """Find ``value`` with ``measure(value)`` within ``tolerance`` (relative) of ``target``.

    Secant in log-log space: a power law ``row ∝ value^k`` is solved in one step once k is known;
    k starts at ``exponent`` and is then taken from the last two runs (kept at the sign of
    ``exponent`` and within 0.2-5 times it, so one noisy run cannot send the step the wrong way).
    ``value`` stays within ``bounds``; a value pinned at a bound with the row still outside the
    tolerance ends the fit unconverged."""
    _check_row(target, start, bounds)
    lo, hi = bounds
    history: list[tuple[float, float]] = []
    value, slope = start, exponent
    for _ in range(max_runs):
        measured = float(measure(value))
        if not (measured > 0.0 and math.isfinite(measured)):
            raise FitError(f"the row measured {measured} at value {value:.6g}: a fit needs positive finite values")
        history.append((value, measured))
        if abs(measured / target - 1.0) <= tolerance:
            return FitResult(value, measured, target, True, history)
        if len(history) >= 2:
            (v0, m0), (v1, m1) = history[-2], history[-1]
            if v0 != v1 and m0 != m1:
                k = math.log(m1 / m0) / math.log(v1 / v0)
                if k * exponent > 0.0:
                    slope = math.copysign(min(max(abs(k), 0.2 * abs(exponent)), 5.0 * abs(exponent)), exponent)
        new = min(max(value * (target / measured) ** (1.0 / slope), lo), hi)
        if new == value:
            break                                   # pinned at a bound
        value = new
    best = min(history, key=lambda h: abs(math.log(h[1] / target)))
    return FitResult(best[0], best[1], target, False, history)


def fit_vector(measure: Callable[[list[float]], list[float]], targets: list[float], start: list[float],
               jacobian: list[list[float]], bounds: list[tuple[float, float]], tolerance: float = 0.02,
               max_runs: int = DEFAULT_MAX_RUNS) -> list[FitResult]:
    """Find values with every ``measure(values)[i]`` within ``tolerance`` of ``targets[i]``: as
    many values as rows, coupled (each moves every row).

    Newton in log-log space: ``jacobian[i][j]`` is the expected d log(row i) / d log(value j) (the
    design model's), corrected after each run by Broyden's update from the step just taken; a step
    moves no value by more than a factor of 3, and a Jacobian gone singular goes back to the
    declared one. Returns one FitResult per value, with the same history (the run with all rows
    closest to their targets is chosen if none is within the tolerance)."""
    import numpy as np
    n = len(targets)
    if not (len(start) == len(bounds) == len(jacobian) == n and all(len(row) == n for row in jacobian)):
        raise FitError(f"{n} rows need {n} start values, bounds and a {n}x{n} Jacobian")
    for target, value, row_bounds in zip(targets, start, bounds):
        _check_row(target, value, row_bounds)
    declared = np.array(jacobian, dtype=float)
    if abs(np.linalg.det(declared)) < 1e-9:
        raise FitError("the declared Jacobian is singular: the rows cannot fix these values together")
    log_lo, log_hi = np.log([b[0] for b in bounds]), np.log([b[1] for b in bounds])
    target = np.array(targets, dtype=float)
    log_targets = np.log(target)
    x = np.log(start)
    j = declared.copy()
    history: list[tuple[np.ndarray, np.ndarray]] = []
    for _ in range(max_runs):
        measured = np.array([float(m) for m in measure([float(v) for v in np.exp(x)])])
        if not np.all((measured > 0.0) & np.isfinite(measured)):
            raise FitError(f"the rows measured {measured.tolist()} at {np.exp(x).tolist()}: a fit needs positive "
                           f"finite values")
        r = np.log(measured) - log_targets
        if history:
            dx, dr = x - history[-1][0], r - (np.log(history[-1][1]) - log_targets)
            if dx @ dx > 0.0:
                j = j + np.outer(dr - j @ dx, dx) / (dx @ dx)
            if abs(np.linalg.det(j)) < 1e-6:
                j = declared.copy()
        history.append((x.copy(), measured))
        if np.all(np.abs(measured / target - 1.0) <= tolerance):
            break
        step = np.clip(-np.linalg.solve(j, r), -math.log(3.0), math.log(3.0))
        new = np.clip(x + step, log_lo, log_hi)
        if np.allclose(new, x):
            break                                   # pinned at the bounds
        x = new
    best_x, best_m = min(history, key=lambda h: float(np.max(np.abs(np.log(h[1]) - log_targets))))
    converged = bool(np.all(np.abs(best_m / target - 1.0) <= tolerance))
    return [FitResult(float(np.exp(best_x[i])), float(best_m[i]), float(targets[i]), converged,
                      [(float(np.exp(hx[i])), float(hm[i])) for hx, hm in history]) for i in range(n)]


# ---------------------------------------------------------------- the unknowns
def _set(data: dict[str, Any], path: tuple[str, ...], value: Any) -> None:
    for key in path[:-1]:
        data = data.setdefault(key, {})
    data[path[-1]] = value


def _servo_factor(joints: tuple[str, ...], name: str) -> Apply:
    def apply(data: dict[str, Any], value: float) -> None:
        for joint in joints:
            _set(data, ("servo_design", joint, name), round(value, 6))
    return apply


def _pv_speed(data: dict[str, Any], value: float) -> None:
    _servo_factor(JOINTS, "pv_speed_factor")(data, value)
    for joint in JOINTS:
        _set(data, ("servo_design", joint, "pv_velocity_feedforward"), False)


def _torque_loop(data: dict[str, Any], value: float) -> None:
    _servo_factor(JOINTS, "torque_loop_gain_factor")(data, value)
    for joint in JOINTS:
        _set(data, ("servo_design", joint, "torque_feedforward"), False)


@functools.cache
def _motors_yaml() -> dict[str, Any]:
    """The catalogue as written (read once): the fitted factors scale its values."""
    return yaml.safe_load((config_dir() / "motors.yaml").read_text())


def _isolation_gain(data: dict[str, Any], value: float) -> None:
    nominal = _motors_yaml()["sensors"]["isolation_gain_v_per_v"]
    _set(data, ("catalogue_overrides", "sensors", "isolation_gain_v_per_v"), round(nominal * value, 6))


def _ripple(motor: str) -> Apply:
    def apply(data: dict[str, Any], value: float) -> None:
        harmonics = copy.deepcopy(_motors_yaml()["motors"][motor]["torque_ripple"])
        for h in harmonics:
            h["amplitude"] = round(h["amplitude"] * value, 6)
        _set(data, ("catalogue_overrides", "motors", motor, "torque_ripple"), harmonics)
    return apply


def _link_field(role: str, key: str) -> Apply:
    def apply(data: dict[str, Any], value: float) -> None:
        name = next(n for n, link in data["links"].items() if link.get("role") == role)
        _set(data, ("links", name, key), round(value, 6))
    return apply


def _joint_field(joint: str, key: str) -> Apply:
    def apply(data: dict[str, Any], value: float) -> None:
        _set(data, ("joints", joint, key), round(value, 6))
    return apply


UNKNOWNS: tuple[Fit, ...] = (
    Unknown("pv_speed", "yt.step.delay.pv", "step_pv", -1.0, (0.05, 2.0),
            _pv_speed,
            "servo_design.<every joint>.pv_speed_factor with pv_velocity_feedforward false: the PV cascade rule "
            "on the lag τ/factor, ζ = 0.5 kept (the thesis: 'fairly slow and poor in damping'), position and "
            "velocity fed back ('position and velocity are fed back', §7.3.2); one factor for every joint, "
            "measured on joint 2"),
    Unknown("pva_base", "yt.stiffness.base", "stiffness_base", 3.0, (0.34, 3.0),
            _servo_factor(("joint1",), "pva_pole_ratio_factor"),
            "servo_design.joint1.pva_pole_ratio_factor: the base's PVA triple pole (K_p ∝ its cube)"),
    Unknown("pva_arm", "yt.stiffness.other", "stiffness_arm", 3.0, (0.34, 3.0),
            _servo_factor(("joint2", "joint3"), "pva_pole_ratio_factor"),
            "servo_design.joint2/joint3.pva_pole_ratio_factor: joints 2-3's PVA triple pole"),
    Coupled("torque_loop", (
        Unknown("torque_gain", "yt.torque.delay", "torque_step", -1.0, (0.01, 5.0), _torque_loop,
                "servo_design.<every joint>.torque_loop_gain_factor with torque_feedforward false: the torque "
                "PI's gain, acting alone (with the demand fed forward the step is the current loop's whatever the "
                "gain: 1.15 ms at the rule's gain, 1.64 ms at 1/100 of it; docs/IDENTIFICATION.md)"),
        Unknown("torque_integral", "yt.torque.bandwidth", "torque_bandwidth", -1.3, (0.05, 20.0),
                _servo_factor(JOINTS, "torque_integral_time_factor"),
                "servo_design.<every joint>.torque_integral_time_factor: the torque PI's integral time, τ x "
                "factor (the rule: on the lag τ); with the gain it fixes delay and bandwidth together")),
        # the discrete PI on the current lag with a tick of loop delay, at the rule's integral time
        # (docs/IDENTIFICATION.md): the gain speeds both rows, a longer integral time slows both
        jacobian=((-1.0, 0.7), (1.0, -1.3))),
    Unknown("ripple", "yt.ripple.raw", "torque_ripple", 1.0, (0.1, 10.0), _ripple("bl25"),
            "catalogue_overrides.motors.bl25.torque_ripple: every Kt(θ) harmonic's amplitude times the factor"),
    Unknown("adc_gain", "yt.cal.cw", "torque_calibration", 1.0, (0.1, 10.0), _isolation_gain,
            "catalogue_overrides.sensors.isolation_gain_v_per_v: the estimator's ADC path gain times the factor "
            "(the servo's own current signal, the amplifier's K_i feedback, is not this path)"),
    Unknown("upper_arm_balance", "yt.t72.m1base.95.0p5hz", "coupling_m1base_95_0p5hz", 1.0, (0.005, 0.3),
            _link_field("upper_arm", "com_m"),
            "links.<upper_arm>.com_m (m, g2): the upper arm's mass centre along its axis, which breaks (6.4)'s "
            "c12 = m2 y2 g2 - m4 y4 g4 + m5 y5 g5 + m6 y6 l2 and couples joint 2 to the base as c12 sin α2; "
            "the rows fix |c12|, not which term of it is off (the forearm's mass off its design lateral "
            "position by |c12| / (m6 l2) would read the same) nor g2's sign; the base in its velocity loop",
            also=(("yt.t72.m1base.95.5hz", "coupling_m1base_95_5hz"),), db=True,
            # a forearm fit of 2026-12-18 read the passive base at d13 = m6 y6 n6 = 0.0046 kg m² as -70.8 dB:
            # the thesis's -59 dB wants |c12| about 3.9 times that, 0.018 kg m², g2 = 0.018 / (m2 |y2|) = 0.13 m
            start=0.13),
    Coupled("joint2_coupling", (
        Unknown("forearm_balance", "yt.t72.m2m1.95.5hz", "coupling_m2m1_95_5hz", 1.0, (0.0005, 0.1),
                _link_field("forearm", "com_normal_m"),
                "links.<forearm>.com_normal_m (m, n6): the forearm's mass centre across its axis, which couples "
                "joints 2 and 3 as s23 sin(α3 - α2), s23 = -m6 l2 n6, largest near the 95° configuration; the "
                "passive joint in its velocity loop (the coupling experiments)",
                db=True,
                # the design model's answer for the 95° level and the start of forearm_balance_along below
                start=0.0305),
        Unknown("forearm_balance_along", "yt.t72.m2m1.110.5hz", "coupling_m2m1_110_5hz", -2.2, (0.001, 0.2),
                _link_field("forearm", "com_m"),
                "links.<forearm>.com_m (m, g6): the forearm's mass centre along its axis, (6.1)'s c23 = m6 l2 g6 "
                "((6.3) broken). With n6 it is one mass offset whose direction sets where G23 = c23 cos(α3 - α2) "
                "+ s23 sin(α3 - α2) passes zero: the 110° 5 Hz row, 9 dB below the 95° one in the thesis, fixes "
                "it, which the 95° rows alone cannot",
                db=True,
                # the design model: G23's zero at α3 - α2 = -118°, where |sin(110° - 118°) / sin(95° - 118°)|
                # is the thesis's -9 dB from 95° to 110° at 5 Hz, with the 95° level kept: g6 = 57.5 mm,
                # n6 = 30.5 mm
                start=0.0575),
        Unknown("joint2_friction", "yt.t72.m2m1.95.0p5hz", "coupling_m2m1_95_0p5hz", -0.5, (1e-4, 1.0),
                _joint_field("joint2", "coulomb_friction_nm"),
                "joints.joint2.coulomb_friction_nm (Nm): dry friction on the passive joint of those rows. At "
                "0.5 Hz the coupling torque, |G23| A ω², is 0.065 Nm at 95°, so a few hundredths of a Nm stick "
                "the joint for part of each cycle; at 5 Hz it is 100 times larger and the friction barely shows. "
                "The 95° rows' spread (5 Hz over 0.5 Hz) fixes the friction, their level the offset",
                db=True,
                # where the 0.5 Hz row starts to feel it with the offset in this direction: 0.018 and
                # 0.031 Nm read it alike (-47.42 / -47.43 dB), 0.05 Nm 7 dB lower (runs of 2026-12-22)
                start=0.03)),
        # d log(row) / d log(n6, g6, friction) of the design model at the starts: at 95° the across term
        # carries G23 (+1.2) and the along one takes a little off it (-0.2); at 110°, near G23's zero,
        # both are large and opposed (+3.2, -2.2); the 0.5 Hz row follows its coupling torque about twice
        # as steeply (partly stuck), and friction lowers it only
        jacobian=((1.2, -0.2, 0.0), (3.2, -2.2, 0.0), (2.4, -0.4, -0.5))),
)
"""In fitting order (a Coupled group is fitted at once). The servo loops come first (the ripple's
row depends on how joint 3 is moved); the ADC gain last, since it changes only what the estimator
sees and its run's calibration is the identified set's; the coupling rows after it (they read the
servos' loops, not the other way round), the upper arm's balance first: its rows, joint 2 driving
the passive base, see neither the forearm's mass offset (G12 has no n6 or g6 term) nor joint 2's friction
(their driven joint), while the upper arm's mass centre moves h22, and with it the passive joint 2's
velocity loop, under the motor 2 -> motor 1 rows."""


def parts(fit: Fit) -> tuple[Unknown, ...]:
    return fit.parts if isinstance(fit, Coupled) else (fit,)


def scalar_unknowns(fits: tuple[Fit, ...] = UNKNOWNS) -> list[Unknown]:
    return [u for fit in fits for u in parts(fit)]


def seed_values() -> dict[str, float]:
    return {s.id: float(s.seed_value) for s in load_seed_values(seed_file())}


def candidate_set(base: dict[str, Any], values: dict[str, float], name: str) -> dict[str, Any]:
    data = copy.deepcopy(base)
    data["name"] = name
    by_name = {u.name: u for u in scalar_unknowns()}
    for unknown, value in values.items():
        by_name[unknown].apply(data, value)
    return data


def write_set(data: dict[str, Any], path: Path, header: str = "") -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(header + yaml.safe_dump(data, sort_keys=False, allow_unicode=True, width=110,
                                            default_flow_style=None))
    return path


DB_TOLERANCE = 0.5
"""dB: a coupling row read as Table 7-II does, peak to peak of 16-bit resolver angles, moves in
steps of one count, 0.8 dB at the 95° motor 2 -> motor 1 row's 0.5 Hz swing of about 12 counts;
far inside the rows' ±6 dB acceptance."""


def identify(base_name: str, name: str, fits: list[Fit], out_root: Path, short: bool, composed: bool,
             tolerance: float, max_runs: int, log: Callable[[str], None] = print,
             tolerance_db: float = DB_TOLERANCE, calibration: dict[str, str] | None = None) -> Identified:
    """Fit ``fits`` in order on ``base_name``; returns the identified set and its chosen runs.
    ``tolerance`` is relative; a dB unknown's rows stop within ``tolerance_db`` (their mean).
    ``calibration``: the estimator parameters the candidates' runs take (default: the base set's
    shipped calibration)."""
    from ddarm_description.params import resolve_arm_path

    from .runner import calibration_of, run_experiment
    seeds = seed_values()
    roles, _ = load_roles(tools_config_dir() / ROLES_FILE, list(seeds))
    for u in scalar_unknowns(tuple(fits)):
        for row, _ in u.pairs:
            role = roles.get(row)
            if role is None or role.role != "fit":
                raise FitError(f"{u.name}: row {row} is declared {role.role if role else 'nowhere'} in "
                               f"thesis_roles.yaml, not fit: it cannot fix a parameter")
    base = yaml.safe_load(resolve_arm_path(base_name).read_text())
    earlier = base.get("provenance") or {}
    earlier_records = earlier.get("unknowns", {})
    # a candidate is a file, so the runner finds no shipped calibration for it: its estimator gets
    # the base set's (the ADC-gain fit's own run calibrates; its row does not use the file)
    base_calibration = calibration if calibration is not None else calibration_of(str(base.get("name", base_name)))
    db_tolerance = 10.0 ** (tolerance_db / 20.0) - 1.0
    values: dict[str, float] = {}
    provenance: dict[str, Any] = {}
    chosen_runs: dict[str, Path] = {}
    for fit in fits:
        group = parts(fit)
        experiments = {e: load_experiment(e) for u in group for _, e in u.pairs}
        trials: dict[tuple[float, ...], tuple[dict[str, Path], dict[str, float]]] = {}
        """Per tuple of values tried: each experiment's run directory, and each row measured."""

        def measure(trial_values: list[float], fit=fit, group=group, experiments=experiments,
                    trials=trials) -> list[float]:
            trial = candidate_set(base, {**values, **{u.name: v for u, v in zip(group, trial_values)}}, name)
            path = write_set(trial, out_root / "sets" / f"{fit.name}-{len(trials)}.yaml")
            done = {n: run_experiment(replace(e, sim={**e.sim, "arm": str(path)},
                                              estimator=None if e.estimator is None else
                                              {**base_calibration, **e.estimator}),
                                      out_root, short=short, composed=composed) for n, e in experiments.items()}
            measured = {row: done[e].rows[row] for u in group for row, e in u.pairs}
            trials[tuple(trial_values)] = ({n: r.run_dir for n, r in done.items()}, measured)
            log(f"identify: {', '.join(f'{u.name} = {v:.5g}' for u, v in zip(group, trial_values))}: "
                + ", ".join(f"{row} = {m:.5g} (thesis {seeds[row]:g})" for row, m in measured.items())
                + f" [{', '.join(r.run_dir.name for r in done.values())}]")
            return [u.combined(measured) for u in group]

        # an identified base starts each unknown from its fitted value (a refit confirms it in one run)
        records = [earlier_records.get(u.name, {}) for u in group]
        start = [r["value"] if r.get("converged") else u.start for u, r in zip(group, records)]
        targets = [u.combined(seeds) for u in group]
        # rows in dB (a group's, or one unknown's) stop within the dB tolerance, as amplitude ratios
        fit_tolerance = db_tolerance if all(u.db for u in group) else tolerance
        if isinstance(fit, Coupled):
            results = fit_vector(measure, targets, start, [list(r) for r in fit.jacobian],
                                 [u.bounds for u in group], fit_tolerance, max_runs)
        else:
            results = [fit_scalar(lambda v: measure([v])[0], targets[0], start[0], fit.exponent, fit.bounds,
                                  fit_tolerance, max_runs)]
        chosen, measured = trials[tuple(r.value for r in results)]
        for u, result in zip(group, results):
            values[u.name] = result.value
            chosen_runs[u.name] = chosen[u.experiment]
            provenance[u.name] = {
                "sets": u.describes, "row": u.row, "experiment": u.experiment + (" (short form)" if short else ""),
                "thesis": seeds[u.row], "measured": round(measured[u.row], 6),
                "value": round(result.value, 6),
                "residual_pct": round(result.residual_pct, 3), "converged": result.converged,
                "runs": [{"value": round(v, 6),
                          # a dB fit's runs in dB too: the rows' mean, 20 log10 of the fitted ratio
                          "measured": round(20.0 * math.log10(m) if u.db else m, 6)} for v, m in result.history]}
            if u.db:
                provenance[u.name]["residual_db"] = round(20.0 * math.log10(result.measured / result.target), 3)
            if u.also:
                # the fitted number is the rows' geometric mean; each row's own result beside it
                provenance[u.name]["fitted_on"] = ("geometric mean of the rows"
                                                   + (" as amplitude ratios" if u.db else ""))
                provenance[u.name]["rows"] = {
                    row: {"experiment": e, "thesis": seeds[row], "measured": round(measured[row], 6)}
                    for row, e in u.pairs}
            if isinstance(fit, Coupled):
                provenance[u.name]["fitted_with"] = [o.name for o in group if o is not u]
            off = (f"{provenance[u.name]['residual_db']:+.2f} dB" if u.db
                   else f"{result.residual_pct:+.2f} %")
            log(f"identify: {u.name} = {result.value:.5g}, {u.row} {off} of the thesis"
                f"{'' if result.converged else ' (NOT within the tolerance)'}")
    data = candidate_set(base, values, name)
    # refitting some unknowns of an identified set keeps the record of the others
    if not earlier:
        data["description"] = (f"{base.get('description', base_name)}, with the servo loops and sensors fitted "
                               f"to the thesis's fit rows by `ddarm_tools identify` (provenance below)")
    data["provenance"] = {"base": earlier.get("base", base_name),
                          "fitted_at": datetime.now(UTC).strftime("%Y-%m-%dT%H:%M:%SZ"),
                          "command": "ddarm_tools identify" + (" --short" if short else ""),
                          "tolerance_pct": 100.0 * tolerance, "tolerance_db": tolerance_db, "max_runs": max_runs,
                          "roles": "ddarm_tools/config/thesis_roles.yaml",
                          "unknowns": {**earlier.get("unknowns", {}), **provenance}}
    return Identified(data, chosen_runs)


def identify_passes(base_name: str, name: str, fits: list[Fit], out_root: Path, short: bool, composed: bool,
                    tolerance: float, max_runs: int, passes: int = DEFAULT_PASSES, log: Callable[[str], None] = print,
                    tolerance_db: float = DB_TOLERANCE) -> Identified:
    """``identify`` ``passes`` times, each pass on the set the last one wrote and with the estimator
    calibration its ADC-gain run made: a value fitted later can move a row fitted earlier (the
    forearm's mass offset moves the base's stiffness through the h11 its PVA rule designs on), and
    the next pass refits that row from there (a value still within its tolerance confirms in one run)."""
    if passes < 1:
        raise FitError(f"passes must be >= 1, got {passes}")
    base, calibration = base_name, None
    for n in range(1, passes + 1):
        result = identify(base, name, fits, out_root, short, composed, tolerance, max_runs, log, tolerance_db,
                          calibration)
        result.data["provenance"]["passes"] = passes
        if n < passes:
            base = str(write_set(result.data, out_root / "sets" / f"pass-{n}.yaml"))
            made = result.calibration()
            if made is not None:
                calibration = {"calibration_file": str(made.resolve())}
            log(f"identify: pass {n} of {passes} written to {base}; the next pass fits on it")
    return result


@dataclass(frozen=True)
class Identified:
    data: dict[str, Any]
    """The identified parameter set, as written."""
    runs: dict[str, Path]
    """Per fitted unknown: the run directory of the value chosen."""

    def calibration(self) -> Path | None:
        """The estimator calibration that the ADC-gain fit's chosen run wrote: the torque_calibration
        experiment on the identified set (ripple and sensor gain as fitted), or None."""
        run = self.runs.get("adc_gain")
        path = run / "calibrate" / "calibration.yaml" if run else None
        return path if path is not None and path.exists() else None


HEADER = ("# Written by `ddarm_tools identify` (docs/IDENTIFICATION.md): the base set with the unknowns\n"
          "# fitted to the fit rows of ddarm_tools/config/thesis_roles.yaml; see provenance. Rerun, do not edit.\n"
          "# The base set's comments say why each of its numbers is what it is.\n")


def main(argv: list[str] | None = None) -> int:
    names = [fit.name for fit in UNKNOWNS]
    p = argparse.ArgumentParser(prog="ddarm_tools identify", description=__doc__.split("\n")[0])
    p.add_argument("--base", default="mit_3dof", help="parameter set the unknowns are fitted on (an identified "
                   "set: refit the --only unknowns, keep the others and their record)")
    p.add_argument("--name", default="mit_3dof_identified", help="name of the identified set")
    p.add_argument("--output", type=Path, default=None,
                   help="YAML to write (default: ddarm_description/config/<name>.yaml, from the source tree's root)")
    p.add_argument("--calibration-output", type=Path, default=None,
                   help="estimator calibration of the identified set, written when the ADC gain is fitted "
                        "(default: ddarm_torque_estimator/config/calibration_<name>.yaml from the source "
                        "tree's root, else beside --output)")
    p.add_argument("--only", nargs="+", choices=names, default=None,
                   help="fit these unknowns only (in order; torque_loop is the torque PI's gain and integral time)")
    p.add_argument("--short", action="store_true", help="the experiments' short CI forms")
    p.add_argument("--composed", action="store_true", help="every node in one process (faster)")
    p.add_argument("--tolerance-pct", type=float, default=2.0, help="stop once the row is this close (%%)")
    p.add_argument("--tolerance-db", type=float, default=DB_TOLERANCE,
                   help="stop once a dB row (their mean) is this close (dB)")
    p.add_argument("--max-runs", type=int, default=DEFAULT_MAX_RUNS,
                   help="runs per unknown (or coupled group) at most")
    p.add_argument("--passes", type=int, default=DEFAULT_PASSES,
                   help="fit the unknowns this many times in order, each pass on the last one's set (a value "
                        "fitted later can move an earlier row; docs/IDENTIFICATION.md)")
    p.add_argument("--out", type=Path, default=Path("runs/identify"), help="run directories go here")
    a = p.parse_args(argv)
    if not (0.0 < a.tolerance_pct < 50.0 and math.isfinite(a.tolerance_pct)):
        p.error(f"--tolerance-pct must be in (0, 50), got {a.tolerance_pct}")
    if not (0.0 < a.tolerance_db < 6.0 and math.isfinite(a.tolerance_db)):
        p.error(f"--tolerance-db must be in (0, 6), got {a.tolerance_db}")
    if a.max_runs < 1:
        p.error(f"--max-runs must be >= 1, got {a.max_runs}")
    if a.passes < 1:
        p.error(f"--passes must be >= 1, got {a.passes}")
    chosen = [u for u in UNKNOWNS if a.only is None or u.name in a.only]
    output = a.output or Path("ddarm_description") / "config" / f"{a.name}.yaml"
    if not output.parent.is_dir():
        p.error(f"{output.parent} is not a directory: run from the source tree (then scripts/setup.sh installs "
                f"the set) or give --output")
    shipped = Path("ddarm_torque_estimator") / "config"
    calibration_output = a.calibration_output or (
        (shipped if shipped.is_dir() else output.parent) / f"calibration_{a.name}.yaml")
    try:
        result = identify_passes(a.base, a.name, chosen, a.out, a.short, a.composed, a.tolerance_pct / 100.0,
                                 a.max_runs, a.passes, tolerance_db=a.tolerance_db)
    except (FitError, ValueError, RuntimeError) as exc:
        print(f"ddarm_tools identify: error: {exc}", file=sys.stderr)
        return 1
    data = result.data
    write_set(data, output, HEADER)
    print(f"ddarm_tools identify: wrote {output}")
    calibration = result.calibration()
    if calibration is not None:
        calibration_output.write_text(f"# The estimator's calibration of {a.name}: written by `calibrate` in the "
                                      f"torque_calibration run that fixed its ADC gain (ddarm_tools identify)\n"
                                      + calibration.read_text())
        print(f"ddarm_tools identify: wrote {calibration_output} (from {calibration})")
    failed = [n for n, v in data["provenance"]["unknowns"].items() if not v["converged"]]
    if failed:
        print(f"ddarm_tools identify: not within {a.tolerance_pct:g} % ({a.tolerance_db:g} dB): {', '.join(failed)}",
              file=sys.stderr)
    return 0
