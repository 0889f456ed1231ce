"""ROS domain ids: one pool, inside the port ranges where Fast DDS and the OS leave them alone."""
from __future__ import annotations

import re
import subprocess
from pathlib import Path

import pytest

from ddarm_description.testing import (
    EPHEMERAL_PORTS,
    INTERACTIVE_DOMAIN_IDS,
    SAFE_DOMAIN_IDS,
    domain_ports,
    held_domain,
)

ROOT = Path(__file__).resolve().parents[2]
PARTICIPANTS = 40
"""More DDS participants than any test, benchmark or graph of ours starts in one domain (a graph
is 7 processes, a test adds one or two)."""


@pytest.mark.parametrize("domain", SAFE_DOMAIN_IDS)
def test_every_pool_domain_has_valid_ports_outside_the_ephemeral_range(domain):
    ports = domain_ports(domain, PARTICIPANTS)
    assert ports[-1] <= 65535
    assert ports[-1] < EPHEMERAL_PORTS.start or ports[0] >= EPHEMERAL_PORTS.stop


def test_the_domains_that_failed_are_not_in_the_pool():
    """233+ made Fast DDS refuse the domain; 100-199 shared ports with outgoing connections."""
    for domain in (*range(233, 256), *range(102, 215), *INTERACTIVE_DOMAIN_IDS):
        assert domain not in SAFE_DOMAIN_IDS


def test_held_domain_refuses_a_domain_outside_the_pool():
    with pytest.raises(ValueError, match="outside SAFE_DOMAIN_IDS"):
        with held_domain(range(230, 240)):
            pass


def test_two_holders_never_get_the_same_domain():
    with held_domain() as (first, env):
        assert env["ROS_DOMAIN_ID"] == str(first) and env["ROS_AUTOMATIC_DISCOVERY_RANGE"] == "LOCALHOST"
        with held_domain() as (second, _):
            assert second != first


DOMAIN_LITERAL = re.compile(r"(?:ROS_DOMAIN_ID\w*\W{1,4}|domain_id=|--domain )(\d+)(?=\D)"
                            r"|DOMAIN\w* = range\((\d+), (\d+)\)")


def test_no_test_benchmark_or_script_hard_codes_another_domain():
    """A literal domain id anywhere in the repository is interactive (0, 42) or from the pool."""
    files = subprocess.run(["git", "ls-files", "*.py", "*.sh", "*.md"], cwd=ROOT, capture_output=True,
                           text=True, check=True).stdout.split()
    found = []
    for name in files:
        text = (ROOT / name).read_text(errors="replace")
        for m in DOMAIN_LITERAL.finditer(text):
            ids = [int(v) for v in m.groups() if v is not None]
            if m.group(3) is not None:
                ids = list(range(ids[0], ids[1]))
            if any(d not in (*SAFE_DOMAIN_IDS, *INTERACTIVE_DOMAIN_IDS) for d in ids):
                found.append(f"{name}: {m.group(0)}")
    assert not found
