"""The one error type of the bag core: its message names the file or value that is wrong."""
from __future__ import annotations


class BagError(RuntimeError):
    """A bag cannot be written, read or recovered; ``str(err)`` is a one-line user message."""
