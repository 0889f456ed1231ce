"""Typed access to nested YAML mappings with errors that name the file and field."""
from __future__ import annotations

import math
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import yaml

from .errors import ParameterError


def load_yaml(path: Path, error_type: type[ParameterError] = ParameterError) -> dict:
    """Read a YAML mapping; a missing file or bad syntax becomes a ``error_type``."""
    try:
        text = Path(path).read_text()
    except OSError as exc:
        raise error_type(str(path), "<file>", f"cannot read: {exc.strerror}") from exc
    try:
        data = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        raise error_type(str(path), "<file>", f"malformed YAML: {exc}") from exc
    if not isinstance(data, dict):
        raise error_type(str(path), "<file>", "top level must be a mapping")
    return data


class Fields:
    """A view of one mapping inside a parameter file, at a dotted ``prefix``."""

    def __init__(self, data: Mapping[str, Any], source: str, prefix: str = "",
                 error_type: type[ParameterError] = ParameterError):
        if not isinstance(data, Mapping):
            raise error_type(source, prefix or "<file>", "must be a mapping")
        self.data = data
        self.source = source
        self.prefix = prefix
        self.error_type = error_type

    def path(self, key: str) -> str:
        return f"{self.prefix}.{key}" if self.prefix else key

    def error(self, key: str, problem: str) -> ParameterError:
        return self.error_type(self.source, self.path(key), problem)

    def has(self, key: str) -> bool:
        return key in self.data

    def raw(self, key: str, default: Any = ...) -> Any:
        if key not in self.data:
            if default is ...:
                raise self.error(key, "missing")
            return default
        return self.data[key]

    def sub(self, key: str) -> Fields:
        return Fields(self.raw(key), self.source, self.path(key), self.error_type)

    def items(self, key: str) -> list[Fields]:
        """A list of mappings at ``key``, each as Fields (``key[i]``)."""
        value = self.raw(key)
        if not isinstance(value, list):
            raise self.error(key, f"must be a list, got {value!r}")
        return [Fields(v, self.source, f"{self.path(key)}[{i}]", self.error_type) for i, v in enumerate(value)]

    def number(self, key: str, default: Any = ..., *, minimum: float | None = None,
               maximum: float | None = None, positive: bool = False,
               nonnegative: bool = False) -> float:
        value = self.raw(key, default)
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise self.error(key, f"must be a number, got {value!r}")
        value = float(value)
        if not math.isfinite(value):
            raise self.error(key, f"must be finite, got {value}")
        if positive and value <= 0.0:
            raise self.error(key, f"must be > 0, got {value}")
        if nonnegative and value < 0.0:
            raise self.error(key, f"must be >= 0, got {value}")
        if minimum is not None and value < minimum:
            raise self.error(key, f"must be >= {minimum}, got {value}")
        if maximum is not None and value > maximum:
            raise self.error(key, f"must be <= {maximum}, got {value}")
        return value

    def integer(self, key: str, default: Any = ..., *, minimum: int | None = None) -> int:
        value = self.raw(key, default)
        if isinstance(value, bool) or not isinstance(value, int):
            raise self.error(key, f"must be an integer, got {value!r}")
        if minimum is not None and value < minimum:
            raise self.error(key, f"must be >= {minimum}, got {value}")
        return value

    def string(self, key: str, default: Any = ..., *, choices: tuple[str, ...] | None = None) -> str:
        value = self.raw(key, default)
        if not isinstance(value, str):
            raise self.error(key, f"must be a string, got {value!r}")
        if choices is not None and value not in choices:
            raise self.error(key, f"must be one of {', '.join(choices)}; got {value!r}")
        return value

    def numbers(self, key: str, length: int, default: Any = ...) -> tuple[float, ...]:
        value = self.raw(key, default)
        if not isinstance(value, (list, tuple)) or len(value) != length:
            raise self.error(key, f"must be a list of {length} numbers, got {value!r}")
        out = []
        for i, item in enumerate(value):
            if isinstance(item, bool) or not isinstance(item, (int, float)) or not math.isfinite(item):
                raise self.error(f"{key}[{i}]", f"must be a finite number, got {item!r}")
            out.append(float(item))
        return tuple(out)

    def unknown_keys(self, allowed: set[str]) -> None:
        extra = sorted(set(self.data) - allowed)
        if extra:
            raise self.error(extra[0], f"unknown field (allowed: {', '.join(sorted(allowed))})")
