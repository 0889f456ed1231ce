"""Long work shows its progress; one failed experiment does not abort the reproduction."""
from __future__ import annotations

import io
import json

import pytest

from ddarm_tools.experiments import progress as progress_module
from ddarm_tools.experiments import reproduce
from ddarm_tools.experiments.cli import listing
from ddarm_tools.experiments.definition import list_experiments, load_experiment
from ddarm_tools.experiments.progress import ProgressReport
from ddarm_tools.experiments.runner import RunResult, _simulated_s


class FakeClock:
    def __init__(self):
        self.now = 1000.0

    def __call__(self):
        return self.now


@pytest.fixture
def clock(monkeypatch):
    c = FakeClock()
    monkeypatch.setattr(progress_module.time, "monotonic", c)
    return c


def test_plain_lines_at_most_every_10_s_with_count_times_and_estimate(clock):
    out = io.StringIO()
    report = ProgressReport(out, total=3, total_simulated_s=6.0, tty=False)
    report.start(1, "a", 2.0)
    for t in range(1, 26):                      # 25 s wall, updated every second
        clock.now += 1.0
        report.update(simulated_s=t * 0.08, wall_s=float(t))
    report.done()
    lines = out.getvalue().splitlines()
    assert lines[0] == "[1/3] a: 2 s to simulate"
    assert len(lines) == 1 + 2 + 1               # start, at 10 s and 20 s, done
    assert lines[1].startswith("[1/3] a: 0.8 of 2 s simulated, 10 s wall")
    # 25 s wall for 2 s simulated: the 4 s still to simulate take about 50 s
    assert lines[-1] == "[1/3] a: 2 s simulated in 25 s wall, about 50 s left"


def test_a_terminal_gets_one_line_redrawn_in_place(clock):
    out = io.StringIO()
    report = ProgressReport(out, total=1, total_simulated_s=1.0, tty=True)
    report.start(1, "a", 1.0)
    clock.now += 0.5
    report.update(0.5, 0.5)
    clock.now += 0.5
    report.done()
    text = out.getvalue()
    assert text.count("\n") == 1 and text.count("\r") == 3 and text.endswith("1 s simulated in 1 s wall\x1b[K\n")


def test_a_failure_is_reported_and_counted_in_the_estimate(clock):
    out = io.StringIO()
    report = ProgressReport(out, total=2, total_simulated_s=4.0, tty=False)
    report.start(1, "a", 2.0)
    clock.now += 30.0
    report.done(ok=False, reason="sim_node exited with 1")
    assert out.getvalue().splitlines()[-1] == "[1/2] a: FAILED after 30 s wall: sim_node exited with 1, about 30 s left"


def test_the_runner_reads_the_simulators_progress_lines(tmp_path):
    log = tmp_path / "sim.log"
    assert _simulated_s(log) is None
    log.write_text("[INFO] [1.0] [ddarm.sim]: sim running\n")
    assert _simulated_s(log) is None
    log.write_text(log.read_text() + "[INFO] [2.0] [ddarm.sim]: progress: 1.500 s of 6 s simulated\n"
                   "[INFO] [3.0] [ddarm.sim]: progress: 2.750 s of 6 s simulated\n")
    assert _simulated_s(log) == 2.75


def test_list_gives_every_experiment_its_length_and_description():
    lines = listing().splitlines()
    assert [line.split()[0] for line in lines] == list_experiments()
    step = next(line for line in lines if line.startswith("step_pva "))
    e = load_experiment("step_pva")
    assert f"{e.duration_s:g} s ({e.short_duration_s:g} s short)" in step and "0.05 rad position step" in step


def test_one_failed_experiment_leaves_a_table_with_its_rows_failed(tmp_path, monkeypatch, capsys):
    """Before: the first RuntimeError aborted the whole reproduction with exit 2 and no table."""
    def fake_run(experiment, out, short, progress, composed=False):
        progress(experiment.duration_s / 2, 1.0)
        if experiment.name == "step_pv":
            raise RuntimeError("step_pv: analysis step failed (exit 2)")
        return RunResult(tmp_path, tmp_path / "bag", {}, {row: 20.0 for row in experiment.rows})
    monkeypatch.setattr(reproduce, "run_experiment", fake_run)
    code = reproduce.main(["--out", str(tmp_path), "step_pv", "step_pva", "motor_constant"])
    assert code == 1
    captured = capsys.readouterr()
    assert "[1/3] step_pv: FAILED" in captured.err and "[3/3] motor_constant: " in captured.err
    assert "1 experiment(s) failed: step_pv" in captured.err
    table = (tmp_path / "reproduction" / "thesis.md").read_text()
    row = next(line for line in table.splitlines() if "P+V feedback" in line)
    assert "| — |" in row and "| failed |" in row
    assert "experiment step_pv failed: step_pv: analysis step failed (exit 2)" in table
    csv = (tmp_path / "reproduction" / "thesis.csv").read_text()
    assert csv.count(",failed,") == len(load_experiment("step_pv").rows)
    assert ",within ±20 %," in csv or ",outside ±20 %," in csv      # the other runs' rows are there


def test_a_failed_table_7_ii_run_leaves_the_worst_coupling_failed_not_wrong(tmp_path):
    rows, _ = reproduce.build_table({"yt.t72.m2base.95.5hz": -41.5}, {}, tmp_path,
                                    failed={"yt.t72.m2m1.95.5hz": "experiment coupling_m2m1_95_5hz failed: x"})
    worst = next(r for r in rows if r.seed.id == "yt.coupling.worst")
    assert worst.verdict == "failed"
    json.dumps([r.verdict for r in rows])
