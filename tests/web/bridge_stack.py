"""A small running stack for the bridge and CLI tests: a wall-clock graph, a 20 Hz GPS-like node
and a rosbridge server on a free port, assembled by :class:`dronenav.stack.Stack`."""

from __future__ import annotations

import json
import queue
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from typing import Any

import websockets.sync.client

from dronenav.graph import LocalGraph, Node, Transport
from dronenav.launch import LaunchPlan
from dronenav.msgs import (
    Point,
    Pose,
    PoseStamped,
    SetBool,
    SetBoolRequest,
    SetBoolResponse,
    Vector3,
)
from dronenav.stack import Stack as RunningStack
from dronenav.stack import StackOptions
from dronenav.web.bridge import RosbridgeServer

#: No launch file: the stack's only node is the one the tests add.
EMPTY_PLAN = LaunchPlan(file=None, args={}, params={}, nodes=())


class FakeGps(Node):
    """Publishes /uav/sensors/gps at 20 Hz (x = message count, frame "map"), keeps the goals it
    hears on /uav/input/goal and serves ``~enable`` (std_srvs/SetBool)."""

    def __init__(self, transport: Transport, rate_hz: float = 20.0) -> None:
        super().__init__("fake_gps", transport)
        self.count = 0
        self.enabled = True
        self.goals: queue.Queue[Vector3] = queue.Queue()
        self.gps = self.create_publisher("/uav/sensors/gps", PoseStamped)
        self.create_subscription("/uav/input/goal", Vector3, self.goals.put)
        self.create_service("~enable", SetBool, self._enable)
        self.create_rate(rate_hz, self._tick)

    def _tick(self) -> None:
        if not self.enabled:
            return
        self.count += 1
        pose = Pose(position=Point(x=float(self.count), y=-1.5, z=2.0))
        self.gps.publish(PoseStamped(header=self.header("map"), pose=pose))

    def _enable(self, request: SetBoolRequest) -> SetBoolResponse:
        was, self.enabled = self.enabled, request.data
        return SetBoolResponse(success=True, message=f"was {'on' if was else 'off'}")


@dataclass
class Stack:
    graph: LocalGraph
    server: RosbridgeServer
    gps: FakeGps

    @property
    def port(self) -> int:
        return self.server.port


@contextmanager
def running_stack(rate_hz: float = 20.0) -> Iterator[Stack]:
    running = RunningStack(
        EMPTY_PLAN,
        StackOptions(bridge_port=0),
        extra_nodes=[lambda transport: FakeGps(transport, rate_hz)],
    )
    with running.start():
        gps = running.extra_nodes[0]
        assert isinstance(gps, FakeGps) and running.bridge is not None
        yield Stack(running.graph, running.bridge, gps)


def wait_for(condition: Callable[[], Any], timeout: float = 5.0) -> Any:
    """Poll ``condition`` until it is truthy (returning it) or ``timeout`` seconds pass."""
    deadline = time.monotonic() + timeout
    while True:
        result = condition()
        if result or time.monotonic() > deadline:
            return result
        time.sleep(0.01)


class RawClient:
    """A bare WebSocket client speaking rosbridge JSON by hand."""

    def __init__(self, port: int) -> None:
        connection = websockets.sync.client.connect(
            f"ws://127.0.0.1:{port}", max_size=None, proxy=None
        )
        self.ws = connection.__enter__()  # closed by close(); websockets 17 asks for this
        self.texts: list[str] = []

    def send(self, op: dict[str, Any] | str) -> None:
        self.ws.send(op if isinstance(op, str) else json.dumps(op))

    def recv(self, op: str | None = None, timeout: float = 5.0) -> dict[str, Any]:
        """The next operation from the server (the next ``op`` one, if given)."""
        deadline = time.monotonic() + timeout
        while True:
            text = str(self.ws.recv(timeout=max(0.01, deadline - time.monotonic())))
            self.texts.append(text)
            msg: dict[str, Any] = json.loads(text)
            if op is None or msg.get("op") == op:
                return msg

    def call(self, service: str, args: Any = None, cid: str = "c1") -> dict[str, Any]:
        self.send({"op": "call_service", "id": cid, "service": service, "args": args or {}})
        while True:
            msg = self.recv("service_response")
            if msg.get("id") == cid:
                return msg

    def close(self) -> None:
        self.ws.close()

    def __enter__(self) -> RawClient:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
