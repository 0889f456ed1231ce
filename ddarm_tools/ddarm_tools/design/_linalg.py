"""Small guarded linear-algebra helpers shared by the design modules."""
from __future__ import annotations

import numpy as np

from .errors import DesignInputError, SingularConfigurationError

CONDITION_LIMIT = 1e10
"""Beyond this 2-norm condition number a matrix is treated as singular: its inverse would carry
fewer than ~6 significant digits in double precision, too few for the reported 3-4 digit values."""


def checked_inverse(matrix: np.ndarray, what: str, where: str) -> np.ndarray:
    """Inverse of ``matrix``, or SingularConfigurationError naming ``what`` and ``where``."""
    matrix = np.asarray(matrix, dtype=float)
    if not np.all(np.isfinite(matrix)):
        raise SingularConfigurationError(f"{what} at {where} has non-finite entries")
    cond = np.linalg.cond(matrix)
    if not np.isfinite(cond) or cond > CONDITION_LIMIT:
        raise SingularConfigurationError(
            f"{what} is singular at {where} (condition number {cond:.3g} > {CONDITION_LIMIT:.0e})")
    return np.linalg.inv(matrix)


def positive_vector(values, n: int, name: str) -> np.ndarray:
    """``values`` as an (n,) array of finite numbers > 0 (a scalar is broadcast)."""
    arr = np.asarray(values, dtype=float)
    if arr.ndim == 0:
        arr = np.full(n, float(arr))
    if arr.shape != (n,):
        raise DesignInputError(f"{name} must have {n} entries, got {arr.shape[0] if arr.ndim else 1}")
    if not np.all(np.isfinite(arr)) or np.any(arr <= 0.0):
        raise DesignInputError(f"{name} must be finite and > 0, got {arr.tolist()}")
    return arr


def fmt_q(q) -> str:
    """A configuration in degrees, for error messages."""
    return "q = (" + ", ".join(f"{v:.4g}°" for v in np.degrees(np.asarray(q, dtype=float))) + ")"
