"""The rosbridge wire format and error handling, with a bare WebSocket client."""

from __future__ import annotations

import asyncio
import json
import math
import os
import signal
import socket
import threading
import time
from collections.abc import Iterator
from dataclasses import field
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer
from typing import Any

import numpy as np
import pytest
from websockets.exceptions import ConnectionClosed

from dronenav.graph import Node, ServiceError
from dronenav.msgs import (
    Bool,
    MapMetaData,
    Message,
    OccupancyGrid,
    Path,
    PoseStamped,
    SetBool,
    SetBoolRequest,
    Vector3,
    message,
)
from dronenav.web.bridge import (
    BridgeClient,
    BridgeError,
    BridgeOptions,
    NoStackError,
    RosbridgeServer,
)
from dronenav.web.bridge.codec import message_json
from dronenav.web.server import port_is_free
from tests.support import free_port
from tests.web.bridge_stack import RawClient, Stack, running_stack, wait_for

pytestmark = pytest.mark.bridge


@message("dronenav_test/Blob", "uint8[] data\nfloat32[] values\nint8[3] fixed")
class Blob(Message):
    data: bytes = b""
    values: np.ndarray = field(default_factory=lambda: np.zeros(0, np.float32))
    fixed: np.ndarray = field(default_factory=lambda: np.zeros(3, np.int8))


@pytest.fixture(scope="module")
def stack() -> Iterator[Stack]:
    with running_stack() as s:
        yield s


@pytest.fixture
def raw(stack: Stack) -> Iterator[RawClient]:
    with RawClient(stack.port) as client:
        yield client


@pytest.fixture
def node(stack: Stack) -> Iterator[Node]:
    n = Node("probe", stack.graph)
    yield n
    n.close()


# --- message text -------------------------------------------------------------------------


@pytest.mark.parametrize(
    "msg",
    [
        Vector3(x=-2, y=-1, z=5),
        PoseStamped(),
        Path(poses=[PoseStamped(), PoseStamped()]),
        Blob(data=b"\x00\xffab", values=np.array([1.5, -2.0], np.float32), fixed=[-128, 0, 127]),
        OccupancyGrid(
            info=MapMetaData(width=3, height=2, resolution=0.5),
            data=np.array([-1, 0, 100, 50, -128, 127], np.int8),
        ),
    ],
    ids=lambda m: type(m).__name__,
)
def test_message_json_is_the_dict_form(msg: Message) -> None:
    text = message_json(msg)
    assert json.loads(text) == msg.to_dict()
    assert text == json.dumps(msg.to_dict())  # same text, same field order as rosbridge_server


def test_nan_travels_as_null() -> None:
    assert json.loads(message_json(Vector3(x=math.nan, y=math.inf))) == {
        "x": None,
        "y": None,
        "z": 0.0,
    }
    blob = Blob(values=np.array([1.0, np.nan], np.float32))
    assert json.loads(message_json(blob))["values"] == [1.0, None]


def test_uint8_array_is_base64() -> None:
    assert json.loads(message_json(Blob(data=b"\x01\x02\x03")))["data"] == "AQID"


# --- topics -------------------------------------------------------------------------------


def test_publish_op_has_rosbridge_shape(raw: RawClient) -> None:
    raw.send({"op": "subscribe", "id": "s1", "topic": "/uav/sensors/gps"})
    msg = raw.recv("publish")
    assert list(msg) == ["op", "topic", "msg"]
    assert msg["topic"] == "/uav/sensors/gps"
    assert raw.texts[-1].startswith('{"op": "publish", "topic": "/uav/sensors/gps", "msg": {')
    PoseStamped.from_dict(msg["msg"])  # a complete, valid message


def test_latched_map_of_a_million_cells(raw: RawClient, node: Node) -> None:
    cells = np.tile(np.array([-1, 0, 100, 37], np.int8), 250_000)
    grid = OccupancyGrid(info=MapMetaData(width=1000, height=1000, resolution=0.1), data=cells)
    node.create_publisher("/big_map", OccupancyGrid, latch=True).publish(grid)
    raw.send({"op": "subscribe", "id": "m", "topic": "/big_map", "type": "nav_msgs/OccupancyGrid"})
    msg = raw.recv("publish", timeout=20)["msg"]
    assert msg["info"]["width"] == 1000 and len(msg["data"]) == 1_000_000
    assert np.array_equal(np.array(msg["data"], np.int8), cells)


def test_client_advertise_and_publish_reach_a_node(raw: RawClient, stack: Stack) -> None:
    raw.send(
        {"op": "advertise", "id": "a", "topic": "/uav/input/goal", "type": "geometry_msgs/Vector3"}
    )
    raw.send({"op": "publish", "id": "p", "topic": "/uav/input/goal", "msg": {"x": 1, "z": 2}})
    assert stack.gps.goals.get(timeout=5) == Vector3(x=1, y=0, z=2)  # left out: default
    info = stack.graph.topic_info("/uav/input/goal")
    assert "/rosbridge_websocket" in info.publishers


def test_publish_without_advertise_infers_the_type(raw: RawClient, stack: Stack) -> None:
    raw.send({"op": "publish", "topic": "uav/input/goal", "msg": {"x": 7}})  # relative name
    assert stack.gps.goals.get(timeout=5).x == 7


def test_header_left_out_is_stamped_now(raw: RawClient, node: Node, stack: Stack) -> None:
    got: list[PoseStamped] = []
    node.create_subscription("/stamped", PoseStamped, got.append)
    raw.send({"op": "advertise", "topic": "/stamped", "type": "geometry_msgs/PoseStamped"})
    before = stack.graph.now()
    raw.send({"op": "publish", "topic": "/stamped", "msg": {"header": {"frame_id": "map"}}})
    assert wait_for(lambda: got)
    assert got[0].header.frame_id == "map"
    assert before - 1e-3 <= got[0].header.stamp.to_sec() <= stack.graph.now()


def test_queue_length_drops_the_oldest(raw: RawClient, node: Node) -> None:
    pub = node.create_publisher("/burst", Vector3)
    raw.send(
        {
            "op": "subscribe",
            "id": "b",
            "topic": "/burst",
            "type": "geometry_msgs/Vector3",
            "throttle_rate": 300,
            "queue_length": 2,
        }
    )
    assert wait_for(lambda: pub.subscriber_count() == 1)
    for x in range(10):
        pub.publish(Vector3(x=x))
    xs = [raw.recv("publish")["msg"]["x"]]
    while xs[-1] != 9.0:
        xs.append(raw.recv("publish", timeout=3)["msg"]["x"])
    assert xs == sorted(xs) and len(xs) <= 5  # the burst's middle was dropped
    assert xs[-2:] == [8.0, 9.0]  # the newest two waited


def test_unsubscribe_stops_messages(raw: RawClient, stack: Stack) -> None:
    raw.send({"op": "subscribe", "id": "u", "topic": "/uav/sensors/gps"})
    raw.recv("publish")
    raw.send({"op": "unsubscribe", "id": "u", "topic": "/uav/sensors/gps"})
    assert wait_for(
        lambda: "/rosbridge_websocket" not in stack.graph.topic_info("/uav/sensors/gps").subscribers
    )


def test_disconnect_withdraws_what_the_client_registered(stack: Stack) -> None:
    with RawClient(stack.port) as client:
        client.send({"op": "advertise", "topic": "/short_lived", "type": "std_msgs/Bool"})
        client.send({"op": "subscribe", "topic": "/uav/sensors/gps"})
        client.send(
            {"op": "advertise_service", "service": "/short_srv", "type": "std_srvs/SetBool"}
        )
        assert wait_for(lambda: "/short_srv" in stack.graph.service_types())
        assert "/short_lived" in [t.name for t in stack.graph.topic_infos()]
    assert wait_for(lambda: "/short_srv" not in stack.graph.service_types())
    assert wait_for(lambda: "/short_lived" not in [t.name for t in stack.graph.topic_infos()])
    gps = stack.graph.topic_info("/uav/sensors/gps")
    assert "/rosbridge_websocket" not in gps.subscribers


# --- services -----------------------------------------------------------------------------


def test_service_response_echoes_the_id(raw: RawClient) -> None:
    answer = raw.call("/fake_gps/enable", {"data": True}, cid="call-42")
    assert answer == {
        "op": "service_response",
        "service": "/fake_gps/enable",
        "id": "call-42",
        "values": {"success": True, "message": "was on"},
        "result": True,
    }


def test_args_as_a_list_fill_fields_in_order(raw: RawClient) -> None:
    answer = raw.call("/rosapi/topic_type", ["/uav/input/goal"])
    assert answer["values"] == {"type": "geometry_msgs/Vector3"}


def test_unknown_service_fails_with_status_and_response(raw: RawClient) -> None:
    raw.send({"op": "call_service", "id": "x", "service": "/nope", "args": {}})
    status = raw.recv("status")
    assert status["level"] == "error" and status["id"] == "x"
    assert "no service /nope" in status["msg"] and "/fake_gps/enable" in status["msg"]
    answer = raw.recv("service_response")
    assert answer["result"] is False and "no service /nope" in answer["values"]


def test_rosapi_set_param_needs_json(raw: RawClient) -> None:
    answer = raw.call("/rosapi/set_param", {"name": "/p", "value": "{not json"})
    assert answer["result"] is False and "must be JSON text" in answer["values"]
    answer = raw.call("/rosapi/get_param", {"name": "/missing", "default": "7"})
    assert answer["values"] == {"value": "7"}


def test_client_service_failure_reaches_the_caller(raw: RawClient, stack: Stack) -> None:
    raw.send({"op": "advertise_service", "service": "/failing", "type": "std_srvs/SetBool"})
    assert wait_for(lambda: "/failing" in stack.graph.service_types())
    errors: list[str] = []

    def call() -> None:
        try:
            stack.graph.call_service("/failing", SetBool, SetBoolRequest(data=True))
        except ServiceError as exc:
            errors.append(str(exc))

    caller = threading.Thread(target=call)
    caller.start()
    request = raw.recv("call_service")
    assert request["service"] == "/failing" and request["args"] == {"data": True}
    raw.send(
        {
            "op": "service_response",
            "id": request["id"],
            "service": "/failing",
            "values": "broken",
            "result": False,
        }
    )
    caller.join(timeout=5)
    assert errors and "/failing failed in the client: broken" in errors[0]


# --- bad input answers a status error and breaks nothing ----------------------------------


@pytest.mark.parametrize(
    ("op", "expected"),
    [
        ("{not json", "not a JSON rosbridge message"),
        ("[1, 2]", 'JSON object with an "op" string'),
        ({"op": "fly_away", "id": "f"}, "unknown op 'fly_away'; supported ops: advertise"),
        (
            {"op": "subscribe", "topic": "/t", "type": "foo_msgs/Bar"},
            "unknown message type 'foo_msgs/Bar'",
        ),
        (
            {"op": "subscribe", "topic": "/does/not/exist"},
            "cannot tell the type of /does/not/exist",
        ),
        (
            {"op": "subscribe", "topic": "/uav/sensors/gps", "type": "std_msgs/Bool"},
            "carries geometry_msgs/PoseStamped, not std_msgs/Bool",
        ),
        (
            {"op": "subscribe", "topic": "/uav/sensors/gps", "compression": "png"},
            "compression 'png' is not supported",
        ),
        ({"op": "subscribe"}, '"subscribe" needs a "topic" string'),
        (
            {"op": "subscribe", "topic": "/uav/sensors/gps", "throttle_rate": "fast"},
            '"throttle_rate" must be a number',
        ),
        (
            {"op": "publish", "topic": "/uav/input/goal", "msg": {"x": 1, "w": 2}},
            "geometry_msgs/Vector3 has no field 'w'",
        ),
        (
            {"op": "publish", "topic": "/uav/input/goal", "msg": {"x": "left"}},
            "must be a number, got 'left'",
        ),
        ({"op": "publish", "topic": "/nowhere", "msg": {}}, "cannot tell the type of /nowhere"),
        (
            {"op": "advertise", "topic": "/uav/input/goal", "type": "std_msgs/Bool"},
            "carries geometry_msgs/Vector3, not std_msgs/Bool",
        ),
        ({"op": "advertise", "topic": "/bad name!", "type": "std_msgs/Bool"}, "invalid graph name"),
        (
            {"op": "advertise_service", "service": "/s", "type": "no_srvs/Nope"},
            "unknown service type 'no_srvs/Nope'",
        ),
        (
            {"op": "advertise_service", "service": "/fake_gps/enable", "type": "std_srvs/SetBool"},
            "already provided by /fake_gps",
        ),
    ],
    ids=lambda v: str(v)[:40],
)
def test_bad_input_answers_a_status_error(
    raw: RawClient, stack: Stack, op: object, expected: str
) -> None:
    raw.send(op if isinstance(op, str) else json.dumps(op))
    status = raw.recv("status")
    assert status["op"] == "status" and status["level"] == "error"
    assert expected in status["msg"]
    if isinstance(op, dict) and "id" in op:
        assert status["id"] == op["id"]
    # the connection, the server and the graph carry on
    assert raw.call("/rosapi/topic_type", {"topic": "/uav/sensors/gps"})["values"]["type"] == (
        "geometry_msgs/PoseStamped"
    )
    count = stack.gps.count
    assert wait_for(lambda: stack.gps.count > count)


def test_set_level_warning_reports_warnings(raw: RawClient) -> None:
    raw.send({"op": "unadvertise", "topic": "/never_advertised"})  # below the default level
    raw.send({"op": "set_level", "level": "warning"})
    raw.send({"op": "unadvertise", "id": "w", "topic": "/never_advertised"})
    status = raw.recv("status")
    assert status == {
        "op": "status",
        "level": "warning",
        "msg": "unadvertise: this client does not advertise /never_advertised",
        "id": "w",
    }
    raw.send({"op": "publish", "id": "p", "topic": "/uav/input/goal", "msg": {"x": 1}})
    status = raw.recv("status")
    assert status["msg"] == "publish /uav/input/goal: fields left out took their defaults: y, z"


# --- the server ---------------------------------------------------------------------------


def test_port_in_use_is_a_clear_error(stack: Stack) -> None:
    second = RosbridgeServer(
        stack.graph, port=stack.port, node_name="second_bridge", rosapi_name="second_rosapi"
    )
    with pytest.raises(BridgeError, match=rf"127.0.0.1:{stack.port}: the port is in use"):
        second.start()
    assert "/second_bridge" not in stack.graph.node_names()  # nothing left behind


def test_stop_closes_clients_and_leaves_the_graph_running(stack: Stack) -> None:
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        free = probe.getsockname()[1]
    server = RosbridgeServer(
        stack.graph, port=free, node_name="temp_bridge", rosapi_name="temp_rosapi"
    )
    server.start()
    assert server.port == free
    client = RawClient(free)
    client.send({"op": "subscribe", "topic": "/uav/sensors/gps"})
    client.recv("publish")
    server.stop()
    assert "/temp_bridge" not in stack.graph.node_names()
    assert "/temp_rosapi/topics" not in stack.graph.service_types()
    with pytest.raises(ConnectionClosed):
        for _ in range(1000):
            client.recv("nothing", timeout=2)
    count = stack.gps.count
    assert wait_for(lambda: stack.gps.count > count)


class BindsAfterTheInterrupt(RosbridgeServer):
    """A server whose loop thread says when it runs, then binds only once ``interrupted`` is
    set: a Ctrl-C lands while it binds, however late the threads get to run."""

    def __init__(self, graph: Any, port: int) -> None:
        super().__init__(graph, port=port, node_name="slow_bridge", rosapi_name="slow_rosapi")
        self.in_loop = threading.Event()
        self.interrupted = threading.Event()

    async def _serve(self) -> None:
        self.in_loop.set()
        while not self.interrupted.is_set():
            await asyncio.sleep(0.01)
        await super()._serve()


def test_ctrl_c_while_it_binds_leaves_nothing_serving(stack: Stack) -> None:
    free = free_port()
    server = BindsAfterTheInterrupt(stack.graph, free)
    loops_before = sum(t.name == "rosbridge" for t in threading.enumerate())

    def ctrl_c(signum: int, frame: object) -> None:
        server.interrupted.set()  # the loop binds only now: start() is still waiting for it
        raise KeyboardInterrupt

    def ctrl_c_once_the_loop_runs() -> None:
        assert server.in_loop.wait(timeout=30)
        os.kill(os.getpid(), signal.SIGINT)

    previous = signal.signal(signal.SIGINT, ctrl_c)
    interrupter = threading.Thread(target=ctrl_c_once_the_loop_runs)
    began = time.monotonic()
    try:
        interrupter.start()
        with pytest.raises(KeyboardInterrupt):
            server.start()
        server.stop()  # as the stack's close does: nothing left to stop
    finally:
        signal.signal(signal.SIGINT, previous)
        interrupter.join()
    assert server.interrupted.is_set()
    assert time.monotonic() - began < 5  # the stop was not lost while the thread bound
    assert not server.running
    assert sum(t.name == "rosbridge" for t in threading.enumerate()) == loops_before
    assert "/slow_bridge" not in stack.graph.node_names()
    assert port_is_free("127.0.0.1", free)  # the loop bound, then stopped: nothing listens


def test_bool_topic_round_trip(raw: RawClient, node: Node) -> None:
    got: list[Bool] = []
    node.create_subscription("/flag", Bool, got.append)
    raw.send({"op": "advertise", "topic": "/flag", "type": "std_msgs/Bool", "latch": True})
    raw.send({"op": "publish", "topic": "/flag", "msg": {"data": True}})
    assert wait_for(lambda: got) and got[0].data is True


@pytest.mark.slow
def test_a_client_that_stops_reading_never_stalls_the_graph(stack: Stack, node: Node) -> None:
    cells = np.zeros(1_000_000, np.int8)
    grid = OccupancyGrid(info=MapMetaData(width=1000, height=1000), data=cells)
    pub = node.create_publisher("/flood", OccupancyGrid)
    with RawClient(stack.port) as stalled:
        stalled.send(
            {
                "op": "subscribe",
                "topic": "/flood",
                "type": "nav_msgs/OccupancyGrid",
                "queue_length": 2,
            }
        )
        assert wait_for(lambda: pub.subscriber_count() == 1)
        count = stack.gps.count
        for _ in range(40):  # 160 MB of JSON the client never reads
            pub.publish(grid)
        # the executor delivered every /flood message and the 20 Hz node keeps its pace
        assert wait_for(lambda: stack.gps.count >= count + 10, timeout=5)
        with RawClient(stack.port) as other:  # the server still answers others
            assert other.call("/rosapi/get_time")["result"] is True


def test_call_service_without_a_name(raw: RawClient) -> None:
    raw.send({"op": "call_service", "id": "n", "args": {}})
    status = raw.recv("status")
    assert status["id"] == "n" and '"call_service" needs a "service" string' in status["msg"]


def test_options_are_checked(stack: Stack) -> None:
    with pytest.raises(BridgeError, match="service_timeout must be positive seconds, got 0"):
        BridgeOptions(service_timeout=0)
    with pytest.raises(BridgeError, match=r"port must be 0\.\.65535, got 70000"):
        RosbridgeServer(stack.graph, port=70000)


@pytest.mark.slow
def test_client_facing_something_else() -> None:
    http = ThreadingHTTPServer(("127.0.0.1", 0), BaseHTTPRequestHandler)
    thread = threading.Thread(target=http.serve_forever, daemon=True)
    thread.start()
    try:
        port = http.server_address[1]
        with pytest.raises(NoStackError, match=rf"no rosbridge server answers on 127.0.0.1:{port}"):
            BridgeClient(port=port, timeout=5)
    finally:
        http.shutdown()
        http.server_close()
