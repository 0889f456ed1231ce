"""Experiment definitions and the reproduction table (no nodes started)."""
import pytest
import yaml

from ddarm_tools.design.seeds import load_seed_values
from ddarm_tools.experiments.definition import ExperimentError, list_experiments, load_experiment
from ddarm_tools.experiments.reproduce import FRICTION_SUFFIX, VARIANT_SUFFIX, build_table, seed_file
from ddarm_tools.experiments.runner import _lookup


def test_every_shipped_experiment_loads_and_names_real_seed_rows():
    seeds = {s.id for s in load_seed_values(seed_file())}
    names = list_experiments()
    assert {"step_pv", "step_pva", "base_slew", "stiffness_base", "motor_constant"} <= set(names)
    for name in names:
        e = load_experiment(name)
        assert e.short_duration_s <= e.duration_s
        # a variant row: the seed row's quantity on another arm, shown beside it (not compared)
        base = {r.removesuffix(VARIANT_SUFFIX).removesuffix(FRICTION_SUFFIX) for r in e.rows}
        assert base <= seeds, f"{name}: rows not in the seed file: {base - seeds}"
        for suffix in (VARIANT_SUFFIX, FRICTION_SUFFIX):
            expected = name.endswith("_" + suffix[1:])
            assert all(r.endswith(suffix) for r in e.rows) == expected or not e.rows, name


def _write(tmp_path, data):
    path = tmp_path / "x.yaml"
    path.write_text(yaml.safe_dump(data) if not isinstance(data, str) else data)
    return path


@pytest.mark.parametrize("data, match", [
    ("name: [unclosed", "cannot read"),
    ({"name": "x", "duration_s": -1}, "duration_s must be a positive"),
    ({"name": "x", "duration_s": 1, "servos": {"joint9": {}}}, "unknown joint 'joint9'"),
    ({"name": "x", "duration_s": 1, "colour": 1}, "unknown field 'colour'"),
    ({"name": "x", "duration_s": 1, "analyses": [{"args": []}]}, "must be a ddarm-analyze subcommand"),
    ({"name": "x", "duration_s": 1, "analyses": [{"command": "calibrate", "package": "os"}]},
     "must name a ddarm package"),
    ({"name": "x", "duration_s": 1, "analyses": [{"command": "step"}], "rows": {"yt.km": "stiffness"}},
     "must name a listed analysis"),
    # checked against the registry and the nodes' declared parameters (a typo used to be ignored)
    ({"name": "x", "duration_s": 1, "servos": {"joint2": {"mdoe": "position"}}},
     r"x.yaml: servos.joint2.mdoe: not a parameter of this node \(did you mean 'mode'\?\)"),
    ({"name": "x", "duration_s": 1, "servos": {"joint2": {"mode": "fly"}}}, r"servos.joint2.mode: mode must be one of"),
    ({"name": "x", "duration_s": 1, "sim": {"lockstep_timeout_s": -3.0}}, "sim.lockstep_timeout_s"),
    ({"name": "x", "duration_s": 1, "commander": {"profile": "sine", "amplitude": [0.1]}},
     "commander.amplitude: amplitude must have 3 elements"),
    ({"name": "x", "duration_s": 1, "estimator": {"flow_corection": True}}, "estimator.flow_corection"),
    ({"name": "x", "duration_s": 1, "analyses": [{"command": "bode"}]},
     r"analyses\[0\].command: unknown analysis 'bode'"),
    ({"name": "x", "duration_s": 1, "analyses": [{"command": "coupling", "args": ["--active", "joint2"]}]},
     r"analyses\[0\].args: the following arguments are required: --passive"),
    ({"name": "x", "duration_s": 1, "analyses": [{"command": "step", "args": ["--step-time", "soon"]}]},
     r"analyses\[0\].args: argument --step-time: invalid float value"),
])
def test_malformed_definitions_are_clear_errors(tmp_path, data, match):
    with pytest.raises(ExperimentError, match=match):
        load_experiment(_write(tmp_path, data))


def test_unknown_experiment_lists_the_known_ones():
    with pytest.raises(ExperimentError, match="unknown experiment 'nope'.*step_pv"):
        load_experiment("nope")


def test_row_lookup_thesis_entry_and_explicit_path():
    analyses = {"step": {"thesis": {"yt.step.delay.pv": {"ours": 30.0}}},
                "coupling": {"passive": {"joint1": {"ratio_db": -70.0}}}}
    assert _lookup(analyses, "yt.step.delay.pv", "step") == 30.0
    assert _lookup(analyses, "yt.t72.m2base.95.5hz", "coupling:passive.joint1.ratio_db") == -70.0
    with pytest.raises(KeyError):
        _lookup(analyses, "yt.km", "step")


def test_reproduction_table_verdicts_and_missing_rows(tmp_path):
    rows, missing = build_table({"yt.step.delay.pv": 90.0, "yt.step.delay.pva": 60.0},
                                {"yt.step.delay.pva": "a model choice"}, tmp_path)
    verdicts = {r.seed.id: r.verdict for r in rows}
    # the PV delay is a fit row (±10 %), the PVA delay a validation row (±20 %): thesis_roles.yaml
    assert verdicts == {"yt.step.delay.pv": "within ±10 %", "yt.step.delay.pva": "outside ±20 %"}
    assert "yt.km" in missing
    text = (tmp_path / "thesis.md").read_text()
    assert "a model choice" in text and "Not measured" in text
    header = (tmp_path / "thesis.csv").read_text().splitlines()[0]
    assert header == "quantity,unit,seed_value,ours,error_pct,error_db,role,verdict,source"


def test_unbalanced_rows_are_shown_beside_the_decoupled_ones(tmp_path):
    rows, _ = build_table({"yt.t72.m2base.95.5hz": -205.7, "yt.t72.m2base.95.5hz.unbalanced": -62.0}, {}, tmp_path)
    assert {r.seed.id for r in rows} == {"yt.t72.m2base.95.5hz", "yt.coupling.worst"}, "a variant is no seed row"
    text = (tmp_path / "thesis.md").read_text()
    assert "| coupling motor 2 → base, 95°, 5 Hz | -34 | -205.7 | -62 | +143.7 |" in text


def test_worst_coupling_row_is_the_largest_table_7_ii_row(tmp_path):
    rows, missing = build_table({"yt.t72.m2m1.95.0p5hz": -58.0, "yt.t72.m2base.95.5hz": -41.5, "yt.km": 2.3},
                                {}, tmp_path)
    ours = {r.seed.id: r.ours for r in rows}
    assert ours["yt.coupling.worst"] == -41.5 and "yt.coupling.worst" not in missing
    rows, missing = build_table({"yt.km": 2.3}, {}, tmp_path)
    assert "yt.coupling.worst" in missing, "nothing to derive it from"


def test_table_from_the_newest_full_runs(tmp_path):
    import json

    from ddarm_tools.experiments.reproduce import latest_rows
    for stamp, value, arm in (("20260101-000000", 10.0, "mit_3dof_identified"),
                              ("20260102-000000", 20.0, "mit_3dof_identified"), ("20260103-000000", 5.0, "mit_3dof")):
        run = tmp_path / f"step_pv-{stamp}"
        run.mkdir()
        (run / "metrics.json").write_text(json.dumps({"experiment": "step_pv", "arm": arm, "short": False,
                                                      "rows": {"yt.step.delay.pv": value}}))
    short = tmp_path / "step_pv-short-20260103-000000"
    short.mkdir()
    (short / "metrics.json").write_text(json.dumps({"experiment": "step_pv", "short": True,
                                                    "rows": {"yt.step.delay.pv": 99.0}}))
    other = tmp_path / "torque_ripple-20260101-000000"
    other.mkdir()
    (other / "metrics.json").write_text(json.dumps({"experiment": "torque_ripple", "arm": "mit_3dof_identified",
                                                    "short": False, "rows": {"yt.ripple.raw": 7.0}}))
    rows, absent = latest_rows(tmp_path, ["step_pv", "base_slew"])
    assert rows == {"yt.step.delay.pv": 20.0} and absent == ["base_slew"]      # not torque_ripple: not named
    rows, _ = latest_rows(tmp_path, ["step_pv", "torque_ripple"])
    assert rows == {"yt.step.delay.pv": 20.0, "yt.ripple.raw": 7.0}
    # the design-rule arm's runs are the other column: newest on that set, the identified ones left out
    rows, absent = latest_rows(tmp_path, ["step_pv", "torque_ripple"], "mit_3dof")
    assert rows == {"yt.step.delay.pv": 5.0} and absent == ["torque_ripple"]


def test_the_table_shows_the_ideal_arm_beside_the_identified_one(tmp_path):
    rows, _ = build_table({"yt.step.delay.pv": 81.0, "yt.stiffness.base": 299.6}, {}, tmp_path,
                          ideal={"yt.step.delay.pv": 28.73, "yt.stiffness.base": 986.5})
    text = (tmp_path / "thesis.md").read_text()
    section = text[text.index("## The ideal arm beside the identified one"):]
    assert "| position step delay time, P+V feedback | ms | 82 | 28.73 | -65.0 % | 81 | -1.2 % | fit |" in section
    assert "| 986.5 | +228.8 % | 299.6 | -0.1 % | fit |" in section
    rows, _ = build_table({"yt.step.delay.pv": 81.0}, {}, tmp_path)
    assert "ideal arm beside" not in (tmp_path / "thesis.md").read_text()


def test_reproduce_on_an_unknown_arm_set_stops_before_running(tmp_path, capsys):
    from ddarm_tools.experiments.reproduce import main
    assert main(["--out", str(tmp_path), "--arm", "mit_4dof", "step_pv"]) == 2
    assert "unknown arm 'mit_4dof'" in capsys.readouterr().err
    assert not list(tmp_path.glob("step_pv-*"))


def test_reproduce_thesis_through_the_dispatcher(tmp_path, capsys):
    """`ddarm_tools reproduce-thesis --out DIR --table-only` reaches its own parser (argparse's
    REMAINDER would swallow nothing and reject --out)."""
    import json

    from ddarm_tools.cli import main
    run = tmp_path / "motor_constant-20260101-000000"
    run.mkdir()
    (run / "metrics.json").write_text(json.dumps({"experiment": "motor_constant", "arm": "mit_3dof_identified",
                                                  "short": False, "rows": {"yt.km": 2.3}}))
    assert main(["reproduce-thesis", "--out", str(tmp_path), "--table-only", "motor_constant"]) == 0
    assert "motor constant" in capsys.readouterr().out
    assert (tmp_path / "reproduction" / "thesis.csv").exists()


def test_every_bandwidth_experiment_answers_the_row_its_joints_analysis_reports():
    """A row answered by an analysis's own thesis value must be the one that analysis reports for
    that joint (bandwidth_joint3 once named a row the frequency analysis never wrote)."""
    from ddarm_tools.analysis.commands import BANDWIDTH_ROWS
    checked = 0
    for name in list_experiments():
        e = load_experiment(name)
        for analysis in e.analyses:
            if analysis.command != "frequency" or "--output" in analysis.args:
                continue
            joint = analysis.args[analysis.args.index("--joint") + 1]
            rows = [row for row, source in e.rows.items() if source == "frequency"]
            assert rows == [BANDWIDTH_ROWS[joint]], name
            checked += 1
    assert checked == 3, "bandwidth_base, bandwidth_joint2, bandwidth_joint3"


def test_friction_rows_are_a_variant_beside_the_unbalanced_ones(tmp_path):
    rows, _ = build_table({"yt.t72.m2m1.95.5hz": -297.6, "yt.t72.m2m1.95.5hz.unbalanced": -40.3,
                           "yt.t72.m2m1.95.5hz.friction": -10.0}, {}, tmp_path)
    worst = next(r for r in rows if r.seed.id == "yt.coupling.worst")
    assert worst.ours == -297.6, "a variant never enters the decoupled arm's worst coupling"
    text = (tmp_path / "thesis.md").read_text()
    assert "| coupling motor 2 → motor 1, 95°, 5 Hz | -31 | -40.3 | -10 |" in text
    assert "| unbalanced with friction | 1 of 1 |" not in text and "| unbalanced with friction | 0 of 1 |" in text


def test_reproduce_composed_runs_every_experiment_in_one_process(tmp_path, monkeypatch, capsys):
    """`reproduce-thesis --composed` hands ``composed`` to every run (the runner's composed graph:
    test_step_short_form_composed_in_one_process shows it gives the same rows)."""
    from ddarm_tools.experiments import reproduce

    class Result:
        rows = {"yt.km": 2.3}
    calls = []
    monkeypatch.setattr(reproduce, "run_experiment",
                        lambda experiment, out, **kw: calls.append((experiment.name, kw["composed"])) or Result())
    assert reproduce.main(["--out", str(tmp_path), "--composed", "motor_constant", "step_pv"]) == 0
    assert calls == [("motor_constant", True), ("step_pv", True)]
    calls.clear()
    reproduce.main(["--out", str(tmp_path), "motor_constant"])
    assert calls == [("motor_constant", False)]


@pytest.mark.parametrize("preset", [None, "0", "1"])
def test_a_run_holds_a_free_ros_domain_unless_the_caller_chose_one(tmp_path, monkeypatch, preset):
    """Two experiments at once on one domain see each other's traffic (the recorder then finds
    stamps going backwards). Without an env a run takes a free domain of the shared pool, held
    while it runs, unless the caller chose ROS_DOMAIN_ID (env.sh's DDARM_DOMAIN_PRESET=1)."""
    from ddarm_description.testing import LOCK_DIR, SAFE_DOMAIN_IDS
    from ddarm_tools.experiments import runner
    seen = {}

    class Stop(Exception):
        pass

    def fake_graph(run_dir, env):
        import fcntl
        seen["domain"] = int(env["ROS_DOMAIN_ID"])
        with open(LOCK_DIR / f"{env['ROS_DOMAIN_ID']}.lock", "w") as handle:
            try:
                fcntl.flock(handle, fcntl.LOCK_EX | fcntl.LOCK_NB)
                seen["locked"] = False
            except BlockingIOError:
                seen["locked"] = True             # held by the run
        raise Stop
    monkeypatch.setattr(runner, "Graph", fake_graph)
    monkeypatch.setenv("ROS_DOMAIN_ID", "42")
    if preset is None:
        monkeypatch.delenv(runner.DOMAIN_PRESET, raising=False)
    else:
        monkeypatch.setenv(runner.DOMAIN_PRESET, preset)
    with pytest.raises(Stop):
        runner.run_experiment(load_experiment("step_pv"), tmp_path, short=True)
    if preset == "1":
        assert seen["domain"] == 42
    else:
        assert seen["domain"] in SAFE_DOMAIN_IDS and seen["locked"]
