"""A rosbag2-layout MCAP bag writer over raw CDR bytes (no rclpy).

``<bag_dir>/<name>_0.mcap`` (profile ``ros2``, ``ros2msg`` schemas, ``cdr`` channels, chunked and
compressed, message indexes and summary) plus ``metadata.yaml``, as ``ros2 bag record`` lays it out.
Messages are written as received (the serialized bytes), which is what makes this fast: no
deserialisation, one ``mcap`` call per message.
"""
from __future__ import annotations

import io
import os
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

from mcap.writer import CompressionType, Writer

from .errors import BagError
from .metadata import BagMetadata, TopicSpec, dump_qos_profiles
from .msgdef import ros2msg_definition

COMPRESSIONS = {"zstd": CompressionType.ZSTD, "lz4": CompressionType.LZ4, "none": CompressionType.NONE}
MIN_CHUNK_SIZE_BYTES = 1024
LIBRARY = "ddarm_tools.bag"


@dataclass(frozen=True)
class WriterOptions:
    """Storage options.

    ``chunk_size_bytes``: uncompressed bytes a chunk collects before it is compressed and written
    (a SIGKILL loses at most the chunk in progress). ``compression``: zstd, lz4 or none.
    """

    chunk_size_bytes: int = 1024 * 1024
    compression: str = "zstd"

    def __post_init__(self) -> None:
        if self.compression not in COMPRESSIONS:
            raise BagError(f"compression must be one of {sorted(COMPRESSIONS)}, got {self.compression!r}")
        if self.chunk_size_bytes < MIN_CHUNK_SIZE_BYTES:
            raise BagError(f"chunk_size_bytes must be >= {MIN_CHUNK_SIZE_BYTES}, got {self.chunk_size_bytes}")


class BagWriter:
    """Writes one bag directory; ``add_topic`` then ``write`` per message, ``close`` to finalise.

    ``definition_source`` maps a type name to its ros2msg text (default: the installed .msg files).
    """

    def __init__(self, bag_dir: Path, options: WriterOptions = WriterOptions(), ros_distro: str = "jazzy",
                 definition_source: Callable[[str], str] = ros2msg_definition) -> None:
        self.bag_dir = Path(bag_dir)
        if self.bag_dir.exists():
            raise BagError(f"bag directory already exists: {self.bag_dir}")
        self.file_name = f"{self.bag_dir.name}_0.mcap"
        try:
            self.bag_dir.mkdir(parents=True)
            # Unbuffered file under a 1-byte BufferedWriter (mcap wraps raw files in an 8 KiB
            # buffer): every finished chunk reaches the kernel at once, so a SIGKILL cannot strand
            # small compressed chunks in a user-space buffer.
            self._file = io.BufferedWriter(io.FileIO(self.bag_dir / self.file_name, "wb"), buffer_size=1)
        except OSError as err:
            raise BagError(f"cannot create bag {self.bag_dir}: {err.strerror}") from None
        self._mcap = Writer(self._file, chunk_size=options.chunk_size_bytes,
                            compression=COMPRESSIONS[options.compression])
        self._mcap.start(profile="ros2", library=LIBRARY)
        self._ros_distro = ros_distro
        self._definitions = definition_source
        self._schemas: dict[str, int] = {}
        self._topics: dict[int, TopicSpec] = {}
        self._counts: dict[int, int] = {}
        self._first_ns: int | None = None
        self._last_ns = 0
        self._closed = False

    @property
    def path(self) -> Path:
        """The MCAP file."""
        return self.bag_dir / self.file_name

    def add_topic(self, spec: TopicSpec, definition: str | None = None) -> int:
        """Register a topic (and its type's schema once); returns the channel id for ``write``."""
        if any(t.name == spec.name for t in self._topics.values()):
            raise BagError(f"topic {spec.name} is already in the bag")
        schema_id = self._schemas.get(spec.type)
        if schema_id is None:
            text = definition if definition is not None else self._definitions(spec.type)
            schema_id = self._mcap.register_schema(spec.type, "ros2msg", text.encode("utf-8"))
            self._schemas[spec.type] = schema_id
        channel_id = self._mcap.register_channel(
            spec.name, spec.serialization_format, schema_id,
            {"offered_qos_profiles": dump_qos_profiles(spec.offered_qos_profiles),
             "topic_type_hash": spec.type_description_hash})
        self._topics[channel_id] = spec
        self._counts[channel_id] = 0
        return channel_id

    def write(self, channel_id: int, data: bytes, log_time_ns: int, publish_time_ns: int | None = None,
              sequence: int = 0) -> None:
        """Append one serialized message; times in ns since the epoch (publish defaults to log)."""
        self._mcap.add_message(channel_id, log_time_ns, data,
                               log_time_ns if publish_time_ns is None else publish_time_ns, sequence)
        self._counts[channel_id] += 1
        if self._first_ns is None or log_time_ns < self._first_ns:
            self._first_ns = log_time_ns
        if log_time_ns > self._last_ns:
            self._last_ns = log_time_ns

    def counts(self) -> dict[str, int]:
        """Messages written per topic name."""
        return {self._topics[cid].name: n for cid, n in self._counts.items()}

    def metadata(self) -> BagMetadata:
        """The bag's metadata as of now."""
        start = self._first_ns or 0
        return BagMetadata(self.file_name, [(self._topics[cid], n) for cid, n in self._counts.items()],
                           start, max(0, self._last_ns - start) if self._first_ns is not None else 0,
                           self._ros_distro)

    def close(self) -> BagMetadata:
        """Finish the MCAP file (last chunk, indexes, summary, ``rosbag2`` metadata record) and
        write ``metadata.yaml``. Idempotent."""
        meta = self.metadata()
        if self._closed:
            return meta
        self._closed = True
        try:
            self._mcap.add_metadata("rosbag2", {"serialized_metadata": meta.info_yaml()})
            self._mcap.finish()
            self._file.flush()
            os.fsync(self._file.fileno())
            self._file.close()
            meta.write(self.bag_dir)
        except OSError as err:
            raise BagError(f"cannot finalise bag {self.bag_dir}: {err.strerror}") from None
        return meta
