"""ros2msg schema text of a message type, assembled from the installed ``.msg`` files.

The layout is the one rosbag2 writes into MCAP schemas (``rosbag2_cpp`` local message definition
source, documented in rosbag2 ``docs/message_definition_encoding.md``): the root ``.msg`` file
verbatim, then each dependency once, depth first, dependencies of one file in sorted order, each
preceded by a line of 80 ``=`` and a line ``MSG: <pkg>/<Type>`` (the name as the field declares it).
"""
from __future__ import annotations

import functools
import os
import re
import sys
from pathlib import Path

from .errors import BagError

DELIMITER = "=" * 80
PRIMITIVE_TYPES = frozenset({
    "bool", "byte", "char", "float32", "float64", "int8", "uint8", "int16", "uint16",
    "int32", "uint32", "int64", "uint64", "string", "wstring"})
# "<pkg>/<Type>" or "<pkg>/msg/<Type>" (the graph and schema names use the long form).
_TYPE_NAME = re.compile(r"^([A-Za-z][A-Za-z0-9_]*)/(?:msg/)?([A-Za-z][A-Za-z0-9_]*)$")


def split_type_name(type_name: str) -> tuple[str, str]:
    """``sensor_msgs/msg/JointState`` or ``sensor_msgs/JointState`` → (package, type)."""
    match = _TYPE_NAME.match(type_name)
    if match is None:
        raise BagError(f"not a message type name: {type_name!r} (expected pkg/msg/Type)")
    return match.group(1), match.group(2)


def _share_roots() -> list[Path]:
    """Install prefixes to search, in ament order, then this interpreter's prefix.

    The ROS wheels install ``share/<pkg>/msg`` under the venv prefix, which is not on
    ``AMENT_PREFIX_PATH`` when only the colcon workspace is sourced, hence the fallback.
    """
    prefixes = [p for p in os.environ.get("AMENT_PREFIX_PATH", "").split(os.pathsep) if p]
    prefixes.append(sys.prefix)
    return [Path(p) / "share" for p in prefixes]


@functools.cache
def msg_file_text(package: str, type_: str) -> str:
    """Contents of ``share/<package>/msg/<type_>.msg`` from the first prefix that has it."""
    for root in _share_roots():
        path = root / package / "msg" / f"{type_}.msg"
        if path.is_file():
            return path.read_text(encoding="utf-8")
    raise BagError(f"no .msg definition for {package}/msg/{type_} under {[str(r) for r in _share_roots()]}")


def field_dependencies(text: str, package: str) -> list[str]:
    """Non-primitive field types of a ``.msg`` text as ``pkg/Type``, sorted, without duplicates."""
    deps: set[str] = set()
    for line in text.splitlines():
        line = line.split("#", 1)[0].strip()
        if not line:
            continue
        # First token is the type; drop an array suffix ("[]", "[3]", "[<=5]") and a string bound.
        base = re.split(r"[\[<]", line.split()[0], maxsplit=1)[0]
        if base in PRIMITIVE_TYPES:
            continue
        deps.add(base if "/" in base else f"{package}/{base}")
    return sorted(deps)


@functools.cache
def ros2msg_definition(type_name: str) -> str:
    """The complete ros2msg definition of ``type_name`` (e.g. ``sensor_msgs/msg/JointState``)."""
    seen: set[tuple[str, str]] = set()

    def expand(package: str, type_: str) -> str:
        text = msg_file_text(package, type_)
        parts = [text]
        for dep in field_dependencies(text, package):
            key = split_type_name(dep)
            if key not in seen:
                seen.add(key)
                parts.append(f"\n{DELIMITER}\nMSG: {dep}\n{expand(*key)}")
        return "".join(parts)

    return expand(*split_type_name(type_name))
