"""Test support shared by every package's integration tests (pure Python, no rclpy).

Each package's tests draw ROS domain ids from their own range, so suites running at the same
time never see each other's traffic; within a range, a lock file marks a domain in use.
"""
from __future__ import annotations

import contextlib
import fcntl
import os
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
