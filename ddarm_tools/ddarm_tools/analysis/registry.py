"""Every ``ddarm-analyze`` analysis, registered once (``@analysis``): its name, title, help, options
and what it runs. The command line (``analysis.cli``) and the experiment definitions (which check
an analysis and its arguments when they are loaded) both take them from here, so a new analysis
is one decorated function (model: dm_control's ``@SUITE.add``).
"""
from __future__ import annotations

import argparse
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

Arguments = Callable[[argparse.ArgumentParser], None]
Runner = Callable[..., Any]
"""``run(ctx, report, arm, args, sig)``: ``sig(text)`` parses a TOPIC:FIELD for the analysed joint."""


@dataclass(frozen=True)
class AnalysisCommand:
    name: str
    title: str
    help: str
    needs_arm: bool
    arguments: Arguments
    run: Runner


ANALYSES: dict[str, AnalysisCommand] = {}


def analysis(name: str, title: str, help: str, *, arm: bool = False,
             arguments: Arguments = lambda parser: None) -> Callable[[Runner], Runner]:
    """Register the decorated ``run`` as the analysis ``name``."""
    def register(run: Runner) -> Runner:
        if name in ANALYSES:
            raise ValueError(f"analysis {name!r} registered twice")
        ANALYSES[name] = AnalysisCommand(name, title, help, arm, arguments, run)
        return run
    return register
