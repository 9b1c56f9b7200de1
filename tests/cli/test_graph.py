"""``dronenav graph``: the rqt_graph view of a running stack."""

from __future__ import annotations

import shutil
from collections.abc import Iterator
from pathlib import Path

import pytest

from dronenav.cli.graph import RosGraph, to_dot
from dronenav.graph import Node
from dronenav.msgs import PoseStamped, Vector3
from tests.cli.bridge_cli import Result, run_cli
from tests.support import require
from tests.web.bridge_stack import Stack, running_stack

pytestmark = pytest.mark.bridge


@pytest.fixture(scope="module")
def stack() -> Iterator[Stack]:
    with running_stack() as s:
        planner = Node("planner", s.graph)
        planner.create_subscription("/uav/sensors/gps", PoseStamped, lambda m: None)
        planner.create_publisher("/uav/input/goal", Vector3)
        yield s
        planner.close()


def graph(capsys: pytest.CaptureFixture[str], stack: Stack, *argv: str) -> Result:
    return run_cli(capsys, "graph", *argv, "--port", str(stack.port))


def test_text(capsys: pytest.CaptureFixture[str], stack: Stack) -> None:
    result = graph(capsys, stack)
    assert result.status == 0, result.err
    assert result.out == (
        "nodes:\n"
        "  /fake_gps\n"
        "  /planner\n"
        "topics (publishers -> subscribers):\n"
        "  /uav/input/goal [geometry_msgs/Vector3]: /planner -> /fake_gps\n"
        "  /uav/sensors/gps [geometry_msgs/PoseStamped]: /fake_gps -> /planner\n"
    )
    everything = graph(capsys, stack, "--all").out
    assert "/rosout [rosgraph_msgs/Log]" in everything and "  /rosapi\n" in everything


def test_dot(capsys: pytest.CaptureFixture[str], stack: Stack, tmp_path: Path) -> None:
    out = tmp_path / "stack.dot"
    result = graph(capsys, stack, "-o", str(out))
    assert result.status == 0 and result.out == f"wrote {out}\n"
    text = out.read_text()
    assert text.startswith("digraph rosgraph {\n") and text.endswith("}\n")
    assert '"n:/fake_gps" -> "t:/uav/sensors/gps";' in text
    assert '"t:/uav/sensors/gps" -> "n:/planner";' in text
    assert (
        '"t:/uav/input/goal" [label="/uav/input/goal\\n[geometry_msgs/Vector3]", shape=box];'
        in text
    )


def test_dot_quotes_names() -> None:
    text = to_dot(RosGraph(nodes=['/a"b'], topics={}))
    assert '"n:/a\\"b" [label="/a\\"b", shape=ellipse];' in text


@pytest.mark.parametrize(("suffix", "magic"), [("svg", b"<?xml"), ("png", b"\x89PNG")])
def test_images_through_graphviz(
    capsys: pytest.CaptureFixture[str], stack: Stack, tmp_path: Path, suffix: str, magic: bytes
) -> None:
    require(shutil.which("dot") is not None, "Graphviz's dot is not installed")
    out = tmp_path / f"stack.{suffix}"
    result = graph(capsys, stack, "-o", str(out))
    assert result.status == 0, result.err
    data = out.read_bytes()
    assert data.startswith(magic)
    if suffix == "svg":
        assert b"/uav/sensors/gps" in data and b"/fake_gps" in data


def test_without_graphviz_is_a_clear_error(
    capsys: pytest.CaptureFixture[str],
    stack: Stack,
    tmp_path: Path,
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    monkeypatch.setenv("PATH", str(tmp_path))
    result = graph(capsys, stack, "-o", str(tmp_path / "g.svg"))
    assert result.status == 2
    assert (
        "drawing SVG needs Graphviz's 'dot' on PATH (Debian: apt-get install graphviz)"
        in result.err
    )


@pytest.mark.parametrize(
    ("argv", "expected"),
    [
        (["-f", "png"], "a PNG goes to a file: pass -o FILE.png"),
        (["-o", "g.jpeg"], "cannot tell the format of g.jpeg"),
    ],
)
def test_bad_output(
    capsys: pytest.CaptureFixture[str], stack: Stack, argv: list[str], expected: str
) -> None:
    result = graph(capsys, stack, *argv)
    assert result.status == 2 and expected in result.err


def test_help_has_an_example(capsys: pytest.CaptureFixture[str]) -> None:
    result = run_cli(capsys, "graph", "--help")
    assert result.status == 0 and "example:\n  dronenav graph" in result.out
