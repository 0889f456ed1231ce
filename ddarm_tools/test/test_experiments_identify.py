"""`ddarm_tools identify`: the secant fit on known laws, bad input, and one real fit in short form."""

import inspect

import pytest
import yaml

from ddarm_description import load_arm
from ddarm_description.paths import config_dir
from ddarm_tools.experiments import identify as idf


@pytest.mark.parametrize("exponent, true_k", [(-1.0, -1.0), (-1.0, -0.6), (3.0, 3.0), (3.0, 2.2), (1.0, 1.4)])
def test_the_secant_finds_a_power_law_within_the_tolerance(exponent, true_k):
    """A row ∝ value^k with k unknown to the fit (it starts from ``exponent``): within 1 % in at most
    five runs from a start 3× off the answer."""
    answer = 0.35
    measure = lambda v: 82.0 * (v / answer) ** true_k
    r = idf.fit_scalar(measure, 82.0, 1.0, exponent, (0.01, 10.0), tolerance=0.01, max_runs=5)
    assert r.converged and abs(r.residual_pct) <= 1.0, r
    assert r.value == pytest.approx(answer, rel=0.01 / abs(true_k) + 1e-9)
    assert len(r.history) <= 5


def test_a_value_pinned_at_its_bound_ends_unconverged_with_the_best_run():
    r = idf.fit_scalar(lambda v: 10.0 * v, 100.0, 1.0, 1.0, (0.1, 2.0), tolerance=0.02, max_runs=6)
    assert not r.converged and r.value == 2.0 and r.measured == 20.0
    assert len(r.history) == 2                        # the second run hit the bound; no third


@pytest.mark.parametrize("true_j", [((-1.0, 0.7), (1.0, -1.3)), ((-0.6, 1.1), (1.4, -0.8)),
                                    ((-1.5, 0.2), (0.5, -2.0))])
def test_the_coupled_fit_finds_two_values_that_move_both_rows(true_j):
    """Two rows, each a power law of both values with exponents the fit does not know (it starts from
    the torque loop's declared Jacobian): both rows within 1 % in at most six runs from a start 2-3×
    off the answer. A one-at-a-time secant needs many passes here: each value undoes the other's row."""
    answer = (0.3, 0.6)
    targets = (6.0, 30.0)

    def measure(v):
        return [t * (v[0] / answer[0]) ** j[0] * (v[1] / answer[1]) ** j[1] for t, j in zip(targets, true_j)]
    results = idf.fit_vector(measure, list(targets), [1.0, 1.0], [[-1.0, 0.7], [1.0, -1.3]],
                             [(0.01, 5.0), (0.05, 20.0)], tolerance=0.01, max_runs=6)
    assert all(r.converged and abs(r.residual_pct) <= 1.0 for r in results), results
    assert [r.value for r in results] == pytest.approx(answer, rel=0.03)
    assert len(results[0].history) == len(results[1].history) <= 6


def test_the_coupled_fit_refuses_a_singular_jacobian_and_mismatched_sizes():
    with pytest.raises(idf.FitError, match="singular"):
        idf.fit_vector(lambda v: v, [1.0, 1.0], [1.0, 1.0], [[1.0, 2.0], [2.0, 4.0]], [(0.1, 2.0)] * 2)
    with pytest.raises(idf.FitError, match="2 rows need"):
        idf.fit_vector(lambda v: v, [1.0, 1.0], [1.0], [[1.0, 0.0], [0.0, 1.0]], [(0.1, 2.0)] * 2)
    with pytest.raises(idf.FitError, match="positive finite"):
        idf.fit_vector(lambda v: [float("nan"), 1.0], [1.0, 1.0], [1.0, 1.0], [[1.0, 0.0], [0.0, 1.0]],
                       [(0.1, 2.0)] * 2)


@pytest.mark.parametrize("bad", [float("nan"), float("inf"), 0.0, -3.0])
def test_a_run_that_measures_no_positive_finite_row_stops_the_fit(bad):
    with pytest.raises(idf.FitError, match="positive finite"):
        idf.fit_scalar(lambda v: bad, 82.0, 1.0, -1.0, (0.01, 10.0))


@pytest.mark.parametrize("target, start, bounds", [(float("nan"), 1.0, (0.1, 2.0)), (-1.0, 1.0, (0.1, 2.0)),
                                                   (1.0, 5.0, (0.1, 2.0)), (1.0, 1.0, (0.0, 2.0))])
def test_bad_targets_and_starts_are_refused(target, start, bounds):
    with pytest.raises(idf.FitError):
        idf.fit_scalar(lambda v: v, target, start, 1.0, bounds)


def test_every_unknown_writes_a_set_that_loads_and_changes_what_it_says(tmp_path):
    base = yaml.safe_load((config_dir() / "mit_3dof.yaml").read_text())
    data = idf.candidate_set(base, {u.name: 0.5 for u in idf.scalar_unknowns()}, "trial")
    path = tmp_path / "trial.yaml"
    path.write_text(yaml.safe_dump(data))
    arm, ideal = load_arm(path), load_arm("mit_3dof")
    for joint in arm.joint_names:
        d = arm.params.servo_design_of(joint)
        assert d.pv_speed_factor == 0.5 and d.pva_pole_ratio_factor == 0.5 and d.torque_loop_gain_factor == 0.5
        assert d.torque_integral_time_factor == 0.5 and not d.torque_feedforward and not d.pv_velocity_feedforward
    assert arm.catalogue.sensors.isolation_gain_v_per_v == 0.5 * ideal.catalogue.sensors.isolation_gain_v_per_v
    for h, h0 in zip(arm.catalogue.motor("bl25").torque_ripple, ideal.catalogue.motor("bl25").torque_ripple):
        assert h.amplitude == pytest.approx(0.5 * h0.amplitude) and h.phase_rad == h0.phase_rad
    assert arm.catalogue.motor("bl35") == ideal.catalogue.motor("bl35")
    assert arm.params.role("forearm").com_normal_m == 0.5 and ideal.params.role("forearm").com_normal_m == 0.0


def test_a_validation_row_cannot_be_fitted(tmp_path):
    cheat = idf.Unknown("bw", "yt.bw.base", "bandwidth_base", -1.0, (0.1, 10.0),
                        idf._servo_factor(("joint1",), "pv_speed_factor"), "the base bandwidth")
    with pytest.raises(idf.FitError, match="declared validation"):
        idf.identify("mit_3dof", "x", [cheat], tmp_path, True, False, 0.02, 3)
    assert not list(tmp_path.iterdir())                      # refused before anything ran


def test_bad_command_lines_are_refused(capsys):
    for argv in (["--tolerance-pct", "nan"], ["--tolerance-pct", "0"], ["--max-runs", "0"], ["--only", "kp"],
                 ["--tolerance-db", "inf"], ["--tolerance-db", "6"], ["--tolerance-db", "-1"]):
        with pytest.raises(SystemExit) as exit_:
            idf.main(argv)
        assert exit_.value.code == 2
    err = capsys.readouterr().err
    assert "--max-runs must be >= 1" in err and "--tolerance-db must be in (0, 6)" in err


def test_identify_fits_the_pv_loop_to_the_thesis_delay_through_the_graph(tmp_path):
    """The command itself, on the graph, in short form: the PV speed factor only, two runs. From the
    rule (28.7 ms against 82 ms) the second run is closer to the thesis than the first; the set it
    writes loads, slows PV on every joint, and records both runs in its provenance."""
    import subprocess
    import sys

    from ddarm_description.testing import held_domain
    out = tmp_path / "identified.yaml"
    with held_domain() as (_, env):
        done = subprocess.run([sys.executable, "-m", "ddarm_tools.cli", "identify", "--only", "pv_speed", "--short",
                               "--max-runs", "2", "--output", str(out), "--out", str(tmp_path / "runs")],
                              env=env, capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stdout + done.stderr
    arm = load_arm(out)
    record = arm.params.provenance["unknowns"]["pv_speed"]
    (v0, m0), (v1, m1) = [(r["value"], r["measured"]) for r in record["runs"]]
    assert v0 == 1.0 and v1 < 1.0 and abs(m1 - 82.0) < abs(m0 - 82.0), record
    assert record["row"] == "yt.step.delay.pv" and record["thesis"] == 82.0
    assert {arm.params.servo_design_of(j).pv_speed_factor for j in arm.joint_names} == {record["value"]}


def test_candidates_estimate_with_the_base_sets_calibration_and_the_coupled_fit_records_both(tmp_path, monkeypatch):
    """A candidate set is a file, for which the runner finds no shipped calibration: refitting the
    identified set, the torque experiments' estimator must still use that set's calibration (the
    one the table's runs use), not the ideal arm's default. A fake runner records what it was given
    and answers with power laws of the two torque-loop factors."""
    from types import SimpleNamespace

    from ddarm_tools.experiments import runner
    given = []

    def fake_run(experiment, out_root, short, composed):
        given.append(experiment)
        d = yaml.safe_load(open(experiment.sim["arm"]))["servo_design"]["joint2"]
        k, ti = d["torque_loop_gain_factor"], d.get("torque_integral_time_factor", 1.0)
        rows = {"yt.torque.delay": 6.0 * (k / 0.3) ** -1.0 * (ti / 0.4) ** 0.7,
                "yt.torque.bandwidth": 30.0 * (k / 0.3) ** 1.0 * (ti / 0.4) ** -1.3}
        run_dir = tmp_path / f"run{len(given)}"
        run_dir.mkdir()
        return SimpleNamespace(rows=rows, run_dir=run_dir)
    monkeypatch.setattr(runner, "run_experiment", fake_run)
    (loop,) = [f for f in idf.UNKNOWNS if f.name == "torque_loop"]
    result = idf.identify(str(config_dir() / "mit_3dof_identified.yaml"), "mit_3dof_identified", [loop], tmp_path,
                          True, False, 0.01, 6, log=lambda _line: None)
    assert given and all(e.estimator["calibration_file"] == "calibration_mit_3dof_identified.yaml" for e in given)
    record = result.data["provenance"]["unknowns"]
    assert record["torque_gain"]["value"] == pytest.approx(0.3, rel=0.02)
    assert record["torque_integral"]["value"] == pytest.approx(0.4, rel=0.02)
    assert record["torque_gain"]["fitted_with"] == ["torque_integral"] and record["torque_gain"]["converged"]
    # the records of the unknowns not refitted are kept
    assert record["pv_speed"]["row"] == "yt.step.delay.pv"


def test_one_value_fitted_to_two_rows_in_db_meets_their_mean(tmp_path, monkeypatch):
    """The upper arm's balance against the two 95° motor 1 → base rows (−59 and −49 dB): a fake
    runner answers a linear coupling, 20 log10(g2) plus a fixed offset per row that leaves the two
    rows 2 dB further apart than the thesis's. One value cannot meet both: the fit meets their mean
    (the rows' geometric mean as ratios) within the tolerance, each row 1 dB off the other way,
    and the provenance records both rows."""
    import math
    from types import SimpleNamespace

    from ddarm_tools.experiments import runner
    offsets = {"coupling_m1base_95_0p5hz": ("yt.t72.m1base.95.0p5hz", -59.0 - 1.0 - 20 * math.log10(0.1)),
               "coupling_m1base_95_5hz": ("yt.t72.m1base.95.5hz", -49.0 + 1.0 - 20 * math.log10(0.1))}

    def fake_run(experiment, out_root, short, composed):
        data = yaml.safe_load(open(experiment.sim["arm"]))
        g2 = data["links"]["link2"]["com_m"]
        row, offset = offsets[experiment.name]
        run_dir = tmp_path / f"{experiment.name}-{g2}"
        run_dir.mkdir()
        return SimpleNamespace(rows={row: 20 * math.log10(g2) + offset}, run_dir=run_dir)
    monkeypatch.setattr(runner, "run_experiment", fake_run)
    (balance,) = [f for f in idf.UNKNOWNS if f.name == "upper_arm_balance"]
    result = idf.identify("mit_3dof", "x", [balance], tmp_path, True, False, 0.01, 6, log=lambda _line: None,
                          tolerance_db=0.05)
    record = result.data["provenance"]["unknowns"]["upper_arm_balance"]
    assert record["converged"] and record["value"] == pytest.approx(0.1, rel=0.01)
    assert abs(record["residual_db"]) < 0.1
    assert record["rows"]["yt.t72.m1base.95.0p5hz"]["measured"] == pytest.approx(-60.0, abs=0.1)
    assert record["rows"]["yt.t72.m1base.95.5hz"]["measured"] == pytest.approx(-48.0, abs=0.1)
    assert result.data["links"]["link2"]["com_m"] == record["value"]


ANSWER = {"n6": 0.028, "g6": 0.05, "friction": 0.012}
"""The fake arm's offset across and along the forearm's axis (m) and joint 2's friction (Nm)."""


def _g23(n6: float, g6: float, q_deg: float) -> float:
    """G23 = c23 cos q + s23 sin q of the forearm's mass offset alone (m6 l2 = 2.7 kg m)."""
    import math
    q = math.radians(q_deg)
    return abs(2.7 * (g6 * math.cos(q) - n6 * math.sin(q)))


def _stuck_coupling_rows(n6: float, g6: float, friction_nm: float) -> dict[str, float]:
    """A passive joint under a linear coupling ∝ |G23| of the configuration, with dry friction: the
    5 Hz rows are the coupling's (its torque is far above the friction); at 0.5 Hz the joint moves
    only while the coupling torque, 0.065 Nm at the answer's 95° G23, exceeds the friction, down to a
    floor. In dB; at ``ANSWER`` they are the thesis's −31, −40 and −48 dB."""
    import math

    def level(q_deg: float) -> float:
        return _g23(n6, g6, q_deg) / _g23(ANSWER["n6"], ANSWER["g6"], q_deg)

    def moving(scale: float, friction: float) -> float:
        return max(1.0 - friction / (0.065 * scale), 0.01)
    at_answer = moving(1.0, ANSWER["friction"])
    return {"yt.t72.m2m1.95.5hz": -31.0 + 20 * math.log10(level(-95.0)),
            "yt.t72.m2m1.110.5hz": -40.0 + 20 * math.log10(level(-110.0)),
            "yt.t72.m2m1.95.0p5hz": -48.0 + 20 * math.log10(level(-95.0) * moving(level(-95.0), friction_nm)
                                                           / at_answer)}


def test_the_forearm_offset_and_joint2_friction_are_fitted_together_on_the_95_and_110_degree_rows(tmp_path,
                                                                                                  monkeypatch):
    """One offset across the forearm scales every row alike, so the 95° rows fix its level and not
    where G23 passes zero; its direction (the offset along the axis beside it) sets how far the 110°
    row falls below the 95° one; dry friction on the passive joint lowers the 0.5 Hz row and leaves
    the 5 Hz ones. A fake runner answers ``_stuck_coupling_rows`` (a law the fit does not know); from
    the declared starts the coupled fit puts the three rows within the 0.1 dB asked, writes both
    offsets on the forearm and the friction on joint 2 only, and records each value with its row
    and its partners."""
    import math
    from types import SimpleNamespace

    from ddarm_tools.experiments import runner
    row = {"coupling_m2m1_95_5hz": "yt.t72.m2m1.95.5hz", "coupling_m2m1_110_5hz": "yt.t72.m2m1.110.5hz",
           "coupling_m2m1_95_0p5hz": "yt.t72.m2m1.95.0p5hz"}

    def fake_run(experiment, out_root, short, composed):
        data = yaml.safe_load(open(experiment.sim["arm"]))
        forearm = data["links"]["link6"]
        rows = _stuck_coupling_rows(forearm["com_normal_m"], forearm["com_m"],
                                    data["joints"]["joint2"].get("coulomb_friction_nm", 0.0))
        run_dir = tmp_path / f"{experiment.name}-{len(list(tmp_path.iterdir()))}"
        run_dir.mkdir()
        return SimpleNamespace(rows={row[experiment.name]: rows[row[experiment.name]]}, run_dir=run_dir)
    monkeypatch.setattr(runner, "run_experiment", fake_run)
    (group,) = [f for f in idf.UNKNOWNS if f.name == "joint2_coupling"]
    result = idf.identify("mit_3dof", "x", [group], tmp_path, True, False, 0.02, 6, log=lambda _line: None,
                          tolerance_db=0.1)
    record = result.data["provenance"]["unknowns"]
    across, along, friction = record["forearm_balance"], record["forearm_balance_along"], record["joint2_friction"]
    assert across["converged"] and along["converged"] and friction["converged"], record
    assert all(abs(r["residual_db"]) <= 0.1 for r in (across, along, friction))
    assert across["value"] == pytest.approx(ANSWER["n6"], rel=0.03)
    assert along["value"] == pytest.approx(ANSWER["g6"], rel=0.03)
    assert friction["value"] == pytest.approx(ANSWER["friction"], rel=0.1)
    assert across["fitted_with"] == ["forearm_balance_along", "joint2_friction"]
    assert along["row"] == "yt.t72.m2m1.110.5hz" and friction["row"] == "yt.t72.m2m1.95.0p5hz"
    forearm = result.data["links"]["link6"]
    assert (forearm["com_normal_m"], forearm["com_m"]) == (across["value"], along["value"])
    joints = result.data["joints"]
    assert joints["joint2"]["coulomb_friction_nm"] == friction["value"]
    assert all("coulomb_friction_nm" not in joints[j] for j in ("joint1", "joint3"))
    # the offset across the axis alone, at the 95° level, leaves the 110° row 8 dB above the thesis's
    alone = _g23(across["value"], 0.0, -110.0) / _g23(across["value"], 0.0, -95.0)
    assert 20 * math.log10(alone) > -40.0 + 31.0 + 8.0


def _passes_runner(tmp_path, given):
    """A fake runner on laws the fit does not know, where a value fitted later moves an earlier row:
    the base's stiffness grows with the upper arm's mass centre g2 (fitted after it) as (1 + g2),
    as the forearm's offset moves it through h11 on the real arm. The ADC-gain run writes a
    calibration file, as `calibrate` does; every run's experiment and directory are kept in ``given``."""
    import math
    from types import SimpleNamespace

    def fake_run(experiment, out_root, short, composed):
        data = yaml.safe_load(open(experiment.sim["arm"]))
        g2 = data["links"]["link2"]["com_m"]
        design = data.get("servo_design", {})
        pole = design.get("joint1", {}).get("pva_pole_ratio_factor", 1.0)
        ripple = data.get("catalogue_overrides", {}).get("motors", {}).get("bl25", {}).get("torque_ripple")
        ripple_factor = ripple[0]["amplitude"] / 0.04 if ripple else 1.0
        run_dir = tmp_path / "runs" / f"{experiment.name}-{len(given)}"
        run_dir.mkdir(parents=True)
        given.append((experiment, run_dir))
        rows = {"stiffness_base": lambda: {"yt.stiffness.base": 300.0 * (pole / 0.66) ** 3 * (1.0 + g2)},
                "torque_ripple": lambda: {"yt.ripple.raw": 10.0 * ripple_factor / 1.6},
                "torque_calibration": lambda: {"yt.cal.cw": 0.223},
                "coupling_m1base_95_0p5hz": lambda: {"yt.t72.m1base.95.0p5hz": -59.0 + 20 * math.log10(g2 / 0.13)},
                "coupling_m1base_95_5hz": lambda: {"yt.t72.m1base.95.5hz": -49.0 + 20 * math.log10(g2 / 0.13)}}
        if experiment.name == "torque_calibration":
            (run_dir / "calibrate").mkdir()
            (run_dir / "calibrate" / "calibration.yaml").write_text(f"made_by: {run_dir.name}\n")
        return SimpleNamespace(rows=rows[experiment.name](), run_dir=run_dir)
    return fake_run


@pytest.mark.parametrize("passes", [1, 2])
def test_a_second_pass_refits_a_row_that_a_later_value_moved(tmp_path, monkeypatch, passes):
    """One pass fits the base's stiffness before the upper arm's balance, which then moves it 13 %
    (the fake law): the set is left outside the 2 % the fit asked. A second pass fits on the first
    pass's set, with the calibration its ADC-gain run made (what the torque experiments' estimator
    must use on that set), and puts the row back within 2 %; the provenance says how many passes."""
    from ddarm_tools.experiments import runner
    given = []
    monkeypatch.setattr(runner, "run_experiment", _passes_runner(tmp_path, given))
    fits = [f for f in idf.UNKNOWNS if f.name in ("pva_base", "ripple", "adc_gain", "upper_arm_balance")]
    result = idf.identify_passes("mit_3dof", "x", fits, tmp_path / "runs", True, False, 0.02, 6, passes,
                                 log=lambda _line: None)
    data = result.data
    pole = data["servo_design"]["joint1"]["pva_pole_ratio_factor"]
    stiffness = 300.0 * (pole / 0.66) ** 3 * (1.0 + data["links"]["link2"]["com_m"])
    assert data["provenance"]["passes"] == passes and data["provenance"]["base"] == "mit_3dof"
    assert data["provenance"]["max_runs"] == 6
    if passes == 1:
        assert stiffness / 300.0 - 1.0 > 0.1
    else:
        assert abs(stiffness / 300.0 - 1.0) <= 0.02
        first_calibration = next(d for e, d in given if e.name == "torque_calibration")
        last_ripple = [e for e, _ in given if e.name == "torque_ripple"][-1]
        made = first_calibration / "calibrate" / "calibration.yaml"
        assert last_ripple.estimator["calibration_file"] == str(made.resolve())


def test_passes_below_one_are_refused(tmp_path, capsys):
    with pytest.raises(idf.FitError, match="passes must be >= 1"):
        idf.identify_passes("mit_3dof", "x", [], tmp_path, True, False, 0.02, 6, 0)
    with pytest.raises(SystemExit) as exit_:
        idf.main(["--passes", "0"])
    assert exit_.value.code == 2 and "--passes must be >= 1" in capsys.readouterr().err


def test_the_commands_defaults_are_the_shipped_sets_recipe(tmp_path, monkeypatch):
    """`identify` with no flags fits as the shipped set was fitted (its provenance: passes and runs
    per unknown), so the one command reproduces it; with fewer runs the coupled forearm group ends
    outside its tolerance (docs/IDENTIFICATION.md)."""
    from ddarm_description.params import resolve_arm_path

    seen, signature = {}, inspect.signature(idf.identify_passes)

    def capture(*args, **kwargs):
        call = signature.bind(*args, **kwargs).arguments
        seen.update(max_runs=call["max_runs"], passes=call["passes"])
        raise idf.FitError("captured")

    monkeypatch.setattr(idf, "identify_passes", capture)
    assert idf.main(["--output", str(tmp_path / "set.yaml")]) == 1
    shipped = yaml.safe_load(resolve_arm_path("mit_3dof_identified").read_text())["provenance"]
    assert seen == {"max_runs": shipped["max_runs"], "passes": shipped["passes"]} == {"max_runs": 10, "passes": 2}


@pytest.mark.parametrize("tolerance_db, converges", [(idf.DB_TOLERANCE, True), (0.05, False)])
def test_a_db_fit_stops_within_the_db_tolerance_on_rows_read_in_counts(tmp_path, monkeypatch, tolerance_db, converges):
    """Table 7-II's rows are peak to peak of resolver counts, so a row moves in steps: here the
    fake runner's rows are the linear coupling's rounded to 0.8 dB (a count of a 12-count swing).
    The fit stops within the dB tolerance (0.5 dB, inside the ±6 dB acceptance); asked for 0.05 dB
    it cannot get there, and says so instead of claiming a fit."""
    import math
    from types import SimpleNamespace

    from ddarm_tools.experiments import runner
    offsets = {"coupling_m1base_95_0p5hz": ("yt.t72.m1base.95.0p5hz", -59.0 - 20 * math.log10(0.1)),
               "coupling_m1base_95_5hz": ("yt.t72.m1base.95.5hz", -49.0 - 20 * math.log10(0.1))}

    def fake_run(experiment, out_root, short, composed):
        data = yaml.safe_load(open(experiment.sim["arm"]))
        n = data["links"]["link2"]["com_m"]
        row, offset = offsets[experiment.name]
        run_dir = tmp_path / f"{experiment.name}-{n}"
        run_dir.mkdir(exist_ok=True)
        return SimpleNamespace(rows={row: 0.8 * round((20 * math.log10(n) + offset) / 0.8) + 0.3}, run_dir=run_dir)
    monkeypatch.setattr(runner, "run_experiment", fake_run)
    (balance,) = [f for f in idf.UNKNOWNS if f.name == "upper_arm_balance"]
    result = idf.identify("mit_3dof", "x", [balance], tmp_path, True, False, 0.02, 6, log=lambda _line: None,
                          tolerance_db=tolerance_db)
    record = result.data["provenance"]["unknowns"]["upper_arm_balance"]
    assert record["converged"] is converges
    assert abs(record["residual_db"]) <= (tolerance_db if converges else 0.8)
    assert result.data["provenance"]["tolerance_db"] == tolerance_db


def test_the_upper_arms_balance_is_fitted_before_the_rows_it_moves(tmp_path):
    """The motor 1 → base rows (joint 2 driving, the base passive) see G12, which has no term of the
    forearm's mass offset across or along its axis, while the upper arm's mass centre moves h22, the inertia of the
    passive joint 2 under the motor 2 → motor 1 rows: so `upper_arm_balance` is fitted first and
    `joint2_coupling` on its value (fitted the other way round, the 0.5 Hz row of the finished set
    read 1.2 dB below its fit). Checked on the arm model at the 95° configuration of both rows."""
    import numpy as np
    names = [f.name for f in idf.UNKNOWNS]
    assert names.index("upper_arm_balance") < names.index("joint2_coupling")
    base = yaml.safe_load((config_dir() / "mit_3dof.yaml").read_text())
    q = np.radians([0.0, 90.0, -5.0])

    def inertia(values):
        path = tmp_path / f"trial{len(list(tmp_path.iterdir()))}.yaml"
        path.write_text(yaml.safe_dump(idf.candidate_set(base, values, "trial")))
        return load_arm(path).inertia_matrix(q)
    ideal = inertia({})
    off_axis = inertia({"forearm_balance": 0.025, "forearm_balance_along": 0.05, "joint2_friction": 0.02})
    heavier_back = inertia({"upper_arm_balance": 0.13})
    assert off_axis[0, 1] == pytest.approx(ideal[0, 1], abs=1e-12)      # G12: no n6 or g6 term, no friction
    assert abs(off_axis[1, 2] - ideal[1, 2]) > 0.05                      # G23 = c23 cos + s23 sin(α3 − α2)
    assert heavier_back[1, 1] - ideal[1, 1] == pytest.approx(4.5 * 0.13 ** 2, rel=1e-6)   # m2 g2²
