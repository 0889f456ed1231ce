"""The README's first command, ``bash scripts/demo.sh``, run as a user runs it (on its own domain)."""
from __future__ import annotations

import re
import subprocess
from pathlib import Path

import pytest

from ddarm_description.testing import held_domain

pytestmark = pytest.mark.integration
ROOT = Path(__file__).resolve().parents[2]


def test_no_script_pipes_into_a_reader_that_closes_early():
    """Under ``set -o pipefail`` a writer killed by SIGPIPE (``cmd | head -14``: BrokenPipeError)
    becomes the script's exit status, depending on pipe timing: the demo failed that way."""
    offenders = [f"{path.name}: {line.strip()}" for path in sorted((ROOT / "scripts").glob("*.sh"))
                 for line in path.read_text().splitlines()
                 if re.search(r"\|\s*(head|grep\s+-q|sed\s+-n\s*\d+q)\b", line) and not line.lstrip().startswith("#")]
    assert not offenders


def test_demo_runs_every_step(tmp_path):
    """Every step of the demo: the arm model, the graph's 3 s move recorded tick for tick, a clean
    stop of all seven nodes, the step_pva short form and its report."""
    with held_domain() as (_, env):
        env = dict(env, DDARM_RUNS=str(tmp_path))
        done = subprocess.run(["bash", str(ROOT / "scripts/demo.sh")], env=env, capture_output=True, text=True,
                              timeout=900)
    out = done.stdout + done.stderr
    assert done.returncode == 0, out
    assert "Traceback" not in out and "BrokenPipeError" not in out, out
    assert "== arm model ==" in out and "G at nominal q" in out
    assert "lockstep tick wall time over 2999 ticks" in out, out
    assert re.search(r"recorded \d+ messages on \d+ topics \(3000 ticks\)", out), out
    # the simulator ends at its duration; the other six stop on SIGINT, none needs a harder signal
    assert len(re.findall(r"^stop: \S+ \(pid \d+\) (stopped \(SIGINT\)|had already exited)$", out, re.M)) == 7, out
    report = re.search(r"^report: (\S+)$", out, re.M)
    assert report and Path(report.group(1)).is_file() and Path(report.group(1)).is_relative_to(tmp_path)
