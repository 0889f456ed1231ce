"""Declared parameters: every node's parameters are the fields of one frozen dataclass, each with
type, default, unit, range and description, declared once.

The table feeds three consumers: ``validate()`` (refuses a bad value with a reason), the node's
ROS parameter declarations (``ros_parameters``) and the docs' parameter tables
(``parameter_table_markdown``), so code, ROS and docs cannot drift apart. Pure Python.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field, fields, replace
from typing import Any, TypeVar

T = TypeVar("T")

_TYPES = {"str": str, "float": float, "int": int, "bool": bool,
          "tuple[float, ...]": tuple[float, ...], "tuple[str, ...]": tuple[str, ...]}


@dataclass(frozen=True)
class ParameterSpec:
    """One declared parameter. ``minimum``/``maximum`` are inclusive unless ``minimum_open``;
    for arrays they bound every element, and ``length`` (if set) fixes the array length."""
    name: str
    type: Any
    default: Any
    unit: str
    description: str
    minimum: float | None = None
    maximum: float | None = None
    minimum_open: bool = False
    choices: tuple[str, ...] = ()
    length: int | None = None
    read_only: bool = False

    @property
    def is_array(self) -> bool:
        return self.type in (tuple[float, ...], tuple[str, ...])

    @property
    def element_type(self) -> type:
        return {tuple[float, ...]: float, tuple[str, ...]: str}.get(self.type, self.type)

    @property
    def type_name(self) -> str:
        return {tuple[float, ...]: "float[]", tuple[str, ...]: "string[]"}.get(self.type, self.type.__name__)

    def range_text(self) -> str:
        if self.choices:
            return " \\| ".join(self.choices)
        length = f" × {self.length}" if self.length else ""
        if self.minimum is None and self.maximum is None:
            return "—" + length if not length else length.strip(" ×") + " values"
        lo = "(" if self.minimum_open else "["
        return f"{lo}{_fmt(self.minimum)}, {_fmt(self.maximum)}]{length}"

    def check(self, value: Any) -> str | None:
        """Reason why ``value`` is not acceptable, or None."""
        if self.is_array:
            if not isinstance(value, (list, tuple)):
                return f"{self.name} must be an array, got {value!r}"
            if self.length is not None and len(value) != self.length:
                return f"{self.name} must have {self.length} elements, got {len(value)}"
            for item in value:
                reason = self._check_scalar(item, self.element_type)
                if reason:
                    return reason
            return None
        return self._check_scalar(value, self.type)

    def _check_scalar(self, value: Any, kind: type) -> str | None:
        if kind is bool:
            return None if isinstance(value, bool) else f"{self.name} must be a bool, got {value!r}"
        if kind is str:
            if not isinstance(value, str) or (not value and not self.is_array):
                return f"{self.name} must be a non-empty string, got {value!r}"
            if self.choices and value not in self.choices:
                return f"{self.name} must be one of {', '.join(self.choices)}; got {value!r}"
            return None
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            return f"{self.name} must be a number, got {value!r}"
        if kind is int and not isinstance(value, int):
            return f"{self.name} must be an integer, got {value!r}"
        if not math.isfinite(value):
            return f"{self.name} must be finite, got {value}"
        unit = f" {self.unit}" if self.unit else ""
        if self.minimum is not None:
            if self.minimum_open and value <= self.minimum:
                return f"{self.name} must be > {_fmt(self.minimum)}{unit}, got {value}"
            if not self.minimum_open and value < self.minimum:
                return f"{self.name} must be >= {_fmt(self.minimum)}{unit}, got {value}"
        if self.maximum is not None and value > self.maximum:
            return f"{self.name} must be <= {_fmt(self.maximum)}{unit}, got {value}"
        return None


def _fmt(x: float | None) -> str:
    return "∞" if x is None else f"{x:g}"


def declared(default: Any, unit: str, description: str, minimum: float | None = None,
             maximum: float | None = None, *, minimum_open: bool = False, choices: tuple[str, ...] = (),
             length: int | None = None, read_only: bool = False):
    """A dataclass field carrying its parameter declaration. ``read_only``: fixed at start-up."""
    return field(default=default, metadata={
        "unit": unit, "description": description, "minimum": minimum, "maximum": maximum,
        "minimum_open": minimum_open, "choices": choices, "length": length, "read_only": read_only})


def parameter_specs(cls: type) -> tuple[ParameterSpec, ...]:
    """The declarative table of a parameter dataclass, in declaration order."""
    out = []
    for f in fields(cls):
        m = f.metadata
        # annotations are strings under `from __future__ import annotations`, types otherwise
        kind = _TYPES.get(f.type) if isinstance(f.type, str) else (f.type if f.type in _TYPES.values() else None)
        if kind is None:
            raise TypeError(f"{cls.__name__}.{f.name}: unsupported parameter type {f.type!r}")
        out.append(ParameterSpec(f.name, kind, f.default, m["unit"], m["description"], m["minimum"], m["maximum"],
                                 m["minimum_open"], m["choices"], m.get("length"), m.get("read_only", False)))
    return tuple(out)


def check_fields(values: Any) -> str | None:
    """The first reason a field of a parameter dataclass instance is out of its declaration."""
    for spec in parameter_specs(type(values)):
        reason = spec.check(getattr(values, spec.name))
        if reason:
            return reason
    return None


def with_changes(values: T, **changes: Any) -> T:
    """A copy with some fields changed; arrays are stored as tuples."""
    names = {s.name for s in parameter_specs(type(values))}
    unknown = sorted(set(changes) - names)
    if unknown:
        raise KeyError(f"unknown parameter {unknown[0]!r}")
    return replace(values, **{k: tuple(v) if isinstance(v, list) else v for k, v in changes.items()})


def parameter_table_markdown(cls: type, exclude: type | None = None) -> str:
    """The Markdown parameter table of a parameter dataclass, generated from its declarations;
    ``exclude``: a base class whose fields are documented elsewhere (a node's own table)."""
    rows = ["| parameter | type | default | unit | range | description |",
            "|---|---|---|---|---|---|"]
    inherited = {s.name for s in parameter_specs(exclude)} if exclude is not None else set()
    for s in parameter_specs(cls):
        if s.name in inherited:
            continue
        if s.type is bool:
            default = str(s.default).lower()
        elif s.is_array:
            default = "[" + ", ".join(f"{v:g}" if isinstance(v, float) else str(v) for v in s.default) + "]"
        else:
            default = f"{s.default}"
        description = s.description + (" (read-only after start-up)" if s.read_only else "")
        rows.append(f"| `{s.name}` | {s.type_name} | {default} | {s.unit or '—'} | "
                    f"{s.range_text()} | {description} |")
    return "\n".join(rows) + "\n"
