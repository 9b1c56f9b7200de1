"""The parts of dronenav's ROS 1 launching that need no ROS: rospy's command-line words, the
package's files and its ROS_PACKAGE_PATH line, where a roscore goes, the options' checks."""

from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path

import pytest

from dronenav.cli._ros1 import run_ros1
from dronenav.errors import DronenavError
from dronenav.launch import load_launch
from dronenav.ros1 import (
    DEFAULT_MASTER_URI,
    Roscore,
    find_executable,
    ros_packages,
    roscore_port_for,
    roscore_started_line,
)
from dronenav.stack.ros1.launcher import Ros1Launch, Ros1LaunchOptions
from dronenav.stack.ros1.node import BRIDGE_TYPE, RosbridgeNode, _split_rospy_words, node_class
from dronenav.stack.ros1.package import executables, export_line, write_package
from tests.support import free_port


def test_rospy_words_are_split_from_the_nodes_own() -> None:
    words = ["gap.yaml", "_safe_distance:=2", "__name:=pp", "__log:=/tmp/x.log",
             "__master:=http://10.0.0.1:11311", "__ip:=10.0.0.2", "/map:=/m"]  # fmt: skip
    rest, special = _split_rospy_words(words)
    assert rest == ["gap.yaml", "_safe_distance:=2", "__name:=pp", "/map:=/m"]
    assert special == {"__log": "/tmp/x.log", "__master": "http://10.0.0.1:11311",
                       "__ip": "10.0.0.2"}  # fmt: skip


def test_node_types_are_the_labs_and_the_bridge() -> None:
    assert node_class(BRIDGE_TYPE) is RosbridgeNode
    assert node_class("path_planner.py").__name__ == "PathPlanner"
    with pytest.raises(DronenavError, match=r"unknown node type 'nope'.*known types: .*map_server"):
        node_class("nope")


def test_the_package_has_a_manifest_the_launch_files_and_one_executable_per_type(
    tmp_path: Path,
) -> None:
    root = write_package(tmp_path, python="/opt/venv/bin/python")
    manifest = (root / "package.xml").read_text()
    assert '<package format="2">' in manifest and "<name>dronenav</name>" in manifest
    assert (root / "fly.launch").read_text() == load_launch("fly.launch").files[0].read_text()
    assert sorted(p.name for p in (root / "nodes").iterdir()) == sorted(executables())
    script = root / "nodes" / "path_planner"
    assert os.access(script, os.X_OK)
    text = script.read_text()
    assert text.startswith("#!/opt/venv/bin/python\n") and 'main(type_name="path_planner")' in text
    again = write_package(tmp_path, python=sys.executable)  # rewritten, not added to
    assert again == root and sys.executable in (root / "nodes" / "map_server").read_text()


def test_the_export_line_puts_the_folder_first_once() -> None:
    folder = Path("/x/ros")
    assert export_line(folder, None) == "export ROS_PACKAGE_PATH=/x/ros"
    assert export_line(folder, "/a:/x/ros:/b") == "export ROS_PACKAGE_PATH=/x/ros:/a:/b"
    assert export_line(Path("/with space"), "") == "export ROS_PACKAGE_PATH='/with space'"


def test_a_roscore_goes_on_the_local_uris_port_else_a_free_one() -> None:
    free, taken = (lambda port: True), (lambda port: False)
    assert roscore_port_for("http://127.0.0.1:23456", free) == 23456
    assert roscore_port_for("http://localhost:23457/", free) == 23457
    # ROS's own default, where rostopic & co look when ROS_MASTER_URI is unset
    assert roscore_port_for(DEFAULT_MASTER_URI, free) == 11311
    for uri, is_free in ((DEFAULT_MASTER_URI, taken), ("http://10.1.2.3:23458", free)):
        port = roscore_port_for(uri, is_free)
        assert port not in (11311, 23458) and port > 1024


def test_a_roscore_elsewhere_than_asked_says_what_to_export(tmp_path: Path) -> None:
    where_asked = Roscore(11311, log=tmp_path / "roscore.log")  # made, never started
    assert roscore_started_line(DEFAULT_MASTER_URI, where_asked) == (
        "no ROS master answered at http://localhost:11311; started roscore at "
        "http://127.0.0.1:11311"
    )
    elsewhere = Roscore(40123, log=tmp_path / "roscore.log")
    for asked in (DEFAULT_MASTER_URI, "http://10.1.2.3:11311"):
        assert roscore_started_line(asked, elsewhere) == (
            f"no ROS master answered at {asked}; started roscore at http://127.0.0.1:40123; "
            "for the ROS tools in other terminals: export ROS_MASTER_URI=http://127.0.0.1:40123"
        )


def test_options_are_checked_once() -> None:
    with pytest.raises(DronenavError, match="http://HOST:PORT"):
        Ros1LaunchOptions(master_uri="localhost:11311")
    with pytest.raises(DronenavError, match="bridge=True"):
        from dronenav.stack import PageOptions

        Ros1LaunchOptions(page=PageOptions(maps_dir=Path(".")))
    with pytest.raises(DronenavError, match="start_timeout"):
        Ros1LaunchOptions(start_timeout=0)


def test_an_unknown_node_type_starts_nothing(tmp_path: Path) -> None:
    launch = tmp_path / "bad.launch"
    launch.write_text('<launch><node name="x" pkg="dronenav" type="nope"/></launch>')
    uri = f"http://127.0.0.1:{free_port()}"  # nothing answers: no roscore may be started
    lines: list[str] = []
    with pytest.raises(DronenavError, match=r'bad.launch:1: <node name="x">: unknown node type'):
        Ros1Launch(load_launch(launch), Ros1LaunchOptions(master_uri=uri), say=lines.append).start()
    assert lines == []


def test_no_master_and_no_roscore_to_start_is_one_line() -> None:
    uri = f"http://127.0.0.1:{free_port()}"
    options = Ros1LaunchOptions(master_uri=uri, start_master=False)
    with pytest.raises(DronenavError, match=f"^no ROS master answers at {uri}$"):
        Ros1Launch(load_launch("fly.launch"), options).start()


def test_speed_is_refused_over_ros1() -> None:
    args = argparse.Namespace(speed=2.0)
    with pytest.raises(DronenavError, match="--speed needs dronenav's own graph"):
        run_ros1(load_launch("fly.launch"), args, "dronenav launch", bridge=False, bridge_port=0)


def test_ros_packages_and_their_executables_are_found_as_rospack_finds_them(
    tmp_path: Path,
) -> None:
    for name, folder in (("student_nav", "ws/a/student_nav"), ("other", "ws/b/other"),
                         ("hidden", "ws/c/hidden")):  # fmt: skip
        (tmp_path / folder / "scripts").mkdir(parents=True)
        (tmp_path / folder / "package.xml").write_text(
            f'<package format="2"><name> {name} </name></package>'
        )
    (tmp_path / "ws" / "c" / "CATKIN_IGNORE").write_text("")
    script = tmp_path / "ws/a/student_nav/scripts/planner.py"
    script.write_text("#!/usr/bin/python3\n")
    (tmp_path / "ws/a/student_nav/scripts/notes.txt").write_text("")
    found = ros_packages(f"{tmp_path / 'ws'}:/nonexistent")
    assert found == {"student_nav": tmp_path / "ws/a/student_nav", "other": tmp_path / "ws/b/other"}
    assert find_executable(found["student_nav"], "planner.py") is None  # not executable yet
    script.chmod(0o755)
    assert find_executable(found["student_nav"], "planner.py") == script
    assert find_executable(found["student_nav"], "notes.txt") is None


def test_another_packages_node_must_be_on_ros_package_path(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    launch = tmp_path / "mine.launch"
    launch.write_text('<launch><node name="path_planner" pkg="student_nav" type="p.py"/></launch>')
    (tmp_path / "student_nav").mkdir()
    (tmp_path / "student_nav" / "package.xml").write_text(
        "<package><name>student_nav</name></package>"
    )
    monkeypatch.setenv("ROS_PACKAGE_PATH", str(tmp_path))
    plan = load_launch(launch, more_packages=ros_packages())
    uri = f"http://127.0.0.1:{free_port()}"
    with pytest.raises(DronenavError, match=r"no executable file 'p.py' in package student_nav"):
        Ros1Launch(plan, Ros1LaunchOptions(master_uri=uri)).start()
    monkeypatch.setenv("ROS_PACKAGE_PATH", "/nonexistent")
    with pytest.raises(DronenavError, match="package 'student_nav' is not on ROS_PACKAGE_PATH"):
        Ros1Launch(plan, Ros1LaunchOptions(master_uri=uri)).start()
