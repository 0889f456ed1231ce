"""Errors of the bag analysis."""
from __future__ import annotations


class AnalysisInputError(ValueError):
    """A bag, a signal or an option given to the analysis is unusable (the message says why)."""
