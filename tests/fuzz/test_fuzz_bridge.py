"""Fuzzing the rosbridge protocol over a real WebSocket server on a free port: frames drawn
from the ops, fields, topics, types and services the protocol knows, and raw text and bytes.
The server answers or refuses each (status replies of one bounded line), never closes a
connection on an internal error (1011), and serves every client afterwards."""

from __future__ import annotations

import itertools
import json
import time
from typing import Any

import pytest
from hypothesis import given
from hypothesis import strategies as st
from websockets.exceptions import ConnectionClosed

from dronenav.inputs import LINE_CHARS
from dronenav.msgs import PoseStamped, SetBoolRequest, Vector3
from dronenav.web.bridge.operations import SUPPORTED
from tests.fuzz.strategies import JSON_VALUES, NASTY_TEXT, message_dicts
from tests.web.bridge_stack import RawClient, Stack, running_stack

pytestmark = pytest.mark.bridge

TOPICS = st.sampled_from(["/uav/input/goal", "/uav/sensors/gps", "/rosout", "/fuzz", "", "/"])
TYPES = st.sampled_from(
    ["geometry_msgs/Vector3", "geometry_msgs/PoseStamped", "std_msgs/String", "nav_msgs/Path", "x"]
)
SERVICES = st.sampled_from(
    ["/fake_gps/enable", "/fuzz_service", "/rosapi/get_param", "/rosapi/nodes"]
)
NUMBERS = st.one_of(st.integers(-5, 10**6), st.floats(allow_nan=True), NASTY_TEXT)
MSGS = st.one_of(
    message_dicts(Vector3),
    message_dicts(PoseStamped),
    message_dicts(SetBoolRequest),
    st.fixed_dictionaries({"x": st.integers() | st.sampled_from([10**400, -(10**400)])}),
    JSON_VALUES,
)
FIELDS: dict[str, st.SearchStrategy[Any]] = {
    "id": st.one_of(NASTY_TEXT, st.integers(), JSON_VALUES),
    "topic": TOPICS | NASTY_TEXT,
    "type": TYPES | NASTY_TEXT,
    "msg": MSGS,
    "service": SERVICES | NASTY_TEXT,
    "args": MSGS,
    "values": MSGS,
    "result": st.booleans() | JSON_VALUES,
    "throttle_rate": NUMBERS,
    "queue_length": NUMBERS,
    "queue_size": NUMBERS,
    "fragment_size": NUMBERS,
    "compression": st.sampled_from(["none", "png", "cbor", "cbor-raw"]) | NASTY_TEXT,
    "level": st.sampled_from(["info", "warning", "error"]) | NASTY_TEXT,
    "latch": st.booleans() | JSON_VALUES,
}
OPS = st.builds(
    lambda op, fields: json.dumps({"op": op, **fields}),
    st.sampled_from([*SUPPORTED, "fragment", "png", "auth", "nope"]) | NASTY_TEXT,
    st.fixed_dictionaries({}, optional=FIELDS),
)
RAW = st.one_of(
    st.text(max_size=300),
    st.binary(max_size=300),
    JSON_VALUES.map(json.dumps),
    st.integers(1, 3000).map(lambda n: "[" * n + "]" * n),
    st.integers(1, 3000).map(lambda n: '{"op": "publish", "msg": ' * n + "1" + "}" * n),
)
FRAMES = st.lists(OPS | RAW, min_size=1, max_size=3)


class Fuzzer:
    """A client that sends frames and then checks, with a rosapi call, that it is still
    served; a connection the server closes on purpose (a limit, with its reason) is reopened,
    one closed on an internal error is a failure."""

    def __init__(self, stack: Stack) -> None:
        self.stack = stack
        self.client = RawClient(stack.port)
        self.ids = itertools.count()
        self.statuses: list[str] = []

    def send(self, frames: list[str | bytes]) -> None:
        try:
            for frame in frames:
                self.client.ws.send(frame)
            self.ping()
        except ConnectionClosed as exc:
            code = exc.rcvd.code if exc.rcvd is not None else None
            assert code != 1011, f"internal error: {exc.rcvd}"
            self.client.close()
            self.client = RawClient(self.stack.port)
            self.ping()

    def ping(self) -> None:
        cid = f"ping-{next(self.ids)}"
        self.client.send({"op": "set_level", "level": "error"})
        self.client.send({"op": "call_service", "id": cid, "service": "/rosapi/nodes"})
        deadline = time.monotonic() + 10
        while time.monotonic() < deadline:
            reply = self.client.recv(timeout=deadline - time.monotonic())
            if reply.get("op") == "status":
                self.statuses.append(str(reply.get("msg")))
            if reply.get("op") == "service_response" and reply.get("id") == cid:
                assert reply["result"] is True, reply
                return
        raise AssertionError("the server stopped answering")


def test_frames_in() -> None:
    with running_stack() as stack:
        fuzzer = Fuzzer(stack)

        @given(FRAMES)
        def frames(sent: list[str | bytes]) -> None:
            fuzzer.send(sent)

        try:
            frames()
        finally:
            fuzzer.client.close()
        assert fuzzer.statuses, "no frame was refused: the fuzzer sends nothing hostile"
        too_long = [s for s in fuzzer.statuses if len(s) > LINE_CHARS + 50 or "\n" in s]
        assert not too_long, too_long[0][:300]
        with RawClient(stack.port) as fresh:  # the server still serves a new client
            assert fresh.call("/rosapi/nodes")["result"] is True
