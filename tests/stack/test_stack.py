"""The running stack: what starts, the order things stop in, failed starts, and signals."""

from __future__ import annotations

import dataclasses
import json
import logging
import re
import signal
import socket
import threading
import urllib.request
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

import pytest

from dronenav.errors import DronenavError
from dronenav.graph import ClockMode, Node, Transport
from dronenav.launch import LaunchPlan
from dronenav.launch.rosrun import rosrun_plan
from dronenav.nodes import get_node_type
from dronenav.stack import (
    HOST,
    PageOptions,
    RunOptions,
    Stack,
    StackOptions,
    run_until_stopped,
)
from dronenav.web.server import port_is_free

STOP_STEPS = [
    "stack: stopped the page",
    "stack: stopped the rosbridge endpoint",
    "stack: stopped the executor",
    "stack: stopped the plan's nodes",
]


def map_server_plan() -> LaunchPlan:
    """One real node, quick to start: map_server serving gap.yaml."""
    return rosrun_plan("dronenav", "map_server", ["gap.yaml"], default_name="map_server")


class Witness(Node):
    """A node that calls ``on_close`` when the stack closes it (before it leaves the graph)."""

    def __init__(self, transport: Transport, name: str, on_close: Callable[[], None]) -> None:
        super().__init__(name, transport)
        self._on_close = on_close

    def close(self) -> None:
        self._on_close()
        super().close()


@pytest.fixture
def busy_port() -> Iterator[int]:
    with socket.socket() as sock:
        sock.bind((HOST, 0))
        sock.listen()
        yield sock.getsockname()[1]


def stop_steps(caplog: pytest.LogCaptureFixture, *, nodes: bool = False) -> list[str]:
    """What the stack said it stopped, in order (single nodes only when ``nodes``)."""
    said = [r.getMessage() for r in caplog.records]
    return [
        m
        for m in said
        if m.startswith("stack: stopped") and (nodes or not m.startswith("stack: stopped node "))
    ]


def test_start_runs_everything_and_close_stops_page_bridge_executor_nodes(
    tmp_path: Path, caplog: pytest.LogCaptureFixture
) -> None:
    ports: dict[str, int] = {}
    at_close: dict[str, bool] = {}

    def witness(transport: Transport) -> Node:
        def look() -> None:
            at_close["executor stopped"] = stack.graph.stopped
            at_close["bridge port free"] = port_is_free(HOST, ports["bridge"])
            at_close["page port free"] = port_is_free(HOST, ports["page"])

        return Witness(transport, "witness", look)

    page = PageOptions(maps_dir=tmp_path, http_port=0, planner="jps", map_file="gap.yaml")
    options = StackOptions(speed=2.0, sim_control=True, bridge_port=0, page=page)
    stack = Stack(map_server_plan(), options, extra_nodes=[witness])
    with caplog.at_level(logging.DEBUG, logger="dronenav.stack"), stack.start():
        assert stack.bridge is not None and stack.web is not None
        ports["bridge"], ports["page"] = stack.bridge.port, stack.web.port
        assert stack.bridge_url == f"ws://{HOST}:{ports['bridge']}"
        assert stack.url == f"http://{HOST}:{ports['page']}/"
        assert stack.transport is stack.graph
        assert stack.graph.clock.mode is ClockMode.WALL and stack.graph.clock.speed == 2.0
        names = set(stack.graph.node_names())
        assert {"/map_server", "/witness", "/sim_control", "/rosbridge_websocket"} <= names
        assert [n.name for n in stack.launched.nodes] == ["/map_server"]
        assert stack.graph.latched_message("/map") is not None
        with urllib.request.urlopen(stack.url + "config.json", timeout=10) as resp:
            config = json.load(resp)
        assert config["bridge_port"] == ports["bridge"]
        assert (config["planner"], config["map_file"]) == ("jps", "gap.yaml")
    assert stop_steps(caplog, nodes=True) == [
        *STOP_STEPS[:3],
        "stack: stopped node /sim_control",
        "stack: stopped node /witness",
        STOP_STEPS[3],
    ]
    # the nodes close last: by then the executor, the bridge and the page are gone
    assert at_close == {"executor stopped": True, "bridge port free": True, "page port free": True}
    assert stack.graph.node_names() == []
    assert stack.bridge is None and stack.web is None and stack.sim_control is None


def test_params_are_set_before_the_plan_and_the_plan_wins() -> None:
    plan = rosrun_plan(
        "dronenav", "map_server", ["gap.yaml", "_frame_id:=plan"], default_name="map_server"
    )
    params = {"/map_server/frame_id": "mine", "/extra/value": 3}
    options = StackOptions(clock=ClockMode.SIM, spin_in_background=False, bridge=False)
    with Stack(plan, options, params=params).start() as stack:
        assert stack.graph.get_param("/map_server/frame_id") == "plan"
        assert stack.graph.get_param("/extra/value") == 3
        assert stack.graph.clock.mode is ClockMode.SIM
        assert not stack.graph.stopped  # no executor thread: the caller spins
        with pytest.raises(DronenavError, match="no rosbridge endpoint"):
            _ = stack.bridge_url
        with pytest.raises(DronenavError, match="no page"):
            _ = stack.url


def failing_factory(transport: Transport) -> Node:
    raise DronenavError("the extra node cannot start")


@pytest.mark.parametrize("what", ["bridge", "page", "extra node"])
def test_a_failed_start_closes_what_had_started(
    what: str, busy_port: int, tmp_path: Path, caplog: pytest.LogCaptureFixture
) -> None:
    bridge_port = busy_port if what == "bridge" else 0
    http_port = busy_port if what == "page" else 0
    page = PageOptions(maps_dir=tmp_path, http_port=http_port)
    extra = [failing_factory] if what == "extra node" else []
    options = StackOptions(sim_control=True, bridge_port=bridge_port, page=page)
    stack = Stack(map_server_plan(), options, extra_nodes=extra)
    expected = {
        "bridge": f"cannot serve rosbridge on {HOST}:{busy_port}",
        "page": f"cannot listen on {HOST}:{busy_port}",
        "extra node": "the extra node cannot start",
    }[what]
    with (
        caplog.at_level(logging.DEBUG, logger="dronenav.stack"),
        pytest.raises(DronenavError, match=re.escape(expected)),
    ):
        stack.start()
    assert stop_steps(caplog) == STOP_STEPS
    assert stack.graph.stopped
    assert stack.graph.node_names() == []
    assert stack.bridge is None and stack.web is None
    with pytest.raises(DronenavError, match="already started"):
        stack.start()  # a stack starts once


def test_ctrl_c_during_the_start_closes_what_had_started_then_propagates() -> None:
    def interrupted(transport: Transport) -> Node:
        raise KeyboardInterrupt  # away from run_until_stopped, nothing catches SIGINT

    stack = Stack(map_server_plan(), StackOptions(bridge_port=0), extra_nodes=[interrupted])
    with pytest.raises(KeyboardInterrupt):
        stack.start()
    assert stack.graph.node_names() == []
    assert stack.bridge is None and not any(
        t.name == "dronenav-executor" for t in threading.enumerate()
    )


def test_a_node_failing_to_close_is_logged_and_the_rest_still_closes(
    caplog: pytest.LogCaptureFixture,
) -> None:
    def broken() -> None:
        raise RuntimeError("stuck")

    options = StackOptions(bridge_port=0)
    stack = Stack(map_server_plan(), options, extra_nodes=[lambda t: Witness(t, "broken", broken)])
    with caplog.at_level(logging.DEBUG, logger="dronenav.stack"), stack.start():
        pass
    failures = [r for r in caplog.records if r.levelno == logging.ERROR]
    assert [r.getMessage() for r in failures] == ["stack: stopping node /broken failed"]
    assert failures[0].exc_info is not None and "stuck" in str(failures[0].exc_info[1])
    assert "/map_server" not in stack.graph.node_names()
    assert stack.graph.stopped
    stack.close()  # closing again does nothing


def test_ctrl_c_while_closing_still_closes_everything_then_propagates() -> None:
    def interrupted() -> None:
        raise KeyboardInterrupt

    stack = Stack(
        map_server_plan(),
        StackOptions(bridge_port=0),
        extra_nodes=[lambda t: Witness(t, "interrupted", interrupted)],
    ).start()
    with pytest.raises(KeyboardInterrupt):
        stack.close()
    # the node raising was the extra one; the plan's map_server closed after it all the same
    assert "/map_server" not in stack.graph.node_names()
    assert stack.graph.stopped and stack.bridge is None


class CutShort(Node):
    """A plan's node whose close is cut by a Ctrl-C, once it has left the graph."""

    def __init__(self, transport: Transport, *, name: str, **spec: Any) -> None:
        super().__init__(name, transport)

    def close(self) -> None:
        super().close()
        raise KeyboardInterrupt


def test_ctrl_c_while_a_plan_node_closes_still_closes_the_plans_other_nodes() -> None:
    first = map_server_plan()
    last = dataclasses.replace(first.nodes[0], name="cut_short", type="cut_short")
    plan = dataclasses.replace(first, nodes=(*first.nodes, last))
    types = {"map_server": get_node_type("map_server"), "cut_short": CutShort}
    stack = Stack(plan, StackOptions(bridge=False), node_types=types).start()
    assert [n.name for n in stack.launched.nodes] == ["/map_server", "/cut_short"]
    with pytest.raises(KeyboardInterrupt):
        stack.close()
    # /cut_short started last, so it closed first; map_server closed after it all the same
    assert stack.graph.node_names() == []


def test_a_closed_stack_does_not_start() -> None:
    stack = Stack(map_server_plan(), StackOptions(bridge_port=0))
    stack.close()
    with pytest.raises(DronenavError, match="already started or closed"):
        stack.start()
    # nothing was left running that no close would stop
    assert stack.graph.node_names() == [] and stack.bridge is None
    assert not any(t.name in ("dronenav-executor", "rosbridge") for t in threading.enumerate())


def test_nothing_is_there_before_the_start() -> None:
    stack = Stack(map_server_plan(), StackOptions(bridge=False))
    with pytest.raises(DronenavError, match="not started"):
        _ = stack.launched
    stack.close()
    assert stack.graph.stopped


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"speed": 0.0}, "speed must be a positive finite factor, got 0.0"),
        ({"speed": float("nan")}, "speed must be a positive finite factor"),
        ({"clock": "wall"}, "clock must be a ClockMode"),
        ({"bridge_port": 70000}, r"bridge_port must be a TCP port 0\.\.65535 or None, got 70000"),
        ({"bridge": False, "page": PageOptions(Path("maps"))}, "give bridge=True"),
    ],
)
def test_bad_options_are_one_line_errors(kwargs: dict[str, Any], match: str) -> None:
    with pytest.raises(DronenavError, match=match):
        StackOptions(**kwargs)


def test_a_bad_page_port_is_an_error() -> None:
    with pytest.raises(DronenavError, match="the page's http_port must be a TCP port"):
        PageOptions(Path("maps"), http_port=-1)


def test_run_options_keep_the_commands_messages() -> None:
    with pytest.raises(DronenavError, match="--speed must be a positive factor, got 0"):
        RunOptions(speed=0)
    with pytest.raises(DronenavError, match=r"--port must be 0\.\.65535, got 70000"):
        RunOptions(port=70000)
    options = RunOptions(speed=3.0, port=0).stack_options()
    assert (options.clock, options.speed, options.bridge_port) == (ClockMode.WALL, 3.0, 0)
    assert options.page is None and not options.sim_control


def test_sigterm_stops_the_run_and_a_second_ctrl_c_does_not_cut_the_shutdown() -> None:
    before = {s: signal.getsignal(s) for s in (signal.SIGINT, signal.SIGTERM)}
    closed: list[str] = []

    def impatient() -> None:
        # Ctrl-C again while the stack closes: ignored, the remaining nodes still close
        signal.raise_signal(signal.SIGINT)
        closed.append("impatient")

    def ready(stack: Stack) -> None:
        # only send SIGTERM once it is caught: the default action would end the test run
        assert signal.getsignal(signal.SIGTERM) not in (signal.SIG_DFL, before[signal.SIGTERM])
        signal.raise_signal(signal.SIGTERM)

    stack = Stack(
        map_server_plan(),
        StackOptions(bridge=False),
        extra_nodes=[lambda t: Witness(t, "impatient", impatient)],
    )
    assert run_until_stopped(stack, ready=ready) == "SIGTERM"
    assert closed == ["impatient"]
    assert stack.graph.node_names() == []
    assert {s: signal.getsignal(s) for s in before} == before


def test_away_from_the_main_thread_only_the_event_stops_the_run() -> None:
    stop = threading.Event()
    result: list[str | BaseException] = []
    stack = Stack(map_server_plan(), StackOptions(bridge=False))

    def run() -> None:
        try:
            result.append(run_until_stopped(stack, ready=lambda s: stop.set(), stop=stop))
        except BaseException as exc:  # signal.signal() here would raise ValueError
            result.append(exc)

    thread = threading.Thread(target=run)
    thread.start()
    thread.join(timeout=30)
    assert not thread.is_alive()
    assert result == ["stop"]
    assert stack.graph.node_names() == []


def test_a_stop_during_the_start_stops_the_stack_without_announcing_it() -> None:
    stop = threading.Event()

    def stop_while_starting(transport: Transport) -> Node:
        stop.set()  # as SIGINT does while the nodes load
        return Node("late", transport)

    stack = Stack(map_server_plan(), StackOptions(bridge=False), extra_nodes=[stop_while_starting])
    announced = run_until_stopped(stack, ready=lambda s: pytest.fail("announced"), stop=stop)
    assert announced == "stop"
    assert stack.graph.node_names() == []


def test_a_failed_start_is_raised_with_the_handlers_back(busy_port: int) -> None:
    before = {s: signal.getsignal(s) for s in (signal.SIGINT, signal.SIGTERM)}
    stack = Stack(map_server_plan(), StackOptions(bridge_port=busy_port))
    with pytest.raises(DronenavError, match="the port is in use"):
        run_until_stopped(stack, ready=lambda s: pytest.fail("ready after a failed start"))
    assert {s: signal.getsignal(s) for s in before} == before
    assert stack.graph.node_names() == []
