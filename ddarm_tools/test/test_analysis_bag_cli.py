"""Bag reading (vectorised vs message-by-message decoding, layouts, errors) and every
ddarm-analyze command end to end on a synthetic bag with known answers."""
from __future__ import annotations

import json

import numpy as np
import pytest
from scipy import optimize

from ddarm_description import load_arm
from ddarm_tools.analysis import AnalysisInputError, bagio, synthetic
from ddarm_tools.analysis.cli import main

T = np.arange(200) / 1000.0


def test_vectorised_decoding_equals_the_reference_decoder(tmp_path):
    rng = np.random.default_rng(0)
    data = rng.standard_normal((T.size, 3))
    js = synthetic.joint_states("/a", synthetic.JOINTS, T, data, 2 * data, 3 * data)
    partial = synthetic.joint_states("/b", ("joint2",), T, effort=data[:, :1])   # empty position/velocity
    bag = synthetic.write_bag(tmp_path / "x.mcap", [js, partial, bagio.ScalarSeries("/f", T + 0.5, data[:, 0])])
    out = bagio.read_bag(bag, ["/a", "/b", "/f"])
    from mcap.reader import make_reader
    with open(bag, "rb") as handle:
        raw = [(s, m.data) for s, c, m in make_reader(handle).iter_messages(topics=["/a"])]
    reference = bagio._joint_states_each("/a", bagio._decoder(raw[0][0]), [d for _, d in raw])
    for field in ("time_s", "position", "velocity", "effort"):
        np.testing.assert_array_equal(getattr(out["/a"], field), getattr(reference, field))
    np.testing.assert_array_equal(out["/a"].position, data)                  # and equal to what was written
    np.testing.assert_allclose(out["/a"].time_s, T, atol=1e-12)
    assert out["/b"].position.shape == (T.size, 0) and out["/b"].column("effort", "joint2") == pytest.approx(data[:, 0])
    assert isinstance(out["/f"], bagio.ScalarSeries)
    np.testing.assert_allclose(out["/f"].time_s, T + 0.5, atol=1e-12)         # Float64: log time


@pytest.mark.parametrize("compression", ["zstd", "lz4", "none"])
def test_indexed_and_stream_reading_agree(tmp_path, compression):
    data = np.random.default_rng(1).standard_normal((T.size, 3))
    bag = synthetic.write_bag(tmp_path / "x.mcap", [synthetic.joint_states("/a", synthetic.JOINTS, T, data),
                                                    synthetic.joint_states("/b", ("joint1",), T, data[:, :1])],
                              compression=compression)
    results = []
    for reader in (bagio._read_indexed, bagio._read_stream):
        raw, seen = {}, set()
        with open(bag, "rb") as handle:
            assert reader(handle, {"/a"}, raw, seen, lambda position: None) in (True, None)
        assert seen == {"/a", "/b"} and set(raw) == {"/a"}
        results.append(raw["/a"].merged())
    np.testing.assert_array_equal(results[0][0], results[1][0])
    np.testing.assert_array_equal(results[0][1], np.array([np.frombuffer(m, np.uint8) for m in results[1][1]]))
    np.testing.assert_array_equal(bagio.read_bag(bag, ["/a"])["/a"].position, data)


def test_changing_layouts_fall_back_to_message_by_message(tmp_path):
    names = ["joint1"] * 100 + ["joint2"] * 100          # same length, other name: must not pass as one layout
    series = [synthetic.joint_states("/same_length", (n,), T[k:k + 1], [k], [0.0], [0.0]) for k, n in enumerate(names)]
    bag = synthetic.write_bag(tmp_path / "names", series)
    with pytest.raises(AnalysisInputError, match="joint names change"):
        bagio.read_bag(bag, ["/same_length"])
    grows = [synthetic.joint_states("/grows", ("joint1",) * (1 + k % 2), T[k:k + 1], [[1.0] * (1 + k % 2)])
             for k in range(10)]
    with pytest.raises(AnalysisInputError, match="position length changes"):
        bagio.read_bag(synthetic.write_bag(tmp_path / "grows.mcap", grows), ["/grows"])


def test_split_bag_directory_and_progress(tmp_path, capsys):
    first = synthetic.joint_states("/a", ("joint1",), T[:100], T[:100, None])
    second = synthetic.joint_states("/a", ("joint1",), T[100:], T[100:, None])
    directory = tmp_path / "run"
    synthetic.write_bag(directory, [first])
    (directory / "run_0.mcap").rename(directory / "run_2.mcap")
    synthetic.write_bag(directory, [second])
    (directory / "run_0.mcap").rename(directory / "run_10.mcap")     # name order would put it first
    out = bagio.read_bag(directory, ["/a"], progress=True)
    np.testing.assert_allclose(out["/a"].column("position", "joint1"), T)
    assert "100 %" in capsys.readouterr().err
    bagio.read_bag(directory, ["/a"])                    # not a terminal: silent
    assert capsys.readouterr().err == ""


def test_bag_errors_are_clear(tmp_path):
    with pytest.raises(AnalysisInputError, match="does not exist"):
        bagio.read_bag(tmp_path / "none", ["/a"])
    (tmp_path / "empty").mkdir()
    with pytest.raises(AnalysisInputError, match="no .mcap"):
        bagio.read_bag(tmp_path / "empty", ["/a"])
    (tmp_path / "junk.mcap").write_bytes(b"\x89MCAP0\r\n garbage")
    with pytest.raises(AnalysisInputError, match="cannot read"):
        bagio.read_bag(tmp_path / "junk.mcap", ["/a"])
    bag = synthetic.write_bag(tmp_path / "a.mcap", [synthetic.joint_states("/a", ("joint1",), T, T[:, None])])
    with pytest.raises(AnalysisInputError, match=r"no topic /b \(topics: /a\)"):
        bagio.read_bag(bag, ["/b"])
    assert "/b" not in bagio.read_bag(bag, ["/a"], optional=["/b"])
    with pytest.raises(AnalysisInputError, match="no entry 'joint7'"):
        bagio.read_bag(bag, ["/a"])["/a"].column("position", "joint7")
    with pytest.raises(AnalysisInputError, match="carry no velocity"):
        bagio.read_bag(bag, ["/a"])["/a"].column("velocity", "joint1")


# ------------------------------------------------------------------------------ end to end
P = synthetic.DemoParameters()
DURATION = 10.0


@pytest.fixture(scope="module")
def demo_bag(tmp_path_factory):
    return synthetic.write_demo_bag(tmp_path_factory.mktemp("demo") / "demo", duration_s=DURATION, p=P).parent


def analyze(tmp_path, *argv, thesis=True):
    out = tmp_path / argv[0]
    assert main([argv[0], "--out", str(out), *argv[1:]]) == 0
    report = (out / "report.md").read_text()
    pngs = list(out.glob("*.png"))
    assert pngs and all(f"]({p.name})" in report for p in pngs)      # every plot is embedded
    assert ("### Thesis figures" in report) == thesis
    return json.loads((out / "metrics.json").read_text())


def step_closed_form(t, zeta, wn):
    wd = wn * np.sqrt(1 - zeta**2)
    return 1 - np.exp(-zeta * wn * t) * (np.cos(wd * t) + zeta / np.sqrt(1 - zeta**2) * np.sin(wd * t))


def test_cli_step(demo_bag, tmp_path):
    m = analyze(tmp_path, "step", "--bag", str(demo_bag))
    wn = 2 * np.pi * P.step_wn_hz
    delay = optimize.brentq(lambda t: step_closed_form(t, P.step_zeta, wn) - 0.5, 0, 0.1)
    assert m["step_time_s"] == pytest.approx(P.step_time_s)
    # 0.2 % noise of the step shifts the 50 % crossing by < 0.1 ms (slope ~ 20 /s); ±0.5 ms
    assert m["delay_time_s"] == pytest.approx(delay, abs=5e-4)
    # the sampled maximum picks up the noise too: ~3 sigma = 0.6 % points
    assert m["overshoot_pct"] == pytest.approx(100 * np.exp(-np.pi * P.step_zeta / np.sqrt(1 - P.step_zeta**2)),
                                               abs=1.0)
    assert m["thesis"]["yt.step.delay.pv"]["thesis"] == 82
    given = analyze(tmp_path / "given", "step", "--bag", str(demo_bag), "--step-time", str(P.step_time_s))
    assert given["delay_time_s"] == pytest.approx(m["delay_time_s"], abs=1e-3)   # window ends at the record end


def test_cli_frequency_bandwidth(demo_bag, tmp_path):
    m = analyze(tmp_path, "frequency", "--bag", str(demo_bag), "--joint", "joint2")
    z, wn = P.loop_zeta, P.loop_wn_hz
    exact = wn * np.sqrt(1 - 2 * z**2 + np.sqrt(4 * z**4 - 4 * z**2 + 2))
    # whole-record estimate of a 10 s chirp with 0.2 % position noise: -0.7 % seen noise-free
    assert m["bandwidth_hz"] == pytest.approx(exact, rel=0.015)
    # each joint answers its own thesis row (joint 3 is one of "the other motors" too)
    assert set(m["thesis"]) == {"yt.bw.other"}


def test_cli_open_loop_identification(demo_bag, tmp_path):
    m = analyze(tmp_path, "open-loop", "--bag", str(demo_bag), "--joint", "joint2")
    # a 10 s chirp has a sixth of the 60 s unit test's bins (1 % / 1.5 % there): 3 %
    assert m["poles_hz"] == pytest.approx(P.open_loop_poles_hz, rel=0.03)
    assert m["dc_gain"] == pytest.approx(P.open_loop_dc_gain, rel=0.02)
    drive = load_arm("mit_3dof").catalogue.drive("bl25")
    volts = m["dc_gain"] * 2.2 * drive.current_demand_a_per_v
    assert m["dc_gain_tach_v_per_command_v_db"] == pytest.approx(20 * np.log10(volts))


def test_cli_coupling(demo_bag, tmp_path):
    m = analyze(tmp_path, "coupling", "--bag", str(demo_bag), "--active", "joint3", "--passive", "joint1",
                "--signal", "/ddarm/joint_states:velocity")
    r = m["passive"]["joint1"]
    assert r["ratio_db"] == pytest.approx(20 * np.log10(P.coupling_ratio), abs=0.01)
    assert r["frequency_hz"] == pytest.approx(P.coupling_hz, rel=1e-6)


def test_cli_coupling_bounds_a_passive_axis_stuck_on_one_resolver_count(tmp_path, capsys):
    """Table 7-II read as the thesis did, on the measured (16-bit) angles: a passive axis that
    never leaves its count has no ratio, only the bound at one count (2π / 2^16 rad) over the
    active axis's peak to peak, marked upper_bound; a float velocity stuck the same way is still an
    error (no resolution to bound it by)."""
    t = np.arange(4000) / 1000.0
    count = 2 * np.pi / 2 ** load_arm("mit_3dof").catalogue.sensors.resolver_bits
    position = np.zeros((t.size, 3))
    position[:, 2] = count * np.round(0.1 * np.sin(2 * np.pi * 5.0 * t) / count)
    position[:, 0] = 1234 * count
    bag = synthetic.write_bag(tmp_path / "stuck.mcap",
                              [synthetic.joint_states(bagio.JOINT_STATES, synthetic.JOINTS, t, position, position,
                                                      position)])
    m = analyze(tmp_path, "coupling", "--bag", str(bag), "--active", "joint3", "--passive", "joint1")
    r = m["passive"]["joint1"]
    assert r["upper_bound"] and r["ratio_db"] == pytest.approx(20 * np.log10(count / np.ptp(position[:, 2])), abs=1e-9)
    assert main(["coupling", "--bag", str(bag), "--out", str(tmp_path / "v"), "--active", "joint3", "--passive",
                 "joint1", "--signal", f"{bagio.JOINT_STATES}:velocity"]) != 0
    assert "does not move at all" in capsys.readouterr().err


def test_cli_torque_ripple(demo_bag, tmp_path):
    m = analyze(tmp_path, "torque-ripple", "--bag", str(demo_bag), "--joint", "joint3")
    motor = load_arm("mit_3dof").catalogue.motor("bl25")
    w = 2 * np.pi / 720
    for h in motor.torque_ripple:        # harmonic orders come from the catalogue (poles, slots)
        sinc = np.sin(h.per_revolution * w / 2) / (h.per_revolution * w / 2)
        # position noise (0 on joint3) aside, only the bin sinc scales the amplitude
        assert m["harmonics_pct"][str(h.per_revolution)] == pytest.approx(100 * h.amplitude * sinc, rel=2e-3)
    assert m["full_revolution"] is True


def test_cli_torque_ripple_skips_the_start(demo_bag, tmp_path, capsys):
    """--skip-s drops the start (a servo taking up its load): half the run is half a revolution."""
    m = analyze(tmp_path, "torque-ripple", "--bag", str(demo_bag), "--joint", "joint3", "--skip-s", str(DURATION / 2))
    assert m["full_revolution"] is False
    assert main(["torque-ripple", "--bag", str(demo_bag), "--out", str(tmp_path / "x"), "--joint", "joint3",
                 "--skip-s", str(2 * DURATION)]) == 2
    assert "fewer than 5 samples" in capsys.readouterr().err


def test_cli_stiffness(demo_bag, tmp_path):
    force = np.array(P.tip_force_n)
    m = analyze(tmp_path, "stiffness", "--bag", str(demo_bag), "--force", ",".join(map(str, force)),
                "--load-start", str(P.load_start_fraction * DURATION), "--positions", bagio.TRUE_JOINT_STATES)
    arm = load_arm("mit_3dof")
    jac = arm.tip_jacobian(np.array(P.hold_q))
    direction = force / np.linalg.norm(force)
    compliance = np.diag(P.compliance_rad_per_nm)
    # the load settles with a 50 ms time constant, so the last 0.5 s of 4 s is settled to e^-70;
    # the FK's second-order term is ~|dq| relative
    assert m["stiffness_n_per_mm"] == pytest.approx(
        np.linalg.norm(force) / (1e3 * direction @ jac @ compliance @ jac.T @ force), rel=1e-3)


def test_cli_motor_constant_uses_the_winding_temperature(demo_bag, tmp_path):
    m = analyze(tmp_path, "motor-constant", "--bag", str(demo_bag), "--joint", "joint2")
    motor = load_arm("mit_3dof").catalogue.motor("bl25")
    hot = 1 + motor.thermal.resistance_tempco_per_k * (P.temperature_start_c[1] - motor.thermal.ambient_c)
    # ideal currents: τ/√P = kt/√(1.5 R(T)) exactly, to rounding
    assert m["motor_constant_nm_per_sqrt_w"] == pytest.approx(motor.motor_constant_nm_per_sqrt_w / np.sqrt(hot),
                                                              rel=1e-9)


def test_cli_temperatures_and_tip_profile(demo_bag, tmp_path):
    m = analyze(tmp_path, "temperatures", "--bag", str(demo_bag), thesis=False)
    last = DURATION - 1e-3
    for j, joint in enumerate(synthetic.JOINTS):
        expected = P.temperature_start_c[j] + P.temperature_rise_k[j] * (1 - np.exp(-last / P.temperature_tau_s))
        assert m["joints"][joint]["max_c"] == pytest.approx(expected, rel=1e-12)
    m = analyze(tmp_path, "tip-profile", "--bag", str(demo_bag), "--end", "3")
    # joint1's step of 0.2 rad dominates: the tip moves fastest during the step's rise
    assert P.step_time_s < m["peak_speed_time_s"] < P.step_time_s + 0.2
    assert m["peak_acceleration_g"] == pytest.approx(m["peak_acceleration_m_s2"] / 9.80665)


def test_cli_progress_goes_to_stderr(demo_bag, tmp_path, capsys):
    assert main(["temperatures", "--bag", str(demo_bag), "--out", str(tmp_path), "--progress"]) == 0
    assert "reading" in capsys.readouterr().err


@pytest.mark.parametrize("argv,needle", [
    (["step", "--response", "/ddarm/nothing:position"], "no topic /ddarm/nothing"),
    (["step", "--response", "/ddarm/joint_states"], "must be TOPIC:FIELD"),
    (["step", "--joint", "joint9"], "no entry 'joint9'"),
    (["step", "--response", "/ddarm/joint_states:data"], "is a JointState topic"),
    (["open-loop", "--joint", "joint9"], "no joint 'joint9'"),
    (["stiffness", "--force", "0,0,100", "--load-start", "6", "--positions", "/ddarm/sim/true_joint_states"],
     "did not yield"),
    (["stiffness", "--force", "0,0,-100", "--load-start", "60"], "load start"),
    (["coupling", "--active", "joint1", "--passive", "joint1"], "both active and passive"),
])
def test_cli_bad_input_gives_one_clear_error(demo_bag, tmp_path, capsys, argv, needle):
    assert main(argv + ["--bag", str(demo_bag), "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert needle in err and "Traceback" not in err and len(err.strip().splitlines()) == 1


def test_cli_aligns_topics_that_start_and_end_at_different_ticks(tmp_path):
    """The estimate starts 50 ms before and ends 50 ms after the truth: only the common span counts."""
    t = np.arange(0, 4, 1 / 1000.0)
    theta = np.linspace(0, 2 * np.pi, t.size)
    truth = synthetic.joint_states(bagio.TRUE_JOINT_STATES, ("joint2",), t[50:-50], effort=np.full(t.size - 100, 40.0))
    estimate = synthetic.joint_states(bagio.TORQUE_ESTIMATES, ("joint2",), t,
                                      effort=40.0 * (1 + 0.05 * np.cos(18 * theta)))
    angle = synthetic.joint_states(bagio.JOINT_STATES, ("joint2",), t, theta[:, None])
    bag = synthetic.write_bag(tmp_path / "a.mcap", [truth, estimate, angle])
    m = analyze(tmp_path, "torque-ripple", "--bag", str(bag), "--joint", "joint2", "--bins-per-rev", "360")
    assert m["mean_truth_nm"] == 40.0
    # 360 bins of 1°: sinc(18 · 0.5°) = 0.9959; the 100 dropped samples leave 97.5 % of the turn
    assert m["harmonics_pct"]["18"] == pytest.approx(5.0 * 0.99589, rel=2e-3)


def test_cli_rejects_malformed_bags_and_nan(tmp_path, capsys):
    (tmp_path / "bad.mcap").write_bytes(b"not an mcap file at all")
    assert main(["step", "--bag", str(tmp_path / "bad.mcap"), "--out", str(tmp_path / "o")]) == 2
    assert "cannot read" in capsys.readouterr().err
    t = np.arange(2000) / 1000.0
    y = np.where(t > 1.0, 1.0, 0.0)
    y[1500] = np.nan
    bag = synthetic.write_bag(tmp_path / "nan.mcap",
                              [synthetic.joint_states(bagio.JOINT_STATES, ("joint1",), t, y[:, None]),
                               synthetic.joint_states(bagio.REFERENCES, ("joint1",), t, y[:, None])])
    assert main(["step", "--bag", str(bag), "--out", str(tmp_path / "o")]) == 2
    assert "NaN" in capsys.readouterr().err
