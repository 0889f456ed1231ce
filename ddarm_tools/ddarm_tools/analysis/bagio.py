"""Read a rosbag2 MCAP recording into numpy arrays, one series per topic.

Only the topics asked for are decoded, and only their records are touched: the summary's chunk
and message indexes give each wanted message's offset in its decompressed chunk, and the
records are sliced out with numpy (the Python readers cost ~4 µs per record of *every* topic,
i.e. 2.5 s for a 60 s bag of 11 topics, whatever is asked for). Files without a chunk index
(unchunked, or without a summary) are read with ``mcap``'s stream reader instead.
``sensor_msgs/JointState`` messages of one topic normally share one byte layout (same names,
same array lengths), so they are decoded all at once with numpy views over the CDR bytes; the
layout is taken from the first message and checked against ``mcap_ros2``'s decoder, and any
topic whose messages differ in layout is decoded message by message instead.

Times: JointState series use ``header.stamp`` (the simulation time of the tick,
docs/INTERFACES.md); ``std_msgs/Float64`` has no header, so its series use the log time.
"""
from __future__ import annotations

import re
import struct
import sys
from collections.abc import Callable, Iterable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ddarm_description import topics as T

from .errors import AnalysisInputError

JOINT_STATE = "sensor_msgs/msg/JointState"
FLOAT64 = "std_msgs/msg/Float64"
FIELDS = ("position", "velocity", "effort")
PROGRESS_STEP = 0.1
"""Fraction of the bag's bytes between two progress lines."""

# Topic names of docs/INTERFACES.md, plus those the lead has announced (estimator, commander,
# drive status: position = winding temperature in °C per joint).
JOINT_STATES = T.JOINT_STATES.name
TRUE_JOINT_STATES = T.TRUE_JOINT_STATES.name
TORQUE_ESTIMATES = T.TORQUE_ESTIMATES.name
REFERENCES = T.COMMANDER_REFERENCES.name
DRIVE_STATUS = T.DRIVE_STATUS.name


PHASE_CURRENTS = T.PHASE_CURRENTS.name


def joint_phases(series: JointStateSeries, joint: str, field: str) -> np.ndarray:
    """(n, 3) samples of one joint's three phases in ``/ddarm/phase_currents`` (``field``:
    ``effort`` amperes, ``position`` ADC counts)."""
    return np.stack([series.column(field, name) for name in T.phase_names(joint)], axis=1)


def current_command_topic(joint: str) -> str:
    return T.CURRENT_COMMAND_STAMPED.name_for(joint)


@dataclass(frozen=True)
class JointStateSeries:
    """One JointState topic: ``time_s`` (n,) from the header stamps and one (n, len(names)) array
    per field; a field the messages leave empty has shape (n, 0)."""
    topic: str
    names: tuple[str, ...]
    time_s: np.ndarray
    position: np.ndarray
    velocity: np.ndarray
    effort: np.ndarray

    def column(self, field: str, name: str) -> np.ndarray:
        """The samples of one field for one name, e.g. ``column("position", "joint2")``."""
        if field not in FIELDS:
            raise AnalysisInputError(f"{self.topic}: unknown field {field!r} (JointState has {FIELDS})")
        if name not in self.names:
            raise AnalysisInputError(f"{self.topic} has no entry {name!r} (names: {list(self.names)})")
        values = getattr(self, field)
        if values.shape[1] != len(self.names):
            raise AnalysisInputError(f"{self.topic}: the messages carry no {field} for each name")
        return values[:, self.names.index(name)]


@dataclass(frozen=True)
class ScalarSeries:
    """One std_msgs/Float64 topic: ``time_s`` is the log time (the message has no stamp)."""
    topic: str
    time_s: np.ndarray
    value: np.ndarray


Series = JointStateSeries | ScalarSeries


def bag_files(path: str | Path) -> list[Path]:
    """The .mcap files of a rosbag2 directory (split bags in their index order: name_2 before
    name_10), or the file itself."""
    path = Path(path)
    if path.is_dir():
        files = sorted(path.glob("*.mcap"), key=lambda f: [int(p) if p.isdigit() else p
                                                          for p in re.split(r"(\d+)", f.name)])
        if not files:
            raise AnalysisInputError(f"bag directory {path} holds no .mcap file")
        return files
    if not path.is_file():
        raise AnalysisInputError(f"bag {path} does not exist")
    return [path]


def _progress_printer(label: str, total_bytes: int, enabled: bool | None) -> Callable[[int], None]:
    """A callback taking bytes read so far; prints every PROGRESS_STEP to stderr. ``enabled=None``
    means: only when stderr is a terminal (logs and CI stay clean)."""
    if enabled is None:
        enabled = sys.stderr.isatty()
    if not enabled or total_bytes <= 0:
        return lambda done: None
    state = {"next": PROGRESS_STEP}

    def report(done: int) -> None:
        fraction = done / total_bytes
        if fraction >= state["next"] or done >= total_bytes:
            print(f"reading {label}: {min(100.0, 100.0 * fraction):3.0f} %", file=sys.stderr, flush=True)
            state["next"] = (np.floor(fraction / PROGRESS_STEP) + 1) * PROGRESS_STEP
    return report


@dataclass
class _Raw:
    """Undecoded messages of one topic: blocks of (log times ns, payloads), a payload block being
    a (n, length) uint8 table when its messages have one length, else a list of bytes."""
    schema: object
    blocks: list = field(default_factory=list)

    def add(self, log_time_ns: np.ndarray, payload) -> None:
        self.blocks.append((log_time_ns, payload))

    def merged(self) -> tuple[np.ndarray, np.ndarray | list[bytes]]:
        times = np.concatenate([b[0] for b in self.blocks])
        tables = [b[1] for b in self.blocks]
        if all(isinstance(t, np.ndarray) for t in tables) and len({t.shape[1] for t in tables}) == 1:
            payload = np.concatenate(tables)
        else:
            payload = [bytes(row) for t in tables for row in t]
        order = np.argsort(times, kind="stable")
        return times[order], payload[order] if isinstance(payload, np.ndarray) else [payload[i] for i in order]


def read_bag(path: str | Path, topics: Iterable[str], optional: Iterable[str] = (),
             progress: bool | None = None) -> dict[str, Series]:
    """Decode ``topics`` (each must be present) and ``optional`` topics (absent ones are left out)
    of a bag into series keyed by topic name."""
    files = bag_files(path)
    topics = list(dict.fromkeys(topics))
    optional = [t for t in dict.fromkeys(optional) if t not in topics]
    wanted = set(topics) | set(optional)
    raw: dict[str, _Raw] = {}
    seen: set[str] = set()
    total = sum(f.stat().st_size for f in files)
    report = _progress_printer(str(path), total, progress)
    done = 0
    for file in files:
        try:
            with open(file, "rb") as handle:
                step = lambda position, done=done: report(done + position)  # noqa: E731
                if not _read_indexed(handle, wanted, raw, seen, step):
                    handle.seek(0)
                    _read_stream(handle, wanted, raw, seen, step)
        except AnalysisInputError:
            raise
        except Exception as exc:  # mcap and the decompressors raise many types on a damaged file
            raise AnalysisInputError(f"cannot read {file} as an MCAP bag: {exc}") from exc
        done += file.stat().st_size
    report(total)
    missing = [t for t in topics if t not in seen]
    if missing:
        raise AnalysisInputError(f"bag {path} has no topic {', '.join(missing)} "
                                 f"(topics: {', '.join(sorted(seen)) or 'none'})")
    out: dict[str, Series] = {}
    for topic in topics + optional:
        if topic not in raw or not raw[topic].blocks:
            if topic in topics:
                raise AnalysisInputError(f"bag {path}: topic {topic} has no messages")
            continue
        times, payload = raw[topic].merged()
        out[topic] = _decode(topic, raw[topic].schema, payload, times)
    return out


def _read_indexed(handle, wanted: set[str], raw: dict[str, _Raw], seen: set[str], step) -> bool:
    """Read through the summary's chunk and message indexes: only the wanted channels' message
    records are touched, sliced out of each decompressed chunk with numpy (no per-message
    Python). False when the file has no chunk index (then the stream reader is used)."""
    from mcap.reader import make_reader

    summary = make_reader(handle).get_summary()
    if summary is None or not summary.chunk_indexes:
        return False
    channels = summary.channels
    seen.update(ch.topic for ch in channels.values())
    ids = {cid for cid, ch in channels.items() if ch.topic in wanted}
    for cid in ids:
        ch = channels[cid]
        if ch.schema_id not in summary.schemas:
            raise AnalysisInputError(f"channel {ch.topic} has no schema")
        raw.setdefault(ch.topic, _Raw(summary.schemas[ch.schema_id]))
    for index in summary.chunk_indexes:
        offsets = {cid: off for cid, off in index.message_index_offsets.items() if cid in ids}
        if not offsets:
            continue
        handle.seek(index.chunk_start_offset)
        block = handle.read(index.chunk_length + index.message_index_length)
        records = _chunk_records(block, index)
        buffer = np.frombuffer(records, dtype=np.uint8)
        for cid, offset in offsets.items():
            at = offset - index.chunk_start_offset
            # MessageIndex: opcode u8, record length u64, channel id u16, array bytes u32, (log time u64, offset u64)*
            (count_bytes,) = struct.unpack_from("<I", block, at + 11)
            pairs = np.frombuffer(block, dtype="<u8", count=count_bytes // 8, offset=at + 15).reshape(-1, 2)
            if pairs.size == 0:
                continue
            # Message record: opcode u8, length u64, channel u16, sequence u32, log time u64, publish time u64, data
            starts = pairs[:, 1].astype(np.int64)
            lengths = buffer[starts[:, None] + np.arange(1, 9)].copy().view("<u8")[:, 0].astype(np.int64) - 22
            data_starts = starts + 31
            if np.all(lengths == lengths[0]):
                payload = buffer[data_starts[:, None] + np.arange(lengths[0])]
            else:
                payload = [records[a:a + n] for a, n in zip(data_starts, lengths)]
            raw[channels[cid].topic].add(pairs[:, 0].astype(np.int64), payload)
        step(index.chunk_start_offset + index.chunk_length)
    return True


def _chunk_records(block: bytes, index) -> bytes:
    """The decompressed records of the Chunk record at the start of ``block``."""
    # Chunk: opcode u8, length u64, start u64, end u64, uncompressed size u64, crc u32,
    # compression string (u32 length + bytes), records (u64 length + bytes)
    (name_length,) = struct.unpack_from("<I", block, 37)
    compression = block[41:41 + name_length].decode()
    (size,) = struct.unpack_from("<Q", block, 41 + name_length)
    data = block[49 + name_length:49 + name_length + size]
    if compression == "zstd":
        import zstandard
        return zstandard.ZstdDecompressor().decompress(data, max_output_size=index.uncompressed_size)
    if compression == "lz4":
        import lz4.frame
        return lz4.frame.decompress(data)
    if compression:
        raise AnalysisInputError(f"unsupported chunk compression {compression!r}")
    return data


def _read_stream(handle, wanted: set[str], raw: dict[str, _Raw], seen: set[str], step) -> None:
    """Sequential reading of every record (files without a chunk index, e.g. unchunked)."""
    from mcap.records import Channel, Message, Schema
    from mcap.stream_reader import StreamReader

    schemas, channels, pending = {}, {}, {}
    for count, record in enumerate(StreamReader(handle, skip_magic=False, emit_chunks=False).records):
        if isinstance(record, Message):
            if record.channel_id in channels:
                pending[channels[record.channel_id]].append((record.log_time, record.data))
            if count % 4096 == 0:
                step(handle.tell())
        elif isinstance(record, Schema):
            schemas[record.id] = record
        elif isinstance(record, Channel):
            seen.add(record.topic)
            if record.topic in wanted and record.id not in channels:
                if record.schema_id not in schemas:
                    raise AnalysisInputError(f"channel {record.topic} has no schema")
                channels[record.id] = record.topic
                raw.setdefault(record.topic, _Raw(schemas[record.schema_id]))
                pending.setdefault(record.topic, [])
    for topic, messages in pending.items():
        if messages:
            raw[topic].add(np.array([m[0] for m in messages], dtype=np.int64), [m[1] for m in messages])


def _decoder(schema) -> Callable[[bytes], object]:
    from mcap_ros2.decoder import DecoderFactory

    decode = DecoderFactory().decoder_for("cdr", schema)
    if decode is None:
        raise AnalysisInputError(f"cannot decode schema {schema.name} (encoding {schema.encoding})")
    return decode


def _decode(topic: str, schema, payload: np.ndarray | list[bytes], log_time_ns: np.ndarray) -> Series:
    """``payload``: a (n, length) uint8 table of equal-length messages, or a list of bytes."""
    try:
        if schema.name == JOINT_STATE:
            fast = _joint_states_vectorised(topic, schema, payload) if isinstance(payload, np.ndarray) else None
            if fast is not None:
                return fast
            return _joint_states_each(topic, _decoder(schema), [bytes(m) for m in payload])
        if schema.name == FLOAT64:
            decode = _decoder(schema)
            return ScalarSeries(topic, log_time_ns * 1e-9,
                                np.array([decode(bytes(m)).data for m in payload], dtype=float))
    except AnalysisInputError:
        raise
    except Exception as exc:
        raise AnalysisInputError(f"topic {topic}: cannot decode {schema.name} messages: {exc}") from exc
    raise AnalysisInputError(f"topic {topic} has type {schema.name}; the analysis reads {JOINT_STATE} and {FLOAT64}")


def _joint_states_each(topic: str, decode, data: list[bytes]) -> JointStateSeries:
    """Message-by-message decoding (any layout); names and array lengths must stay constant."""
    messages = [decode(d) for d in data]
    names = tuple(messages[0].name)
    stamps = np.array([m.header.stamp.sec + 1e-9 * m.header.stamp.nanosec for m in messages])
    fields = {}
    for name in FIELDS:
        lengths = {len(getattr(m, name)) for m in messages}
        if len(lengths) != 1:
            raise AnalysisInputError(f"{topic}: {name} length changes between messages ({sorted(lengths)})")
        fields[name] = np.array([list(getattr(m, name)) for m in messages], dtype=float).reshape(len(messages), -1)
    changed = next((m.name for m in messages if tuple(m.name) != names), None)
    if changed is not None:
        raise AnalysisInputError(f"{topic}: joint names change between messages ({list(names)} vs {list(changed)})")
    return JointStateSeries(topic, names, stamps, **fields)


def _joint_state_layout(data: bytes):
    """Byte offsets of one little-endian CDR JointState: (names span, {field: (offset, count)}),
    or None when the message is not plain little-endian CDR. CDR aligns each primitive to its
    size, counted from the end of the 4-byte encapsulation header."""
    if len(data) < 16 or data[:2] != b"\x00\x01":
        return None

    def align(pos: int, size: int) -> int:
        return 4 + -(-(pos - 4) // size) * size

    def u32(pos: int) -> int:
        return struct.unpack_from("<I", data, pos)[0]

    pos = 12                                   # after stamp.sec and stamp.nanosec
    pos = 4 + pos + u32(pos)                   # frame_id: length then bytes (NUL included)
    names_start = pos = align(pos, 4)
    count = u32(pos)
    pos += 4
    for _ in range(count):
        pos = align(pos, 4)
        pos += 4 + u32(pos)
    names_end = pos
    fields = {}
    for name in FIELDS:
        pos = align(pos, 4)
        count = u32(pos)
        pos += 4
        if count:
            pos = align(pos, 8)
        fields[name] = (pos, count)
        pos += 8 * count
    if pos > len(data):
        return None
    return (names_start, names_end), fields


def _joint_states_vectorised(topic: str, schema, table: np.ndarray) -> JointStateSeries | None:
    """All messages (rows of equal length) at once when they share the first message's layout;
    None otherwise."""
    first_bytes = table[0].tobytes()
    layout = _joint_state_layout(first_bytes)
    if layout is None:
        return None
    (names_start, names_end), fields = layout
    n = table.shape[0]
    if not np.all(table[:, names_start:names_end] == table[0, names_start:names_end]):
        return None                            # same length, other names: decode one by one
    stamps = (np.ascontiguousarray(table[:, 4:8]).view("<i4")[:, 0].astype(float)
              + 1e-9 * np.ascontiguousarray(table[:, 8:12]).view("<u4")[:, 0])
    arrays = {f: np.ascontiguousarray(table[:, o:o + 8 * c]).view("<f8").reshape(n, c)
              for f, (o, c) in fields.items()}
    first = _decoder(schema)(first_bytes)
    # the layout walk must agree with the reference decoder on the first message
    if (first.header.stamp.sec + 1e-9 * first.header.stamp.nanosec != stamps[0]
            or any(not np.array_equal(np.asarray(getattr(first, f), float), arrays[f][0]) for f in FIELDS)):
        return None
    return JointStateSeries(topic, tuple(first.name), stamps, **arrays)

