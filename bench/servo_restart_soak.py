"""Soak: joint 2's servo dies and a new one starts, many times against one simulator. Prints
``name: value unit``.

Repeats the sequence of test_sim_node's dead-servo test on one lockstep simulator run: the servo
answers ``--answer-limit`` states, falls silent, is killed with SIGKILL once the simulator logs the
loss, and a new servo process starts at once. Counts the new servos that hear nothing from the
simulator within ``--wait-s`` (once seen in 38 runs of that test, 2026-12-24) and times the others'
first state and rejoin. The caller's DDS environment passes through (with
ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST, ``FASTDDS_BUILTIN_TRANSPORTS=UDPv4`` still left Fast DDS
2.14's shared-memory ports in /dev/shm: it does not switch the transport here). Not part of
bench/run.sh:

    bash scripts/setup.sh && source scripts/env.sh
    python bench/servo_restart_soak.py --cycles 30 [--out DIR]
"""
from __future__ import annotations

import argparse
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "ddarm_sim" / "test"))
from sim_testutil import Domain, responder_command, sim_command, start, stop  # noqa: E402


def _count(log: Path, text: str) -> int:
    return log.read_text().count(text) if log.exists() else 0


def _wait(log: Path, text: str, count: int, since: float, timeout_s: float) -> float | None:
    """Wall seconds from ``since`` (time.monotonic) until ``text`` appears ``count`` times in
    ``log``, or None if it has not ``timeout_s`` after ``since``."""
    while time.monotonic() - since < timeout_s:
        if _count(log, text) >= count:
            return time.monotonic() - since
        time.sleep(0.02)
    return None


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--cycles", type=int, default=30, help="servo restarts")
    p.add_argument("--answer-limit", type=int, default=1500, help="states each servo answers before it falls silent")
    p.add_argument("--wait-s", type=float, default=15.0, help="wall time a new servo is given to hear the simulator")
    p.add_argument("--out", type=Path, default=None, help="logs and records go here (default: a temporary folder)")
    a = p.parse_args()
    if a.cycles < 1 or a.answer_limit < 1 or not a.wait_s > 0:
        p.error("--cycles and --answer-limit must be >= 1 and --wait-s > 0")
    out = a.out or Path(tempfile.mkdtemp(prefix="servo_restart_"))
    out.mkdir(parents=True, exist_ok=True)
    domain = Domain()
    env = domain.env()
    sim_log = out / "sim.log"
    sim = start(sim_command(lockstep_timeout_s=1.0), env, sim_log)
    others = start(responder_command(out / "others.npy", joints=("joint1", "joint3")), env, out / "others.log")
    unheard, losses, first_state_s, rejoin_s = 0, 0, [], []
    try:
        for cycle in range(a.cycles + 1):                      # cycle 0 is the first servo, not a restart
            log = out / f"servo{cycle}.log"
            launched = time.monotonic()
            servo = start(responder_command(out / f"servo{cycle}.npy", joints=("joint2",),
                                            answer_limit=a.answer_limit), env, log)
            heard = _wait(log, "sim_responder: first state", 1, launched, a.wait_s)
            joined = (_wait(sim_log, "sim running", 1, launched, 60.0) if cycle == 0 else
                      _wait(sim_log, "joint2: its servo answers tick", len(rejoin_s) + 1, launched, a.wait_s))
            if heard is None or joined is None:
                unheard += heard is None
                print(f"# restart {cycle}: {'heard nothing' if heard is None else 'heard, never joined'} "
                      f"in {a.wait_s:g} s", file=sys.stderr)
                stop(servo)
                continue
            if cycle:
                first_state_s.append(heard)
                rejoin_s.append(joined)
            losses += 1
            if _wait(sim_log, "joint2: no command stamped", losses, time.monotonic(), 30.0) is None:
                print("# the simulator never logged the servo's silence; stopping", file=sys.stderr)
                return 1
            servo.kill()                                       # no clean stop: SIGKILL
            servo.wait()
    finally:
        stop(others)
        stop(sim, timeout=30)
        domain.close()
    print(f"servo_restart.restarts: {a.cycles}")
    print(f"servo_restart.unheard: {unheard}")
    if first_state_s:
        print(f"servo_restart.first_state.max: {max(first_state_s):.2f} s")
        print(f"servo_restart.first_state.median: {float(np.median(first_state_s)):.2f} s")
        print(f"servo_restart.rejoin.max: {max(rejoin_s):.2f} s")
    print(f"# logs in {out}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
