"""``dronenav topic`` against a running stack (a test graph behind a real rosbridge server)."""

from __future__ import annotations

import math
import re
import time
from collections.abc import Iterator

import numpy as np
import pytest
import yaml

from dronenav.cli import main
from dronenav.cli._graphtools import format_message
from dronenav.graph import Node
from dronenav.msgs import (
    Bool,
    Header,
    Log,
    MapMetaData,
    Message,
    OccupancyGrid,
    Path,
    PoseStamped,
    String,
    Time,
    Vector3,
)
from tests.cli.bridge_cli import Child, Result, run_cli
from tests.support import free_port
from tests.web.bridge_stack import Stack, running_stack, wait_for

pytestmark = pytest.mark.bridge


@pytest.fixture(scope="module")
def stack() -> Iterator[Stack]:
    with running_stack() as s:
        yield s


@pytest.fixture
def node(stack: Stack) -> Iterator[Node]:
    n = Node("cli_probe", stack.graph)
    yield n
    n.close()


def topic(capsys: pytest.CaptureFixture[str], stack: Stack, *argv: str) -> Result:
    return run_cli(capsys, "topic", *argv, "--port", str(stack.port))


# --- the text rostopic prints -------------------------------------------------------------


@pytest.mark.parametrize(
    "msg",
    [
        Vector3(x=-2, y=-1, z=5),
        PoseStamped(header=Header(seq=3, stamp=Time(12, 345), frame_id="map")),
        Path(header=Header(frame_id="map"), poses=[PoseStamped(), PoseStamped()]),
        Path(),
        Log(level=Log.WARN, name="/n", msg='say "hi"', topics=["/a", "/b"]),
        OccupancyGrid(info=MapMetaData(width=2, height=2), data=np.array([-1, 0, 100, 5], np.int8)),
        Bool(data=True),
    ],
    ids=lambda m: type(m).__name__,
)
def test_echo_text_is_yaml_of_the_message(msg: Message) -> None:
    data = msg.to_dict()
    assert yaml.safe_load(format_message(type(msg), data)) == data


def test_echo_text_layout() -> None:
    text = format_message(PoseStamped, PoseStamped(header=Header(frame_id="map")).to_dict())
    assert text.splitlines()[:7] == [
        "header:",
        "  seq: 0",
        "  stamp:",
        "    secs: 0",
        "    nsecs: 0",
        '  frame_id: "map"',
        "pose:",
    ]
    assert format_message(String, {"data": ""}) == "data: ''"
    grid = OccupancyGrid(data=np.zeros(400, np.int8)).to_dict()
    assert "data: <array type: int8, length: 400>" in format_message(
        OccupancyGrid, grid, noarr=True
    )


# --- list, info, type ---------------------------------------------------------------------


def test_list(capsys: pytest.CaptureFixture[str], stack: Stack) -> None:
    result = topic(capsys, stack, "list")
    assert result.status == 0, result.err
    names = result.out.split()
    assert {"/uav/sensors/gps", "/uav/input/goal", "/rosout"} <= set(names)
    assert names == sorted(names)


def test_list_verbose(capsys: pytest.CaptureFixture[str], stack: Stack) -> None:
    out = topic(capsys, stack, "list", "-v").out
    published = out.split("Subscribed topics:")[0]
    assert " * /uav/sensors/gps [geometry_msgs/PoseStamped] 1 publisher\n" in published
    assert " * /uav/input/goal [geometry_msgs/Vector3] 1 subscriber" in out


def test_info(capsys: pytest.CaptureFixture[str], stack: Stack) -> None:
    result = topic(capsys, stack, "info", "/uav/input/goal")
    assert result.out == (
        "Type: geometry_msgs/Vector3\n\nPublishers: None\n\nSubscribers:\n * /fake_gps\n\n"
    )


def test_type(capsys: pytest.CaptureFixture[str], stack: Stack) -> None:
    assert topic(capsys, stack, "type", "/uav/sensors/gps").out == "geometry_msgs/PoseStamped\n"


def test_find(capsys: pytest.CaptureFixture[str], stack: Stack) -> None:
    assert topic(capsys, stack, "find", "geometry_msgs/Vector3").out == "/uav/input/goal\n"
    assert topic(capsys, stack, "find", "nav_msgs/Path").out == ""
    result = topic(capsys, stack, "find", "geometry_msgs/Vector4")
    assert result.status == 2 and "unknown message type 'geometry_msgs/Vector4'" in result.err


def test_unknown_topic_lists_the_known_ones(
    capsys: pytest.CaptureFixture[str], stack: Stack
) -> None:
    for action in ("info", "echo", "hz", "type"):
        result = topic(capsys, stack, action, "/uav/sensor/gps")
        assert result.status == 2
        assert result.err.startswith(
            "dronenav topic: error: unknown topic /uav/sensor/gps; topics: "
        )
        assert "/uav/sensors/gps" in result.err and len(result.err.splitlines()) == 1


# --- echo and hz --------------------------------------------------------------------------


def test_echo_prints_documents(capsys: pytest.CaptureFixture[str], stack: Stack) -> None:
    result = topic(capsys, stack, "echo", "/uav/sensors/gps", "-n", "3")
    assert result.status == 0, result.err
    docs = [d for d in result.out.split("---\n") if d.strip()]
    assert len(docs) == 3 and result.out.endswith("---\n")
    parsed = [yaml.safe_load(d) for d in docs]
    assert all(p["header"]["frame_id"] == "map" for p in parsed)
    xs = [p["pose"]["position"]["x"] for p in parsed]
    assert xs == sorted(xs) and len(set(xs)) == 3
    assert parsed[0]["pose"]["position"]["y"] == -1.5


def test_echo_a_field(capsys: pytest.CaptureFixture[str], stack: Stack) -> None:
    out = topic(capsys, stack, "echo", "/uav/sensors/gps/pose/position", "-n", "1").out
    doc = yaml.safe_load(out.split("---\n")[0])
    assert set(doc) == {"x", "y", "z"} and (doc["y"], doc["z"]) == (-1.5, 2.0)
    assert topic(capsys, stack, "echo", "/uav/sensors/gps/header/frame_id", "-n", "1").out == (
        '"map"\n---\n'
    )
    stamp = topic(capsys, stack, "echo", "/uav/sensors/gps/header/stamp", "-n", "1").out
    assert re.fullmatch(r"secs: \d+\nnsecs: \d+\n---\n", stamp)
    result = topic(capsys, stack, "echo", "/uav/sensors/gps/pose/posit")
    assert result.status == 2 and result.err == (
        "dronenav topic: error: geometry_msgs/Pose has no field 'posit'; "
        "its fields: position, orientation\n"
    )


@pytest.mark.slow
def test_echo_a_million_cell_map(
    capsys: pytest.CaptureFixture[str], stack: Stack, node: Node
) -> None:
    cells = np.tile(np.array([0, 100, -1, 0], np.int8), 250_000)
    grid = OccupancyGrid(info=MapMetaData(width=1000, height=1000, resolution=0.05), data=cells)
    node.create_publisher("/cli_map", OccupancyGrid, latch=True).publish(grid)
    out = topic(capsys, stack, "echo", "/cli_map", "-n", "1").out
    line = next(x for x in out.splitlines() if x.startswith("data: "))
    assert line.startswith("data: [0, 100, -1, 0, 0, 100") and line.endswith("-1, 0]")
    assert line.count(",") == 999_999  # printed in full, as rostopic does
    short = topic(capsys, stack, "echo", "/cli_map", "-n", "1", "--noarr").out
    assert "data: <array type: int8, length: 1000000>" in short
    assert "  width: 1000\n" in short


@pytest.mark.slow
def test_hz(capsys: pytest.CaptureFixture[str], stack: Stack) -> None:
    result = topic(capsys, stack, "hz", "/uav/sensors/gps", "--duration", "2.2")
    assert result.status == 0, result.err
    assert result.out.startswith("subscribed to [/uav/sensors/gps]\n")
    rates = [float(r) for r in re.findall(r"average rate: ([\d.]+)", result.out)]
    assert len(rates) in (1, 2)  # one report a second
    assert 5 < rates[-1] < 40  # a 20 Hz publisher, seen through a loaded machine
    assert re.search(r"\tmin: [\d.]+s max: [\d.]+s std dev: [\d.]+s window: \d+", result.out)


def test_echo_and_pub_carry_nan(
    capsys: pytest.CaptureFixture[str], stack: Stack, node: Node
) -> None:
    node.create_publisher("/cli/nan", Vector3, latch=True).publish(
        Vector3(x=math.nan, y=1.0, z=-math.inf)
    )
    out = topic(capsys, stack, "echo", "/cli/nan", "-n", "1").out
    assert out == "x: nan\ny: 1.0\nz: nan\n---\n"  # rosbridge sends non-finite floats as null
    got: list[Vector3] = []
    node.create_subscription("/cli/nan_in", Vector3, got.append)
    argv = ["pub", "-1", "/cli/nan_in", "geometry_msgs/Vector3", "{x: .nan, y: .inf, z: 1}"]
    assert topic(capsys, stack, *argv).status == 0
    assert wait_for(lambda: got)
    assert math.isnan(got[0].x) and got[0].y == math.inf and got[0].z == 1.0


# --- pub ----------------------------------------------------------------------------------


def test_pub_once_reaches_the_node(capsys: pytest.CaptureFixture[str], stack: Stack) -> None:
    result = topic(
        capsys,
        stack,
        "pub",
        "-1",
        "/uav/input/goal",
        "geometry_msgs/Vector3",
        "{x: -2, y: -1, z: 5}",
    )
    assert result.status == 0, result.err
    assert stack.gps.goals.get(timeout=5) == Vector3(x=-2, y=-1, z=5)


def test_pub_values_in_field_order(
    capsys: pytest.CaptureFixture[str], stack: Stack, node: Node
) -> None:
    got: list[String] = []
    node.create_subscription("/chatter", String, got.append)
    assert topic(capsys, stack, "pub", "-1", "/chatter", "std_msgs/String", "hello").status == 0
    assert wait_for(lambda: got) and got[0].data == "hello"


@pytest.mark.parametrize(
    ("topic_name", "header"),
    [
        ("/cli/stamped_auto", "auto"),
        ("/cli/stamped_now", "{stamp: now, frame_id: map}"),
        ("/cli/stamped_default", "{frame_id: map}"),
    ],
)
def test_pub_stamps_now(
    capsys: pytest.CaptureFixture[str], stack: Stack, node: Node, topic_name: str, header: str
) -> None:
    # One topic per case: a latched message of an earlier case must not be taken for this one's.
    got: list[PoseStamped] = []
    node.create_subscription(topic_name, PoseStamped, got.append)
    before = stack.graph.now()
    argv = ["pub", "-1", topic_name, "geometry_msgs/PoseStamped"]
    result = topic(capsys, stack, *argv, f"{{header: {header}, pose: {{position: {{x: 1}}}}}}")
    assert result.status == 0, result.err
    assert wait_for(lambda: got)
    assert before - 1e-3 <= got[0].header.stamp.to_sec() <= stack.graph.now()
    assert got[0].pose.position.x == 1
    assert got[0].header.frame_id == ("map" if "frame_id: map" in header else "")


def test_pub_values_as_separate_arguments(capsys: pytest.CaptureFixture[str], stack: Stack) -> None:
    port = ["--port", str(stack.port)]
    argv = ["topic", "pub", *port, "-1", "/uav/input/goal", "geometry_msgs/Vector3"]
    assert run_cli(capsys, *argv, "1", "2.5", "3").status == 0
    assert stack.gps.goals.get(timeout=5) == Vector3(x=1, y=2.5, z=3)
    assert run_cli(capsys, *argv, "--", "-2", "-1", "5").status == 0  # negative: after --
    assert stack.gps.goals.get(timeout=5) == Vector3(x=-2, y=-1, z=5)


def test_pub_latches_until_interrupted(stack: Stack) -> None:
    child = Child(
        "topic", "pub", "/cli/latched", "std_msgs/String", "{data: kept}", "--port", str(stack.port)
    )
    try:
        assert wait_for(lambda: child.printed("publishing and latching message"), timeout=30)
        assert stack.graph.latched_message("/cli/latched") == String(data="kept")
    finally:
        result = child.interrupt()
    assert "Traceback" not in result.err
    assert wait_for(lambda: stack.graph.latched_message("/cli/latched") is None)


@pytest.mark.slow
def test_pub_at_a_rate(stack: Stack, node: Node) -> None:
    got: list[Vector3] = []
    node.create_subscription("/cli/rate", Vector3, got.append, queue_size=0)
    child = Child(
        "topic",
        "pub",
        "-r",
        "20",
        "/cli/rate",
        "geometry_msgs/Vector3",
        "{x: 1}",
        "--port",
        str(stack.port),
    )
    try:
        assert wait_for(lambda: len(got) >= 5, timeout=30)
    finally:
        child.interrupt()
    assert all(v == Vector3(x=1) for v in got)


@pytest.mark.parametrize(
    ("argv", "expected"),
    [
        (
            ["/uav/input/goal", "geometry_msgs/Vector3", "{x: 1, w: 2}"],
            "geometry_msgs/Vector3 has no field 'w' (at geometry_msgs/Vector3); its fields: x, y, z",
        ),
        (
            ["/uav/input/goal", "std_msgs/Bool", "true"],
            "topic /uav/input/goal carries geometry_msgs/Vector3, not std_msgs/Bool",
        ),
        (["/x", "geometry_msgs/Vector4", "{}"], "unknown message type 'geometry_msgs/Vector4'"),
        (["/x", "geometry_msgs/Vector3", "{x: [1"], "the message is not valid YAML"),
        (
            ["/x", "geometry_msgs/Vector3", "[1, 2, 3, 4]"],
            "geometry_msgs/Vector3 has 3 field(s) (x, y, z), got 4 value(s)",
        ),
        (["/x", "geometry_msgs/Vector3", "{x: left}"], "must be a number, got 'left'"),
    ],
)
def test_pub_errors_are_one_line(
    capsys: pytest.CaptureFixture[str], stack: Stack, argv: list[str], expected: str
) -> None:
    result = topic(capsys, stack, "pub", "-1", *argv)
    assert result.status == 2
    assert expected in result.err and len(result.err.splitlines()) == 1


def test_no_stack_on_the_port(capsys: pytest.CaptureFixture[str]) -> None:
    port = free_port()
    result = run_cli(capsys, "topic", "list", "--port", str(port))
    assert result.status == 2
    assert result.err.startswith(
        f"dronenav topic: error: no dronenav stack is running on 127.0.0.1:{port}"
    )


@pytest.mark.parametrize("action", ["list", "info", "type", "find", "echo", "hz", "pub"])
def test_help_has_an_example(capsys: pytest.CaptureFixture[str], action: str) -> None:
    result = run_cli(capsys, "topic", action, "--help")
    assert result.status == 0 and "example:\n  dronenav topic" in result.out
    assert "--port" in result.out


def test_unquoted_yaml_gets_a_hint(capsys: pytest.CaptureFixture[str]) -> None:
    # the shell splits {x: -2, y: -1, z: 5} into words, and argparse reads "-1," as an option
    argv = ["topic", "pub", "-1", "/uav/input/goal", "geometry_msgs/Vector3"]
    with pytest.raises(SystemExit) as exit_info:
        main([*argv, "{x:", "-2,", "y:", "-1,", "z:", "5}"])
    assert exit_info.value.code == 2
    assert "quote the message as one word, a space after each colon: '{x: -2, y: -1, z: 5}'" in (
        capsys.readouterr().err
    )


@pytest.mark.parametrize(
    "words",
    [
        ["{x:", "-2,", "y:", "-1,", "z:", "5}"],  # argparse takes "-1," for an option
        ["{x:", "2,", "y:", "1,", "z:", "5}"],  # six words, "{x:" no YAML of its own
        ["x:2", "y:1", "z:5"],  # {x:2,y:1,z:5}: bash's brace expansion
        ["{x:2,y:1,z:5}"],  # quoted, but a colon with no space makes keys "x:2", ...
    ],
    ids=["negative", "positive", "brace-expanded", "no-spaces"],
)
def test_every_shape_of_unquoted_yaml_gets_the_same_hint(
    capsys: pytest.CaptureFixture[str], words: list[str]
) -> None:
    # no stack is needed: the words are judged before anything connects
    result = run_cli(
        capsys, "topic", "pub", "-1", "/uav/input/goal", "geometry_msgs/Vector3", *words,
        "--port", str(free_port()),
    )  # fmt: skip
    assert result.status == 2
    last = result.err.strip().splitlines()[-1]
    assert last.endswith(
        "quote the message as one word, a space after each colon: '{x: -2, y: -1, z: 5}'"
    ), result.err
    assert "must be a number" not in result.err and "while parsing" not in result.err


def test_echo_timeout_bounds_the_whole_wait_and_says_how_many_came(
    capsys: pytest.CaptureFixture[str], stack: Stack, node: Node
) -> None:
    pub = node.create_publisher("/cli/few", String, latch=True)
    pub.publish(String(data="only one"))
    began = time.monotonic()
    result = topic(capsys, stack, "echo", "-n", "3", "/cli/few", "--timeout", "1.5")
    waited = time.monotonic() - began
    assert result.status == 1
    assert result.out == 'data: "only one"\n---\n'
    assert result.err == (
        "dronenav topic echo: 1 of 3 messages arrived on /cli/few within --timeout 1.5 s\n"
    )
    assert 1.4 < waited < 4.0
    # without -n, --timeout is how long to listen; what came is counted, and that is no error
    result = topic(capsys, stack, "echo", "/cli/few", "--timeout", "0.5")
    assert result.status == 0
    assert result.err.startswith("dronenav topic echo: 1 message arrived on /cli/few in 0.")
    # enough messages: no word on stderr
    result = topic(capsys, stack, "echo", "-n", "1", "/cli/few", "--timeout", "5")
    assert (result.status, result.err) == (0, "")
