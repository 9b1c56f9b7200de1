"""`dronenav fly`: options, ports, and a real run in a subprocess (stack, bridge and page)."""

from __future__ import annotations

import _socket
import json
import os
import shutil
import signal
import socket
import subprocess
import sys
import urllib.request
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest
from websockets.sync.client import connect

from dronenav.cli import main
from dronenav.cli.fly import has_display
from dronenav.errors import DronenavError
from dronenav.maps import data_dir
from dronenav.stack import FlyOptions, fly_stack, map_argument, pick_port
from tests.support import DEFAULT_PORTS, ROOT, Lines, NetworkNamespace, free_port


@pytest.fixture
def busy_port() -> Iterator[int]:
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as sock:
        sock.bind(("127.0.0.1", 0))
        sock.listen()
        yield sock.getsockname()[1]


def test_help_ends_with_an_example(capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit) as info:
        main(["fly", "--help"])
    assert info.value.code == 0
    out = capsys.readouterr().out
    for flag in ("--map", "--safe-distance", "--planner", "--port", "--http-port", "--no-browser"):
        assert flag in out
    assert "example:\n  dronenav fly" in out


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["--planner", "nope"], "--planner 'nope' is unknown; known: "),
        (
            ["--planner", "none.py:AStarPlanner"],
            "--planner: planner 'none.py:AStarPlanner': there is no file none.py",
        ),
        (["--safe-distance", "-1"], "--safe-distance must be a whole number of cells >= 0"),
        (["--speed", "0"], "--speed must be a factor in 0.01 .. 100"),
        (["--port", "70000"], "--port must be a TCP port"),
        (["--map", "no_such_map"], "no_such_map: map file not found"),
    ],
)
def test_bad_options_are_one_line_errors(
    capsys: pytest.CaptureFixture[str], argv: list[str], message: str
) -> None:
    assert main(["fly", "--no-browser", "--port", "0", "--http-port", "0", *argv]) == 2
    err = capsys.readouterr().err
    assert err.startswith("dronenav fly: error: ")
    assert message in err
    assert err.count("\n") == 1


def test_ports_default_or_fall_back_when_taken(busy_port: int) -> None:
    assert pick_port(None, busy_port) == 0  # the default is taken: any free port
    assert pick_port(1234, busy_port) == 1234  # asked for: used as it is
    with socket.socket() as free:
        free.bind(("127.0.0.1", 0))
        port = free.getsockname()[1]
    assert pick_port(None, port) == port


def test_an_explicit_busy_port_fails_and_stops_what_started(busy_port: int, tmp_path: Path) -> None:
    stack = fly_stack(
        FlyOptions(bridge_port=0, http_port=busy_port, maps_dir=tmp_path, open_browser=False)
    )
    with pytest.raises(DronenavError, match=f"cannot listen on 127.0.0.1:{busy_port}"):
        stack.start()
    assert stack.graph.stopped
    assert stack.graph.node_names() == []


def test_a_path_map_is_passed_absolute(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    assert map_argument("gap.yaml") == "gap.yaml"  # packaged: by name
    for name in ("gap.yaml", "gap.pgm"):
        shutil.copy(data_dir() / name, tmp_path / name)
    monkeypatch.chdir(tmp_path)
    # a file of that name here wins, as a path, and travels absolute
    assert map_argument("gap.yaml") == str(tmp_path.resolve() / "gap.yaml")


def test_display_detection(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(sys, "platform", "linux")
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    assert not has_display()
    monkeypatch.setenv("WAYLAND_DISPLAY", "wayland-0")
    assert has_display()


def start_fly(
    home: Path, *args: str, namespace: NetworkNamespace | None = None
) -> tuple[subprocess.Popen[str], Lines, Lines]:
    """``dronenav fly ARGS`` as a fresh install runs it: ``home`` as its home folder, no display
    (in ``namespace`` when given); its output read with deadlines."""
    env = dict(os.environ, HOME=str(home), PYTHONUNBUFFERED="1")
    env.pop("DISPLAY", None)
    env.pop("WAYLAND_DISPLAY", None)
    argv = [sys.executable, "-m", "dronenav", "fly", *args]
    proc = subprocess.Popen(
        argv if namespace is None else namespace.command(*argv),
        cwd=ROOT,
        env=env,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    return proc, Lines(proc.stdout, "stdout"), Lines(proc.stderr, "stderr")


@pytest.fixture
def namespace() -> Iterator[NetworkNamespace]:
    """A network namespace of the test's own, where 8080 and 9090 are free (the machine's are
    never touched: a bare ``dronenav fly`` runs in here)."""
    made = NetworkNamespace()
    try:
        yield made
    finally:
        made.close()


def holding(ports: tuple[int, ...]) -> list[socket.socket]:
    """Listening sockets on ``ports`` of 127.0.0.1, as another program holds them."""
    held = []
    for port in ports:
        sock = socket.socket()
        _socket.socket.bind(sock, ("127.0.0.1", port))  # past the suite's refusal: in a namespace
        sock.listen()
        held.append(sock)
    return held


def check_a_bare_fly(
    namespace: NetworkNamespace, home: Path, stop_signal: signal.Signals, taken: bool
) -> None:
    proc, out, err = start_fly(home, namespace=namespace)
    try:
        bridge_line = out.wait_for("rosbridge on ", timeout_s=60)
        url = out.wait_for("open http://", timeout_s=10).split()[1]
        assert url.startswith("http://127.0.0.1:")
        assert url.startswith("http://127.0.0.1:8080/") is not taken

        def ask() -> tuple[dict[str, Any], bytes, dict[str, Any]]:
            with urllib.request.urlopen(url + "config.json", timeout=10) as resp:
                config = json.load(resp)
            with urllib.request.urlopen(url, timeout=10) as resp:
                page = resp.read()
            # the bridge the page is told about serves the stack's latched map
            with connect(f"ws://127.0.0.1:{config['bridge_port']}", open_timeout=10) as ws:
                ws.send(json.dumps({"op": "subscribe", "topic": "/map_metadata"}))
                reply = json.loads(ws.recv(timeout=10))
            return config, page, reply

        config, page, reply = namespace.call(ask)
        assert config["maps_dir"] == str(home / "dronenav-maps")
        assert config["map_file"] == "medium0.yaml"
        bridge_port = config["bridge_port"]
        if taken:
            assert bridge_port != 9090
            assert bridge_line == (
                f"rosbridge on ws://127.0.0.1:{bridge_port}  (9090 was taken: "
                f"give --port {bridge_port} to dronenav topic, param, ...)\n"
            )
        else:
            assert bridge_line == "rosbridge on ws://127.0.0.1:9090\n"
        assert b"dronenav" in page
        assert reply["op"] == "publish" and reply["topic"] == "/map_metadata"
        assert reply["msg"]["width"] > 0
        proc.send_signal(stop_signal)
        proc.wait(timeout=30)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait(timeout=10)
    stdout, stderr = out.rest(), err.rest()
    assert proc.returncode == 0, stderr
    assert "dronenav fly: stopped" in stdout
    assert "Traceback" not in stderr


@pytest.mark.parametrize("stop_signal", [signal.SIGINT, signal.SIGTERM], ids=["int", "term"])
@pytest.mark.slow
def test_a_bare_fly_serves_the_page_and_the_bridge_until_stopped(
    tmp_path: Path, stop_signal: signal.Signals, namespace: NetworkNamespace
) -> None:
    # a fresh install: nothing in the home folder, no display, no options at all; 9090 and 8080
    # free (in a network namespace of the test's own), so it takes them
    check_a_bare_fly(namespace, tmp_path, stop_signal, taken=False)


@pytest.mark.slow
def test_a_bare_fly_moves_to_free_ports_when_the_defaults_are_taken(
    tmp_path: Path, namespace: NetworkNamespace
) -> None:
    # 9090 and 8080 held by another program (a `dronenav fly` of one's own): it moves to free
    # ports and says which
    held = namespace.call(lambda: holding(DEFAULT_PORTS))
    try:
        check_a_bare_fly(namespace, tmp_path, signal.SIGINT, taken=True)
    finally:
        for sock in held:
            sock.close()


@pytest.mark.slow
def test_a_port_given_with_port_is_not_called_taken(tmp_path: Path) -> None:
    # the "9090 was taken" hint is for a port picked in place of the default, not one asked for
    port = free_port()
    proc, out, err = start_fly(tmp_path, "--no-browser", "--port", str(port), "--http-port", "0")
    try:
        bridge_line = out.wait_for("rosbridge on ", timeout_s=60)
        proc.send_signal(signal.SIGINT)
        proc.wait(timeout=30)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait(timeout=10)
    out.rest(), err.rest()
    assert bridge_line == f"rosbridge on ws://127.0.0.1:{port}\n"
    assert proc.returncode == 0


def test_a_broken_map_file_is_named_before_anything_starts(
    capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    bad = tmp_path / "bad.yaml"
    bad.write_text(
        "image: bad.png\nresolution: 1\norigin: [0, 0, 0]\n"
        "occupied_thresh: 0.65\nfree_thresh: 0.2\nnegate: 0\n"
    )
    (tmp_path / "bad.png").write_bytes(b"not a png")
    assert main(["fly", "--no-browser", "--port", "0", "--http-port", "0", "--map", str(bad)]) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"dronenav fly: error: {bad}")
    assert "fly.launch" not in err and err.count("\n") == 1


def fly_args(*words: str) -> FlyOptions:
    from dronenav.cli import build_parser
    from dronenav.cli.fly import options_from_args

    return options_from_args(build_parser("fly").parse_args(["fly", *words]))


def test_fly_takes_fly_launchs_args_as_roslaunch_does(tmp_path: Path) -> None:
    # the lab's terminal: `roslaunch flightcontroller fly.launch map_file:=...`
    options = fly_args("map_file:=gap.yaml", "--no-browser", "safe_distance:=2", "planner:=jps")
    assert (options.map_file, options.safe_distance, options.planner) == ("gap.yaml", 2, "jps")
    assert fly_args("--map", "gap", "--safe-distance", "3").safe_distance == 3
    assert fly_args().map_file == "medium0.yaml" and fly_args().safe_distance == 1


def test_fly_takes_the_map_source_as_fly_launch_does() -> None:
    assert fly_args().map_source == "file"
    assert fly_args("--map-source", "sensed").map_source == "sensed"
    assert fly_args("map_source:=sensed").map_source == "sensed"
    # the same plan as `dronenav launch fly.launch map_source:=sensed`: slam_mapping owns /map
    plan = fly_stack(fly_args("map_source:=sensed", "--map", "gap")).plan
    names = [n.full_name for n in plan.nodes]
    assert "/slam_mapping" in names and "/range_sensor" in names
    server = next(n for n in plan.nodes if n.full_name == "/map_server")
    assert ("/map", "/world") in server.remaps
    assert plan.params["/slam_mapping/frontier_clearance"] == 1  # the safe distance
    plain = [n.full_name for n in fly_stack(fly_args("--map", "gap")).plan.nodes]
    assert "/slam_mapping" not in plain


@pytest.mark.parametrize(
    ("words", "message"),
    [
        (["map_file:=gap.yaml", "--map", "small0"], "map_file:= and --map both given"),
        (
            ["speed:=2"],
            "speed:= is not an arg of fly.launch; its args: map_file:=, safe_distance:=",
        ),
        (["safe_distance:=two"], "safe_distance:= must be a whole number of cells >= 0, got 'two'"),
        (["gap.yaml"], "expected NAME:=VALUE for a launch arg, got 'gap.yaml'"),
        (["map_source:=lidar"], "--map-source must be file or sensed, got 'lidar'"),
        (["map_source:=sensed", "--map-source", "file"], "map_source:= and --map-source both"),
    ],
)
def test_fly_launch_args_mistakes_are_one_line(
    capsys: pytest.CaptureFixture[str], words: list[str], message: str
) -> None:
    assert main(["fly", *words]) == 2
    err = capsys.readouterr().err
    assert err.startswith("dronenav fly: error: ") and message in err and err.count("\n") == 1


def test_a_map_saved_in_the_maps_folder_is_found_by_name(tmp_path: Path) -> None:
    shutil.copy(data_dir() / "gap.yaml", tmp_path / "my_trap.yaml")
    shutil.copy(data_dir() / "gap.pgm", tmp_path / "gap.pgm")  # the image its YAML names
    assert map_argument("my_trap", tmp_path) == str((tmp_path / "my_trap.yaml").resolve())
    with pytest.raises(DronenavError, match="did you mean my_trap"):
        map_argument("my_trapp", tmp_path)
    with pytest.raises(DronenavError, match="did you mean small0"):
        map_argument("map_small0.yaml", tmp_path)
