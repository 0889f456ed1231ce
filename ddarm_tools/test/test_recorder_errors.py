"""Bad input to the recorder and to ``ddarm_tools recover``: a clear error, exit 2, no traceback."""
from __future__ import annotations

import pytest
from recorder_testutil import (
    ros_domain,  # noqa: F401  (fixture)
    run_tool,
    start_recorder,
)

pytestmark = pytest.mark.integration


@pytest.mark.parametrize("param, value, message", [
    ("chunk_size_bytes", "10", "chunk_size_bytes"),
    ("compression", "brotli", "compression: must be one of"),
    ("topics_regex", "'(unclosed'", "invalid regular expression"),
    ("discovery_period_s", "0.0", "discovery_period_s"),
    ("qos_depth", "'many'", "qos_depth"),
])
def test_invalid_parameter_is_a_logged_error(ros_domain, tmp_path, param, value, message):
    recorder = start_recorder(ros_domain, tmp_path / "bags", "bad", **{param: value})
    assert recorder.popen.wait(30) == 2
    recorder.close()
    out = recorder.output()
    assert message in out and "[ERROR]" in out and "Traceback" not in out, out
    assert not (tmp_path / "bags" / "bad").exists()


def test_unwritable_output_dir_is_a_logged_error(ros_domain, tmp_path):
    (tmp_path / "afile").write_text("not a directory")
    recorder = start_recorder(ros_domain, tmp_path / "afile", "bag")
    assert recorder.popen.wait(30) == 2
    recorder.close()
    out = recorder.output()
    assert "cannot create bag" in out and "Traceback" not in out, out


def test_existing_bag_is_not_overwritten(ros_domain, tmp_path):
    (tmp_path / "bags" / "bag").mkdir(parents=True)
    recorder = start_recorder(ros_domain, tmp_path / "bags", "bag")
    assert recorder.popen.wait(30) == 2
    recorder.close()
    assert "already exists" in recorder.output() and "Traceback" not in recorder.output()


@pytest.mark.parametrize("content, message", [
    (b"", "not an MCAP file"),
    (b"garbage that is not an mcap file at all" * 10, "not an MCAP file"),
    (None, "no such bag or file"),
])
def test_recover_rejects_malformed_input(ros_domain, tmp_path, content, message):
    path = tmp_path / "broken.mcap"
    if content is not None:
        path.write_bytes(content)
    result = run_tool(ros_domain, "recover", str(path), "--out", str(tmp_path / "out"))
    assert result.returncode == 2
    assert message in result.stderr and "Traceback" not in result.stderr, result.stderr
    assert not (tmp_path / "out").exists()
