"""Start the node graph as separate processes (each with its params file, log and PID) and stop
exactly those processes: SIGINT, then SIGTERM after a grace period, then SIGKILL."""
from __future__ import annotations

import os
import signal
import subprocess
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml


def install_root() -> Path:
    """The colcon install space this package runs from (or the workspace's)."""
    here = Path(__file__).resolve()
    for parent in here.parents:
        if parent.name == "install" or (parent / "install" / "setup.bash").exists():
            return parent if parent.name == "install" else parent / "install"
    raise FileNotFoundError("colcon install space not found: run scripts/setup.sh")


def executable(package: str, name: str) -> Path:
    """The path ``ros2 run <package> <name>`` would use."""
    path = install_root() / package / "lib" / package / name
    if not path.exists():
        raise FileNotFoundError(f"{path} not found: run scripts/setup.sh")
    return path


@dataclass
class NodeProcess:
    name: str
    command: list[str]
    log: Path
    process: subprocess.Popen | None = None

    @property
    def running(self) -> bool:
        return self.process is not None and self.process.poll() is None


@dataclass
class Graph:
    """Processes of one run; ``run_dir`` receives params/, logs/ and pids.txt."""
    run_dir: Path
    env: dict[str, str]
    nodes: list[NodeProcess] = field(default_factory=list)

    def add(self, name: str, package: str, exe: str, params: dict[str, Any],
            namespace: str | None = None) -> NodeProcess:
        params_dir = self.run_dir / "params"
        params_dir.mkdir(parents=True, exist_ok=True)
        params_file = params_dir / f"{name}.yaml"
        params_file.write_text(yaml.safe_dump({"/**": {"ros__parameters": params}}, sort_keys=False))
        command = [str(executable(package, exe)), "--ros-args", "--params-file", str(params_file)]
        if namespace:
            command += ["-r", f"__ns:={namespace}"]
        node = NodeProcess(name, command, self.run_dir / "logs" / f"{name}.log")
        self.nodes.append(node)
        return node

    def add_command(self, name: str, command: list[str]) -> NodeProcess:
        """A process given by its whole command line (its parameters are in it)."""
        node = NodeProcess(name, command, self.run_dir / "logs" / f"{name}.log")
        self.nodes.append(node)
        return node

    def start(self, node: NodeProcess) -> None:
        node.log.parent.mkdir(parents=True, exist_ok=True)
        node.process = subprocess.Popen(node.command, env=self.env, stdout=open(node.log, "w"),
                                        stderr=subprocess.STDOUT, start_new_session=True)
        with open(self.run_dir / "pids.txt", "a") as pids:
            pids.write(f"{node.name} {node.process.pid}\n")

    def wait_for_log(self, node: NodeProcess, text: str, timeout_s: float) -> None:
        end = time.monotonic() + timeout_s
        while time.monotonic() < end:
            if node.log.exists() and text in node.log.read_text(errors="replace"):
                return
            if not node.running:
                raise RuntimeError(f"{node.name} exited early (code {node.process.returncode}); see {node.log}")
            time.sleep(0.05)
        raise TimeoutError(f"{node.name}: '{text}' not logged within {timeout_s:g} s; see {node.log}")

    def stop(self, node: NodeProcess, grace_s: float = 10.0) -> int | None:
        """SIGINT, SIGTERM after ``grace_s``, SIGKILL after as long again; returns the exit code."""
        p = node.process
        if p is None:
            return None
        for sig in (signal.SIGINT, signal.SIGTERM, signal.SIGKILL):
            if p.poll() is not None:
                break
            os.killpg(p.pid, sig) if sig is signal.SIGKILL else p.send_signal(sig)
            try:
                p.wait(grace_s)
            except subprocess.TimeoutExpired:
                continue
        return p.returncode

    def stop_all(self) -> None:
        for node in reversed(self.nodes):
            self.stop(node)
