"""Experiment replay from a synthetic MCAP bag, the seed table and the CLI."""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
import yaml
from mcap_ros2.writer import Writer
from scipy.integrate import solve_ivp

from ddarm_description import load_arm
from ddarm_tools.bag.msgdef import ros2msg_definition
from ddarm_tools.design import accel_sets as acc
from ddarm_tools.design import replay as rp
from ddarm_tools.design import seeds
from ddarm_tools.design.cli import main
from ddarm_tools.design.errors import DesignInputError

Q0 = np.array([0.0, np.radians(90.0)])


def write_run(path: Path, arm, torque, dt=0.01, samples=12, keep=slice(None)):
    """kd model integrated from rest under a constant torque pair, sampled every dt (``keep``: the
    samples this file holds, for a split bag)."""
    rhs = lambda t, x: np.concatenate([x[2:], arm.forward_dynamics(x[:2], x[2:], torque)])  # noqa: E731
    times = dt * np.arange(samples)
    sol = solve_ivp(rhs, (0, times[-1]), np.concatenate([Q0, [0, 0]]), t_eval=times, rtol=1e-11, atol=1e-13)
    with open(path, "wb") as f:
        writer = Writer(f)
        schema = writer.register_msgdef("sensor_msgs/msg/JointState", ros2msg_definition("sensor_msgs/msg/JointState"))
        for k, t in list(enumerate(times))[keep]:
            ns = int(round(t * 1e9))
            msg = {"header": {"stamp": {"sec": ns // 10**9, "nanosec": ns % 10**9}, "frame_id": ""},
                   "name": list(arm.joint_names), "position": sol.y[:2, k].tolist(),
                   "velocity": sol.y[2:, k].tolist(), "effort": list(torque)}
            writer.write_message(rp.JOINT_STATES_TOPIC, schema, msg, log_time=ns, publish_time=ns, sequence=k)
        writer.finish()
    return path


def test_replay_recovers_the_computed_vertex_to_second_order(tmp_path):
    arm = load_arm("kd_type1")
    torque = np.array([8.0, 2.0])
    errors = []
    for dt in (0.01, 0.005):
        run = rp.measure_vertex(arm, rp.read_joint_states(write_run(tmp_path / f"r{dt}.mcap", arm, torque, dt),
                                                          arm.joint_names))
        np.testing.assert_allclose(run.computed, acc.acceleration_matrix(arm, Q0) @ torque, rtol=1e-12)
        np.testing.assert_allclose(run.torque_nm, torque)
        errors.append(run.vector_error)
    # from rest d(qdd)/dt = 0, so the (2.37) window centred at dt errs by O(dt²): halving dt
    # divides the error by ~4 (3 allows for the integrator's own error)
    assert errors[0] < 0.01 and errors[0] / errors[1] > 3.0


def test_cli_replay_with_two_vertices_writes_table5(tmp_path):
    arm = load_arm("kd_type1")
    bags = [write_run(tmp_path / "a.mcap", arm, (8.0, 2.0)), write_run(tmp_path / "b.mcap", arm, (8.0, -2.0))]
    out = tmp_path / "out"
    assert main(["replay", "--arm", "kd_type1", "--bag", str(bags[0]), "--bag", str(bags[1]), "--out", str(out)]) == 0
    metrics = json.loads((out / "metrics.json").read_text())
    t5 = metrics["table5"]
    assert t5["a_iso_su"]["measured"] == pytest.approx(t5["a_iso_su"]["computed"], rel=0.01)
    assert {"replay_accel.png", "replay_vertices.png", "report.md"} <= {p.name for p in out.iterdir()}


def test_vertex_measures_reproduce_table4_arithmetic():
    # Table 5's experimental values from Table 4's printed vertices: a_max = 7.27, a_iso = 3.52
    a_max, a_iso = rp.startup_measures_from_vertices((-4.08, 6.02), (2.96, 6.31))
    assert a_max == pytest.approx(np.hypot(-4.08, 6.02))
    assert a_iso == pytest.approx(abs(-4.08 * 6.31 - 6.02 * 2.96) / np.hypot(1.12, 12.33))


def test_a_split_bag_is_read_whole_in_its_files_order(tmp_path):
    """A rosbag2 directory split into r_0.mcap and r_1.mcap reads as the one-file bag: every
    sample, in order (reading the first file only gave half)."""
    arm = load_arm("kd_type1")
    whole = rp.read_joint_states(write_run(tmp_path / "whole.mcap", arm, (8.0, 2.0)), arm.joint_names)
    split = tmp_path / "split"
    split.mkdir()
    write_run(split / "r_0.mcap", arm, (8.0, 2.0), keep=slice(0, 6))
    write_run(split / "r_1.mcap", arm, (8.0, 2.0), keep=slice(6, None))
    parts = rp.read_joint_states(split, arm.joint_names)
    assert len(parts.time_s) == len(whole.time_s) == 12
    np.testing.assert_array_equal(parts.time_s, whole.time_s)
    np.testing.assert_array_equal(parts.position, whole.position)
    np.testing.assert_array_equal(parts.effort, whole.effort)


def test_replay_bad_input(tmp_path):
    arm = load_arm("kd_type1")
    with pytest.raises(DesignInputError, match="does not exist"):
        rp.read_joint_states(tmp_path / "none.mcap", arm.joint_names)
    (tmp_path / "junk.mcap").write_bytes(b"not a bag")
    with pytest.raises(DesignInputError, match="cannot read"):
        rp.read_joint_states(tmp_path / "junk.mcap", arm.joint_names)
    bag = write_run(tmp_path / "a.mcap", arm, (1.0, 1.0))
    with pytest.raises(DesignInputError, match="lacks joints"):
        rp.read_joint_states(bag, ("joint1", "joint9"))


def test_seed_table_loader_rejects_malformed_rows(tmp_path):
    bad = tmp_path / "s.yaml"
    bad.write_text(yaml.safe_dump({"rows": [{"id": "x", "quantity": "q", "unit": "m", "seed_value": "a",
                                             "resolution": 0.1, "source": "s"}]}))
    with pytest.raises(DesignInputError, match="seed_value"):
        seeds.load_seed_values(bad)
    bad.write_text("rows: [unclosed")
    with pytest.raises(DesignInputError, match="cannot read"):
        seeds.load_seed_values(bad)


def test_reproduce_writes_the_table_with_no_unexpected_mismatch(tmp_path):
    assert main(["reproduce", "--out", str(tmp_path)]) == 0
    lines = (tmp_path / "design.csv").read_text().splitlines()
    assert lines[0] == ",".join(seeds.CSV_COLUMNS)
    assert not any(",MISMATCH," in line for line in lines)
    by_id = {r["id"]: r for r in json.loads((tmp_path / "metrics.json").read_text())["rows"]}
    # tests pin our values where the seed is inconsistent (SOURCES §3A recomputation)
    assert by_id["kd.t2.type1.local"]["ours"] == pytest.approx(-5.736, abs=5e-4)
    assert by_id["kd.t2.type2.im"]["ours"] == pytest.approx(9.983, abs=5e-4)
    assert by_id["kd.t3.type2.im"]["ours"] == pytest.approx(31.53, abs=5e-3)


@pytest.mark.parametrize("argv,needle", [
    (["accel-sets", "--arm", "kd_type1", "--torque", "30,-1"], "torque limits"),
    (["accel-sets", "--arm", "kd_type1", "--q-deg", "0,0"], "singular"),
    (["power", "--arm", "no_such_arm"], "unknown arm"),
    (["decoupling", "--arm", "BROKEN"], "malformed YAML"),
    (["sizing", "--tolerance", "2"], "tolerance"),
])
def test_cli_bad_input_gives_one_clear_error(tmp_path, capsys, argv, needle):
    if "BROKEN" in argv:
        broken = tmp_path / "broken.yaml"
        broken.write_text("name: [x\n")
        argv = [str(broken) if a == "BROKEN" else a for a in argv]
    assert main(argv + ["--out", str(tmp_path / "o")]) == 2
    assert needle in capsys.readouterr().err


@pytest.mark.parametrize("command", ["power", "decoupling", "accel-sets", "sizing"])
def test_cli_commands_write_metrics_plots_and_report(tmp_path, command):
    assert main([command, "--out", str(tmp_path)]) == 0
    assert json.loads((tmp_path / "metrics.json").read_text())
    report = (tmp_path / "report.md").read_text()
    pngs = list(tmp_path.glob("*.png"))
    assert pngs and all(f"({p.name})" in report for p in pngs)
