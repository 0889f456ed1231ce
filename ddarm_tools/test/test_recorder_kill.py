"""SIGKILL the recorder mid-run; ``ddarm_tools recover`` rebuilds a valid bag missing at most one chunk."""
from __future__ import annotations

import signal
import time
from pathlib import Path

import pytest
import yaml
from mcap.exceptions import EndOfFile
from mcap.records import Chunk, Message
from mcap.stream_reader import StreamReader, breakup_chunk
from recorder_testutil import (
    BASE_TOPICS,
    expected_fields,
    fields_of,
    read_report,
    ros_domain,  # noqa: F401  (fixture)
    run_tool,
    start_publisher,
    start_recorder,
    tick_of,
)
from rosbags.rosbag2 import Reader
from rosbags.typesys import Stores, get_typestore

pytestmark = pytest.mark.integration
TYPESTORE = get_typestore(Stores.ROS2_JAZZY)
CHUNK_BYTES = 65536  # ~600 messages, ~150 ticks of the four base topics
# A message published this long before the kill has been received and written (1 kHz, ~1 ms latency).
DELIVERED_MARGIN_NS = 50_000_000
KILL_AFTER_S = 1.5  # of the 3 s run


def messages_per_chunk(mcap: Path) -> int:
    """The most messages any complete chunk of a (truncated) MCAP file holds."""
    most = 0
    with open(mcap, "rb") as f:
        try:
            for record in StreamReader(f, emit_chunks=True).records:
                if isinstance(record, Chunk):
                    most = max(most, sum(isinstance(r, Message) for r in breakup_chunk(record)))
        except EndOfFile:
            pass
    return most


def test_sigkill_then_recover_loses_at_most_one_chunk(ros_domain, tmp_path):
    bag = tmp_path / "bags" / "killed"
    recorder = start_recorder(ros_domain, tmp_path / "bags", "killed", chunk_size_bytes=CHUNK_BYTES)
    publisher = start_publisher(ros_domain, tmp_path / "pub.json", ticks=3000, ack_timeout_s=0.5)
    try:
        publisher.wait_for_output("publishing", timeout=60)
        time.sleep(KILL_AFTER_S)  # the kill time within the run (discovery is over)
        kill_ns = time.time_ns()
        assert recorder.stop(signal.SIGKILL) == -signal.SIGKILL
        assert publisher.popen.wait(60) == 0, publisher.output()
    finally:
        publisher.close()
        recorder.close()
    assert not (bag / "metadata.yaml").exists()
    with pytest.raises(FileNotFoundError, match="metadata"):  # the killed bag itself is not readable
        Reader(bag)

    result = run_tool(ros_domain, "recover", str(bag), "--out", str(tmp_path / "recovered"))
    assert result.returncode == 0, result.stderr
    assert "truncated" in result.stdout

    chunk_messages = messages_per_chunk(bag / "killed_0.mcap")
    assert chunk_messages > 100
    wall = read_report(tmp_path / "pub.json")["tick_wall_ns"]
    must_have = sum(1 for t in wall if t < kill_ns - DELIVERED_MARGIN_NS)
    assert must_have > 200, "the kill came too early to test anything"
    recovered: dict[str, list[int]] = {}
    with Reader(tmp_path / "recovered") as reader:
        assert set(reader.topics) == set(BASE_TOPICS)
        for conn, _, raw in reader.messages():
            fields = fields_of(TYPESTORE.deserialize_cdr(raw, conn.msgtype))
            tick = tick_of(fields)
            assert fields == expected_fields(conn.topic, tick)
            recovered.setdefault(conn.topic, []).append(tick)
    missing = 0
    for topic, ticks in recovered.items():
        assert ticks == list(range(len(ticks))), f"{topic}: recovered messages are not a gap-free prefix"
        missing += max(0, must_have - len(ticks))
    print(f"delivered before kill {must_have}/topic, recovered {[len(v) for v in recovered.values()]}, "
          f"missing {missing}, per chunk {chunk_messages}")
    assert missing <= chunk_messages, f"lost {missing} delivered messages, more than one chunk"

    info = yaml.safe_load((tmp_path / "recovered" / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    assert info["message_count"] == sum(len(t) for t in recovered.values())
    assert {e["topic_metadata"]["name"]: e["message_count"] for e in info["topics_with_message_count"]} == \
        {t: len(v) for t, v in recovered.items()}
    assert all(e["topic_metadata"]["offered_qos_profiles"] for e in info["topics_with_message_count"])
