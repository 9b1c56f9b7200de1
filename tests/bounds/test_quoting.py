"""Every error quotes input cut to a few hundred characters: message conversion, node logs and
/rosout, the loaders, the command line and the bridge's status replies."""

from __future__ import annotations

import time

import pytest

from dronenav.graph import LocalGraph, Node, ParameterError, load_params
from dronenav.inputs import LINE_CHARS, QUOTE_CHARS, clip_line, quote, shorten
from dronenav.launch.values import convert_value
from dronenav.msgs import Log, MessageError, PoseStamped, Vector3
from tests.nodes.helpers import Probe
from tests.web.bridge_stack import RawClient, running_stack

HUGE = "7" * 20_000_000  # 20 MB: it took 34 s and 850 MB to come back as a status message


def test_quote_cuts_strings_before_formatting_them() -> None:
    start = time.monotonic()
    text = quote(HUGE)
    assert time.monotonic() - start < 0.5
    assert text == repr("7" * QUOTE_CHARS) + f"... ({len(HUGE)} characters)"
    assert quote("short") == "'short'"
    assert quote(b"\x00" * 1000).endswith("... (1000 bytes)")


def test_quote_of_shared_and_huge_structures_is_immediate() -> None:
    layer: list[object] = ["lol"] * 9
    for _ in range(9):  # 9**10 strings if printed in full
        layer = [layer] * 9
    start = time.monotonic()
    text = quote(layer)
    assert time.monotonic() - start < 0.5
    assert len(text) <= QUOTE_CHARS + 30
    assert quote(10**10_000) == "<an integer of 33220 bits>"  # str() would refuse it
    assert quote(12) == "12"


def test_shorten_and_clip_line() -> None:
    assert shorten("abc") == "abc"
    assert shorten("x" * 1000, 10) == "xxxxxxxxxx... (1000 characters)"
    assert len(clip_line("y" * 10_000_000)) < LINE_CHARS + 40


def test_message_conversion_quotes_a_huge_field_short() -> None:
    start = time.monotonic()
    with pytest.raises(MessageError) as info:
        Vector3.from_dict({"x": HUGE, "y": 0, "z": 0})
    assert time.monotonic() - start < 1
    text = str(info.value)
    assert text.startswith("geometry_msgs/Vector3.x (float64) must be a number, got '7777")
    assert len(text) < 400
    with pytest.raises(MessageError) as nested:
        PoseStamped.from_dict({"header": {"frame_id": ["f" * 1_000_000]}})
    assert len(str(nested.value)) < 400


def test_an_integer_beyond_float64_is_a_message_error() -> None:
    with pytest.raises(
        MessageError,
        match=r"Vector3.x \(float64\) must be a number within float64, got <an integer of 1329 bits>",
    ):
        Vector3.from_dict({"x": 10**400})


def test_unknown_field_names_are_quoted_short() -> None:
    with pytest.raises(MessageError) as info:
        Vector3.from_dict({"q" * 1_000_000: 1})
    assert len(str(info.value)) < 500


def test_parameter_errors_quote_short() -> None:
    from dataclasses import dataclass

    @dataclass(frozen=True)
    class Params:
        rate: float = 1.0

    with pytest.raises(ParameterError) as info:
        load_params(Params, {"rate": HUGE}, "/n")
    assert str(info.value).startswith("/n: parameter rate must be a finite number, got '777")
    assert len(str(info.value)) < 400
    with pytest.raises(ParameterError, match="finite number"):
        load_params(Params, {"rate": 10**400}, "/n")  # no OverflowError


def test_launch_value_errors_quote_short() -> None:
    with pytest.raises(ValueError) as info:
        convert_value(HUGE, "bool")
    assert len(str(info.value)) < 400


def test_rosout_lines_are_cut() -> None:
    graph = LocalGraph()
    probe = Probe(graph)
    node = Node("talker", graph)
    node.log.error("bad goal: " + HUGE)
    graph.spin(0.05)
    logs = [entry for entry in probe.logs if entry.name == "/talker"]
    assert len(logs) == 1 and isinstance(logs[0], Log)
    assert logs[0].msg.startswith("bad goal: 7777")
    assert len(logs[0].msg) < LINE_CHARS + 40


def test_cli_errors_are_one_bounded_line(capsys: pytest.CaptureFixture[str]) -> None:
    from dronenav.cli import main

    status = main(["map", "info", "m" * 100_000])
    _, err = capsys.readouterr()
    assert status == 2
    assert len(err.splitlines()) == 1 and len(err) < LINE_CHARS + 100


@pytest.mark.bridge
def test_a_goal_with_a_huge_field_comes_back_as_a_short_status() -> None:
    with running_stack() as stack, RawClient(stack.port) as client:
        client.send(
            {"op": "advertise", "topic": "/uav/input/goal", "type": "geometry_msgs/Vector3"}
        )
        big = "7" * 2_000_000
        start = time.monotonic()
        client.send(
            {"op": "publish", "id": "p1", "topic": "/uav/input/goal", "msg": {"x": big, "y": 0}}
        )
        status = client.recv("status", timeout=10)
        assert time.monotonic() - start < 5
        assert status["level"] == "error"
        assert "must be a number, got '7777" in status["msg"]
        assert len(status["msg"]) < 600
        assert stack.gps.goals.empty()


@pytest.mark.parametrize(
    "planner",
    [
        "x" * 100_000,  # an unknown name
        "y" * 100_000 + ".py:Planner",  # a file name too long for the system (was an OSError)
        "m.py:" + "q" * 100_000,  # not a class name
        "a\0b.py:Planner",  # a NUL in the file's name (was a ValueError)
    ],
)
def test_a_planner_argument_is_quoted_short_and_never_an_os_error(planner: str) -> None:
    from dronenav.errors import DronenavError
    from dronenav.launch import find_launch_file, load_launch, start_plan
    from dronenav.nodes import get_node_type
    from dronenav.stack import MissionConfig

    with pytest.raises(DronenavError) as info:
        MissionConfig("small0", [(0.0, 0.0, 5.0)], planner=planner)
    assert len(str(info.value)) < 600
    plan = load_launch(find_launch_file("fly.launch"), args={"planner": planner})
    with pytest.raises(DronenavError) as info:
        start_plan(plan, LocalGraph(), node_types=get_node_type).close()
    assert len(str(info.value)) < 800, str(info.value)[:300]
    assert "path_planner" in str(info.value)
