"""Where the package's parameter files live, in a source checkout and after colcon install."""
from __future__ import annotations

from pathlib import Path


def config_dir() -> Path:
    """Directory holding the arm parameter sets and the motor catalogue."""
    source_tree = Path(__file__).resolve().parents[1] / "config"
    if source_tree.is_dir():
        return source_tree
    try:
        from ament_index_python.packages import get_package_share_directory
    except ImportError as exc:  # pragma: no cover - only without ament and outside the source tree
        raise FileNotFoundError("ddarm_description config not found: not in a source tree "
                                "and ament_index_python is unavailable") from exc
    return Path(get_package_share_directory("ddarm_description")) / "config"
