"""What each thesis row is for, declared before any fit: ``config/thesis_roles.yaml``.

Roles (issue 14, docs/REPRODUCTION.md):

- ``fit``: a parameter of the identified arm is (to be) fixed from this row; accepted within
  ``fit_pct`` percent.
- ``validation``: predicted, never fitted; accepted within ``validation_pct`` percent. The
  closed-loop bandwidths are validations (predicted from the PV fit).
- ``envelope``: a bound the thesis states (``at_most``, in the row's unit), not a value.
- ``design_target``: where we aim to beat the thesis (``at_most``).
- ``seed_inconsistent``: no single physical model meets it together with the others; the row's
  ``determines`` names the calculation in the docs that shows it.

Rows in dB (Table 7-II) are accepted within ``db`` decibels instead of a percentage, whatever
their role. A row of the seed file without a role, or a role for an unknown row, is an error.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import yaml

from ddarm_tools.design.seeds import Comparison

from .definition import ExperimentError

ROLES = ("fit", "validation", "envelope", "design_target", "seed_inconsistent")
BOUNDED_ROLES = ("envelope", "design_target")
ROLES_FILE = "thesis_roles.yaml"


@dataclass(frozen=True)
class Acceptance:
    fit_pct: float
    validation_pct: float
    db: float
    """Accepted difference of a row whose unit is dB, in dB."""


@dataclass(frozen=True)
class RowRole:
    role: str
    determines: str
    """For a fit row, the parameter it fixes; for others, what it checks."""
    at_most: float | None = None
    """The bound of an envelope or design-target row, in the row's unit."""


@dataclass(frozen=True)
class ThesisRow:
    """A seed-vs-ours comparison judged by its declared role."""
    comparison: Comparison
    role: RowRole
    acceptance: Acceptance

    @property
    def seed(self):
        return self.comparison.seed

    @property
    def ours(self) -> float:
        return self.comparison.ours

    @property
    def note(self) -> str:
        return self.comparison.note

    @property
    def failed(self) -> bool:
        return self.comparison.failed

    @property
    def in_db(self) -> bool:
        return self.seed.unit == "dB"

    @property
    def error_pct(self) -> float:
        return self.comparison.error_pct

    @property
    def error_db(self) -> float:
        return self.ours - self.seed.seed_value if self.in_db else math.nan

    @property
    def error_text(self) -> str:
        if not math.isfinite(self.ours):
            return "—"
        return f"{self.error_db:+.1f} dB" if self.in_db else f"{self.error_pct:+.1f} %"

    @property
    def met(self) -> bool | None:
        """Whether the row meets its role's acceptance; None when it has no value or none applies."""
        if self.failed or not math.isfinite(self.ours) or self.role.role == "seed_inconsistent":
            return None
        if self.role.role in BOUNDED_ROLES:
            return self.ours <= self.role.at_most
        return abs(self.error_db if self.in_db else self.error_pct) <= self._band()

    def _band(self) -> float:
        """The accepted difference of a fit or validation row: dB for rows in dB, % otherwise."""
        if self.in_db:
            return self.acceptance.db
        return self.acceptance.fit_pct if self.role.role == "fit" else self.acceptance.validation_pct

    @property
    def verdict(self) -> str:
        if self.failed:
            return "failed"
        if self.role.role == "seed_inconsistent":
            return "seed inconsistent"
        if self.role.role in BOUNDED_ROLES:
            return f"{'meets' if self.met else 'misses'} ≤ {self.role.at_most:g} {self.seed.unit}"
        return f"{'within' if self.met else 'outside'} ±{self._band():g} {'dB' if self.in_db else '%'}"


def _number(value, where: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise ExperimentError(f"{where}: must be a finite number, got {value!r}")
    return float(value)


def load_roles(path: Path, seed_ids: list[str]) -> tuple[dict[str, RowRole], Acceptance]:
    """The roles file, checked against the seed rows: every row has exactly one role."""
    try:
        data = yaml.safe_load(path.read_text())
    except (OSError, yaml.YAMLError) as exc:
        raise ExperimentError(f"{path}: cannot read the row roles: {exc}") from exc
    if not isinstance(data, dict) or set(data) != {"acceptance", "rows"}:
        raise ExperimentError(f"{path}: expected exactly the keys 'acceptance' and 'rows'")
    acc = data["acceptance"]
    if not isinstance(acc, dict) or set(acc) != {"fit_pct", "validation_pct", "db"}:
        raise ExperimentError(f"{path}: acceptance: expected exactly fit_pct, validation_pct, db")
    acceptance = Acceptance(**{k: _number(v, f"{path}: acceptance.{k}") for k, v in acc.items()})
    if min(acceptance.fit_pct, acceptance.validation_pct, acceptance.db) <= 0:
        raise ExperimentError(f"{path}: acceptance bands must be > 0")
    rows = data["rows"]
    if not isinstance(rows, dict):
        raise ExperimentError(f"{path}: rows: must map row ids to {{role, determines}}")
    roles: dict[str, RowRole] = {}
    for row_id, spec in rows.items():
        where = f"{path}: rows.{row_id}"
        if row_id not in seed_ids:
            raise ExperimentError(f"{where}: no such seed row")
        if not isinstance(spec, dict) or not {"role", "determines"} <= set(spec) <= {"role", "determines", "at_most"}:
            raise ExperimentError(f"{where}: expected role, determines and (envelope, design_target) at_most")
        if spec["role"] not in ROLES:
            raise ExperimentError(f"{where}: role {spec['role']!r} is not one of {', '.join(ROLES)}")
        if not isinstance(spec["determines"], str) or not spec["determines"].strip():
            raise ExperimentError(f"{where}: determines must be a non-empty string")
        bounded = spec["role"] in BOUNDED_ROLES
        if bounded != ("at_most" in spec):
            raise ExperimentError(f"{where}: at_most is required for, and only for, {' and '.join(BOUNDED_ROLES)}")
        at_most = _number(spec["at_most"], f"{where}.at_most") if bounded else None
        roles[row_id] = RowRole(spec["role"], spec["determines"].strip(), at_most)
    missing = [s for s in seed_ids if s not in roles]
    if missing:
        raise ExperimentError(f"{path}: no role declared for {', '.join(missing)}")
    return roles, acceptance
