"""rosbag2 ``metadata.yaml`` (format version 9, what rosbag2 Jazzy writes) and the QoS records.

Version 9 stores ``offered_qos_profiles`` as a YAML list with policy names in lower case
(``keep_last``, ``reliable``...); the same list, dumped to a YAML string, is the MCAP channel's
``offered_qos_profiles`` metadata. The MCAP chunk compression is storage-internal: rosbag2 then
writes ``compression_format`` and ``compression_mode`` as empty strings (they name rosbag2's own
file/message compression, which a reader would otherwise try to undo).
"""
from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

METADATA_VERSION = 9
STORAGE_IDENTIFIER = "mcap"
METADATA_FILE = "metadata.yaml"
# rmw's RMW_DURATION_INFINITE as rosbag2 serialises it (int64 max nanoseconds as sec/nsec).
INFINITE_SEC, INFINITE_NSEC = 9223372036, 854775807


@dataclass(frozen=True)
class QosDuration:
    """A QoS duration: seconds and nanoseconds (rosbag2's ``{sec, nsec}``)."""

    sec: int = INFINITE_SEC
    nsec: int = INFINITE_NSEC

    def to_dict(self) -> dict[str, int]:
        return {"sec": self.sec, "nsec": self.nsec}


@dataclass(frozen=True)
class QosProfileRecord:
    """One offered QoS profile with policy names as rosbag2 writes them (lower case)."""

    history: str = "keep_last"
    depth: int = 100
    reliability: str = "reliable"
    durability: str = "volatile"
    deadline: QosDuration = QosDuration()
    lifespan: QosDuration = QosDuration()
    liveliness: str = "automatic"
    liveliness_lease_duration: QosDuration = QosDuration()
    avoid_ros_namespace_conventions: bool = False

    def to_dict(self) -> dict[str, Any]:
        return {
            "history": self.history, "depth": self.depth, "reliability": self.reliability,
            "durability": self.durability, "deadline": self.deadline.to_dict(),
            "lifespan": self.lifespan.to_dict(), "liveliness": self.liveliness,
            "liveliness_lease_duration": self.liveliness_lease_duration.to_dict(),
            "avoid_ros_namespace_conventions": self.avoid_ros_namespace_conventions,
        }

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> QosProfileRecord:
        dur = lambda key: QosDuration(int(d[key]["sec"]), int(d[key]["nsec"]))  # noqa: E731
        return cls(str(d["history"]), int(d["depth"]), str(d["reliability"]), str(d["durability"]),
                   dur("deadline"), dur("lifespan"), str(d["liveliness"]), dur("liveliness_lease_duration"),
                   bool(d["avoid_ros_namespace_conventions"]))


def dump_qos_profiles(profiles: tuple[QosProfileRecord, ...]) -> str:
    """The MCAP channel metadata string: the profile list as block YAML."""
    return yaml.safe_dump([p.to_dict() for p in profiles], sort_keys=False).strip() if profiles else ""


def load_qos_profiles(text: str) -> tuple[QosProfileRecord, ...]:
    """Inverse of :func:`dump_qos_profiles` (used by recovery to carry QoS over)."""
    loaded = yaml.safe_load(text) if text else None
    return tuple(QosProfileRecord.from_dict(d) for d in loaded or ())


@dataclass(frozen=True)
class TopicSpec:
    """A recorded topic: name, ``pkg/msg/Type``, the publishers' QoS and the type hash."""

    name: str
    type: str
    offered_qos_profiles: tuple[QosProfileRecord, ...] = ()
    type_description_hash: str = ""
    serialization_format: str = "cdr"


@dataclass
class BagMetadata:
    """What ``metadata.yaml`` describes: one storage file, its topics and message counts.

    Times are receive (log) times in nanoseconds since the Unix epoch.
    """

    file_name: str
    topics: list[tuple[TopicSpec, int]] = field(default_factory=list)
    starting_time_ns: int = 0
    duration_ns: int = 0
    ros_distro: str = "jazzy"
    custom_data: dict[str, str] = field(default_factory=dict)

    @property
    def message_count(self) -> int:
        return sum(count for _, count in self.topics)

    def info_dict(self) -> dict[str, Any]:
        """The ``rosbag2_bagfile_information`` mapping, keys in rosbag2's order."""
        start = {"nanoseconds_since_epoch": self.starting_time_ns}
        duration = {"nanoseconds": self.duration_ns}
        return {
            "version": METADATA_VERSION,
            "storage_identifier": STORAGE_IDENTIFIER,
            "duration": duration,
            "starting_time": start,
            "message_count": self.message_count,
            "topics_with_message_count": [
                {"topic_metadata": {
                    "name": spec.name, "type": spec.type,
                    "serialization_format": spec.serialization_format,
                    "offered_qos_profiles": [p.to_dict() for p in spec.offered_qos_profiles],
                    "type_description_hash": spec.type_description_hash},
                 "message_count": count}
                for spec, count in self.topics],
            "compression_format": "",
            "compression_mode": "",
            "relative_file_paths": [self.file_name],
            "files": [{"path": self.file_name, "starting_time": dict(start), "duration": dict(duration),
                       "message_count": self.message_count}],
            "custom_data": dict(self.custom_data) or None,
            "ros_distro": self.ros_distro,
        }

    def info_yaml(self) -> str:
        """The mapping alone, as rosbag2 stores it in the MCAP ``rosbag2`` metadata record."""
        return yaml.safe_dump(self.info_dict(), sort_keys=False)

    def write(self, bag_dir: Path) -> Path:
        """Write ``<bag_dir>/metadata.yaml`` atomically (temp file, then rename)."""
        path = bag_dir / METADATA_FILE
        tmp = path.with_suffix(".yaml.tmp")
        tmp.write_text(yaml.safe_dump({"rosbag2_bagfile_information": self.info_dict()}, sort_keys=False),
                       encoding="utf-8")
        tmp.replace(path)
        return path
