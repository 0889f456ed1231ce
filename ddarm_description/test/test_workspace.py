"""The colcon workspace: five ament_python packages of the documented shape."""
import importlib
import re
import subprocess
import sys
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


def _tracked_text_files() -> dict[str, str]:
    """Every text file git tracks (binary files, with a NUL byte, are left out), path -> text."""
    import subprocess
    if not (ROOT / ".git").exists():
        pytest.skip("not a git checkout")
    names = subprocess.run(["git", "ls-files", "-z"], cwd=ROOT, capture_output=True, check=True).stdout
    texts = {}
    for name in filter(None, names.decode().split("\0")):
        path = ROOT / name
        if not path.is_file():
            continue
        data = path.read_bytes()
        if b"\0" not in data:
            texts[name] = data.decode("utf-8", errors="replace")
    return texts


# Assembled from pieces so that this file does not match itself.
_OUTSIDE = [re.escape(p) for p in ("../" + "shared", "/work" + "/", "shared/" + "seeds",
                                   "REFERENCE" + ".md", "ENVIRONMENT" + ".md")]
_OUTSIDE.append(r"\bREFERENCE" + r"\s*§")     # the shared sheet's section ids
_OUTSIDE.append(r"\bREFERENCE" + r"\s+\d[A-G]")  # ... also without the §
_OUTSIDE_RE = re.compile("|".join(_OUTSIDE))


def test_no_citation_leaves_the_repository():
    """A user's clone has only the repository: no tracked file may cite a file outside it (the
    reference sheet and the runtime facts live in docs/SOURCES.md and docs/RUNTIME_NOTES.md)."""
    hits = []
    for name, text in _tracked_text_files().items():
        for m in _OUTSIDE_RE.finditer(text):  # the whole text: a citation may wrap a line
            n = text.count("\n", 0, m.start()) + 1
            hits.append(f"{name}:{n}: {text.splitlines()[n - 1].strip()[:120]}")
    assert not hits, "\n".join(hits)


def _github_slug(heading: str) -> str:
    return re.sub(r"[^\w\- ]", "", heading.strip().lower()).replace(" ", "-")


def _headings(path: Path) -> tuple[set[str], set[str]]:
    """(section ids, anchors) of a doc: ids are the leading '§1A.' / '§3B-12.' / '3.' of headings."""
    ids, slugs = set(), set()
    for line in path.read_text().splitlines():
        m = re.match(r"#{1,6} (.+)", line)
        if m:
            slugs.add(_github_slug(m.group(1)))
            sid = re.match(r"§?(\d[A-Z]?(?:-\d+)?)\. ", m.group(1))
            if sid:
                ids.add(sid.group(1))
    return ids, slugs


def test_every_cited_section_exists():
    """Each 'SOURCES §<id>' (or 'SOURCES.md §<id>', 'RUNTIME_NOTES.md §<n>') cited anywhere names a
    heading of that doc, and each link to a heading anchor of it finds one: no citation dangles."""
    docs = {"SOURCES": ROOT / "docs/SOURCES.md", "RUNTIME_NOTES": ROOT / "docs/RUNTIME_NOTES.md"}
    known = {key: _headings(path) for key, path in docs.items()}
    assert {"1A", "1G", "2C", "3A", "3B-1", "3B-13", "3C-6", "4", "4-12"} <= known["SOURCES"][0]
    cite = re.compile(r"\b(SOURCES|RUNTIME_NOTES)(?:\.md)?\]?\s*((?:§[\w-]+(?:\s*(?:,|;|and|or)\s*(?=§))?)+)")
    link = re.compile(r"\b(SOURCES|RUNTIME_NOTES)\.md#([\w-]+)")
    dangling, citations = [], 0
    for name, text in _tracked_text_files().items():
        for m in cite.finditer(text):  # the whole text: a citation may wrap a line
            for sid in re.findall(r"§([\w-]+)", m.group(2)):
                citations += 1
                if sid.rstrip("-") not in known[m.group(1)][0]:
                    dangling.append(f"{name}:{text.count(chr(10), 0, m.start()) + 1}: {m.group(1)} §{sid}")
        for m in link.finditer(text):
            if m.group(2) not in known[m.group(1)][1]:
                dangling.append(f"{name}:{text.count(chr(10), 0, m.start()) + 1}: {m.group(1)}.md#{m.group(2)}")
    assert not dangling, "\n".join(dangling)
    assert citations > 0


def _ddarm_imports(package: str) -> set[str]:
    import ast
    found = set()
    for path in (ROOT / package / package).rglob("*.py"):
        for node in ast.walk(ast.parse(path.read_text())):
            names = ([a.name for a in node.names] if isinstance(node, ast.Import) else
                     [node.module] if isinstance(node, ast.ImportFrom) and node.module and node.level == 0 else [])
            found |= {n.split(".")[0] for n in names if n.startswith("ddarm_")}
    return found - {package}


@pytest.mark.parametrize("name", PACKAGES)
def test_a_package_imports_only_the_ddarm_packages_it_depends_on(name):
    """The layering: ddarm_description under everything; the simulator, control and the estimator
    on it alone (the estimator's calibration tooling, which drives the simulator and bags, is in
    ddarm_tools); ddarm_tools on top."""
    xml = ET.parse(ROOT / name / "package.xml").getroot()
    declared = {d.text for d in xml.findall("exec_depend") if d.text.startswith("ddarm_")}
    assert _ddarm_imports(name) <= declared, f"{name} imports {_ddarm_imports(name) - declared} undeclared"
    if name in ("ddarm_sim", "ddarm_control", "ddarm_torque_estimator"):
        assert declared == {"ddarm_description"}, declared


def test_the_workspace_passes_the_linter():
    """ruff (pinned in requirements.txt, configured in ruff.toml): a lint error fails the suite, so CI
    enforces it."""
    ruff = Path(sys.executable).with_name("ruff")
    assert ruff.exists(), f"{ruff} missing: run scripts/setup.sh"
    done = subprocess.run([str(ruff), "check", "--no-cache", str(ROOT)], capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stdout + done.stderr
