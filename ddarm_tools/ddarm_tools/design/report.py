"""Output of a design command: metrics.json, titled PNG plots and a Markdown report."""
from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402  (backend must be chosen first)
import numpy as np  # noqa: E402


def _jsonable(value):
    if isinstance(value, dict):
        return {str(k): _jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_jsonable(v) for v in value]
    if isinstance(value, np.ndarray):
        return _jsonable(value.tolist())
    if isinstance(value, np.generic):
        return value.item()
    return value


@dataclass
class Report:
    """Collects Markdown, figures and metrics for one command; ``write()`` saves them to out_dir."""
    out_dir: Path
    title: str
    lines: list[str] = field(default_factory=list)
    figures: list[str] = field(default_factory=list)
    metrics: dict = field(default_factory=dict)

    def __post_init__(self):
        self.out_dir = Path(self.out_dir)
        self.out_dir.mkdir(parents=True, exist_ok=True)
        self.lines = [f"# {self.title}", ""]

    def text(self, markdown: str) -> None:
        self.lines += [markdown, ""]

    def table(self, headers, rows) -> None:
        self.lines.append("| " + " | ".join(cell(h) for h in headers) + " |")
        self.lines.append("|" + "---|" * len(headers))
        self.lines += ["| " + " | ".join(cell(c) for c in row) + " |" for row in rows]
        self.lines.append("")

    def figure(self, fig, name: str, caption: str) -> None:
        fig.tight_layout()
        fig.savefig(self.out_dir / f"{name}.png", dpi=110)
        plt.close(fig)
        self.figures += [f"![{caption}]({name}.png)", "", f"*{caption}*", ""]

    def write(self) -> Path:
        (self.out_dir / "metrics.json").write_text(json.dumps(_jsonable(self.metrics), indent=2) + "\n")
        path = self.out_dir / "report.md"
        figures = ["## Figures", ""] + self.figures if self.figures else []
        path.write_text("\n".join(self.lines + figures).rstrip() + "\n")
        return path


def new_figure(title: str, xlabel: str, ylabel: str, equal: bool = False):
    fig, ax = plt.subplots(figsize=(7.0, 5.5))
    ax.set_title(title)
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.grid(True, alpha=0.3)
    if equal:
        ax.set_aspect("equal", adjustable="datalim")
    return fig, ax


def cell(value) -> str:
    """Table-cell text: a pipe would end the cell, so it is escaped."""
    return str(value).replace("|", "\\|")


def vec(values, digits: int = 4) -> str:
    """A vector as '[a, b]' with plain floats."""
    return "[" + ", ".join(f"{float(v):.{digits}g}" for v in values) + "]"


def fmt(value, digits: int = 4) -> str:
    """A number for a report table; None reads as 'does not exist'."""
    return "does not exist" if value is None else f"{value:.{digits}g}"
