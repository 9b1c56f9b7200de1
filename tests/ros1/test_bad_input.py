"""Bad input from ROS: logged in one line and dropped, and every node stays up.

The lab's nodes run under ``dronenav launch fly.launch --ros1`` on this test's own roscore
(with the rosbridge endpoint on a free port); Debian's ``rostopic pub`` sends what a broken
node or a typo sends.
"""

from __future__ import annotations

import time
from pathlib import Path

import pytest

from dronenav.graph import open_transport
from dronenav.msgs import Path as PathMsg
from tests.ros1.lab import DRONENAV, LAB_NODES, child, node_names, ros_env, ros_tool
from tests.ros1.roscore import require_ros1, roscore

pytestmark = [pytest.mark.slow, pytest.mark.timeout(400)]


def test_bad_input_from_ros_is_logged_and_dropped(tmp_path: Path) -> None:
    require_ros1()
    with roscore(tmp_path) as uri:
        env = ros_env(uri, tmp_path)
        command = [*DRONENAV, "launch", "fly.launch", "--ros1", "--port", "0",
                   "map_file:=gap.yaml"]  # fmt: skip
        with child(command, env, "dronenav launch --ros1") as launcher:
            launcher.out.wait_for("started 6 node(s)", timeout_s=240)
            bridge = launcher.out.wait_for("rosbridge serving", timeout_s=10).split()[-1]
            out = launcher.out

            def pub_once(topic: str, kind: str, text: str) -> None:
                ros_tool(env, "rostopic", "pub", "-1", topic, kind, text, timeout=60)

            # an OccupancyGrid whose data is not width x height cells
            pub_once("/map", "nav_msgs/OccupancyGrid",
                     "{info: {width: 3, height: 3, resolution: 1.0}, data: [0, 0]}")  # fmt: skip
            line = out.wait_for("ignoring the map on /map", timeout_s=30)
            assert "data holds 2 cells, not width x height = 3 x 3 = 9" in line, line

            # goals that are not finite
            pub_once("/uav/input/goal", "geometry_msgs/Vector3", "{x: .nan, y: 0, z: 5}")
            line = out.wait_for("goal is not usable", timeout_s=30)
            assert "[/path_planner]" in line and "x is nan" in line, line
            pub_once("/uav/input/goal", "geometry_msgs/Vector3", "{x: 1, y: .inf, z: 5}")
            line = out.wait_for("goal is not usable", timeout_s=30)
            assert "y is inf" in line, line

            # a Path with no poses: no node takes /uav/path in; the page's bridge relays it
            port = int(bridge.rsplit(":", 1)[1])
            with open_transport("rosbridge", port=port) as transport:
                paths: list[PathMsg] = []
                transport.register_node("/viewer")
                transport.subscribe("/viewer", "/uav/path", PathMsg, paths.append, queue_size=5)
                pub_once("/uav/path", "nav_msgs/Path", "{header: {frame_id: map}, poses: []}")
                deadline = time.monotonic() + 30
                while not any(not p.poses for p in paths) and time.monotonic() < deadline:
                    time.sleep(0.1)
                assert any(not p.poses for p in paths), paths

            # a publisher of another type on a lab topic: ROS refuses it; the log says so once
            wrong = ["rostopic", "pub", "/uav/input/goal", "std_msgs/String", "data: hi"]
            with child(wrong, env, "wrong-type rostopic pub") as publisher:
                line = out.wait_for("refused a publisher on /uav/input/goal", timeout_s=60)
                assert "[/path_planner]" in line and "publishes std_msgs/String" in line, line
                assert "the topic carries geometry_msgs/Vector3" in line, line
                time.sleep(3.0)  # rospy retries the connection: no line more, no traceback
                publisher.interrupt(timeout=20)

            # every node is still up, and a good goal still plans
            assert node_names(env) >= LAB_NODES | {"/rosbridge_websocket"}
            pub_once("/uav/input/goal", "geometry_msgs/Vector3", "{x: -2, y: -1, z: 5}")
            assert "[/path_planner] planned" in out.wait_for("planned", timeout_s=60)
            assert launcher.interrupt() == 0
            rest = launcher.out.rest()
        seen = out.text
        assert seen.count("refused a publisher on /uav/input/goal") == 1, seen
        assert "Traceback" not in seen and "still running" not in rest, seen
