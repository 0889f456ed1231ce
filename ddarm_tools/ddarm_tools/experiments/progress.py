"""Progress of experiment runs for a person watching: a line redrawn in place on a terminal, plain
lines (at most one per ``line_period_s``) anywhere else, and an estimate of the time left.

    [7/43] coupling_m1base_95_5hz: 1.4 of 2 s simulated, 18 s wall, about 35 min left
    [7/43] coupling_m1base_95_5hz: 2 s simulated in 25 s wall, about 35 min left

The estimate scales the simulated seconds still to run by the wall seconds per simulated second
measured so far (start-up and analysis included), so it improves as the runs go.
"""
from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import TextIO


def _duration(seconds: float) -> str:
    if seconds < 90:
        return f"{seconds:.0f} s"
    if seconds < 5400:
        return f"{seconds / 60:.0f} min"
    return f"{seconds / 3600:.1f} h"


@dataclass
class ProgressReport:
    """``start`` each experiment, ``update`` while it runs, ``done`` when it ends."""
    stream: TextIO
    total: int = 1
    total_simulated_s: float = 0.0
    line_period_s: float = 10.0
    tty: bool | None = None
    _index: int = 0
    _name: str = ""
    _length_s: float = 0.0
    _started: float = 0.0
    _done_simulated_s: float = 0.0
    _done_wall_s: float = 0.0
    _last_line: float = field(default=-1e9)

    def __post_init__(self) -> None:
        if self.tty is None:
            self.tty = bool(getattr(self.stream, "isatty", lambda: False)())

    def _left_s(self, simulated_s: float, wall_s: float) -> float | None:
        spent_sim = self._done_simulated_s + simulated_s
        if spent_sim <= 0.0:
            return None
        rate = (self._done_wall_s + wall_s) / spent_sim
        return max(0.0, self.total_simulated_s - spent_sim) * rate

    def _tail(self, simulated_s: float, wall_s: float) -> str:
        left = self._left_s(simulated_s, wall_s)
        return "" if left is None or left <= 0.0 else f", about {_duration(left)} left"

    def _emit(self, text: str, final: bool) -> None:
        if self.tty:
            self.stream.write("\r" + text + "\x1b[K" + ("\n" if final else ""))
        else:
            self.stream.write(text + "\n")
        self.stream.flush()

    def start(self, index: int, name: str, simulated_s: float) -> None:
        self._index, self._name, self._length_s = index, name, simulated_s
        self._started = time.monotonic()
        self._last_line = time.monotonic()
        self._emit(f"[{index}/{self.total}] {name}: {simulated_s:g} s to simulate", final=not self.tty)

    def update(self, simulated_s: float, wall_s: float) -> None:
        now = time.monotonic()
        if not self.tty and now - self._last_line < self.line_period_s:
            return
        self._last_line = now
        self._emit(f"[{self._index}/{self.total}] {self._name}: {simulated_s:.4g} of {self._length_s:g} s simulated, "
                   f"{wall_s:.0f} s wall{self._tail(simulated_s, wall_s)}", final=False)

    def done(self, ok: bool = True, reason: str = "") -> float:
        """Close the current experiment; returns its wall time (s)."""
        wall_s = time.monotonic() - self._started
        self._done_simulated_s += self._length_s
        self._done_wall_s += wall_s
        head = f"[{self._index}/{self.total}] {self._name}: "
        if ok:
            text = head + f"{self._length_s:g} s simulated in {wall_s:.0f} s wall{self._tail(0.0, 0.0)}"
        else:
            text = head + f"FAILED after {wall_s:.0f} s wall: {reason}{self._tail(0.0, 0.0)}"
        self._emit(text, final=True)
        return wall_s
