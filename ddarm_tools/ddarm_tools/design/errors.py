"""Errors of the design analysis: one ValueError subclass per kind of bad input."""
from __future__ import annotations


class DesignInputError(ValueError):
    """An input to the design analysis is invalid (limits, grids, options, files)."""


class SingularConfigurationError(DesignInputError):
    """The configuration is (numerically) singular: J or D cannot be inverted there."""
