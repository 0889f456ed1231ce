"""Helpers for the simulator's integration tests: DDS domains, node processes, a responder."""
from __future__ import annotations

import signal
import subprocess
import sys
import time
from pathlib import Path

from ddarm_description.testing import held_domain

ROOT = Path(__file__).resolve().parents[2]
SIM_NODE = ROOT / "install" / "ddarm_sim" / "lib" / "ddarm_sim" / "sim_node"
RESPONDER = Path(__file__).with_name("sim_responder.py")


class Domain:
    """An unused ROS_DOMAIN_ID of the shared pool (ddarm_description.testing), held while the test runs."""

    def __init__(self):
        self._held = held_domain()
        self.id, self._env = self._held.__enter__()

    def env(self) -> dict[str, str]:
        return dict(self._env)

    def close(self):
        self._held.__exit__(None, None, None)


def start(cmd: list[str], env: dict[str, str], log: Path) -> subprocess.Popen:
    return subprocess.Popen(cmd, env=env, stdout=open(log, "w"), stderr=subprocess.STDOUT,
                            start_new_session=True)


def sim_command(**params) -> list[str]:
    cmd = [str(SIM_NODE), "--ros-args"]
    for key, value in params.items():
        cmd += ["-p", f"{key}:={value}"]
    return cmd


def responder_command(out: Path, joints=("joint1", "joint2", "joint3"), duration_ticks: int = 0,
                      answer_limit: int = 0) -> list[str]:
    return [sys.executable, str(RESPONDER), str(out), ",".join(joints), str(duration_ticks), str(answer_limit)]


def stop(proc: subprocess.Popen, timeout: float = 10.0) -> int:
    """SIGINT, then SIGKILL if it does not end: returns the exit code."""
    if proc.poll() is None:
        proc.send_signal(signal.SIGINT)
        try:
            proc.wait(timeout)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait()
    return proc.returncode


def wait_exit(proc: subprocess.Popen, timeout: float) -> int:
    try:
        return proc.wait(timeout)
    except subprocess.TimeoutExpired:
        stop(proc)
        raise AssertionError(f"process {proc.args[0]} did not finish within {timeout} s") from None


def wait_for_line(log: Path, text: str, timeout: float) -> None:
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        if log.exists() and text in log.read_text():
            return
        time.sleep(0.05)
    raise AssertionError(f"'{text}' not in {log} after {timeout} s:\n{log.read_text() if log.exists() else ''}")
