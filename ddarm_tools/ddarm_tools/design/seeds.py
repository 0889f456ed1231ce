"""Seed-vs-ours comparison table, driven by a YAML file of seed values.

Each row of the file (``rows:`` list) has ``id``, ``quantity``, ``unit``, ``seed_value``,
``resolution`` (the printed last digit, e.g. 0.1 for "24.4"), ``source`` (seed and section) and
optionally ``seed_consistent: false`` with a ``note`` when SOURCES §3 shows the seed value
cannot follow from the seed's own data. A value is *reproduced* when it is within one unit of
the last printed digit, |ours - seed| <= resolution (plus 1e-9 relative for binary rounding of
the decimals): the seeds both round and truncate (KD print 3.166 as 3.17 but 4.1256 as 4.12),
and Table 3 doubles already-rounded values.
"""
from __future__ import annotations

import csv
import math
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path

import yaml

from .errors import DesignInputError
from .report import cell

CSV_COLUMNS = ("quantity", "unit", "seed_value", "ours", "error_pct", "verdict", "source")


@dataclass(frozen=True)
class SeedValue:
    id: str
    quantity: str
    unit: str
    seed_value: float
    resolution: float
    source: str
    seed_consistent: bool = True
    note: str = ""


def load_seed_values(path: str | Path) -> list[SeedValue]:
    """Rows of a seed-value file; a malformed file or row raises DesignInputError naming it."""
    path = Path(path)
    try:
        data = yaml.safe_load(path.read_text())
    except (OSError, yaml.YAMLError) as exc:
        raise DesignInputError(f"{path}: cannot read seed values: {exc}") from exc
    if not isinstance(data, dict) or not isinstance(data.get("rows"), list):
        raise DesignInputError(f"{path}: expected a mapping with a 'rows' list")
    rows, seen = [], set()
    for i, row in enumerate(data["rows"]):
        where = f"{path}: rows[{i}]"
        if not isinstance(row, dict):
            raise DesignInputError(f"{where}: must be a mapping")
        unknown = set(row) - {f for f in SeedValue.__dataclass_fields__}
        if unknown:
            raise DesignInputError(f"{where}: unknown fields {sorted(unknown)}")
        try:
            value = SeedValue(**row)
        except TypeError as exc:
            raise DesignInputError(f"{where}: {exc}") from exc
        for field in ("seed_value", "resolution"):
            number = getattr(value, field)
            if isinstance(number, bool) or not isinstance(number, (int, float)) or not math.isfinite(number):
                raise DesignInputError(f"{where}: {field} must be a finite number, got {number!r}")
        if value.resolution <= 0:
            raise DesignInputError(f"{where}: resolution must be > 0, got {value.resolution}")
        if value.id in seen:
            raise DesignInputError(f"{where}: duplicate id {value.id!r}")
        seen.add(value.id)
        rows.append(value)
    return rows


@dataclass(frozen=True)
class Comparison:
    seed: SeedValue
    ours: float
    note: str
    failed: bool = False
    """No value: the run that measures this row failed (``note`` says why)."""

    @property
    def error_pct(self) -> float:
        return 100.0 * (self.ours - self.seed.seed_value) / abs(self.seed.seed_value)

    @property
    def reproduced(self) -> bool:
        slack = self.seed.resolution + 1e-9 * abs(self.seed.seed_value)
        return abs(self.ours - self.seed.seed_value) <= slack

    @property
    def verdict(self) -> str:
        if self.failed:
            return "failed"
        if self.reproduced:
            return "reproduced"
        if not self.seed.seed_consistent:
            return "seed inconsistent"
        return "MISMATCH"


def compare(seeds: list[SeedValue], ours: Mapping[str, tuple[float, str]]) -> list[Comparison]:
    """Pair every seed row with our (value, note); a row without a computed value is an error."""
    missing = [s.id for s in seeds if s.id not in ours]
    if missing:
        raise DesignInputError(f"no computed value for seed rows {missing}")
    return [Comparison(s, float(ours[s.id][0]), ours[s.id][1]) for s in seeds]


def format_value(value: float) -> str:
    """A table cell for a value: 4 significant digits, or — for none."""
    if not math.isfinite(value):
        return "—"
    return f"{value:.4g}" if abs(value) < 1e4 else f"{value:.0f}"


def _pct(value: float, spec: str) -> str:
    return format(value, spec) if math.isfinite(value) else "—"


def write_table_csv(path: Path, columns: tuple[str, ...], rows: list[list[str]]) -> None:
    with open(path, "w", newline="") as handle:
        writer = csv.writer(handle)
        writer.writerow(columns)
        writer.writerows(rows)


def write_csv(rows: list[Comparison], path: Path) -> None:
    write_table_csv(path, CSV_COLUMNS, [[r.seed.quantity, r.seed.unit, repr(r.seed.seed_value), format_value(r.ours),
                                         _pct(r.error_pct, ".2f"), r.verdict, r.seed.source] for r in rows])


def footnoted_table(header: list[str], rows: list[tuple[list[str], str]]) -> str:
    """A Markdown table whose rows are (cells, note): a non-empty note becomes a numbered footnote
    marked on the row's first cell."""
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    notes = []
    for cells, note in rows:
        first = cells[0]
        if note:
            notes.append(note)
            first = f"{first} [{len(notes)}]"
        lines.append("| " + " | ".join([first, *cells[1:]]) + " |")
    lines.append("")
    lines += [f"[{i}] {n}" for i, n in enumerate(notes, 1)]
    return "\n".join(lines) + "\n"


def markdown_table(rows: list[Comparison]) -> str:
    return footnoted_table(
        ["quantity", "unit", "seed", "ours", "error %", "verdict", "source"],
        [([cell(r.seed.quantity), r.seed.unit, f"{r.seed.seed_value:g}", format_value(r.ours),
           _pct(r.error_pct, "+.2f"), r.verdict, r.seed.source], " ".join(t for t in (r.seed.note, r.note) if t))
         for r in rows])


def load_seed_inputs(path: str | Path) -> dict:
    """The optional ``inputs`` mapping of a seed-value file: id -> printed value (not compared)."""
    path = Path(path)
    try:
        data = yaml.safe_load(path.read_text()) or {}
    except (OSError, yaml.YAMLError) as exc:
        raise DesignInputError(f"{path}: cannot read seed inputs: {exc}") from exc
    inputs = data.get("inputs", {}) if isinstance(data, dict) else None
    if not isinstance(inputs, dict) or not all(isinstance(v, dict) and "value" in v for v in inputs.values()):
        raise DesignInputError(f"{path}: 'inputs' must map ids to {{value: ..., source: ...}}")
    return {k: v["value"] for k, v in inputs.items()}
