"""Test support shared by every package's integration tests (pure Python, no rclpy).

Each package's tests draw ROS domain ids from their own range, so suites running at the same
time never see each other's traffic; within a range, a lock file marks a domain in use.
"""
from __future__ import annotations

import contextlib
import fcntl
import os
import signal
import subprocess
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Iterator

LOCK_DIR = Path("/tmp/ddarm_test_domains")


@contextlib.contextmanager
def held_domain(domain_range: range) -> Iterator[tuple[int, dict[str, str]]]:
    """An unused ROS_DOMAIN_ID of ``domain_range`` and the environment for the test's processes
    (discovery on localhost only, unbuffered output); held until the block ends."""
    LOCK_DIR.mkdir(exist_ok=True)
    for domain in domain_range:
        handle = open(LOCK_DIR / f"{domain}.lock", "w")
        try:
            fcntl.flock(handle, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            handle.close()
            continue
        env = dict(os.environ, ROS_DOMAIN_ID=str(domain), ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST",
                   PYTHONUNBUFFERED="1")
        try:
            yield domain, env
        finally:
            handle.close()
        return
    raise RuntimeError(f"no free ROS domain id in {domain_range}")


@dataclass
class RosDomain:
    """A domain id held for one test, and the environment every process of the test gets."""
    domain_id: int
    env: dict[str, str]


class LoggedProcess:
    """A child process with its combined output in a log file."""

    def __init__(self, args: list[str], env: dict[str, str], log: Path):
        self.log_path = log
        self._log = open(log, "w")
        self.popen = subprocess.Popen(args, env=env, stdout=self._log, stderr=subprocess.STDOUT)

    def output(self) -> str:
        if not self._log.closed:
            self._log.flush()
        return self.log_path.read_text()

    def wait_for_output(self, text: str, timeout: float) -> None:
        deadline = time.monotonic() + timeout
        while text not in self.output():
            if self.popen.poll() is not None or time.monotonic() > deadline:
                raise AssertionError(f"{text!r} not in output of {self.popen.args}:\n{self.output()}")
            time.sleep(0.02)

    def wait(self, timeout: float) -> int:
        try:
            return self.popen.wait(timeout)
        finally:
            self.close()

    def stop(self, sig: int = signal.SIGINT, timeout: float = 15.0) -> int:
        """Send ``sig`` and wait; a process still alive after ``timeout`` is killed and the test fails."""
        if self.popen.poll() is None:
            self.popen.send_signal(sig)
        try:
            return self.popen.wait(timeout)
        except subprocess.TimeoutExpired:
            raise AssertionError(f"{self.popen.args[0]} ignored signal {sig} for {timeout} s:\n{self.output()}")
        finally:
            self.close()

    def close(self) -> None:
        if self.popen.poll() is None:
            self.popen.kill()
            self.popen.wait()
        self._log.close()
