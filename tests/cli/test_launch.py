"""``dronenav launch``: printing plans, errors, and a real run stopped with Ctrl-C."""

from __future__ import annotations

import json
import re
import signal
import socket
import urllib.request
from pathlib import Path

import pytest
import websockets.sync.client
import yaml

from dronenav.cli import main
from dronenav.cli.launch import parse_assignments
from dronenav.errors import DronenavError
from dronenav.planning import DEFAULT_PLANNER
from tests.launch.helpers import FLY_NODES, Command, call_rosapi, write


def test_print_shows_args_params_and_nodes(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["launch", "fly.launch", "map_file:=gap.yaml", "safe_distance:=2", "--print"]) == 0
    out = capsys.readouterr().out
    assert " * map_file: gap.yaml" in out
    assert " * /path_planner/safe_distance: 2" in out
    assert f" * /path_planner/planner: {DEFAULT_PLANNER}" in out
    assert " * /map_server/map_file: gap.yaml" in out
    assert "  /\n    map_server (dronenav/map_server)\n" in out
    assert out.index("map_server (") < out.index("quadrotor_sim (")


def test_options_may_sit_between_args(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["launch", "fly", "--dry-run", "planner:=jps", "safe_distance:=3"]) == 0
    out = capsys.readouterr().out
    assert " * /path_planner/planner: jps" in out
    assert " * /path_planner/safe_distance: 3" in out


def test_nodes_and_dump_params(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["launch", "fly", "--nodes"]) == 0
    assert capsys.readouterr().out.split() == FLY_NODES
    assert main(["launch", "fly", "--dump-params", "safe_distance:=2", "planner:='2'"]) == 0
    dumped = yaml.safe_load(capsys.readouterr().out)
    assert dumped == {
        "/map_server/map_file": "medium0.yaml",
        "/path_planner/planner": "'2'",
        "/path_planner/safe_distance": 2,
    }


def test_print_a_file_with_groups_and_remaps(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    file = write(
        tmp_path,
        "two.launch",
        """
        <launch>
          <group ns="uav1">
            <node name="planner" pkg="dronenav" type="path_planner">
              <remap from="/map" to="/uav1/map"/>
              <param name="label" value="2" type="str"/>
            </node>
          </group>
        </launch>
        """,
    )
    assert main(["launch", str(file), "--print"]) == 0
    out = capsys.readouterr().out
    assert "  /uav1/\n    planner (dronenav/path_planner)  remaps: /map:=/uav1/map" in out
    assert " * /uav1/planner/label: '2'" in out  # quoted: a string, not the int 2


@pytest.mark.parametrize(
    ("words", "message"),
    [
        (["nope.launch"], "no launch file 'nope.launch'"),
        (["fly", "safe_distanse:=2"], "(did you mean: safe_distanse -> safe_distance?)"),
        (
            ["fly", "safe_distance=2"],
            "expected NAME:=VALUE for a launch arg, got 'safe_distance=2'",
        ),
        (["fly", ":=2"], "expected NAME:=VALUE"),
    ],
)
def test_errors_are_one_line(
    words: list[str], message: str, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main(["launch", *words, "--print"]) == 2
    err = capsys.readouterr().err
    assert message in err
    assert err.startswith("dronenav launch: error: ")
    assert err.count("\n") == 1


def test_malformed_file_names_file_and_line(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    file = write(tmp_path, "bad.launch", "<launch>\n  <node name='x' pkg='dronenav'/>\n</launch>\n")
    assert main(["launch", str(file), "--port", "0"]) == 2
    err = capsys.readouterr().err
    assert f"{file}:2: <node name=\"x\">: missing required attribute 'type'" in err


def test_unknown_node_type_is_reported_before_anything_starts(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    file = write(
        tmp_path, "t.launch", '<launch>\n<node name="x" pkg="dronenav" type="planer"/></launch>'
    )
    assert main(["launch", str(file), "--no-bridge"]) == 2
    err = capsys.readouterr().err
    assert f"{file}:2:" in err
    assert "unknown node type 'planer'" in err and "path_planner" in err


def test_bad_speed_is_an_error(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["launch", "fly", "--speed", "0", "--no-bridge"]) == 2
    assert "--speed must be a positive factor, got 0.0" in capsys.readouterr().err


def test_parse_assignments() -> None:
    assert parse_assignments(["a:=1", "b:=x:=y", "a:=2", "c:="]) == {"a": "2", "b": "x:=y", "c": ""}
    with pytest.raises(DronenavError):
        parse_assignments(["a"])


@pytest.mark.slow
@pytest.mark.parametrize("stop_signal", [signal.SIGINT, signal.SIGTERM], ids=["int", "term"])
def test_fly_runs_until_ctrl_c_or_sigterm_and_stops_cleanly(stop_signal: signal.Signals) -> None:
    command = Command("launch", "fly", "map_file:=gap.yaml", "safe_distance:=2", "--no-bridge")
    command.wait_for("press Ctrl-C to stop")
    status, out, err = command.interrupt(sig=stop_signal)
    assert status == 0, err
    assert "Read a 20 X 20 map @ 1.000 m/cell" in err
    assert "started 5 node(s): " + ", ".join(FLY_NODES) in err
    assert f"dronenav launch: {stop_signal.name}: stopped 5 node(s)" in err
    assert "Traceback" not in err + out


@pytest.mark.slow
@pytest.mark.bridge
def test_fly_serves_rosbridge_with_the_launched_nodes() -> None:
    command = Command("launch", "fly.launch", "--port", "0", "--speed", "2")
    line = command.wait_for("rosbridge serving ws://127.0.0.1:")
    match = re.search(r"ws://127\.0\.0\.1:(\d+)", line)
    assert match is not None
    port = int(match.group(1))
    try:
        nodes = call_rosapi(port, "/rosapi/nodes")["nodes"]
        assert set(FLY_NODES) <= set(nodes)
        command.wait_for("press Ctrl-C to stop")
        # A client still connected (subscribed to the GPS stream) must not hold up Ctrl-C.
        with websockets.sync.client.connect(f"ws://127.0.0.1:{port}", open_timeout=10) as ws:
            subscribe = {"op": "subscribe", "topic": "/uav/sensors/gps"}
            ws.send(json.dumps(subscribe | {"type": "geometry_msgs/PoseStamped"}))
            assert json.loads(ws.recv(timeout=10))["topic"] == "/uav/sensors/gps"
            status, _, err = command.interrupt()
    except BaseException:
        command.stop()
        raise
    assert status == 0, err
    assert "running on wall time at 2x" in err
    assert "dronenav launch: SIGINT: stopped 5 node(s)" in err
    assert "Traceback" not in err


@pytest.mark.bridge
def test_a_busy_port_is_an_error_that_stops_the_nodes(capsys: pytest.CaptureFixture[str]) -> None:
    with socket.socket() as busy:
        busy.bind(("127.0.0.1", 0))
        busy.listen()
        port = busy.getsockname()[1]
        assert main(["launch", "fly", "--port", str(port)]) == 2
    err = capsys.readouterr().err
    assert f"cannot serve rosbridge on 127.0.0.1:{port}: the port is in use" in err
    assert "started" not in err  # nothing reported as running


def test_page_options_come_from_the_plan(tmp_path: Path) -> None:
    from dronenav.cli import build_parser
    from dronenav.cli.run import page_options
    from dronenav.launch import load_launch

    words = ["launch", "fly.launch", "map_file:=gap.yaml", "--page", "safe_distance:=2"]
    args = build_parser("launch").parse_args([*words, "--maps-dir", str(tmp_path)])
    page = page_options(
        load_launch("fly.launch", {"map_file": "gap.yaml", "safe_distance": "2"}), args
    )
    assert page is not None
    assert (page.map_file, page.safe_distance, page.planner) == ("gap.yaml", 2, DEFAULT_PLANNER)
    assert page.maps_dir == tmp_path and {"astar", "jps"} <= set(page.planners)
    assert (
        page_options(load_launch("fly.launch", {}), build_parser("launch").parse_args(words[:2]))
        is None
    )


@pytest.mark.parametrize(
    ("words", "message"),
    [
        (["--page", "--no-bridge"], "--page talks to the stack through the bridge"),
        (["--http-port", "0"], "--http-port is the page's port: give --page too"),
    ],
)
def test_page_mistakes_are_one_line(
    capsys: pytest.CaptureFixture[str], words: list[str], message: str
) -> None:
    assert main(["launch", "fly.launch", *words]) == 2
    err = capsys.readouterr().err
    assert err.startswith("dronenav launch: error: ") and message in err and err.count("\n") == 1


@pytest.mark.slow
@pytest.mark.bridge
def test_launch_page_serves_the_page_of_the_launched_map(tmp_path: Path) -> None:
    # the lab's first terminal, with the page: roslaunch ... fly.launch map_file:=gap.yaml
    command = Command(
        "launch", "fly.launch", "map_file:=gap.yaml", "--page", "safe_distance:=2",
        "--port", "0", "--http-port", "0", "--no-browser", "--maps-dir", str(tmp_path),
    )  # fmt: skip
    try:
        url = command.wait_for("dronenav launch: open http://127.0.0.1:").split()[-1]
        with urllib.request.urlopen(url + "config.json", timeout=10) as resp:
            config = json.load(resp)
        assert (config["map_file"], config["safe_distance"]) == ("gap.yaml", 2)
        assert config["maps_dir"] == str(tmp_path)
        with urllib.request.urlopen(url, timeout=10) as resp:
            assert b"dronenav" in resp.read()
        # the page's Pause and Speed have the sim_control node to talk to
        nodes = call_rosapi(config["bridge_port"], "/rosapi/nodes")["nodes"]
        assert "/sim_control" in nodes and set(FLY_NODES) <= set(nodes)
        command.wait_for("press Ctrl-C to stop")
        status, _, err = command.interrupt()
    except BaseException:
        command.stop()
        raise
    assert status == 0, err
    assert "Traceback" not in err
