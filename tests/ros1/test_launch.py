"""The three ways to start dronenav on ROS 1, and the lab's command lines verbatim against it.

``dronenav launch fly.launch --ros1`` (one process per node on the test's own roscore, or on
one it starts itself), the real ``roslaunch dronenav fly.launch`` with dronenav's ROS
package, and ``dronenav fly --ros1`` with the rosbridge endpoint and the page as a ROS node.
Each test starts its own roscore on a free port and stops it; Debian's ROS tools are run as
the lab's handout types them.
"""

from __future__ import annotations

import json
import os
import re
import signal
import subprocess
import time
import urllib.request
from collections.abc import Iterator
from pathlib import Path

import pytest

from dronenav.maps import load_map
from dronenav.ros1 import master_answers
from tests.ros1.lab import (
    DRONENAV,
    LAB_NODES,
    Child,
    child,
    node_names,
    ros_env,
    ros_tool,
    rospy_script,
)
from tests.ros1.roscore import require_ros1, roscore
from tests.support import free_port

pytestmark = [pytest.mark.slow, pytest.mark.timeout(400)]

LAB_LAUNCH = ["launch", "fly.launch", "--ros1", "--no-bridge", "map_file:=gap.yaml",
              "safe_distance:=2"]  # fmt: skip


class Lab:
    def __init__(self, env: dict[str, str], launcher: Child) -> None:
        self.env, self.launcher = env, launcher


@pytest.fixture(scope="module")
def lab(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Lab]:
    """``dronenav launch fly.launch --ros1 map_file:=gap.yaml safe_distance:=2`` on a roscore
    of this module's own."""
    require_ros1()
    home = tmp_path_factory.mktemp("lab")
    with roscore(home) as uri:
        env = ros_env(uri, home)
        with child([*DRONENAV, *LAB_LAUNCH], env, "dronenav launch --ros1") as launcher:
            launcher.out.wait_for("started 5 node(s)", timeout_s=240)
            yield Lab(env, launcher)
            assert launcher.interrupt() == 0, launcher.out.text
            assert "SIGINT: stopped" in launcher.out.rest(), launcher.out.text


def test_launch_starts_one_process_per_node(lab: Lab) -> None:
    names = node_names(lab.env)
    assert names >= LAB_NODES, names
    pids = set()
    for name in LAB_NODES:
        info = ros_tool(lab.env, "rosnode", "info", name)
        pid = re.search(r"Pid: (\d+)", info)
        assert pid, info
        pids.add(int(pid[1]))
    assert len(pids) == len(LAB_NODES), f"the lab's nodes share processes: {pids}"
    assert lab.launcher.process.pid not in pids


def test_rostopic_list_shows_the_lab_topics(lab: Lab) -> None:
    topics = set(ros_tool(lab.env, "rostopic", "list").split())
    wanted = {
        "/map", "/map_metadata", "/uav/path", "/uav/input/goal", "/uav/input/position_request",
        "/uav/input/position", "/uav/input/velocity", "/uav/sensors/gps",
        "/uav/sensors/at_waypoint", "/rosout",
    }  # fmt: skip
    assert wanted <= topics, sorted(wanted - topics)


def test_rostopic_echo_n1_map_prints_the_map(lab: Lab) -> None:
    out = ros_tool(lab.env, "rostopic", "echo", "-n1", "/map")
    assert "width: 20" in out and "height: 20" in out and "resolution: 1.0" in out, out[:800]
    data = re.search(r"data: \[([^\]]*)\]", out)
    assert data, out[:800]
    cells = [int(v) for v in data[1].split(",")]
    assert cells == [int(v) for v in load_map("gap.yaml").data], "the map's cells differ"


def test_rosnode_list_shows_the_lab_node_names(lab: Lab) -> None:
    assert node_names(lab.env) == LAB_NODES | {"/rosout"}


def test_rosparam_get_reads_the_launch_args(lab: Lab) -> None:
    assert ros_tool(lab.env, "rosparam", "get", "/path_planner/safe_distance").strip() == "2"
    assert ros_tool(lab.env, "rosparam", "get", "/map_server/map_file").strip() == "gap.yaml"


def test_rosservice_call_change_map(lab: Lab) -> None:
    gap = [int(v) for v in load_map("gap.yaml").data]
    medium0 = [int(v) for v in load_map("medium0.yaml").data]
    assert gap != medium0
    try:
        reply = ros_tool(lab.env, "rosservice", "call", "/change_map", "map_url: 'medium0.yaml'")
        assert "result: 0" in reply, reply[-400:]
        out = ros_tool(lab.env, "rostopic", "echo", "-n1", "/map")
        data = re.search(r"data: \[([^\]]*)\]", out)
        assert data and [int(v) for v in data[1].split(",")] == medium0
        missing = ros_tool(lab.env, "rosservice", "call", "/change_map", "map_url: 'nope.yaml'")
        assert "result: 1" in missing, missing  # RESULT_MAP_DOES_NOT_EXIST, the map is kept
    finally:
        ros_tool(lab.env, "rosservice", "call", "/change_map", "map_url: 'gap.yaml'")


def test_rostopic_pub_goal_flies_the_drone_there(lab: Lab) -> None:
    probe_argv = rospy_script("gps_probe.py", "-2", "-1", "5", "0.5", "150")
    with (
        child(probe_argv, lab.env, "probe") as probe,
        child(rospy_script("path_probe.py", "120"), lab.env, "path probe") as path_probe,
    ):
        probe.out.wait_for("listening", timeout_s=30)
        path_probe.out.wait_for("listening", timeout_s=30)
        # the lab's line, as typed: rostopic pub latches and runs until Ctrl-C
        pub = ["rostopic", "pub", "/uav/input/goal", "geometry_msgs/Vector3",
               "{x: -2, y: -1, z: 5}"]  # fmt: skip
        with child(pub, lab.env, "rostopic pub") as publisher:
            path = json.loads(path_probe.out.wait_for("[", timeout_s=130))
            reached = probe.out.wait_for(" ", timeout_s=170)
            assert reached.startswith("reached"), reached
            publisher.interrupt(timeout=20)
    assert path[-1] == [-2.0, -1.0, 5.0], path  # the plan, as /uav/path carried it
    assert "/path_planner] planned" in lab.launcher.out.wait_for("planned", timeout_s=10)
    assert "goal (-2, -1, 5) reached" in lab.launcher.out.wait_for("reached", timeout_s=10)


def test_rosnode_kill_ends_that_node_alone(tmp_path: Path) -> None:
    require_ros1()
    with roscore(tmp_path) as uri:
        env = ros_env(uri, tmp_path)
        with child([*DRONENAV, *LAB_LAUNCH], env, "dronenav launch --ros1") as launcher:
            launcher.out.wait_for("started 5 node(s)", timeout_s=240)
            assert "killed" in ros_tool(env, "rosnode", "kill", "/path_planner")
            line = launcher.out.wait_for("/path_planner", timeout_s=30)
            assert "node /path_planner exited cleanly; 4 node(s) still running" in line, line
            assert node_names(env) == (LAB_NODES - {"/path_planner"}) | {"/rosout"}
            gps = ros_tool(env, "rostopic", "echo", "-n1", "/uav/sensors/gps", timeout=30)
            assert "position:" in gps  # the simulator keeps flying
            # a node process that dies is one line too, and the rest keeps running
            pid = int(
                re.findall(r"Pid: (\d+)", ros_tool(env, "rosnode", "info", "/quadrotor_sim"))[0]
            )
            os.kill(pid, signal.SIGKILL)
            line = launcher.out.wait_for("/quadrotor_sim", timeout_s=30)
            assert "node /quadrotor_sim was killed by SIGKILL; 3 node(s) still running" in line
            assert "/map_server" in node_names(env)
            out = ros_tool(env, "rostopic", "echo", "-n1", "/map_metadata", timeout=30)
            assert "width: 20" in out
            assert launcher.interrupt() == 0
            rest = launcher.out.rest()
        assert "Traceback" not in rest, rest
        time.sleep(0.5)
        # the master forgets what the stopped nodes offered (rosnode cleanup is not needed)
        assert not {"/map_server", "/state_safety"} & node_names(env)


def test_launch_starts_a_roscore_when_none_answers_and_stops_it(tmp_path: Path) -> None:
    require_ros1()
    launch = tmp_path / "map_only.launch"
    launch.write_text(
        '<launch><node name="map_server" pkg="dronenav" type="map_server">'
        '<param name="map_file" value="gap.yaml"/></node></launch>'
    )
    uri = f"http://127.0.0.1:{free_port()}"
    assert not master_answers(uri)
    env = ros_env(uri, tmp_path)
    with child(
        [*DRONENAV, "launch", str(launch), "--ros1", "--no-bridge"], env, "launch"
    ) as launcher:
        line = launcher.out.wait_for("started roscore", timeout_s=60)
        assert f"no ROS master answered at {uri}; started roscore at {uri}" in line, line
        launcher.out.wait_for("started 1 node(s)", timeout_s=120)
        assert node_names(env) == {"/map_server", "/rosout"}
        assert "/map" in ros_tool(env, "rostopic", "list").split()
        assert launcher.interrupt() == 0
        assert f"stopped the roscore at {uri}" in launcher.out.rest()
    assert not master_answers(uri)


def test_roslaunch_runs_the_ros_package(tmp_path: Path) -> None:
    require_ros1()
    env = ros_env("http://127.0.0.1:1", tmp_path, ROS_PACKAGE_PATH="/nonexistent")
    made = subprocess.run(
        [*DRONENAV[:1], "-m", "dronenav.stack.ros1.package", str(tmp_path / "ros")],
        env=env, capture_output=True, text=True, timeout=60,
    )  # fmt: skip
    assert made.returncode == 0, made.stderr
    # what `eval "$(python -m dronenav.stack.ros1.package DIR)"` runs
    assert made.stdout == f"export ROS_PACKAGE_PATH={tmp_path / 'ros'}:/nonexistent\n"
    package = tmp_path / "ros" / "dronenav"
    assert (package / "package.xml").read_text().count('<package format="2">') == 1
    with roscore(tmp_path) as uri:
        env = ros_env(uri, tmp_path, ROS_PACKAGE_PATH=str(tmp_path / "ros"))
        command = ["roslaunch", "dronenav", "fly.launch", "map_file:=gap.yaml", "safe_distance:=2"]
        with child(command, env, "roslaunch") as launcher:
            deadline = time.monotonic() + 240
            while not node_names(env) >= LAB_NODES:
                assert launcher.process.poll() is None, launcher.out.text
                assert time.monotonic() < deadline, launcher.out.text
                time.sleep(1.0)
            assert ros_tool(env, "rosparam", "get", "/path_planner/safe_distance").strip() == "2"
            assert "width: 20" in ros_tool(env, "rostopic", "echo", "-n1", "/map")
            info = ros_tool(env, "rosnode", "info", "/path_planner")
            assert "/uav/input/goal" in info and "/uav/path" in info, info
            assert launcher.interrupt(timeout=90) == 0
            out = launcher.out.rest()
        assert "process has died" not in out, out
        assert "path_planner: stopped (SIGINT)" in out, out
        assert not LAB_NODES & node_names(env)


def test_fly_ros1_serves_the_bridge_and_the_page_as_a_ros_node(tmp_path: Path) -> None:
    require_ros1()
    from dronenav.graph import open_transport
    from dronenav.msgs import Path as PathMsg
    from dronenav.msgs import Vector3

    with roscore(tmp_path) as uri:
        env = ros_env(uri, tmp_path)
        fly = [*DRONENAV, "fly", "--ros1", "--map", "gap", "--port", "0", "--http-port", "0",
               "--no-browser", "--maps-dir", str(tmp_path / "maps")]  # fmt: skip
        with child(fly, env, "dronenav fly --ros1") as flying:
            page = flying.out.wait_for("open http://", timeout_s=240).split()[1]
            bridge = re.search(r"rosbridge serving (ws://\S+)", flying.out.text)
            assert bridge, flying.out.text
            assert node_names(env) == LAB_NODES | {"/rosout", "/rosbridge_websocket"}
            with urllib.request.urlopen(page.rstrip("/") + "/config.json", timeout=10) as r:
                config = json.load(r)
            assert bridge[1].endswith(f":{config['bridge_port']}")
            assert config["safe_distance"] == 1 and config["map_file"] == "gap"
            # a rosbridge client (as the page is) sees the ROS graph and drives the drone
            port = int(bridge[1].rsplit(":", 1)[1])
            with open_transport("rosbridge", port=port) as transport:
                assert set(transport.node_names()) >= LAB_NODES
                paths: list[PathMsg] = []
                transport.register_node("/page")
                transport.subscribe("/page", "/uav/path", PathMsg, paths.append, queue_size=1)
                pub = transport.advertise(
                    "/page", "/uav/input/goal", Vector3, latch=False, queue_size=1
                )
                deadline = time.monotonic() + 120
                while not any(p.poses for p in paths) and time.monotonic() < deadline:
                    pub.publish(Vector3(x=-2, y=-1, z=5))
                    time.sleep(1.0)
                planned = [p for p in paths if p.poses]
                assert planned, f"no plan on /uav/path reached the rosbridge client: {paths}"
                end = planned[0].poses[-1].pose.position
                assert (end.x, end.y) == (-2.0, -1.0)
            assert flying.interrupt() == 0
            assert "SIGINT: stopped" in flying.out.rest()
