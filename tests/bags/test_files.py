"""Recording a mission to a bag and to MCAP, reading both back, and refusing bad files."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from dronenav.bags import RecordingError, RecordingWriter, load_recording, read_recording
from dronenav.bags.files import Channel
from dronenav.cli import main
from dronenav.msgs import OccupancyGrid, PoseStamped, Vector3
from dronenav.msgs.wire import deserialize, serialize

#: A play child's ports: any free ones, never the machine's defaults (should it get to serving).
FREE_PORTS = ("--port", "0", "--http-port", "0")
LAB_TOPICS = ("/map", "/map_metadata", "/uav/sensors/gps", "/uav/path", "/uav/input/goal")


def test_a_missions_bag_holds_every_topic_with_ros_types_and_times(flight_bag: Path) -> None:
    entries = read_recording(flight_bag)
    topics = {e.channel.topic: e.channel for e in entries}
    for topic in LAB_TOPICS:
        assert topic in topics, sorted(topics)
    assert topics["/map"].type == "nav_msgs/OccupancyGrid" and topics["/map"].latched
    assert topics["/uav/sensors/gps"].md5sum == PoseStamped.md5sum()
    assert not topics["/uav/sensors/gps"].latched
    gps = [e for e in entries if e.channel.topic == "/uav/sensors/gps"]
    # 100 Hz over the ~4-5 s simulated flight, stamped from the wall time the mission began
    assert len(gps) > 300
    gaps = np.diff([e.stamp_ns for e in gps]) * 1e-9
    assert np.median(gaps) == pytest.approx(0.01, abs=1e-6)
    assert gps[0].stamp_ns > 1.7e18
    # the drone flew from (0, 0) to (-4, 0)
    first, last = (deserialize(PoseStamped, g.data).pose.position for g in (gps[0], gps[-1]))
    assert abs(first.x) < 0.2 and last.x == pytest.approx(-4, abs=0.5)


def test_the_mcap_has_ros1msg_schemas_and_ros1_channels(flight_mcap: Path) -> None:
    from mcap.reader import make_reader
    from mcap_ros1.decoder import DecoderFactory

    with flight_mcap.open("rb") as stream:
        reader = make_reader(stream, decoder_factories=[DecoderFactory()])
        summary = reader.get_summary()
        assert summary is not None  # finished: the summary is written on close
        schemas = {s.name: s for s in summary.schemas.values()}
        channels = {c.topic: c for c in summary.channels.values()}
        assert schemas["nav_msgs/OccupancyGrid"].encoding == "ros1msg"
        assert schemas["nav_msgs/OccupancyGrid"].data.decode() == OccupancyGrid.full_definition()
        assert channels["/uav/sensors/gps"].message_encoding == "ros1"
        assert channels["/uav/sensors/gps"].metadata["md5sum"] == PoseStamped.md5sum()
        assert channels["/map"].metadata["latching"] == "1"
        # mcap_ros1's own decoder (from the schema text alone) reads what dronenav wrote
        decoded = [
            (ch.topic, msg)
            for _, ch, _, msg in reader.iter_decoded_messages(topics=["/map", "/uav/input/goal"])
        ]
    grid = next(m for t, m in decoded if t == "/map")
    assert grid.info.width * grid.info.height == len(grid.data) > 0
    goal = next(m for t, m in decoded if t == "/uav/input/goal")
    assert (goal.x, goal.y, goal.z) == (-4.0, 0.0, 5.0)


def test_bag_and_mcap_give_the_same_messages_back(flight_bag: Path, flight_mcap: Path) -> None:
    bag, mcap = load_recording(flight_bag), load_recording(flight_mcap)
    assert set(bag.topics()) == set(mcap.topics())
    assert bag.skipped == mcap.skipped == ()
    grid_bag = next(m for _, c, m in bag.messages if c.topic == "/map")
    grid_mcap = next(m for _, c, m in mcap.messages if c.topic == "/map")
    assert grid_bag == grid_mcap and isinstance(grid_bag, OccupancyGrid)


def _cli(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "dronenav", *args], capture_output=True, text=True, timeout=60
    )


def _one_line_error(result: subprocess.CompletedProcess[str], *words: str) -> str:
    assert result.returncode != 0
    assert "Traceback" not in result.stderr, result.stderr
    lines = [line for line in result.stderr.splitlines() if line.strip()]
    assert len(lines) == 1, result.stderr
    for word in words:
        assert word in lines[0], lines[0]
    return lines[0]


def test_a_truncated_bag_is_one_line(flight_bag: Path, tmp_path: Path) -> None:
    cut = tmp_path / "cut.bag"
    data = flight_bag.read_bytes()
    cut.write_bytes(data[: len(data) // 2])
    with pytest.raises(RecordingError, match=r"cut\.bag: not a readable ROS 1 bag.*reindex"):
        read_recording(cut)
    _one_line_error(_cli("play", str(cut), "--no-browser", *FREE_PORTS), "cut.bag", "reindex")


def test_a_truncated_mcap_and_files_that_are_no_recording_are_one_line(
    flight_mcap: Path, tmp_path: Path
) -> None:
    cut = tmp_path / "cut.mcap"
    data = flight_mcap.read_bytes()
    cut.write_bytes(data[: len(data) // 2])
    with pytest.raises(RecordingError, match=r"cut\.mcap: not a readable MCAP"):
        read_recording(cut)
    text = tmp_path / "notes.bag"
    text.write_text("these are my notes, not a bag\n")
    with pytest.raises(RecordingError, match=r"notes\.bag: not a readable ROS 1 bag"):
        read_recording(text)
    empty = tmp_path / "empty.mcap"
    empty.write_bytes(b"")
    with pytest.raises(RecordingError, match=r"empty\.mcap: not a readable MCAP"):
        read_recording(empty)
    with pytest.raises(RecordingError, match=r"flight\.csv: a recording is \.bag"):
        read_recording(tmp_path / "flight.csv")
    with pytest.raises(RecordingError, match=r"nothing\.bag: no such recording"):
        read_recording(tmp_path / "nothing.bag")
    _one_line_error(_cli("play", str(text), "--no-browser", *FREE_PORTS), "notes.bag")
    _one_line_error(
        _cli("mission", "--map", "small0", "--goal", "1", "1", "--record", "out.txt"), "out.txt"
    )


@pytest.mark.parametrize("suffix", [".bag", ".mcap"])
def test_unknown_types_and_damaged_messages(tmp_path: Path, suffix: str) -> None:
    path = tmp_path / f"mixed{suffix}"
    writer = RecordingWriter(path)
    imu = Channel(
        "/imu", "sensor_msgs/Imu", "6a62c6daae103f4ff57a132d6f95cec2", "float64 x\n", False
    )
    goal = Channel.of("/uav/input/goal", Vector3, False, "/test")
    for channel in (imu, goal):
        writer.add_channel(channel)
    writer.write("/imu", 1_000_000_000, b"\0" * 8)
    writer.write("/uav/input/goal", 1_500_000_000, serialize(Vector3(x=1, y=2, z=3)))
    writer.close()
    recording = load_recording(path)
    assert recording.skipped == ("/imu (a type dronenav does not know)",)
    assert [m for _, _, m in recording.messages] == [Vector3(x=1, y=2, z=3)]
    assert recording.messages[0][0] == 0.0

    only_unknown = tmp_path / f"imu{suffix}"
    writer = RecordingWriter(only_unknown)
    writer.add_channel(imu)
    writer.write("/imu", 1_000_000_000, b"\0" * 8)
    writer.close()
    with pytest.raises(RecordingError, match=r"no message dronenav can play; left out: /imu"):
        load_recording(only_unknown)

    damaged = tmp_path / f"damaged{suffix}"
    writer = RecordingWriter(damaged)
    writer.add_channel(goal)
    writer.write("/uav/input/goal", 2_000_000_000, b"\0" * 10)
    writer.close()
    with pytest.raises(RecordingError, match=r"/uav/input/goal at 0\.000 s is damaged"):
        load_recording(damaged)
    _one_line_error(_cli("play", str(damaged), "--no-browser", *FREE_PORTS), "damaged")


@pytest.mark.parametrize("command", ["mission", "fly"])
def test_record_refuses_a_file_that_exists_as_png_does(
    command: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    kept = tmp_path / "keep.bag"
    kept.write_bytes(b"an earlier flight")
    words = (
        ["mission", "--map", "small0", "--goal", "-4", "0", "5"]
        if command == "mission"
        else ["fly", "--no-browser", "--port", "0", "--http-port", "0"]
    )
    assert main([*words, "--record", str(kept)]) == 2
    err = capsys.readouterr().err
    assert (
        err == f"dronenav {command}: error: --record {kept}: exists; pass --force to replace it\n"
    )
    assert kept.read_bytes() == b"an earlier flight"


def test_record_with_force_replaces_it_and_says_so(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    kept = tmp_path / "keep.bag"
    kept.write_bytes(b"an earlier flight")
    words = ["mission", "--map", "small0", "--goal", "-4", "0", "5", "--record", str(kept)]
    assert main([*words, "--force"]) == 0
    assert capsys.readouterr().out.splitlines()[-1] == f"wrote {kept}"
    assert "/uav/sensors/gps" in {entry.channel.topic for entry in read_recording(kept)}


@pytest.mark.parametrize(("module", "suffix"), [("rosbags", ".bag"), ("mcap", ".mcap")])
def test_a_missing_extra_names_both_ways_to_install_it(
    module: str, suffix: str, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    for name in [m for m in sys.modules if m == module or m.startswith(f"{module}.")]:
        monkeypatch.delitem(sys.modules, name)
    monkeypatch.setitem(sys.modules, module, None)  # import raises ImportError
    with pytest.raises(RecordingError) as caught:
        RecordingWriter(tmp_path / f"w{suffix}")
    assert str(caught.value) == (
        f'recordings need the {module} package: pip install "dronenav[bags]", '
        'or pip install -e ".[bags]" in a clone'
    )
