"""The installed recorder against a 1 kHz publisher process over DDS, read back with ``rosbags``."""
from __future__ import annotations

import json
import signal
import time

import pytest
import yaml
from mcap.reader import make_reader
from recorder_testutil import (
    BASE_TOPICS,
    IGNORED_TOPIC,
    LATE_TOPIC,
    LATE_TYPE,
    expected_fields,
    fields_of,
    read_report,
    ros_domain,  # noqa: F401  (fixture)
    start_publisher,
    start_recorder,
)
from rosbags.rosbag2 import Reader
from rosbags.typesys import Stores, get_typestore

pytestmark = pytest.mark.integration
TYPESTORE = get_typestore(Stores.ROS2_JAZZY)
METADATA_KEYS = {"version", "storage_identifier", "duration", "starting_time", "message_count",
                 "topics_with_message_count", "compression_format", "compression_mode", "relative_file_paths",
                 "files", "custom_data", "ros_distro"}
QOS_KEYS = {"history", "depth", "reliability", "durability", "deadline", "lifespan", "liveliness",
            "liveliness_lease_duration", "avoid_ros_namespace_conventions"}


def test_sigint_bag_holds_every_published_message(ros_domain, tmp_path):
    ticks, late_ticks = 2000, 300
    start_ns = time.time_ns()
    recorder = start_recorder(ros_domain, tmp_path / "bags", "run", chunk_size_bytes=65536)
    publisher = start_publisher(ros_domain, tmp_path / "pub.json", ticks, late_ticks)
    try:
        assert publisher.popen.wait(60) == 0, publisher.output()
        assert recorder.stop(signal.SIGINT) == 0, recorder.output()
    finally:
        publisher.close()
        recorder.close()
    stop_ns = time.time_ns()
    published = read_report(tmp_path / "pub.json")
    assert published["all_acked"]
    assert published["counts"] == {**dict.fromkeys(BASE_TOPICS, ticks), LATE_TOPIC: late_ticks}
    bag = tmp_path / "bags" / "run"
    total = sum(published["counts"].values())

    # Independent reader: topics, counts and every message's content, in publication order.
    seen: dict[str, list] = {}
    with Reader(bag) as reader:
        assert {t: i.msgtype for t, i in reader.topics.items()} == {**BASE_TOPICS, LATE_TOPIC: LATE_TYPE}
        assert IGNORED_TOPIC not in reader.topics
        for conn, log_ns, raw in reader.messages():
            assert start_ns <= log_ns <= stop_ns  # log time is the receive (wall) time
            seen.setdefault(conn.topic, []).append(fields_of(TYPESTORE.deserialize_cdr(raw, conn.msgtype)))
        assert reader.message_count == total
    for topic, count in published["counts"].items():
        assert seen[topic] == [expected_fields(topic, k) for k in range(count)], topic

    # The recorder's own report agrees.
    counts = json.loads((bag / "counts.json").read_text())
    assert counts["stopped_by"] == "SIGINT"
    assert {t: v["messages"] for t, v in counts["topics"].items()} == published["counts"]
    assert f"stopped (SIGINT): {total} messages" in recorder.output()

    # metadata.yaml as rosbag2 Jazzy writes it.
    info = yaml.safe_load((bag / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    assert set(info) == METADATA_KEYS
    assert (info["version"], info["storage_identifier"], info["ros_distro"]) == (9, "mcap", "jazzy")
    assert info["relative_file_paths"] == ["run_0.mcap"] and info["files"][0]["path"] == "run_0.mcap"
    assert info["message_count"] == info["files"][0]["message_count"] == total
    assert start_ns <= info["starting_time"]["nanoseconds_since_epoch"] <= stop_ns
    assert 0 < info["duration"]["nanoseconds"] < stop_ns - start_ns
    for entry in info["topics_with_message_count"]:
        meta = entry["topic_metadata"]
        assert entry["message_count"] == published["counts"][meta["name"]]
        assert meta["serialization_format"] == "cdr" and meta["type_description_hash"].startswith("RIHS01_")
        assert len(meta["offered_qos_profiles"]) == 1 and set(meta["offered_qos_profiles"][0]) == QOS_KEYS
        assert meta["offered_qos_profiles"][0]["reliability"] == "reliable"

    # The MCAP itself: ros2 profile, ros2msg schemas, chunked, compressed, indexed, with a summary.
    with open(bag / "run_0.mcap", "rb") as f:
        mcap = make_reader(f)
        header, summary = mcap.get_header(), mcap.get_summary()
    assert header.profile == "ros2"
    assert {s.encoding for s in summary.schemas.values()} == {"ros2msg"}
    assert {c.message_encoding for c in summary.channels.values()} == {"cdr"}
    assert len(summary.chunk_indexes) > 3
    assert all(ci.compression == "zstd" and ci.message_index_offsets for ci in summary.chunk_indexes)
    assert summary.statistics.message_count == total


def test_sigterm_with_nothing_published_leaves_an_empty_valid_bag(ros_domain, tmp_path):
    recorder = start_recorder(ros_domain, tmp_path / "bags", "empty", compression="lz4")
    recorder.wait_for_output("recording '", timeout=30)
    assert recorder.stop(signal.SIGTERM) == 0, recorder.output()
    with Reader(tmp_path / "bags" / "empty") as reader:
        assert reader.message_count == 0 and reader.topics == {}
    assert json.loads((tmp_path / "bags" / "empty" / "counts.json").read_text())["stopped_by"] == "SIGTERM"


def test_the_recorder_reports_the_publishers_its_readers_matched(ros_domain, tmp_path):
    """/ddarm/recorder/subscriptions (latched): per recorded topic, the publishers its reader has
    matched, updated as they come. A lockstep simulator starts only once this covers the graph."""
    import rclpy
    import rclpy.executors
    from diagnostic_msgs.msg import DiagnosticArray
    from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
    from std_msgs.msg import Float64

    recorder = start_recorder(ros_domain, tmp_path / "bags", "report")
    context = rclpy.Context()
    rclpy.init(context=context, domain_id=ros_domain.domain_id)
    node = rclpy.create_node("report_reader", context=context)
    executor = rclpy.executors.SingleThreadedExecutor(context=context)
    executor.add_node(node)
    reports = []
    latched = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL)
    node.create_subscription(DiagnosticArray, "/ddarm/recorder/subscriptions",
                             lambda m: reports.append({v.key: int(v.value) for v in m.status[0].values}), latched)
    publishers = [node.create_publisher(Float64, "/ddarm/report_test", 10) for _ in range(2)]

    def spin_until(predicate, timeout_s):
        end = time.monotonic() + timeout_s
        while not predicate() and time.monotonic() < end:
            executor.spin_once(timeout_sec=0.05)
        return predicate()
    try:
        assert spin_until(lambda: reports and reports[-1].get("/ddarm/report_test") == 2, 30.0), reports
        node.destroy_publisher(publishers.pop())
        assert spin_until(lambda: reports[-1].get("/ddarm/report_test") == 1, 30.0), reports
        assert "/ddarm/recorder/subscriptions" not in reports[-1], "it does not record its own report"
        assert recorder.stop(signal.SIGINT) == 0, recorder.output()
    finally:
        executor.shutdown()
        node.destroy_node()
        rclpy.shutdown(context=context)
        recorder.close()
