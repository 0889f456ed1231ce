"""Timing of the design commands on their default grids; prints `name: value unit` lines.

Run: PYTHONPATH=ddarm_description:ddarm_tools python bench/design_bench.py
"""
from __future__ import annotations

import contextlib
import io
import tempfile
import time
from pathlib import Path

from ddarm_tools.design.cli import main

COMMANDS = ("power", "decoupling", "accel-sets", "sizing", "reproduce")


def bench() -> None:
    with tempfile.TemporaryDirectory() as tmp:
        for command in COMMANDS:
            start = time.perf_counter()
            with contextlib.redirect_stdout(io.StringIO()):
                status = main([command, "--out", str(Path(tmp) / command)])
            if status != 0:
                raise SystemExit(f"{command} failed")
            print(f"{command}: {time.perf_counter() - start:.3f} s")


if __name__ == "__main__":
    bench()
