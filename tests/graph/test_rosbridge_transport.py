"""The rosbridge transport beyond the conformance suite: options, a stack that is not there or
goes away, and the remote graph's own nodes talking to the transport's."""

from __future__ import annotations

import json
import socket
import threading
import time
from collections.abc import Iterator
from contextlib import contextmanager

import pytest

from dronenav.errors import DronenavError
from dronenav.graph import (
    GraphError,
    LocalGraph,
    Node,
    ServiceError,
    TransportOptionError,
    open_transport,
)
from dronenav.msgs import Log, SetBool, SetBoolRequest, SetBoolResponse, String, Vector3
from dronenav.web.bridge import BridgeError, RemoteError, RosbridgeServer
from dronenav.web.bridge.transport import BridgeTransport
from tests.graph.transports import wait_for

pytestmark = pytest.mark.bridge


@contextmanager
def served(**clock: object) -> Iterator[tuple[LocalGraph, RosbridgeServer]]:
    """A LocalGraph on the given clock options, served by a RosbridgeServer on a free port."""
    graph = open_transport("local", **clock)
    assert isinstance(graph, LocalGraph)
    server = RosbridgeServer(graph, "127.0.0.1", 0)
    server.start()
    try:
        yield graph, server
    finally:
        server.stop()
        graph.close()


@pytest.fixture
def stack() -> Iterator[tuple[LocalGraph, RosbridgeServer]]:
    with served(clock="wall") as (graph, server):
        graph.start()
        yield graph, server


def _transport_threads() -> list[str]:
    names = ("rosbridge-reader", "rosbridge-executor", "rosbridge-services")
    return [t.name for t in threading.enumerate() if t.name in names]


@pytest.mark.parametrize(
    ("options", "message"),
    [
        ({"port": 0}, "port must be 1..65535, got 0"),
        ({"port": 70000}, "port must be 1..65535, got 70000"),
        ({"timeout": 0}, "timeout must be positive seconds"),
        ({"host": ""}, "host must not be empty"),
        ({"hots": "x"}, "transport rosbridge has no option hots; options: bridge_node, host"),
    ],
)
def test_bad_options_are_refused(options: dict[str, object], message: str) -> None:
    with pytest.raises(TransportOptionError, match=message):
        open_transport("rosbridge", **options)


def test_no_stack_is_one_clear_error() -> None:
    with socket.socket() as probe:  # a port nothing listens on once the probe closes
        probe.bind(("127.0.0.1", 0))
        port = probe.getsockname()[1]
    with pytest.raises(DronenavError, match=f"no dronenav stack is running on 127.0.0.1:{port}"):
        open_transport("rosbridge", port=port, timeout=2.0)


def test_remote_nodes_and_bridge_nodes_talk_both_ways(
    stack: tuple[LocalGraph, RosbridgeServer],
) -> None:
    graph, server = stack
    with open_transport("rosbridge", port=server.port) as bridge:
        assert isinstance(bridge, BridgeTransport)
        # A latched message of the stack reaches a subscriber over the bridge.
        stack_node = Node("map_server", graph)
        stack_node.create_publisher("/status", String, latch=True).publish(String(data="ready"))
        teleop = Node("teleop", bridge)
        heard: list[String] = []
        teleop.create_subscription("/status", String, heard.append)
        assert wait_for(lambda: len(heard) == 1, 5.0), f"latched /status over the bridge: {heard}"
        # The stack's nodes call a service the bridge's node provides, and hear its logs.
        teleop.create_service(
            "~arm", SetBool, lambda req: SetBoolResponse(success=req.data, message="armed")
        )
        logs: list[Log] = []
        stack_node.create_subscription("/rosout", Log, logs.append, queue_size=0)
        reply = graph.call_service("/teleop/arm", SetBool, SetBoolRequest(data=True))
        assert reply == SetBoolResponse(success=True, message="armed")
        teleop.log.warn("low battery")
        assert wait_for(lambda: any(e.msg == "low battery" for e in logs), 5.0), logs
        assert next(e for e in logs if e.msg == "low battery").name == "/teleop"
        # The stack sees the bridge's node and its service, provided through the bridge.
        assert "/teleop" in bridge.node_names()
        assert graph.service_info("/teleop/arm").provider == "/rosbridge_websocket"
        assert bridge.service_info("/teleop/arm").provider == "/teleop"
        teleop.close()
        assert "/teleop/arm" not in bridge.service_types()
        assert "/teleop" not in bridge.node_names()
        with pytest.raises(GraphError, match="a node named /map_server is already running"):
            bridge.register_node("/map_server")
    assert _transport_threads() == [], "the transport's threads outlived close()"


def test_a_stack_that_goes_away_fails_calls_and_never_hangs(
    stack: tuple[LocalGraph, RosbridgeServer],
) -> None:
    _, server = stack
    bridge = open_transport("rosbridge", port=server.port, timeout=2.0)
    bridge.register_node("/n")
    pub = bridge.advertise("/n", "/v", Vector3, latch=False, queue_size=1)
    server.stop()
    with pytest.raises(ServiceError, match=r"closed the connection|did not answer"):
        bridge.call_service("/rosapi/get_time", None, None)
    with pytest.raises(DronenavError, match="closed the connection"):
        pub.publish(Vector3(x=1.0))
    with pytest.raises(BridgeError, match="closed the connection"):
        bridge.sync()
    pub.close()  # withdrawing from a stack that is gone is no error
    bridge.close()
    bridge.close()
    assert _transport_threads() == []


def test_graph_time_is_the_stacks_clock_not_this_processs() -> None:
    # A simulated clock that stands still: the graph is never spun.
    with (
        served(clock="sim", start_time=1000.0) as (_, server),
        open_transport("rosbridge", port=server.port) as bridge,
    ):
        assert bridge.graph_time() == 1000.0
        assert abs(bridge.now() - time.time()) < 5.0  # the timers' clock is this process's


def test_sync_raises_what_the_stack_refused_since_the_last_sync(
    stack: tuple[LocalGraph, RosbridgeServer],
) -> None:
    _, server = stack
    with open_transport("rosbridge", port=server.port) as bridge:
        assert isinstance(bridge, BridgeTransport)
        for topic in ("/nothing", "/neither"):  # no type to publish them with: refused
            bridge._send_text(json.dumps({"op": "publish", "topic": topic, "msg": {}}))
        with pytest.raises(RemoteError, match=r"/nothing.* \(and 1 more\)$"):
            bridge.sync()
        bridge.sync()  # reported once
