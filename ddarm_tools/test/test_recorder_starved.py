"""A recorder starved of CPU in a lockstep graph: the loss it used to suffer silently, and none now.

Reproduction of the loss seen on a loaded machine (10-12 consecutive ticks missing from every
per-tick topic): the recorder runs in the SCHED_IDLE class, and three CPU hogs run in bursts (2 s
on, 1 s off), so during a burst the recorder gets no CPU at all while the simulator and a
responder (the servos) go on. Two
mechanisms lose messages then (measured with DDS's message-lost events, since removed: see
recorder_node): a writer's keep-last history (depth 100) drops samples the recorder has not
acknowledged yet (thousands), and a keep-last reader history drops the oldest samples the
recorder has not taken yet (a few hundred), neither of which the recorder used to report.
The fix: the recorder's readers keep all, and the simulator keeps within ``recorder_window_ticks``
of the newest /clock the recorder reports written (``/ddarm/recorder/clock``)."""
from __future__ import annotations

import json
import shutil
import signal
import subprocess
import sys
from pathlib import Path

import pytest

from ddarm_description.testing import held_domain

pytestmark = pytest.mark.integration
ROOT = Path(__file__).resolve().parents[2]
SIM = ROOT / "install/ddarm_sim/lib/ddarm_sim/sim_node"
RECORDER = ROOT / "install/ddarm_tools/lib/ddarm_tools/recorder_node"
RESPONDER = ROOT / "ddarm_sim/test/sim_responder.py"
TICKS = 3000
HOG_BURST_S, HOG_PAUSE_S = 2.0, 1.0
PER_TICK = ("/clock", "/ddarm/joint_states", "/ddarm/sim/true_joint_states", "/ddarm/phase_currents",
            *(f"/ddarm/joint{i}/current_command/stamped" for i in (1, 2, 3)))


def _starved_run(tmp: Path, name: str, sim_params: dict, recorder_params: dict) -> dict:
    with held_domain() as (_, env):
        logs = tmp / name
        logs.mkdir()
        recorder = subprocess.Popen(
            ["chrt", "--idle", "0", str(RECORDER), "--ros-args", "-p", f"output_dir:={logs}", "-p", "bag_name:=bag",
             *[a for k, v in recorder_params.items() for a in ("-p", f"{k}:={v}")]],
            env=env, stdout=open(logs / "recorder.log", "w"), stderr=subprocess.STDOUT)
        responder = subprocess.Popen([sys.executable, str(RESPONDER), str(logs / "r.npy"), "joint1,joint2,joint3",
                                      "0", "0"], env=env, stdout=open(logs / "responder.log", "w"),
                                     stderr=subprocess.STDOUT)
        params = {"duration_s": TICKS / 1000.0, "startup_listeners": "[/ddarm/recorder]", **sim_params}
        sim = subprocess.Popen([str(SIM), "--ros-args", *[a for k, v in params.items() for a in ("-p", f"{k}:={v}")]],
                               env=env, stdout=open(logs / "sim.log", "w"), stderr=subprocess.STDOUT)
        hogs = []
        try:
            # the hogs start once the simulator runs (start-up itself is not what is measured)
            deadline = 120
            while "sim running" not in (logs / "sim.log").read_text() and sim.poll() is None and deadline:
                subprocess.run(["sleep", "0.1"])
                deadline -= 1
            while sim.poll() is None:
                hogs = [subprocess.Popen([sys.executable, "-c", "while True: pass"]) for _ in range(3)]
                try:
                    sim.wait(HOG_BURST_S)
                except subprocess.TimeoutExpired:
                    pass
                for h in hogs:
                    h.kill()
                    h.wait()
                hogs = []
                try:
                    sim.wait(HOG_PAUSE_S)
                except subprocess.TimeoutExpired:
                    pass
            assert sim.returncode == 0, (logs / "sim.log").read_text()
        finally:
            for h in hogs:
                h.kill()
            for p in (responder, recorder):
                p.send_signal(signal.SIGINT)
            for p in (sim, responder, recorder):
                try:
                    p.wait(60)
                except subprocess.TimeoutExpired:
                    p.kill()
                    p.wait()
            assert recorder.returncode == 0, (logs / "recorder.log").read_text()[-2000:]
        counts = json.loads((logs / "bag" / "counts.json").read_text())
        return counts


@pytest.mark.skipif(shutil.which("chrt") is None, reason="needs chrt (util-linux)")
def test_a_starved_recorder_lost_messages_before_and_loses_none_now(tmp_path):
    before = _starved_run(tmp_path, "before", {"recorder_window_ticks": 0}, {"qos_depth": 100})
    missing = {t: TICKS - before["topics"].get(t, {"messages": 0})["messages"] for t in PER_TICK}
    print(f"before: missing {sum(missing.values())} of {TICKS * len(PER_TICK)} per-tick messages, "
          f"counts.json lost {sum(before['lost'].values())}")
    assert sum(missing.values()) > 0, "the starved recorder kept up: the reproduction did not reproduce"
    # counts.json reports the gaps the stamps show (not the ticks after the last one that arrived)
    assert before["lost"] and all(n > 0 for n in before["lost"].values()), json.dumps(before["lost"])
    now = _starved_run(tmp_path, "now", {}, {})
    missing = {t: TICKS - now["topics"].get(t, {"messages": 0})["messages"] for t in PER_TICK}
    # the commands of the last tick may be in flight when the simulator ends: at most one missing
    assert all(n <= 1 for n in missing.values()) and missing["/clock"] == 0, missing
    assert now["lost"] == {} and now["stamp_gaps"] == {}, (now["lost"], now["stamp_gaps"])
