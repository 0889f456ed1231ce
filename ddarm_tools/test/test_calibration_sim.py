"""Calibration run against the simulator -> bag -> `calibrate` -> fig. 7-8 and fig. 7-7 on the sim.

The short forms run in CI; the full sweep (the shipped run's size, 0.25 deg steps) is ``-m slow``.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from ddarm_description import load_arm
from ddarm_tools.calibration import calibrate
from ddarm_tools.calibration import run as calibration_run
from ddarm_tools.calibration.run import RunConfig, read_bag, segment, write_bag
from ddarm_tools.calibration.sim_acceptance import SweepConfig, fig77_asymmetry, fig78_sweep
from ddarm_torque_estimator.estimator import load_calibrations

ROOT = Path(__file__).resolve().parents[2]

SHIPPED = ROOT / "ddarm_torque_estimator/config/calibration_mit_3dof.yaml"
UNCORRECTED_RANGE_PCT = (3.0, 10.0)
"""The catalogue ripple (4 % + 3 % on bl25, 3.5 % + 2.5 % on bl35) predicts up to ±7 %: at least 3 %
shows the ripple is really there to be corrected; the issue's bound for the uncorrected estimate is ±10 %."""
CORRECTED_MAX_PCT = 2.0
"""Our target (the thesis reached ±6 %). Measured ±0.3-0.6 %: 4 mV rms ADC noise on a 2 V phase
amplitude (0.2 %) at its extremes over the sweep, plus the unfitted dead-band terms."""


@pytest.fixture(scope="module")
def short_run(tmp_path_factory):
    """A 40-position calibration run (seed 0) through the bag and the `calibrate` CLI."""
    out = tmp_path_factory.mktemp("simcal")
    rec = calibration_run.run(RunConfig(seed=0, positions=40))
    counts = write_bag(rec, out / "bag")
    assert set(counts.values()) == {len(rec.stamp_ns)}
    assert calibrate.main([str(out / "bag"), "--output", str(out / "cal.yaml")]) == 0
    return rec, out


def test_bag_round_trip_and_segmentation(short_run):
    rec, out = short_run
    back = read_bag(out / "bag")
    assert back.joint_names == rec.joint_names
    for name in ("stamp_ns", "position_rad", "adc_counts", "motor_torque_nm", "request_a", "true_position_rad"):
        np.testing.assert_array_equal(getattr(back, name), getattr(rec, name))
    zero, loaded = segment(back, 1, RunConfig.settle_ticks)
    cfg = RunConfig(positions=40)
    # per position: zero_ticks + 1 settled zero samples (the first tick after the hold still reflects
    # the zero request) and record_ticks + 1 per loaded hold, minus the last one before each reset
    assert zero.sum() == cfg.positions * (cfg.zero_ticks + 1)
    assert loaded.sum() == cfg.positions * (2 * cfg.levels * (cfg.record_ticks + 1) - 1)
    assert np.all(back.request_a[np.flatnonzero(zero) - 1, 1] == 0.0)
    # settled: the delivered torque has stopped moving (the current loop's time constant is ~2 ms)
    tau = back.motor_torque_nm[:, 1]
    idx = np.flatnonzero(loaded)
    assert np.max(np.abs(tau[idx] - tau[idx - 1]) / np.abs(tau[idx])) < 1e-3


def test_calibrate_prints_before_after_and_fits_every_joint(short_run, capsys):
    _, out = short_run
    assert calibrate.main([str(out / "bag"), "--output", str(out / "again.yaml"), "--joints", "joint2"]) == 0
    text = capsys.readouterr().out
    assert "before positive" in text and "after  negative" in text and "wrote" in text
    cals = load_calibrations(out / "cal.yaml")
    assert sorted(cals) == ["joint1", "joint2", "joint3"]
    arm = load_arm("mit_3dof")
    for j in arm.params.joints:
        c = cals[j.name]
        motor = arm.catalogue.motor(j.motor)
        assert c.motor == motor.name and c.phase_order == -1       # the sim's default wiring is reversed
        # the sim's default commutation offset is 0; 1 deg el is 20x the fitted spread seen
        assert abs(np.degrees(np.angle(np.exp(1j * c.commutation_offset_rad)))) < 1.0
        assert c.kt_positive_nm_per_a == pytest.approx(c.kt_negative_nm_per_a, rel=2e-3)
        ripple = {h.per_revolution: h for h in c.ripple}
        for h in motor.torque_ripple:
            assert ripple[h.per_revolution].amplitude == pytest.approx(h.amplitude, abs=2e-3)


def test_calibrate_report_as_an_analysis(short_run, tmp_path):
    """--bag/--out: the YAML, metrics.json, report.md with its plots, and the fig. 7-7 slopes of the
    calibrated estimator: 1.5 · sense gain / kt per direction (the App. B sum is 1.5 · I · 0.3 V/A
    for a torque kt · I), equal both ways to 0.5 % (the ripple and ADC noise average out)."""
    import json
    _, out = short_run
    assert calibrate.main(["--bag", str(out / "bag"), "--out", str(tmp_path / "cal")]) == 0
    metrics = json.loads((tmp_path / "cal" / "metrics.json").read_text())
    report = (tmp_path / "cal" / "report.md").read_text()
    assert load_calibrations(tmp_path / "cal" / "calibration.yaml").keys() == {"joint1", "joint2", "joint3"}
    assert all(f"]({p.name})" in report for p in (tmp_path / "cal").glob("*.png")) and "### Thesis figures" in report
    arm = load_arm("mit_3dof")
    sense = arm.catalogue.sensors.current_sense_v_per_a
    for j in arm.params.joints:
        m = metrics["joints"][j.name]
        kt = arm.catalogue.motor(j.motor).kt_nm_per_a
        for direction in ("cw", "ccw"):
            assert m["sensitivity_v_per_nm"][direction] == pytest.approx(1.5 * sense / kt, rel=5e-3)
        assert m["after_max_error_pct"] < CORRECTED_MAX_PCT < m["before_max_error_pct"]
    assert metrics["thesis"]["yt.cal.cw"]["ours"] == metrics["joints"]["joint2"]["sensitivity_v_per_nm"]["cw"]


def test_calibrate_refuses_bad_input(short_run, tmp_path, capsys):
    _, out = short_run
    assert calibrate.main([str(tmp_path / "nothing"), "--output", str(tmp_path / "x.yaml")]) == 2
    assert "does not exist" in capsys.readouterr().err
    assert calibrate.main([str(out / "bag"), "--output", str(tmp_path / "x.yaml"), "--joints", "joint9"]) == 2
    assert "joint9" in capsys.readouterr().err
    # holds shorter than the settling time: nothing settles, the tool says so
    assert calibrate.main([str(out / "bag"), "--output", str(tmp_path / "x.yaml"), "--settle-ticks", "500"]) == 2
    assert "settle_ticks=500" in capsys.readouterr().err
    assert not (tmp_path / "x.yaml").exists()
    for argv in ([str(out / "bag"), "--bag", str(out / "bag"), "--output", str(tmp_path / "x.yaml")],
                 [str(out / "bag")], ["--out", str(tmp_path / "y")]):
        assert calibrate.main(argv) == 2
        assert "give one bag" in capsys.readouterr().err


def _check_fig78(result):
    for joint, rows in result.items():
        for row in rows:
            print(row.line(joint))
            assert row.truth_pct < 0.05, "the torque loop holds the delivered torque constant"
            assert UNCORRECTED_RANGE_PCT[0] < row.uncorrected_pct < UNCORRECTED_RANGE_PCT[1]
            assert row.corrected_pct < CORRECTED_MAX_PCT
            assert row.corrected_error_pct < CORRECTED_MAX_PCT


def test_fig78_short_against_the_simulator(short_run, capsys):
    """Calibrated from the seed-0 run; swept with seed 1 (other noise and rotor angles)."""
    _, out = short_run
    result = fig78_sweep(load_calibrations(out / "cal.yaml"), SweepConfig(seed=1, positions=24))
    with capsys.disabled():
        _check_fig78(result)


def test_asymmetry_needs_unremoved_offsets_not_a_commutation_error(short_run, capsys):
    _, out = short_run
    rows = {r.variant: r for r in fig77_asymmetry(load_calibrations(out / "cal.yaml")["joint2"], "joint2",
                                                  positions=10, levels=10)}
    with capsys.disabled():
        for r in rows.values():
            print(r.line())
    for variant in ("calibrated, with (A.i)", "commutation +10 deg el, with (A.i)",
                    "commutation +30 deg el, with (A.i)"):
        # odd chain once offsets are removed: CCW/CW = 1 up to ADC rounding (0.1 % seen)
        assert np.all(np.abs(rows[variant].ratios - 1.0) < 0.01), variant
    # The commutation error scales both directions alike, by cos(30 deg el ± δ): the drive's 10-bit
    # commutation ROM puts its current up to half an LSB (9 x 360/1024/2 = 1.58 deg el) off the rotor
    # angle, depending on the position; 0.2 deg of margin for the noise.
    half_lsb = 9 * 360 / 1024 / 2 + 0.2
    for key in ("positive_v_per_nm", "negative_v_per_nm"):
        ratio = getattr(rows["commutation +30 deg el, with (A.i)"], key) / getattr(rows["calibrated, with (A.i)"], key)
        assert np.all((np.cos(np.radians(30 + half_lsb)) < ratio) & (ratio < np.cos(np.radians(30 - half_lsb))))
    spread = rows["offsets not removed, with (A.i)"].ratios
    # the thesis's 1.166 is a departure of 0.17; un-removed offsets through (A.i) give that order
    assert spread.max() - spread.min() > 0.2
    assert np.ptp(rows["offsets not removed, without (A.i)"].ratios) < np.ptp(spread)


def test_shipped_calibration_serves_the_default_arm():
    cals = load_calibrations(SHIPPED)
    arm = load_arm("mit_3dof")
    assert {j.name: j.motor for j in arm.params.joints} == {j: c.motor for j, c in cals.items()}


@pytest.mark.slow
def test_fig78_full_sweep_with_the_shipped_calibration(capsys):
    """The full fig. 7-8 sweep (520 positions, 0.25 deg on joints 2-3) with the shipped calibration."""
    result = fig78_sweep(load_calibrations(SHIPPED), SweepConfig(seed=1))
    with capsys.disabled():
        _check_fig78(result)
