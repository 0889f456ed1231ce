"""The recorder's bag core (no ROS graph): ros2msg schemas, writer, metadata.yaml, recovery."""
from __future__ import annotations

import numpy as np
import pytest
import yaml
from mcap.reader import make_reader
from mcap.records import Chunk, Message
from mcap.stream_reader import StreamReader, breakup_chunk
from rosbags.rosbag2 import Reader
from rosbags.typesys import Stores, get_types_from_msg, get_typestore

from ddarm_tools.bag import BagError, BagWriter, QosProfileRecord, TopicSpec, WriterOptions, recover_bag
from ddarm_tools.bag.msgdef import DELIMITER, field_dependencies, ros2msg_definition
from ddarm_tools.cli import main as cli_main

TS = get_typestore(Stores.ROS2_JAZZY)
JS, F64 = "sensor_msgs/msg/JointState", "std_msgs/msg/Float64"


def joint_state(k: int) -> bytes:
    t = TS.types
    msg = t[JS](t["std_msgs/msg/Header"](t["builtin_interfaces/msg/Time"](k // 1000, (k % 1000) * 10**6), "base"),
                ["joint1", "joint2", "joint3"], np.array([k, 0.5, -1.0]), np.zeros(3), np.array([1e-3 * k]))
    return bytes(TS.serialize_cdr(msg, JS))


def float64(k: int) -> bytes:
    return bytes(TS.serialize_cdr(TS.types[F64](float(k)), F64))


def write_bag(bag_dir, n=3000, chunk=4096, compression="zstd"):
    """Two JointState topics (one schema) and a Float64 topic, n ticks, log time 1 ms apart."""
    writer = BagWriter(bag_dir, WriterOptions(chunk, compression))
    qos = (QosProfileRecord(),)
    channels = [writer.add_topic(TopicSpec("/ddarm/joint_states", JS, qos, "RIHS01_js")),
                writer.add_topic(TopicSpec("/ddarm/sim/true_joint_states", JS, qos, "RIHS01_js")),
                writer.add_topic(TopicSpec("/ddarm/joint1/current_command", F64, qos, "RIHS01_f"))]
    for k in range(n):
        t = 1_700_000_000_000_000_000 + k * 10**6
        writer.write(channels[0], joint_state(k), t, sequence=k)
        writer.write(channels[1], joint_state(k + 1), t + 1)
        writer.write(channels[2], float64(k), t + 2)
    return writer.close()


def read_all(bag_dir):
    with Reader(bag_dir) as reader:
        return [(c.topic, t, bytes(raw)) for c, t, raw in reader.messages()]


def test_schema_is_the_rosbag2_ros2msg_layout():
    text = ros2msg_definition(JS)
    blocks = text.split(f"\n{DELIMITER}\n")
    assert "float64[] position" in blocks[0] and "std_msgs/Header header" in blocks[0]
    assert [b.splitlines()[0] for b in blocks[1:]] == ["MSG: std_msgs/Header", "MSG: builtin_interfaces/Time"]
    parsed = get_types_from_msg(text, JS)
    assert parsed[JS] == get_types_from_msg(TS.generate_msgdef(JS)[0], JS)[JS]
    assert ros2msg_definition("rosgraph_msgs/msg/Clock").count("MSG: ") == 1


def test_field_dependencies_parse_arrays_bounds_constants_and_comments():
    text = "# Header h\nHeader[] a  # x/Y\nstring<=5 s\nfloat64[3] p\nuint8 K=3\ngeometry_msgs/Point[<=2] q\n"
    assert field_dependencies(text, "pkg") == ["geometry_msgs/Point", "pkg/Header"]
    with pytest.raises(BagError, match="no .msg definition"):
        ros2msg_definition("no_such_pkg/msg/Thing")


def test_written_bag_reads_back_with_rosbags_and_has_a_summary(tmp_path):
    meta = write_bag(tmp_path / "b", n=500)
    messages = read_all(tmp_path / "b")
    assert len(messages) == meta.message_count == 1500
    assert messages[0] == ("/ddarm/joint_states", 1_700_000_000_000_000_000, joint_state(0))
    assert messages[-1][2] == float64(499)
    info = yaml.safe_load((tmp_path / "b" / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    assert info["duration"]["nanoseconds"] == 499 * 10**6 + 2
    assert [e["message_count"] for e in info["topics_with_message_count"]] == [500, 500, 500]
    with open(tmp_path / "b" / "b_0.mcap", "rb") as f:
        reader = make_reader(f)
        summary = reader.get_summary()
        rosbag2_record = [m for m in reader.iter_metadata() if m.name == "rosbag2"]
    assert len(summary.schemas) == 2 and len(summary.channels) == 3
    assert summary.statistics.message_count == 1500 and len(summary.chunk_indexes) > 10
    assert yaml.safe_load(rosbag2_record[0].metadata["serialized_metadata"]) == info


def test_writer_rejects_bad_options_and_existing_or_duplicate(tmp_path):
    with pytest.raises(BagError, match="compression"):
        WriterOptions(compression="gzip")
    with pytest.raises(BagError, match="chunk_size_bytes"):
        WriterOptions(chunk_size_bytes=10)
    (tmp_path / "exists").mkdir()
    with pytest.raises(BagError, match="already exists"):
        BagWriter(tmp_path / "exists")
    writer = BagWriter(tmp_path / "dup")
    writer.add_topic(TopicSpec("/a", F64))
    with pytest.raises(BagError, match="already in the bag"):
        writer.add_topic(TopicSpec("/a", F64))
    writer.close()


def chunk_spans(mcap_path):
    """(start offset, end offset, message count) of every chunk, in file order."""
    with open(mcap_path, "rb") as f:
        chunks = [r for r in StreamReader(f, emit_chunks=True).records if isinstance(r, Chunk)]
    with open(mcap_path, "rb") as f:
        indexes = make_reader(f).get_summary().chunk_indexes
    return [(ci.chunk_start_offset, ci.chunk_start_offset + ci.chunk_length,
             sum(isinstance(r, Message) for r in breakup_chunk(chunk))) for ci, chunk in zip(indexes, chunks)]


@pytest.mark.parametrize("compression", ["zstd", "lz4", "none"])
def test_recovery_keeps_every_complete_chunk(tmp_path, compression):
    write_bag(tmp_path / "full", n=1000, compression=compression)
    original = read_all(tmp_path / "full")
    data = (tmp_path / "full" / "full_0.mcap").read_bytes()
    spans = chunk_spans(tmp_path / "full" / "full_0.mcap")
    for cut_chunk in (0, 1, len(spans) // 2, len(spans) - 1):
        start, end, _ = spans[cut_chunk]
        for cut in (start, (start + end) // 2, end - 1):
            killed = tmp_path / f"k{cut}"
            killed.mkdir()
            (killed / "k_0.mcap").write_bytes(data[:cut])
            report = recover_bag(killed, tmp_path / f"r{cut}")
            assert report.truncated and report.chunks_kept == cut_chunk
            recovered = read_all(tmp_path / f"r{cut}")
            assert recovered == original[:len(recovered)]
            assert report.message_count == len(recovered) == sum(n for _, _, n in spans[:cut_chunk])


def test_recovery_skips_a_damaged_chunk_and_keeps_the_rest(tmp_path):
    write_bag(tmp_path / "full", n=1000, chunk=8192)
    mcap = tmp_path / "full" / "full_0.mcap"
    spans = chunk_spans(mcap)
    data = bytearray(mcap.read_bytes())
    start, end, _ = spans[3]
    data[end - 40:end - 20] = bytes(20)  # inside the compressed payload of chunk 3
    (tmp_path / "damaged").mkdir()
    (tmp_path / "damaged" / "d_0.mcap").write_bytes(bytes(data))
    report = recover_bag(tmp_path / "damaged" / "d_0.mcap", tmp_path / "rec")
    assert report.chunks_damaged == 1 and report.chunks_kept == len(spans) - 1 and not report.truncated
    recovered = read_all(tmp_path / "rec")
    assert len(recovered) == 3000 - spans[3][2]


def test_recover_command_defaults_to_a_sibling_directory(tmp_path, capsys):
    write_bag(tmp_path / "run", n=200)
    assert cli_main(["recover", str(tmp_path / "run")]) == 0
    assert "recovered 600 messages" in capsys.readouterr().out
    assert len(read_all(tmp_path / "run_recovered")) == 600
    assert cli_main(["recover", str(tmp_path / "run"), "--out", str(tmp_path / "run_recovered")]) == 2
    assert "already exists" in capsys.readouterr().err
