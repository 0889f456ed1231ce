"""Memory the MCAP writer keeps per chunk until it writes the summary at close (the recorder's
growth over a long bag). Writes 29 channels of 200-byte messages into 64 KiB chunks through
mcap's ``Writer`` to a sink, and measures with tracemalloc what stays allocated. Prints
``name: value unit``:  python bench/mcap_index_memory.py
"""
from __future__ import annotations

import io
import tracemalloc

from mcap.writer import Writer

CHANNELS, PAYLOAD_BYTES, CHUNK_BYTES = 29, 200, 64 * 1024


class _Sink(io.RawIOBase):
    """A seekable stream that keeps nothing (the writer asks where it is)."""

    def __init__(self) -> None:
        self.position = 0

    def writable(self) -> bool:
        return True

    def seekable(self) -> bool:
        return True

    def tell(self) -> int:
        return self.position

    def write(self, data) -> int:
        self.position += len(data)
        return len(data)


def main() -> None:
    writer = Writer(_Sink(), chunk_size=CHUNK_BYTES)
    writer.start(profile="ros2", library="bench")
    schema = writer.register_schema(name="x", encoding="ros2msg", data=b"")
    channels = [writer.register_channel(topic=f"/t{i}", message_encoding="cdr", schema_id=schema)
                for i in range(CHANNELS)]
    payload = bytes(PAYLOAD_BYTES)
    sequence = 0

    def write(count: int) -> None:
        nonlocal sequence
        for _ in range(count):
            sequence += 1
            writer.add_message(channels[sequence % CHANNELS], log_time=sequence, data=payload, publish_time=sequence)

    write(20_000)
    # the writer's private list of chunk indexes: what it holds until the summary
    chunks_before = len(writer._Writer__chunk_indices)
    tracemalloc.start()
    before = tracemalloc.take_snapshot()
    write(300_000)
    retained = sum(s.size_diff for s in tracemalloc.take_snapshot().compare_to(before, "filename"))
    chunks = len(writer._Writer__chunk_indices) - chunks_before
    print(f"mcap_chunks_written: {chunks} chunks")
    print(f"mcap_retained_per_chunk: {retained / chunks:.0f} bytes ({CHANNELS} channels)")


if __name__ == "__main__":
    main()
