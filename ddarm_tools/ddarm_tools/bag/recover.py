"""Recover a bag whose recorder died (SIGKILL, power loss): no summary, footer or metadata.yaml.

The MCAP file is read record by record from the start. Every chunk that is complete and
decompresses with a matching CRC is kept: its schemas, channels and messages. Reading stops at the
first truncated record (the chunk that was being written); a chunk that is whole but damaged is
skipped and counted. The kept records are written into a new, valid bag (summary, indexes,
metadata.yaml) with the original log/publish times, sequences, QoS and type hashes.
"""
from __future__ import annotations

import struct
from dataclasses import dataclass, field
from pathlib import Path

import zstandard
from mcap.exceptions import McapError
from mcap.records import Channel, Chunk, Message, Schema
from mcap.stream_reader import CRCValidationError, StreamReader, breakup_chunk

from .errors import BagError
from .metadata import TopicSpec, load_qos_profiles
from .writer import BagWriter, WriterOptions


@dataclass
class RecoveryReport:
    """What recovery kept and dropped; ``messages`` per topic of the new bag."""

    source: Path
    bag_dir: Path
    messages: dict[str, int] = field(default_factory=dict)
    chunks_kept: int = 0
    chunks_damaged: int = 0
    truncated: bool = False

    @property
    def message_count(self) -> int:
        return sum(self.messages.values())


def find_mcap(source: Path) -> Path:
    """The MCAP file of ``source``: the file itself or the single ``*.mcap`` in a bag directory."""
    if source.is_file():
        return source
    if source.is_dir():
        files = sorted(source.glob("*.mcap"))
        if len(files) == 1:
            return files[0]
        raise BagError(f"{source} holds {len(files)} .mcap files; pass the file to recover")
    raise BagError(f"no such bag or file: {source}")


class _Rebuilder:
    """Carries schemas and channels of the damaged file over to the new bag on first use."""

    def __init__(self, writer: BagWriter) -> None:
        self.writer = writer
        self.schemas: dict[int, Schema] = {}
        self.channels: dict[int, Channel] = {}
        self.new_channel: dict[int, int] = {}

    def add(self, record: object) -> None:
        if isinstance(record, Schema):
            self.schemas[record.id] = record
        elif isinstance(record, Channel):
            self.channels[record.id] = record
        elif isinstance(record, Message):
            cid = self.new_channel.get(record.channel_id)
            if cid is None:
                cid = self._register(record.channel_id)
            self.writer.write(cid, record.data, record.log_time, record.publish_time, record.sequence)

    def _register(self, old_id: int) -> int:
        channel = self.channels.get(old_id)
        schema = self.schemas.get(channel.schema_id) if channel else None
        if channel is None or schema is None:
            raise BagError(f"message on channel {old_id} before its channel/schema record: not a bag this tool wrote")
        spec = TopicSpec(channel.topic, schema.name,
                         load_qos_profiles(channel.metadata.get("offered_qos_profiles", "")),
                         channel.metadata.get("topic_type_hash", ""), channel.message_encoding)
        cid = self.writer.add_topic(spec, definition=schema.data.decode("utf-8"))
        self.new_channel[old_id] = cid
        return cid


def recover_bag(source: Path, bag_dir: Path, options: WriterOptions = WriterOptions()) -> RecoveryReport:
    """Write the recoverable content of ``source`` (bag dir or .mcap) as a new bag at ``bag_dir``."""
    mcap_path = find_mcap(Path(source))
    report = RecoveryReport(mcap_path, Path(bag_dir))
    try:
        f = open(mcap_path, "rb")
    except OSError as err:
        raise BagError(f"cannot read {mcap_path}: {err.strerror}") from None
    with f:
        reader = StreamReader(f, emit_chunks=True)
        records = reader.records
        try:
            first = next(records)
        except (McapError, struct.error, StopIteration):
            raise BagError(f"{mcap_path} is not an MCAP file (bad magic or header)") from None
        writer = BagWriter(Path(bag_dir), options)
        rebuilder = _Rebuilder(writer)
        rebuilder.add(first)
        try:
            for record in records:
                if isinstance(record, Chunk):
                    try:
                        inner = breakup_chunk(record, validate_crc=True)
                    # A whole chunk with corrupt content: zstandard raises ZstdError, lz4 RuntimeError.
                    except (CRCValidationError, McapError, struct.error, zstandard.ZstdError, RuntimeError):
                        report.chunks_damaged += 1
                        continue
                    for r in inner:
                        rebuilder.add(r)
                    report.chunks_kept += 1
                else:
                    rebuilder.add(record)
            # StreamReader stops after the footer: the file was complete.
        except (McapError, struct.error, EOFError):
            report.truncated = True
        finally:
            writer.close()
    report.messages = writer.counts()
    return report
