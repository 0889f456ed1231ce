"""Test support shared by every package's integration tests and benchmarks (pure Python, no rclpy).

ROS domain ids come from one pool, ``SAFE_DOMAIN_IDS``; a lock file per id marks it in use, so
suites and benchmarks running at the same time never see each other's traffic.
"""
from __future__ import annotations

import contextlib
import fcntl
import os
import signal
import subprocess
import time
from collections.abc import Iterable, Iterator
from dataclasses import dataclass
from pathlib import Path

LOCK_DIR = Path("/tmp/ddarm_test_domains")
FASTDDS_PORT_BASE, FASTDDS_DOMAIN_GAIN = 7400, 250
"""RTPS well-known ports (DDSI-RTPS 2.x §9.6.1.1, Fast DDS defaults): a participant of domain d uses
7400 + 250 d + 0..11 plus 2 per participant index."""
EPHEMERAL_PORTS = range(32768, 61000)
"""Linux's default ``net.ipv4.ip_local_port_range``: any program's outgoing connection may take one."""
INTERACTIVE_DOMAIN_IDS = (0, 42)
"""ROS's default domain and scripts/env.sh's: left to users' interactive graphs."""
SAFE_DOMAIN_IDS = tuple(d for d in (*range(1, 102), *range(215, 233)) if d not in INTERACTIVE_DOMAIN_IDS)
"""Every domain a test, benchmark or script may pick. Above 232 the ports pass 65535 and Fast DDS
refuses the domain ("Calculated port number is too high"); 102-214 put a domain's ports inside the
ephemeral range, where another program's connection can hold one and make a test flaky; 1-101 stay
below it with up to 53 participants, 215-232 above it."""


def domain_ports(domain: int, participants: int = 1) -> range:
    """UDP ports Fast DDS uses for ``participants`` participants of ``domain``."""
    base = FASTDDS_PORT_BASE + FASTDDS_DOMAIN_GAIN * domain
    return range(base, base + 12 + 2 * participants)


@contextlib.contextmanager
def held_domain(domains: Iterable[int] = SAFE_DOMAIN_IDS) -> Iterator[tuple[int, dict[str, str]]]:
    """An unused ROS_DOMAIN_ID of ``domains`` (default: the whole safe pool) and the environment for
    the test's processes (discovery on localhost only, unbuffered output); held until the block ends."""
    domains = list(domains)
    unsafe = [d for d in domains if d not in SAFE_DOMAIN_IDS]
    if unsafe:
        raise ValueError(f"ROS domain ids {unsafe} are outside SAFE_DOMAIN_IDS (see its docstring)")
    LOCK_DIR.mkdir(exist_ok=True)
    for domain in domains:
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
    raise RuntimeError(f"no free ROS domain id among {len(domains)} (all locked in {LOCK_DIR})")


_RESERVED: list = []


def reserved_domain() -> int:
    """A domain of the pool locked for the rest of this process: for a test module's constant."""
    held = held_domain()
    domain, _ = held.__enter__()
    _RESERVED.append(held)
    return domain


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
            raise AssertionError(f"{self.popen.args[0]} ignored signal {sig} for {timeout} s:\n"
                                 f"{self.output()}") from None
        finally:
            self.close()

    def close(self) -> None:
        if self.popen.poll() is None:
            self.popen.kill()
            self.popen.wait()
        self._log.close()


def main(argv: list[str] | None = None) -> int:
    """``python -m ddarm_description.testing CMD ...``: run CMD on a free domain of the pool, held
    while it runs (benchmarks and scripts that must not meet a test suite's traffic)."""
    import sys
    argv = sys.argv[1:] if argv is None else argv
    if argv[:1] == ["--"]:
        argv = argv[1:]
    if not argv:
        print("usage: python -m ddarm_description.testing [--] COMMAND [ARG ...]", file=sys.stderr)
        return 2
    with held_domain() as (_, env):
        return subprocess.run(argv, env=env).returncode


if __name__ == "__main__":
    raise SystemExit(main())
