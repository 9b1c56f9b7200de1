"""The rosbridge server's per-connection limits, each tried as an attack would: a client that
floods and never reads, deep nesting, a fast sender, a huge frame, a service that never
answers. Loopback only, on free ports; every loop is bounded in count and time."""

from __future__ import annotations

import asyncio
import contextlib
import json
import logging
import threading
import time
from collections.abc import Iterator
from typing import Any

import pytest
from websockets.exceptions import ConnectionClosed, InvalidStatus

from dronenav.graph import Node, ServiceError
from dronenav.msgs import PoseStamped, SetBool, SetBoolRequest
from dronenav.web.bridge import BridgeError, BridgeOptions, RosbridgeServer
from dronenav.web.bridge.connection import nesting_depth
from dronenav.web.bridge.outbox import Outbox, Overflow
from tests.web.bridge_stack import RawClient, Stack, running_stack, wait_for
from tests.web.raw_socket import raw_socket, ws_frame

pytestmark = pytest.mark.bridge


@pytest.fixture(scope="module")
def stack() -> Iterator[Stack]:
    with running_stack() as s:
        yield s


def _rss_mb() -> float:
    with open("/proc/self/status") as status:
        for line in status:
            if line.startswith("VmRSS:"):
                return int(line.split()[1]) / 1024
    raise AssertionError("no VmRSS in /proc/self/status")


# --- a client that floods and never reads ------------------------------------------------------


def test_a_flooding_client_that_never_reads_is_cut_off_and_costs_nothing_after(
    stack: Stack,
) -> None:
    # 200,000 bad 80-byte frames, reading none of the error replies: the server used to keep
    # one task per reply (+500 MB) and took minutes to answer the next handshake.
    before = _rss_mb()
    bad = ws_frame(b"x" * 80)
    sent, began = 0, time.monotonic()
    # reset: the server closed the connection
    with raw_socket(stack.port) as flood, pytest.raises(OSError):
        while sent < 200_000 and time.monotonic() - began < 60:
            flood.sendall(bad)
            sent += 1
    assert sent < 200_000, "the server read every bad frame of a client that reads nothing"
    assert _rss_mb() - before < 40
    began = time.monotonic()
    with RawClient(stack.port) as next_client:
        assert next_client.call("/rosapi/get_time")["result"] is True
    assert time.monotonic() - began < 2


def test_a_client_that_does_not_read_is_closed_with_the_reason(
    stack: Stack, caplog: pytest.LogCaptureFixture
) -> None:
    server = RosbridgeServer(
        stack.graph,
        port=0,
        node_name="small",
        rosapi_name="small_rosapi",
        options=BridgeOptions(max_queued_frames=50, max_rate=100_000),
    )
    caplog.set_level(logging.INFO, logger="dronenav.web.bridge")
    with server, raw_socket(server.port) as flood:
        bad = ws_frame(b"{}" * 40)
        with contextlib.suppress(OSError):  # the reset, once the server gave up
            for _ in range(100_000):
                flood.sendall(bad)
    assert wait_for(lambda: "does not read its replies" in caplog.text)
    assert "(at most 50, 67108864 bytes)" in caplog.text
    # thousands of bad frames, a few lines of log: 20 at once, then 5 a second
    errors = [r for r in caplog.records if "not a JSON rosbridge message" in r.getMessage()]
    assert 20 <= len(errors) < 100


# --- frames: depth, size, rate -----------------------------------------------------------------


def test_deep_nesting_is_a_status_error_and_the_connection_carries_on(stack: Stack) -> None:
    with RawClient(stack.port) as client:
        client.send("[" * 100_000 + "]" * 100_000)  # used to close the connection with 1011
        status = client.recv("status")
        assert "nests at most 32 levels deep" in status["msg"]
        assert len(status["msg"]) < 300
        deep = {"op": "publish", "topic": "/x", "msg": {}}
        inner: dict[str, Any] = deep["msg"]  # type: ignore[assignment]
        for _ in range(40):
            inner["a"] = {}
            inner = inner["a"]
        client.send(deep)
        assert "nests at most 32 levels deep" in client.recv("status")["msg"]
        assert client.call("/rosapi/get_time")["result"] is True


def test_nesting_depth_counts_lists_and_objects() -> None:
    assert nesting_depth(1, 5) == 0
    assert nesting_depth({"a": [1, {"b": []}]}, 5) == 4
    assert nesting_depth([[[[[[[]]]]]]], 3) == 4  # stops counting past the limit


def test_a_frame_over_the_size_limit_closes_the_connection(stack: Stack) -> None:
    server = RosbridgeServer(
        stack.graph,
        port=0,
        node_name="tiny",
        rosapi_name="tiny_rosapi",
        options=BridgeOptions(max_message_bytes=4096),
    )
    with server, RawClient(server.port) as client:
        client.send(json.dumps({"op": "publish", "topic": "/x", "msg": {"data": "y" * 5000}}))
        with pytest.raises(ConnectionClosed) as closed:
            client.recv(timeout=5)
        assert closed.value.rcvd is not None and closed.value.rcvd.code == 1009


def test_a_fast_client_is_read_at_the_rate_limit(stack: Stack) -> None:
    server = RosbridgeServer(
        stack.graph,
        port=0,
        node_name="paced",
        rosapi_name="paced_rosapi",
        options=BridgeOptions(max_rate=100, max_burst=10),
    )
    with server, RawClient(server.port) as client:
        began = time.monotonic()
        for _ in range(60):
            client.send("not json")
        for _ in range(60):
            client.recv("status")
        assert time.monotonic() - began >= 0.45  # 10 at once, then 50 at 100 a second


# --- services ----------------------------------------------------------------------------------


def test_a_client_service_that_never_answers_stops_no_node(stack: Stack) -> None:
    # A client advertises a service and never answers it: each call used to silence the
    # 20 Hz node for the whole timeout.
    with RawClient(stack.port) as provider:
        provider.send({"op": "advertise_service", "service": "/mute", "type": "std_srvs/SetBool"})
        caller = Node("mute_caller", stack.graph)
        try:
            assert wait_for(lambda: "/mute" in stack.graph.service_types())
            errors: list[BaseException] = []

            def call() -> None:
                try:
                    caller.call_service("/mute", SetBoolRequest(data=True), SetBool)
                except ServiceError as exc:
                    errors.append(exc)

            thread = threading.Thread(target=call, daemon=True)
            began = time.monotonic()
            thread.start()
            assert provider.recv("call_service")["service"] == "/mute"
            count = stack.gps.count
            time.sleep(1.0)
            assert stack.gps.count - count >= 10, "the 20 Hz node stood still during the call"
            thread.join(timeout=10)
            assert time.monotonic() - began < 8
            assert errors and "did not answer within 5 s" in str(errors[0])
        finally:
            caller.close()


def test_options_are_checked() -> None:
    with pytest.raises(BridgeError, match="max_queued_frames must be >= 1, got 0"):
        BridgeOptions(max_queued_frames=0)
    with pytest.raises(BridgeError, match="max_rate must be positive seconds"):
        BridgeOptions(max_rate=float("inf"))


# --- the outbox --------------------------------------------------------------------------------


def test_the_outbox_drops_the_oldest_topic_frame_and_refuses_replies_beyond_its_bound() -> None:
    async def scenario() -> None:
        box = Outbox(max_frames=3, max_bytes=1000)
        first, second, third = box.topic("a"), box.topic("b"), box.topic("c")
        fourth = box.topic("d")  # one too many: the oldest topic frame goes
        assert first.done() and first.result() is False and not second.done()
        assert len(box) == 3 and box.dropped == 1
        box.reply("r1")  # replies push topic frames out first
        box.reply("r2")
        assert second.result() is False and third.result() is False and len(box) == 3
        box.reply("r3")  # the last topic frame goes
        assert fourth.result() is False and box.dropped == 4
        with pytest.raises(Overflow, match="does not read its replies"):
            box.reply("r4")  # only replies left: the client reads nothing
        taken = [(await box.take()).data for _ in range(3)]
        assert taken == ["r1", "r2", "r3"]
        big = Outbox(max_frames=10, max_bytes=10)
        huge = big.topic("x" * 50)  # a frame larger than the bound still goes alone
        assert not huge.done() and len(big) == 1
        big.topic("y")
        assert huge.result() is False and len(big) == 1
        big.close()
        assert big.topic("z").result() is False and len(big) == 0

    asyncio.run(scenario())


def test_a_slow_subscriber_holds_one_frame_per_subscription(stack: Stack) -> None:
    node = Node("bulk", stack.graph)
    try:
        pub = node.create_publisher("/bulk", PoseStamped)
        with raw_socket(stack.port, receive_buffer=2048) as slow:
            slow.sendall(
                ws_frame(
                    json.dumps(
                        {
                            "op": "subscribe",
                            "topic": "/bulk",
                            "type": "geometry_msgs/PoseStamped",
                            "queue_length": 5,
                        }
                    ).encode()
                )
            )
            assert wait_for(lambda: pub.subscriber_count() == 1)
            before = _rss_mb()
            for i in range(20_000):
                pub.publish(PoseStamped())
                if i % 1000 == 0:
                    time.sleep(0.01)
            time.sleep(0.5)
            assert _rss_mb() - before < 30
        with RawClient(stack.port) as other:
            assert other.call("/rosapi/get_time")["result"] is True
    finally:
        node.close()


def test_a_client_holds_a_bounded_number_of_registrations(stack: Stack) -> None:
    server = RosbridgeServer(
        stack.graph,
        port=0,
        node_name="few",
        rosapi_name="few_rosapi",
        options=BridgeOptions(max_registrations=3),
    )
    gps = "/uav/sensors/gps"
    with server, RawClient(server.port) as client:
        for n in range(3):
            client.send({"op": "subscribe", "id": f"s{n}", "topic": gps, "queue_length": 10**9})
        client.send({"op": "subscribe", "id": "s0", "topic": gps})  # the same one again
        client.send({"op": "subscribe", "id": "s3", "topic": gps})
        status = client.recv("status")
        assert status["id"] == "s3"
        assert "already holds 3 subscriptions, publishers and services (at most 3)" in status["msg"]
        client.send({"op": "advertise_service", "service": "/more", "type": "std_srvs/SetBool"})
        assert "at most 3" in client.recv("status")["msg"]
        client.send({"op": "unsubscribe", "id": "s1", "topic": gps})
        client.send({"op": "advertise", "topic": "/more_goals", "type": "geometry_msgs/Vector3"})
        client.send({"op": "subscribe", "id": "s4", "topic": gps})
        assert "at most 3" in client.recv("status")["msg"]


def test_clients_beyond_the_limit_are_refused_busy(stack: Stack) -> None:
    server = RosbridgeServer(
        stack.graph,
        port=0,
        node_name="crowded",
        rosapi_name="crowded_rosapi",
        options=BridgeOptions(max_clients=2),
    )
    with server, RawClient(server.port) as first:
        with RawClient(server.port):
            assert first.call("/rosapi/get_time")["result"] is True  # both are served
            with pytest.raises(InvalidStatus) as refused:
                RawClient(server.port)
            assert refused.value.response.status_code == 503
            assert b"2 clients already connected" in refused.value.response.body
        # one left: room again, once the server has let it go
        assert wait_for(lambda: server.client_count == 1)
        with RawClient(server.port) as third:
            assert third.call("/rosapi/get_time")["result"] is True
