"""The topic registry is the one home of the topics: docs/INTERFACES.md and the code agree with it."""
from __future__ import annotations

import re
import subprocess
from pathlib import Path

import pytest

from ddarm_description import topics as T

ROOT = Path(__file__).resolve().parents[2]
DOC = ROOT / "docs" / "INTERFACES.md"
NODES = (T.SIM_NODE, T.SERVO_NODE, T.ESTIMATOR_NODE, T.COMMANDER_NODE, T.RECORDER_NODE, T.USER)


@pytest.mark.parametrize("node", NODES)
def test_every_nodes_topic_table_in_interfaces_md_is_the_registrys(node):
    assert T.topic_table_markdown(T.published_by(node)) in DOC.read_text(), \
        "regenerate the table with ddarm_description.topics.topic_table_markdown"


def test_every_topic_interfaces_md_names_is_in_the_registry():
    known = {t.documented_name for t in T.TOPICS} | {s.pattern.replace("{joint}", "<joint>") for s in T.SERVICES}
    nodes = {n.replace("{joint}", "<joint>") for n in NODES}
    known |= nodes | {f"{n}/<joint>" for n in nodes} | {T.NAMESPACE}   # and status names per joint
    named = set(re.findall(r"`(/(?:ddarm|clock)[^`\s]*)`", DOC.read_text()))
    assert named - known == set()


def test_every_topic_is_unique_and_published_by_a_known_node():
    patterns = [t.pattern for t in T.TOPICS]
    assert len(patterns) == len(set(patterns))
    assert {t.publisher for t in T.TOPICS} <= set(NODES)
    assert T.by_name("/ddarm/joint2/current_command") is T.CURRENT_COMMAND
    assert T.by_name("/ddarm/phase_currents") is T.PHASE_CURRENTS
    assert T.phase_names("joint2") == ("joint2/phase_a", "joint2/phase_b", "joint2/phase_c")
    with pytest.raises(KeyError):
        T.by_name("/ddarm/nonsense")


def test_no_package_code_spells_a_topic_name_itself():
    """Every node and tool takes its names from ddarm_description.topics (a literal elsewhere is a
    second home that can drift, as ``sim_node._all_topics`` once did)."""
    files = subprocess.run(["git", "ls-files", "ddarm_*/ddarm_*/*.py", "ddarm_*/ddarm_*/**/*.py"], cwd=ROOT,
                           capture_output=True, text=True, check=True).stdout.split()
    literal = re.compile(r"""f?["']/(?:ddarm/[\w{}<>./]*|clock)["']""")
    found = [f"{name}: {m.group(0)}" for name in files if not name.endswith("ddarm_description/topics.py")
             for m in literal.finditer((ROOT / name).read_text())]
    assert not found


def test_the_scripts_name_registry_topics_and_nodes():
    names = set()
    for script in (ROOT / "scripts").glob("*.sh"):
        names |= set(re.findall(r"(?<![\w$}/])(/(?:ddarm/[\w/$.{}]*|clock\b))", script.read_text()))
    # (a servo's namespace is /ddarm/<joint>: /ddarm/"$joint" in start_servos.sh)
    concrete = {n for t in T.TOPICS for n in t.names()} | set(T.STARTUP_WAITS) | {T.NAMESPACE, T.NAMESPACE + "/"}
    shell_patterns = {t.pattern.replace("{joint}", "$j") for t in T.TOPICS}
    leftovers = {n for n in names if n not in concrete and n not in shell_patterns and not n.startswith("/ddarm/$")}
    assert leftovers == set()


def test_startup_wiring_names_the_simulators_parameters():
    from ddarm_description.parameters import parameter_specs
    try:
        from ddarm_sim.parameters import SimNodeParameters
    except ImportError:
        pytest.skip("ddarm_sim not installed")
    declared = {s.name for s in parameter_specs(SimNodeParameters)}
    assert set(T.STARTUP_WAITS.values()) <= declared
    assert T.startup_wiring([T.COMMANDER_NODE, "/ddarm/other"]) == {"startup_state_listeners": [T.COMMANDER_NODE]}
