"""scripts/stop.sh stops the whole graph, every time: no node survives, none needs SIGKILL."""
from __future__ import annotations

import os
import re
import subprocess
import time
from pathlib import Path

import pytest

from ddarm_description.testing import held_domain

pytestmark = pytest.mark.integration
ROOT = Path(__file__).resolve().parents[2]
CYCLES = 20


def _alive(pid: int) -> bool:
    try:
        with open(f"/proc/{pid}/stat") as f:
            return f.read().rsplit(")", 1)[1].split()[0] != "Z"
    except FileNotFoundError:
        return False


def test_the_graph_stops_cleanly_twenty_times_in_a_row(tmp_path):
    """A servo once stayed alive minutes after stop.sh, busy in rclpy's EventHandler.__exit__, and
    ignored SIGTERM. Each cycle brings up the full graph (simulator, three servos, estimator,
    commander, recorder), lets it run, and stops it while it ticks: every node must end on SIGINT
    within stop.sh's grace period, and no process of any cycle may be left."""
    survivors, hard = [], []
    with held_domain() as (_, env):
        for cycle in range(CYCLES):
            run_dir = tmp_path / f"cycle{cycle}"
            cycle_env = dict(env, DDARM_RUN_DIR=str(run_dir))
            up = subprocess.run(["bash", str(ROOT / "scripts/bringup.sh")], env=cycle_env, capture_output=True,
                                text=True, timeout=180)
            assert up.returncode == 0, up.stdout + up.stderr
            pids = {p.stem: int(p.read_text()) for p in run_dir.glob("*.pid")}
            assert len(pids) == 7, pids
            time.sleep(0.5 + 0.1 * (cycle % 5))        # stop at different points of the run
            started = time.monotonic()
            down = subprocess.run(["bash", str(ROOT / "scripts/stop.sh")], env=cycle_env, capture_output=True,
                                  text=True, timeout=60)
            took = time.monotonic() - started
            hard += [f"cycle {cycle}: {line}" for line in down.stdout.splitlines() + down.stderr.splitlines()
                     if re.search(r"sending SIG(TERM|KILL)|killed|survived", line)]
            survivors += [f"cycle {cycle}: {name} ({pid})" for name, pid in pids.items() if _alive(pid)]
            for pid in pids.values():                  # leave nothing behind, whatever the assertions say
                if _alive(pid):
                    os.kill(pid, 9)
            assert down.returncode in (0, 1), down.stdout + down.stderr
            # every node exits within 2 s of SIGINT: stop.sh is done within that and its polling
            assert took < 3.0, (cycle, took, down.stdout)
    assert not survivors
    assert not hard
