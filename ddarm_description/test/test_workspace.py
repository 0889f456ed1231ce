"""The colcon workspace: five ament_python packages of the documented shape."""
import importlib
import re
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
PACKAGES = ["ddarm_description", "ddarm_sim", "ddarm_control", "ddarm_torque_estimator", "ddarm_tools"]


@pytest.mark.parametrize("name", PACKAGES)
def test_package_shape(name):
    pkg = ROOT / name
    for rel in ("package.xml", "setup.py", "setup.cfg", f"resource/{name}", f"{name}/__init__.py", "config"):
        assert (pkg / rel).exists(), f"{name}/{rel}"
    xml = ET.parse(pkg / "package.xml").getroot()
    assert xml.get("format") == "3" and xml.findtext("name") == name
    assert xml.find("export/build_type").text == "ament_python"
    deps = {d.text for d in xml.findall("exec_depend")}
    if name != "ddarm_description":
        assert {"ddarm_description", "rclpy"} <= deps
    cfg = (pkg / "setup.cfg").read_text()
    assert f"script_dir=$base/lib/{name}" in cfg and f"install_scripts=$base/lib/{name}" in cfg
    assert re.search(rf"package_name = '{name}'", (pkg / "setup.py").read_text())


@pytest.mark.parametrize("name", PACKAGES)
def test_package_imports(name):
    assert importlib.import_module(name).__doc__


def test_core_modules_do_not_import_rclpy():
    """Core logic is pure Python + numpy; only node modules (``*_node.py``) and ROS adapters
    (``ros_*.py``) may import rclpy. ``rclpy.serialization`` (CDR bytes for bag writing, no node
    machinery) is allowed anywhere."""
    offenders = []
    for path in ROOT.glob("ddarm_*/ddarm_*/**/*.py"):
        if path.stem.endswith("_node") or path.stem.startswith("ros_"):
            continue
        if re.search(r"^\s*(import\s+rclpy|from\s+rclpy(?!\.serialization\b))", path.read_text(), re.M):
            offenders.append(str(path.relative_to(ROOT)))
    assert not offenders


def test_declared_parameters_table_and_checks():
    from dataclasses import dataclass

    from ddarm_description.parameters import check_fields, declared, parameter_table_markdown, with_changes

    @dataclass(frozen=True)
    class Example:
        gain: float = declared(1.0, "Nm/rad", "a gain", 0.0, 10.0)
        offsets: tuple[float, ...] = declared((0.0, 0.0), "rad", "two offsets", -1.0, 1.0, length=2)
        names: tuple[str, ...] = declared((), "", "joint names", choices=("joint1", "joint2"))
        mode: str = declared("a", "", "mode", choices=("a", "b"), read_only=True)

    ok = Example()
    assert check_fields(ok) is None
    assert "must be <= 10" in check_fields(with_changes(ok, gain=11.0))
    assert "must be finite" in check_fields(with_changes(ok, gain=float("nan")))
    assert "2 elements" in check_fields(with_changes(ok, offsets=[0.0]))
    assert "must be one of" in check_fields(with_changes(ok, names=["joint9"]))
    assert check_fields(with_changes(ok, names=["joint2"])) is None
    table = parameter_table_markdown(Example)
    assert "| `offsets` | float[] | [0, 0] | rad | [-1, 1] × 2 | two offsets |" in table
    assert "(read-only after start-up)" in table


def _installed_tools() -> list[Path]:
    """Every installed command-line tool (not the nodes, whose --help would start a node)."""
    return sorted(p for p in ROOT.glob("install/ddarm_*/lib/ddarm_*/*") if not p.name.endswith("_node"))


def _help(command: list[str]):
    import subprocess
    return subprocess.run(command + ["--help"], capture_output=True, text=True, timeout=120)


def test_every_tool_and_subcommand_answers_help():
    """``--help`` of each tool and of each of its subcommands prints usage and exits 0: argparse
    %-formats help strings, so one unescaped "50 %" once made ``ddarm-analyze --help`` crash."""
    tools = _installed_tools()
    assert len(tools) >= 6, tools
    failures = []
    for tool in tools:
        done = _help([str(tool)])
        if done.returncode != 0 or "usage:" not in done.stdout:
            failures.append((tool.name, done.stderr[-300:]))
            continue
        choices = re.search(r"^usage: \S+ .*?\{([\w,-]+)\}", done.stdout, re.S | re.M)
        for sub in choices.group(1).split(",") if choices else ():
            done = _help([str(tool), sub])
            if done.returncode != 0 or "usage:" not in done.stdout:
                failures.append((f"{tool.name} {sub}", done.stderr[-300:]))
    assert not failures, failures
