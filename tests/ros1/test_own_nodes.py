"""A student's own rospy nodes in dronenav's ROS 1 graph: their planner in place of
dronenav's path_planner, their map publisher feeding dronenav's planner, dronenav's
map_server feeding their subscriber. The student's nodes are plain rospy on Debian's Python
(tests/ros1/student_*.py); each test runs its own roscore."""

from __future__ import annotations

import itertools
import json
import shutil
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from dronenav.maps import load_map
from tests.ros1.lab import (
    DRONENAV,
    HERE,
    LAB_NODES,
    child,
    node_names,
    ros_env,
    ros_tool,
    rospy_script,
)
from tests.ros1.roscore import require_ros1, roscore

pytestmark = [pytest.mark.slow, pytest.mark.timeout(400)]

STUDENT_MANIFEST = """<?xml version="1.0"?>
<package format="2">
  <name>student_nav</name>
  <version>0.0.1</version>
  <description>A student's lab nodes.</description>
  <maintainer email="student@example.invalid">student</maintainer>
  <license>MIT</license>
  <exec_depend>rospy</exec_depend>
</package>
"""

# The lab's launch file with the student's planner in place of dronenav's path_planner.
STUDENT_LAUNCH = """<launch>
  <node name="map_server" pkg="dronenav" type="map_server">
    <param name="map_file" value="gap.yaml"/>
  </node>
  <node name="path_planner" pkg="student_nav" type="astar_planner.py" output="screen"/>
  <node name="state_safety" pkg="dronenav" type="state_safety"/>
  <node name="position_controller" pkg="dronenav" type="position_controller"/>
  <node name="quadrotor_sim" pkg="dronenav" type="quadrotor_sim"/>
</launch>
"""


def ros_packages(root: Path) -> Path:
    """dronenav's ROS package and the student's, under ``root``; the folder to put on
    ROS_PACKAGE_PATH."""
    subprocess.run(
        [sys.executable, "-m", "dronenav.stack.ros1.package", str(root)],
        check=True, capture_output=True, timeout=60,
    )  # fmt: skip
    student = root / "student_nav"
    (student / "scripts").mkdir(parents=True)
    (student / "package.xml").write_text(STUDENT_MANIFEST)
    (student / "launch").mkdir()
    (student / "launch" / "lab.launch").write_text(STUDENT_LAUNCH)
    planner = student / "scripts" / "astar_planner.py"
    shutil.copyfile(HERE / "student_planner.py", planner)
    planner.chmod(0o755)
    return root


@pytest.mark.parametrize("launcher_name", ["roslaunch", "dronenav launch --ros1"])
def test_a_students_rospy_planner_replaces_path_planner(launcher_name: str, tmp_path: Path) -> None:
    require_ros1()
    packages = ros_packages(tmp_path / "ros")
    with roscore(tmp_path) as uri:
        env = ros_env(uri, tmp_path, ROS_PACKAGE_PATH=str(packages))
        lab = packages / "student_nav" / "launch" / "lab.launch"
        command = (
            ["roslaunch", "student_nav", "lab.launch"]
            if launcher_name == "roslaunch"
            else [*DRONENAV, "launch", str(lab), "--ros1", "--no-bridge"]
        )
        with child(command, env, launcher_name) as launcher:
            deadline = time.monotonic() + 240
            while not node_names(env) >= LAB_NODES:
                assert launcher.process.poll() is None, launcher.out.text
                assert time.monotonic() < deadline, launcher.out.text
                time.sleep(1.0)
            info = ros_tool(env, "rosnode", "info", "/path_planner")
            assert "/uav/planner/status" not in info, "dronenav's planner runs, not the student's"
            goal = ("-6", "7", "5")  # beyond the wall: through the gap, then left
            probe_argv = rospy_script("gps_probe.py", *goal, "0.5", "200")
            with (
                child(probe_argv, env, "gps probe") as probe,
                child(rospy_script("path_probe.py", "60"), env, "path probe") as path_probe,
            ):
                probe.out.wait_for("listening", timeout_s=30)
                path_probe.out.wait_for("listening", timeout_s=30)
                ros_tool(
                    env, "rostopic", "pub", "-1", "/uav/input/goal", "geometry_msgs/Vector3",
                    "{x: -6, y: 7, z: 5}",
                )  # fmt: skip
                path = json.loads(path_probe.out.wait_for("[", timeout_s=90))
                reached = probe.out.wait_for(" ", timeout_s=220)
            assert reached.startswith("reached"), f"{reached}\n{launcher.out.text}"
            assert path[-1] == [-6.0, 7.0, 5.0] and len(path) >= 3, path
            # the plan went through the gap (x -2 .. 2 m) of the wall at y = 4 m
            assert any(-2 < x < 2 and y > 4 for x, y, _ in path), path
            assert launcher.interrupt(timeout=90) == 0
            out = launcher.out.rest()
        assert "student A*" in out and "process has died" not in out, out
        assert "died" not in out and "still running" not in out, out


PLANNER_ONLY = """<launch>
  <node name="path_planner" pkg="dronenav" type="path_planner"/>
  <node name="quadrotor_sim" pkg="dronenav" type="quadrotor_sim"/>
</launch>
"""


def test_a_students_rospy_map_publisher_feeds_dronenavs_planner(tmp_path: Path) -> None:
    require_ros1()
    launch = tmp_path / "planner.launch"
    launch.write_text(PLANNER_ONLY)
    with roscore(tmp_path) as uri:
        env = ros_env(uri, tmp_path)
        with child(rospy_script("student_map.py"), env, "student map") as student_map:
            student_map.out.wait_for("published", timeout_s=30)
            command = [*DRONENAV, "launch", str(launch), "--ros1", "--no-bridge"]
            with (
                child(command, env, "dronenav launch") as launcher,
                child(rospy_script("path_probe.py", "120"), env, "path probe") as path_probe,
            ):
                launcher.out.wait_for("started 2 node(s)", timeout_s=240)
                path_probe.out.wait_for("listening", timeout_s=30)
                ros_tool(
                    env, "rostopic", "pub", "-1", "/uav/input/goal", "geometry_msgs/Vector3",
                    "{x: -2, y: 3, z: 2}",
                )  # fmt: skip
                path = json.loads(path_probe.out.wait_for("[", timeout_s=130))
                assert launcher.interrupt() == 0
                log = launcher.out.rest()
    assert path and path[-1] == [-2.0, 3.0, 2.0], f"{path}\n{log}"
    assert "Read" not in log  # no dronenav map_server ran: the student's map was planned on
    # the student's wall runs from x = -4 to 2 m at y = 1 .. 1.5 m: the plan goes round its end
    assert max(x for x, _, _ in path) > 2.0, path
    for (x0, y0, _), (x1, y1, _) in itertools.pairwise(path):
        for t in np.linspace(0.0, 1.0, 50):
            x, y = x0 + t * (x1 - x0), y0 + t * (y1 - y0)
            assert not (x < 2.0 and 1.0 <= y < 1.5), f"the path crosses the wall at ({x}, {y})"


def test_dronenavs_map_server_feeds_a_students_rospy_subscriber(tmp_path: Path) -> None:
    require_ros1()
    grid = load_map("gap.yaml")
    with roscore(tmp_path) as uri:
        env = ros_env(uri, tmp_path)
        # what `rosrun dronenav map_server _map_file:=gap.yaml` runs
        server = [sys.executable, "-m", "dronenav.stack.ros1.node", "map_server",
                  "_map_file:=gap.yaml"]  # fmt: skip
        with child(server, env, "map_server") as map_server:
            map_server.out.wait_for("Read a 20 X 20 map", timeout_s=120)
            with child(
                rospy_script("rospy_listener.py", "/map", "nav_msgs/OccupancyGrid"), env, "listener"
            ) as listener:
                heard = json.loads(listener.out.wait_for("{", timeout_s=60))
            assert map_server.interrupt() == 0
    assert heard == heard | {"width": 20, "height": 20}, heard
    assert heard["sum"] == int(np.asarray(grid.data, dtype=np.int64).sum())
