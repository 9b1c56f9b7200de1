"""Debian's own ``rosbag info`` and ``rosbag play`` read what ``dronenav mission --record``
wrote: played into a roscore on a free port, ``rostopic echo`` sees the recorded messages."""

from __future__ import annotations

import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from dronenav.bags import Player, load_recording, read_recording
from dronenav.graph import Clock, ClockMode, LocalGraph, Node
from dronenav.msgs import PoseStamped
from dronenav.msgs.wire import deserialize
from tests.ros1.roscore import require_ros1, roscore
from tests.support import ROOT, require


def _require_rosbag() -> None:
    require(
        all(shutil.which(tool) for tool in ("rosbag", "roscore", "rostopic")),
        "Debian's ROS 1 tools (apt-get install ros-core)",
    )


def test_rosbag_info_lists_the_topics_types_and_counts(flight_bag: Path) -> None:
    _require_rosbag()
    out = subprocess.run(
        ["rosbag", "info", "--yaml", str(flight_bag)],
        capture_output=True,
        text=True,
        timeout=60,
        check=True,
    ).stdout
    entries = read_recording(flight_bag)
    gps = sum(e.channel.topic == "/uav/sensors/gps" for e in entries)
    assert f"messages: {len(entries)}" in out
    assert "topic: /uav/sensors/gps" in out and f"messages: {gps}" in out
    assert f"md5: {PoseStamped.md5sum()}" in out
    assert "type: nav_msgs/OccupancyGrid" in out


def _echo(topic: str, env: dict[str, str], out: Path, *extra: str) -> subprocess.Popen[bytes]:
    return subprocess.Popen(
        ["rostopic", "echo", "-p", *extra, topic],
        env=env,
        stdout=out.open("w"),
        stderr=subprocess.STDOUT,
        start_new_session=True,
    )


def _stop(child: subprocess.Popen[bytes]) -> None:
    if child.poll() is None:
        os.killpg(child.pid, signal.SIGINT)
        try:
            child.wait(timeout=10)
        except subprocess.TimeoutExpired:
            os.killpg(child.pid, signal.SIGKILL)
            child.wait()


@pytest.mark.slow
def test_rosbag_play_reaches_rostopic_echo(flight_bag: Path, tmp_path: Path) -> None:
    _require_rosbag()
    entries = read_recording(flight_bag)
    recorded = [
        deserialize(PoseStamped, e.data).pose.position
        for e in entries
        if e.channel.topic == "/uav/sensors/gps"
    ]
    with roscore(tmp_path) as uri:
        env = dict(os.environ, ROS_MASTER_URI=uri, ROS_HOME=str(tmp_path))
        gps_out, goal_out = tmp_path / "gps.csv", tmp_path / "goal.csv"
        echoes = [_echo("/uav/sensors/gps", env, gps_out), _echo("/uav/input/goal", env, goal_out)]
        try:
            time.sleep(3.0)  # the echoes subscribe (rostopic waits for the topic's type)
            duration = (entries[-1].stamp_ns - entries[0].stamp_ns) * 1e-9
            # -k: the player stays (its latched publishers with it) after the last message
            play = subprocess.Popen(
                ["rosbag", "play", "-q", "-k", "-d", "1", str(flight_bag)],
                env=env,
                stdout=subprocess.DEVNULL,
                start_new_session=True,
            )
            echoes.append(play)
            time.sleep(duration + 4.0)
            # the bag's latched /map reaches a subscriber that comes after it was played
            late = subprocess.run(
                ["rostopic", "echo", "-n1", "--noarr", "/map"],
                env=env,
                capture_output=True,
                text=True,
                timeout=30,
            )
        finally:
            for child in echoes:
                _stop(child)
    rows = [r.split(",") for r in gps_out.read_text().splitlines() if r[:1].isdigit()]
    header = next(r for r in gps_out.read_text().splitlines() if r.startswith("%time")).split(",")
    x = header.index("field.pose.position.x")
    echoed = [float(r[x]) for r in rows]
    # rosbag play publishes at the recorded times: all of them reach the subscriber
    assert len(echoed) >= 0.95 * len(recorded), (len(echoed), len(recorded))
    assert echoed[-1] == pytest.approx(recorded[-1].x, abs=1e-9)
    assert min(echoed) == pytest.approx(min(p.x for p in recorded), abs=1e-9)
    assert "-4.0" in goal_out.read_text()
    assert late.returncode == 0, late.stderr
    assert 'frame_id: "map"' in late.stdout or "frame_id: map" in late.stdout, late.stdout
    assert "width: " in late.stdout


@pytest.mark.slow
def test_rosbag_record_of_a_flight_over_ros_plays_in_dronenav(tmp_path: Path) -> None:
    """``rosbag record -a`` of fly.launch's nodes on a roscore (the ros1 transport), a goal
    sent with ``rostopic pub``; dronenav reads the bag rosbag wrote and plays the flight."""
    _require_rosbag()
    require_ros1()
    bag = tmp_path / "ros.bag"
    with roscore(tmp_path) as uri:
        env = dict(os.environ, ROS_MASTER_URI=uri, ROS_HOME=str(tmp_path))
        flight = subprocess.Popen(
            [sys.executable, "-m", "tests.bags.ros1_flight", uri],
            env=env,
            stdin=subprocess.PIPE,
            stdout=subprocess.PIPE,
            text=True,
            cwd=ROOT,
        )
        record = None
        try:
            assert flight.stdout is not None and flight.stdout.readline().strip() == "ready"
            record = subprocess.Popen(
                ["rosbag", "record", "-a", "-O", str(bag)],
                env=env,
                stdout=subprocess.DEVNULL,
                stderr=subprocess.DEVNULL,
                start_new_session=True,
            )
            time.sleep(3.0)  # rosbag subscribes to every topic
            subprocess.run(
                ["rostopic", "pub", "-1", "/uav/input/goal", "geometry_msgs/Vector3",
                 "{x: -4, y: 0, z: 5}"],
                env=env, timeout=30, check=True, stdout=subprocess.DEVNULL,
            )  # fmt: skip
            deadline = time.monotonic() + 40
            while time.monotonic() < deadline:
                time.sleep(1.0)
                if _reached(env):
                    break
            time.sleep(1.0)
        finally:
            if record is not None:
                _stop(record)
            if flight.stdin is not None:
                flight.stdin.close()
            try:
                flight.wait(timeout=20)
            except subprocess.TimeoutExpired:
                flight.kill()
                flight.wait()
    recording = load_recording(bag)
    topics = recording.topics()
    assert {"/map", "/uav/sensors/gps", "/uav/path", "/uav/input/goal"} <= set(topics)
    assert topics["/map"].latched
    # Debian's definitions and MD5 sums (rosbag wrote its own) are dronenav's: nothing left out
    assert recording.skipped == ()
    # the flight dronenav flew over ROS is in rosbag's bag: played on dronenav's graph
    graph = LocalGraph(Clock(ClockMode.SIM))
    heard: list[PoseStamped] = []
    Node("/listen", graph).create_subscription("/uav/sensors/gps", PoseStamped, heard.append)
    player = Player(graph, recording)
    graph.spin(recording.duration_s + 0.5)
    player.close()
    assert len(heard) > 100
    assert heard[-1].pose.position.x == pytest.approx(-4, abs=0.5)


def _reached(env: dict[str, str]) -> bool:
    """Whether the planner's latest status says the goal was reached."""
    out = subprocess.run(
        ["rostopic", "echo", "-n1", "/uav/planner/status"],
        env=env, capture_output=True, text=True, timeout=20, check=False,
    ).stdout  # fmt: skip
    return "reached" in out
