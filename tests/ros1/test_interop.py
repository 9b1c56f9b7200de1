"""A dronenav process over ros1 and Debian's own ROS 1 tools and rospy, on one roscore."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import time
from collections.abc import Iterator
from pathlib import Path

import pytest

from tests.support import ROOT, Lines

pytestmark = [pytest.mark.slow, pytest.mark.timeout(180)]

HERE = Path(__file__).parent
DEBIAN_PYTHON = "/usr/bin/python3"  # Debian's own Python, with Debian's rospy


def ros_env(master_uri: str) -> dict[str, str]:
    return dict(os.environ, ROS_MASTER_URI=master_uri, PYTHONUNBUFFERED="1")


def ros_tool(master_uri: str, *argv: str, timeout: float = 30.0) -> str:
    """Run one of Debian's ROS command-line tools; its output (fails on an error)."""
    run = subprocess.run(
        argv, env=ros_env(master_uri), capture_output=True, text=True, timeout=timeout
    )
    assert run.returncode == 0, f"{' '.join(argv)} failed:\n{run.stdout}\n{run.stderr}"
    return run.stdout


class Talker:
    def __init__(self, child: subprocess.Popen[str]) -> None:
        self.child = child
        self.out = Lines(child.stdout, "talker")

    def send(self, line: str) -> None:
        assert self.child.stdin is not None
        self.child.stdin.write(line + "\n")
        self.child.stdin.flush()


def start_talker(master_uri: str, clock: str) -> subprocess.Popen[str]:
    return subprocess.Popen(
        [sys.executable, str(HERE / "talker.py"), clock],
        cwd=ROOT,
        env=ros_env(master_uri),
        stdin=subprocess.PIPE,
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        text=True,
    )


@pytest.fixture
def talker(master_uri: str) -> Iterator[Talker]:
    with start_talker(master_uri, "wall") as child:
        talker = Talker(child)
        try:
            yield talker
        finally:
            if child.poll() is None:
                talker.send("quit")
                try:
                    child.wait(timeout=10)
                except subprocess.TimeoutExpired:
                    child.kill()
                    child.wait(timeout=5)


def listen(master_uri: str, *argv: str) -> subprocess.Popen[str]:
    return subprocess.Popen(
        [DEBIAN_PYTHON, str(HERE / "rospy_listener.py"), *argv],
        env=ros_env(master_uri),
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        text=True,
    )


def test_a_rospy_subscriber_gets_the_latched_map(master_uri: str, talker: Talker) -> None:
    ready = talker.out.wait_for("ready").split()
    host, data_sum = ready[1], int(ready[2])
    with listen(master_uri, "/map", "nav_msgs/OccupancyGrid") as child:
        lines = Lines(child.stdout, "rospy listener")
        heard = json.loads(lines.wait_for("{", timeout_s=60))
        child.wait(timeout=30)
    assert heard.get("error") is None, heard
    assert (heard["width"], heard["height"], heard["sum"]) == (1000, 1000, data_sum)
    print(f"latched 1000x1000 /map reached a new rospy subscriber in {heard['latency']:.3f} s")
    info = ros_tool(master_uri, "rostopic", "info", "/map")
    assert "Type: nav_msgs/OccupancyGrid" in info and host in info, info
    assert host in ros_tool(master_uri, "rosnode", "list").split()


def test_rostopic_pub_and_rosservice_call_reach_the_dronenav_node(
    master_uri: str, talker: Talker
) -> None:
    talker.out.wait_for("ready")
    ros_tool(
        master_uri, "rostopic", "pub", "-1", "/uav/input/goal", "geometry_msgs/Vector3",
        "{x: -2, y: -1, z: 5}",
    )  # fmt: skip
    assert talker.out.wait_for("goal", timeout_s=30).split()[1:] == ["-2.0", "-1.0", "5.0"]
    reply = ros_tool(master_uri, "rosservice", "call", "/talker/toggle", "data: true")
    assert "success: True" in reply and 'message: "ok"' in reply, reply
    assert "std_srvs/SetBool" in ros_tool(master_uri, "rosservice", "type", "/talker/toggle")


def test_a_log_line_reaches_rosout_once(master_uri: str, talker: Talker) -> None:
    talker.out.wait_for("ready")
    with listen(master_uri, "/rosout", "rosgraph_msgs/Log", "3") as child:
        lines = Lines(child.stdout, "rosout listener")
        lines.wait_for("subscribed", timeout_s=30)
        time.sleep(1.0)  # the listener's connection to the talker forms
        talker.send("log hello once")
        talker.out.wait_for("logged")
        heard = json.loads(lines.wait_for("[", timeout_s=30))
        child.wait(timeout=30)
    mine = [m for m in heard if m["msg"] == "hello once"]
    assert mine == [{"name": "/talker", "msg": "hello once"}], f"/rosout carried {heard}"


def test_sim_time_follows_clock_when_use_sim_time_is_set(master_uri: str) -> None:
    ros_tool(master_uri, "rosparam", "set", "/use_sim_time", "true")
    try:
        with start_talker(master_uri, "auto") as child:
            talker = Talker(child)
            talker.out.wait_for("ready")
            talker.send("now")
            assert float(talker.out.wait_for("now").split()[1]) == 0.0
            ros_tool(
                master_uri, "rostopic", "pub", "-1", "/clock", "rosgraph_msgs/Clock",
                "{clock: {secs: 100, nsecs: 500000000}}",
            )  # fmt: skip
            talker.send("now")
            assert float(talker.out.wait_for("now").split()[1]) == 100.5
            talker.send("quit")
            child.wait(timeout=10)
    finally:
        ros_tool(master_uri, "rosparam", "delete", "/use_sim_time")


def test_a_callback_busy_when_rosnode_kill_stops_its_node_finishes_quietly(
    master_uri: str,
) -> None:
    # rospy closes its topics as it shuts down: what a callback still in flight publishes then
    # has nowhere to go, which is no error of the node's (no "callback ... raised" line)
    with subprocess.Popen(
        [sys.executable, str(HERE / "busy_node.py")],
        cwd=ROOT,
        env=ros_env(master_uri),
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        text=True,
    ) as child:
        try:
            out = Lines(child.stdout, "busy_node")
            out.wait_for("ready", timeout_s=60)
            goal = ["/uav/input/goal", "geometry_msgs/Vector3", "{x: 1, y: 2, z: 5}"]
            ros_tool(master_uri, "rostopic", "pub", "-1", *goal)
            out.wait_for("busy", timeout_s=30)
            assert "killed" in ros_tool(master_uri, "rosnode", "kill", "/busy")
            text = out.rest(timeout_s=30)
            assert child.wait(timeout=10) == 0, text
            assert "published" in text, text
            assert "raised" not in text and "Traceback" not in text, text
        finally:
            if child.poll() is None:
                child.kill()
