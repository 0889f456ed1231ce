"""The one error type of the arm model: it names the file and the field at fault."""
from __future__ import annotations


class ParameterError(ValueError):
    """A parameter file or value is invalid.

    ``source`` is the file (or ``"<dict>"`` for in-memory data) and ``field`` the dotted path of
    the offending entry, so that one message tells the user exactly what to fix.
    """

    def __init__(self, source: str, field: str, problem: str):
        self.source = str(source)
        self.field = field
        self.problem = problem
        super().__init__(f"{self.source}: field '{field}': {problem}")


class UnreachableError(ValueError):
    """An inverse-kinematics target has no solution inside the joint limits."""
