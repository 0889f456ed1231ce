"""Soak: the full graph recording for a long time with the arm kept moving. Prints ``name: value unit``.

Brings up the whole graph with scripts/bringup.sh (simulator, three servos, estimator, commander
with a sine on every joint, recorder; each its own process, lockstep), lets it run ``--minutes``
of wall time, samples every node's resident memory once a minute, stops it with scripts/stop.sh,
then checks the run: memory per node at minute 1 and at the end, lockstep timeouts in the
simulator's log, and the bag against the simulated ticks (every per-tick topic complete, DDS
message-lost events, stamp gaps). ``--composed``: the same nodes in one process
(``DDARM_COMPOSED=1``, intra-process delivery). Not part of bench/run.sh (an hour by default):

    bash scripts/setup.sh && source scripts/env.sh
    python -m ddarm_description.testing python bench/soak.py --minutes 60 [--composed] [--out DIR]
"""
from __future__ import annotations

import argparse
import json
import re
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PER_TICK_TOPICS = ("/clock", "/ddarm/joint_states", "/ddarm/sim/true_joint_states", "/ddarm/torque_estimates",
                   "/ddarm/commander/references", "/ddarm/phase_currents",
                   *(f"/ddarm/joint{i}/current_command/stamped" for i in (1, 2, 3)))
SINE = "-p profile:=sine -p start:=immediate -p amplitude:=[0.3,0.3,0.3] -p frequency_hz:=0.5 -p duration_s:=100000.0"


def rss_mb(pid: int) -> float | None:
    try:
        text = Path(f"/proc/{pid}/status").read_text()
    except FileNotFoundError:
        return None
    return int(re.search(r"VmRSS:\s+(\d+) kB", text).group(1)) / 1024.0


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--minutes", type=float, default=60.0, help="wall time the graph runs")
    ap.add_argument("--out", type=Path, default=None, help="run directory (default: a new temporary one)")
    ap.add_argument("--composed", action="store_true", help="every node in one process (composed_graph)")
    args = ap.parse_args()
    run_dir = args.out or Path(tempfile.mkdtemp(prefix="ddarm_soak_"))
    env = {**__import__("os").environ, "DDARM_RUN_DIR": str(run_dir), "DDARM_COMMANDER_ARGS": SINE,
           "DDARM_COMPOSED": "1" if args.composed else "0"}
    subprocess.run(["bash", str(ROOT / "scripts/bringup.sh")], env=env, check=True, capture_output=True)
    pids = {p.stem: int(p.read_text()) for p in run_dir.glob("*.pid")}
    samples: dict[str, list[float | None]] = {name: [] for name in pids}
    started = time.monotonic()
    try:
        while time.monotonic() - started < args.minutes * 60.0:
            time.sleep(min(60.0, max(0.0, args.minutes * 60.0 - (time.monotonic() - started))))
            for name, pid in pids.items():
                samples[name].append(rss_mb(pid))
            print(f"# soak: {(time.monotonic() - started) / 60:.1f} min", file=sys.stderr, flush=True)
    finally:
        down = subprocess.run(["bash", str(ROOT / "scripts/stop.sh")], env=env, capture_output=True, text=True)
    wall_s = time.monotonic() - started
    sim_log = (run_dir / ("graph.log" if args.composed else "sim.log")).read_text()
    bag = next((run_dir / "bags").iterdir())
    counts = json.loads((bag / "counts.json").read_text())
    topics = counts["topics"]
    ticks = topics["/clock"]["messages"]
    print(f"soak_wall_minutes: {wall_s / 60:.1f} min")
    print(f"soak_simulated_s: {ticks / 1000:.1f} s")
    print(f"soak_real_time_factor: {ticks / 1000 / wall_s:.3f} x")
    for name, values in sorted(samples.items()):
        first, last = values[0], values[-1]
        if first is None or last is None:
            print(f"soak_{name}_died: 1 process")
            continue
        print(f"soak_rss_{name}_minute1: {first:.1f} MB")
        print(f"soak_rss_{name}_end: {last:.1f} MB")
        print(f"soak_rss_{name}_growth: {last - first:+.1f} MB")
    print(f"soak_lockstep_timeouts: {sim_log.count('no command stamped')} events")
    # the tick in flight when the graph was stopped may lack its answers (commands, estimates)
    short = {t: max(0, ticks - 1 - topics.get(t, {"messages": 0})["messages"]) for t in PER_TICK_TOPICS}
    print(f"soak_per_tick_messages_missing: {sum(short.values())} msg")
    print(f"soak_dds_messages_lost: {sum(counts.get('lost', {}).values())} msg")
    print(f"soak_stamp_gaps_missing: {sum(g['missing'] for g in counts.get('stamp_gaps', {}).values())} msg")
    print(f"soak_bag_messages: {counts['message_count']} msg")
    print(f"soak_stop_status: {down.returncode} code")
    (run_dir / "soak.json").write_text(json.dumps({"rss_mb": samples, "missing": short, "counts": counts,
                                                   "stop": down.stdout + down.stderr}, indent=2))
    print(f"# soak: run directory {run_dir}", file=sys.stderr)
    return 0 if down.returncode == 0 and not any(short.values()) else 1


if __name__ == "__main__":
    raise SystemExit(main())
