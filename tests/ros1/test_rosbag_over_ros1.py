"""ROS's own bag tools over a flight flown by ``dronenav launch fly.launch --ros1``: ``rosbag
record -a`` records it, and ``rosbag play`` of that bag into a master where only the page's
node runs (``dronenav launch`` of a launch file with no nodes, ``--page``) flies the drone on
the page in Chromium."""

from __future__ import annotations

import math
import os
import shutil
import signal
import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest
import yaml

from tests.ros1.lab import DRONENAV, child, ros_env, ros_tool
from tests.ros1.roscore import require_ros1, roscore
from tests.support import require
from tests.web.conftest import VIEWPORT, chromium  # noqa: F401  (the browser fixture)

pytestmark = [pytest.mark.slow, pytest.mark.timeout(400)]

FLY = [*DRONENAV, "launch", "fly.launch", "--ros1", "--no-bridge", "map_file:=gap.yaml"]
GOAL = "{x: -2, y: -1, z: 5}"


def _require_rosbag() -> None:
    require_ros1()
    require(shutil.which("rosbag") is not None, "Debian's rosbag (apt-get install ros-core)")


@pytest.fixture(scope="module")
def ros_flight_bag(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Path]:
    """``rosbag record -a`` of fly.launch's five node processes on a roscore of its own, from
    before a goal is sent with ``rostopic pub`` until the launcher says it was reached."""
    _require_rosbag()
    home = tmp_path_factory.mktemp("ros_flight")
    bag = home / "flight.bag"
    with roscore(home) as uri:
        env = ros_env(uri, home)
        with child(FLY, env, "dronenav launch fly.launch --ros1") as launcher:
            launcher.out.wait_for("started 5 node(s)", timeout_s=240)
            record = ["rosbag", "record", "-a", "-q", "-O", str(bag)]
            with child(record, env, "rosbag record -a") as recorder:
                time.sleep(3.0)  # rosbag record subscribes to each topic the master lists
                pub = ["rostopic", "pub", "/uav/input/goal", "geometry_msgs/Vector3", GOAL]
                with child(pub, env, "rostopic pub"):
                    launcher.out.wait_for("reached", timeout_s=170)
                time.sleep(1.0)
                # Ctrl-C to its process group (rosbag's script and its recorder): the bag is
                # closed, flight.bag.active becomes flight.bag
                os.killpg(recorder.process.pid, signal.SIGINT)
                deadline = time.monotonic() + 30
                while not bag.is_file() and time.monotonic() < deadline:
                    time.sleep(0.2)
                recorder.process.wait(timeout=30)
    assert bag.is_file(), sorted(p.name for p in home.iterdir())
    yield bag


def test_rosbag_record_a_of_a_flight_over_ros(ros_flight_bag: Path, tmp_path: Path) -> None:
    env = ros_env("http://127.0.0.1:1", tmp_path)  # rosbag info reads the file, no master
    info = ros_tool(env, "rosbag", "info", "--yaml", "-k", "topics", str(ros_flight_bag))
    topics = {t["topic"]: (t["messages"], t["type"]) for t in yaml.safe_load(info)}
    assert topics["/map"] == (1, "nav_msgs/OccupancyGrid"), info
    gps, gps_type = topics["/uav/sensors/gps"]
    assert gps_type == "geometry_msgs/PoseStamped" and gps > 100, info  # 100 Hz, several s
    path, path_type = topics["/uav/path"]
    assert path_type == "nav_msgs/Path" and path >= 1, info
    assert topics["/uav/input/goal"][1] == "geometry_msgs/Vector3", info


@pytest.mark.browser
def test_rosbag_play_into_the_page_over_ros(
    ros_flight_bag: Path,
    tmp_path: Path,
    chromium: Any,  # noqa: F811
) -> None:
    _require_rosbag()
    # the page's node alone: a launch file with no nodes, with the bridge and the page
    empty = tmp_path / "page.launch"
    empty.write_text("<launch/>\n")
    page_only = [*DRONENAV, "launch", str(empty), "--ros1", "--page", "--port", "0",
                 "--http-port", "0", "--no-browser", "--maps-dir", str(tmp_path / "maps")]  # fmt: skip
    with roscore(tmp_path) as uri:
        env = ros_env(uri, tmp_path)
        with child(page_only, env, "dronenav launch page.launch --ros1 --page") as launcher:
            url = launcher.out.wait_for("open http://", timeout_s=240).split()[1]
            nodes = set(ros_tool(env, "rosnode", "list").split())
            assert nodes == {"/rosout", "/rosbridge_websocket"}, nodes
            context = chromium.new_context(viewport=VIEWPORT, device_scale_factor=1)
            try:
                page = context.new_page()
                errors: list[str] = []
                page.on("pageerror", lambda e: errors.append(str(e)))
                page.goto(url)

                def wait(expression: str, timeout_s: float, arg: Any = None) -> Any:
                    return page.wait_for_function(expression, arg=arg, timeout=timeout_s * 1000)

                wait("() => window.dronenav && window.dronenav.ros.connected", 30)
                # -l: played over and over, so the page sees the flight whenever it looks
                play = ["rosbag", "play", "-q", "-l", str(ros_flight_bag)]
                with child(play, env, "rosbag play"):
                    # the bag's latched /map, drawn
                    wait("() => window.dronenav.view.map !== null", 60)
                    width = page.evaluate("() => window.dronenav.view.map.width")
                    assert width == 20  # gap.yaml
                    wait("() => window.dronenav.view.drone !== null", 60)
                    first = page.evaluate("() => window.dronenav.view.drone")
                    # the drone moves on the page as the recorded GPS plays
                    wait(
                        "([x, y]) => { const d = window.dronenav.view.drone; "
                        "return Math.hypot(d.x - x, d.y - y) > 0.5; }",
                        60,
                        [first["x"], first["y"]],
                    )
                    later = page.evaluate("() => window.dronenav.view.drone")
                    assert math.hypot(later["x"] - first["x"], later["y"] - first["y"]) > 0.5
                assert errors == [], errors
            finally:
                context.close()
            assert launcher.interrupt() == 0
