"""XML, ``$(eval)`` and JSON nesting is bounded: one line naming the depth, never a traceback
(MemoryError, RecursionError) or an HTTP 500."""

from __future__ import annotations

import http.client
import json
import time
from collections.abc import Iterator
from pathlib import Path

import pytest

from dronenav.inputs import MAX_DEPTH, json_depth_problem
from dronenav.launch import LaunchError, load_launch
from dronenav.launch.evaluate import EvalError, evaluate
from dronenav.web.server import WebConfig, WebServer
from tests.web.uploads import sample_cells, upload_body


def test_100000_deep_groups_are_one_line(tmp_path: Path) -> None:
    launch = tmp_path / "deep.launch"
    launch.write_text("<launch>\n" + "<group>" * 100_000 + "</group>" * 100_000 + "\n</launch>")
    start = time.monotonic()
    with pytest.raises(LaunchError) as info:
        load_launch(launch)
    assert time.monotonic() - start < 5
    assert str(info.value) == f"{launch}:2: <group> is nested deeper than {MAX_DEPTH} levels"


def test_groups_as_deep_as_the_bound_still_load(tmp_path: Path) -> None:
    launch = tmp_path / "ok.launch"
    depth = MAX_DEPTH - 2  # <launch> is the first level, <arg> the last
    launch.write_text(
        "<launch>"
        + "<group>" * depth
        + '<param name="a" value="1"/>'
        + "</group>" * depth
        + "</launch>"
    )
    assert load_launch(launch).params == {"/a": 1}


@pytest.mark.parametrize(
    "expression",
    [
        "(" * 100_000 + "1" + ")" * 100_000,
        "not " * 100_000 + "1",
        "-" * 100_000 + "1",
        "+".join(["1"] * 100_000),
        "+".join(["1"] * 2_000),  # parses, but its evaluation would recurse 2000 deep
        "[" * 500 + "]" * 500,
        " if 1 else ".join(["1"] * 500),
    ],
)
def test_deeply_nested_eval_is_an_eval_error(expression: str) -> None:
    start = time.monotonic()
    with pytest.raises(EvalError) as info:
        evaluate(expression, {}, {})
    assert time.monotonic() - start < 5
    text = str(info.value)
    assert "nested deeper than" in text or "too many nested parentheses" in text
    assert len(text) < 200


def test_eval_within_the_bound_still_works() -> None:
    assert evaluate("+".join(["1"] * 50), {}, {}) == "50"
    assert evaluate("(((((2)))))*3", {}, {}) == "6"


def test_deep_eval_in_a_launch_file_is_one_line(tmp_path: Path) -> None:
    launch = tmp_path / "eval.launch"
    launch.write_text(f'<launch><arg name="a" value="$(eval {"not " * 100_000}1)"/></launch>')
    with pytest.raises(LaunchError) as info:
        load_launch(launch)
    assert "nested deeper than" in str(info.value)
    assert len(str(info.value)) < 800


def test_json_depth_problem() -> None:
    assert json_depth_problem("[" * MAX_DEPTH + "]" * MAX_DEPTH) is None
    too_deep = "[" * (MAX_DEPTH + 1) + "]" * (MAX_DEPTH + 1)
    assert json_depth_problem(too_deep) == f"JSON nested deeper than {MAX_DEPTH} levels"
    # brackets inside strings are text, not nesting
    assert json_depth_problem(json.dumps({"name": "[" * 10_000})) is None
    assert json_depth_problem(json.dumps(['\\"[' * 5_000])) is None
    assert json_depth_problem(b'{"a": ' * 200 + b"1" + b"}" * 200) is not None


@pytest.fixture
def web(tmp_path: Path) -> Iterator[WebServer]:
    server = WebServer(WebConfig(bridge_port=9191, maps_dir=tmp_path / "maps", port=0))
    server.start()
    yield server
    server.stop()


def _post(web: WebServer, data: bytes) -> tuple[int, str]:
    conn = http.client.HTTPConnection("127.0.0.1", web.port, timeout=10)
    conn.request("POST", "/api/maps", body=data, headers={"Content-Type": "application/json"})
    resp = conn.getresponse()
    text = resp.read().decode()
    conn.close()
    return resp.status, text


def test_deep_json_over_http_is_a_400(web: WebServer) -> None:
    for deep in (b"[" * 100_000 + b"]" * 100_000, b'{"a":' * 50_000 + b"1" + b"}" * 50_000):
        status, text = _post(web, deep)
        assert status == 400, text
        assert f"JSON nested deeper than {MAX_DEPTH} levels" in text
    body = upload_body(sample_cells(), name="deep", extra=[[[[[[[[[[[[[[[[1]]]]]]]]]]]]]]]])
    status, text = _post(web, json.dumps(body).encode())
    assert status == 400 and "unknown key 'extra'" in text
