"""A small blocking rosbridge client, for the command-line tools (``dronenav topic`` and co).

It speaks the same rosbridge v2 JSON as roslibpy but needs only ``websockets``::

    with BridgeClient(port=9090) as client:
        print(client.topics())
        client.advertise("/uav/input/goal", "geometry_msgs/Vector3")
        client.publish("/uav/input/goal", {"x": -2, "y": -1, "z": 5})
        client.sync()                       # the server has applied both (or said why not)

A status error from the server, a failed service or a lost connection raise a
:class:`~dronenav.web.bridge.errors.BridgeError` subclass whose message is one clear line.
"""

from __future__ import annotations

import itertools
import json
import time
from collections import deque
from collections.abc import Iterator
from typing import Any, NamedTuple

from websockets.exceptions import ConnectionClosed, InvalidHandshake, InvalidURI
from websockets.sync.client import ClientConnection, connect

from dronenav.web.bridge.errors import BridgeError, NoStackError, RemoteError
from dronenav.web.bridge.protocol import DEFAULT_HOST, DEFAULT_PORT


class Received(NamedTuple):
    """A message that arrived on a subscribed topic."""

    topic: str
    msg: dict[str, Any]
    time: float
    """When it arrived (``time.monotonic()`` seconds)."""


class BridgeClient:
    """One WebSocket connection to a rosbridge server at ``host:port``.

    ``timeout`` (seconds) bounds connecting and each service call.
    """

    def __init__(
        self, host: str = DEFAULT_HOST, port: int = DEFAULT_PORT, *, timeout: float = 5.0
    ) -> None:
        self.host, self.port, self.timeout = host, port, timeout
        self._ids = itertools.count(1)
        self._messages: deque[Received] = deque()
        where = f"[{host}]:{port}" if ":" in host else f"{host}:{port}"  # IPv6 in brackets
        try:
            connection = connect(
                f"ws://{where}",
                open_timeout=timeout,
                max_size=None,  # a 1000 x 1000 map is megabytes of JSON
                compression=None,
                proxy=None,
            )
            # Entered as a context manager (closed by close()): websockets 17 asks for that.
            self._ws: ClientConnection = connection.__enter__()
        except (ConnectionRefusedError, TimeoutError) as exc:
            raise NoStackError(
                f"no dronenav stack is running on {where} ({exc.strerror or 'no answer'}); "
                "start one (e.g. 'dronenav fly') or pass --port"
            ) from None
        except (InvalidHandshake, InvalidURI, OSError) as exc:
            raise NoStackError(f"no rosbridge server answers on {where}: {exc}") from None

    def close(self) -> None:
        self._ws.close()

    def __enter__(self) -> BridgeClient:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    # --- the wire ---------------------------------------------------------------------------

    def _closed(self) -> BridgeError:
        return BridgeError(f"the stack on {self.host}:{self.port} closed the connection")

    def _next_id(self, op: str) -> str:
        return f"{op}:{next(self._ids)}"

    def send(self, op: dict[str, Any]) -> None:
        try:
            self._ws.send(json.dumps(op))
        except ConnectionClosed:
            raise self._closed() from None

    def _receive(self, timeout: float | None) -> dict[str, Any] | None:
        """The next operation from the server (``None`` when ``timeout`` passes first)."""
        try:
            raw = self._ws.recv(timeout=timeout)
        except TimeoutError:
            return None
        except ConnectionClosed:
            raise self._closed() from None
        op: dict[str, Any] = json.loads(raw)
        if op.get("op") == "status" and op.get("level") == "error":
            raise RemoteError(str(op.get("msg")))
        if op.get("op") == "publish":
            self._messages.append(Received(op["topic"], op.get("msg", {}), time.monotonic()))
        return op

    # --- services ---------------------------------------------------------------------------

    def call_service(
        self, service: str, args: Any = None, *, timeout: float | None = None
    ) -> dict[str, Any]:
        """Call ``service`` with ``args`` (its request's fields) and return the response's."""
        cid = self._next_id(f"call_service:{service}")
        self.send({"op": "call_service", "id": cid, "service": service, "args": args or {}})
        deadline = time.monotonic() + (timeout or self.timeout)
        while (left := deadline - time.monotonic()) > 0:
            op = self._receive(left)
            if op is None or op.get("op") != "service_response" or op.get("id") != cid:
                continue
            if op.get("result") is False:
                raise RemoteError(f"service {service} failed: {op.get('values')}")
            values: dict[str, Any] = op.get("values") or {}
            return values
        raise BridgeError(f"service {service} did not answer within {timeout or self.timeout:g} s")

    def sync(self) -> None:
        """Wait until the server has applied everything sent so far (raising its errors)."""
        self.call_service("/rosapi/get_time")

    # --- rosapi -----------------------------------------------------------------------------

    def topics(self) -> dict[str, str]:
        """Topic name -> message type name, sorted by name."""
        values = self.call_service("/rosapi/topics")
        return dict(sorted(zip(values["topics"], values["types"], strict=True)))

    def publishers(self, topic: str) -> list[str]:
        return list(self.call_service("/rosapi/publishers", {"topic": topic})["publishers"])

    def subscribers(self, topic: str) -> list[str]:
        return list(self.call_service("/rosapi/subscribers", {"topic": topic})["subscribers"])

    def nodes(self) -> list[str]:
        return list(self.call_service("/rosapi/nodes")["nodes"])

    def node_details(self, node: str) -> dict[str, list[str]]:
        """``{"publishing": [...], "subscribing": [...], "services": [...]}``."""
        return self.call_service("/rosapi/node_details", {"node": node})

    def services(self) -> list[str]:
        return list(self.call_service("/rosapi/services")["services"])

    def service_type(self, service: str) -> str:
        return str(self.call_service("/rosapi/service_type", {"service": service})["type"])

    def get_param(self, name: str) -> Any:
        """The parameter's value (``None`` when unset: check :meth:`has_param`)."""
        return json.loads(self.call_service("/rosapi/get_param", {"name": name})["value"])

    def set_param(self, name: str, value: Any) -> None:
        self.call_service("/rosapi/set_param", {"name": name, "value": json.dumps(value)})

    def has_param(self, name: str) -> bool:
        return bool(self.call_service("/rosapi/has_param", {"name": name})["exists"])

    def delete_param(self, name: str) -> None:
        self.call_service("/rosapi/delete_param", {"name": name})

    def param_names(self) -> list[str]:
        return list(self.call_service("/rosapi/get_param_names")["names"])

    def get_time(self) -> float:
        """The graph's clock, in seconds."""
        t = self.call_service("/rosapi/get_time")["time"]
        return float(t["secs"]) + float(t["nsecs"]) * 1e-9

    # --- topics -----------------------------------------------------------------------------

    def advertise(self, topic: str, type_name: str, *, latch: bool = False) -> None:
        self.send(
            {
                "op": "advertise",
                "id": self._next_id(f"advertise:{topic}"),
                "topic": topic,
                "type": type_name,
                "latch": latch,
            }
        )

    def publish(self, topic: str, msg: dict[str, Any], *, latch: bool = False) -> None:
        op = {"op": "publish", "id": self._next_id(f"publish:{topic}"), "topic": topic}
        self.send({**op, "msg": msg, "latch": latch})

    def unadvertise(self, topic: str) -> None:
        self.send({"op": "unadvertise", "topic": topic})

    def subscribe(
        self,
        topic: str,
        type_name: str | None = None,
        *,
        throttle_ms: int = 0,
        queue_length: int = 0,
    ) -> str:
        """Subscribe to ``topic``; messages then come from :meth:`messages`. Returns the id."""
        sid = self._next_id(f"subscribe:{topic}")
        op: dict[str, Any] = {"op": "subscribe", "id": sid, "topic": topic}
        if type_name:
            op["type"] = type_name
        self.send({**op, "throttle_rate": throttle_ms, "queue_length": queue_length})
        return sid

    def unsubscribe(self, topic: str, sid: str | None = None) -> None:
        op = {"op": "unsubscribe", "topic": topic}
        self.send(op if sid is None else {**op, "id": sid})

    def poll(self, timeout: float = 0.0) -> None:
        """Read what the server sent within ``timeout`` seconds (raising its errors)."""
        deadline = time.monotonic() + timeout
        while self._receive(max(0.0, deadline - time.monotonic())) is not None:
            if time.monotonic() >= deadline:
                break

    def messages(self, timeout: float | None = None) -> Iterator[Received]:
        """Messages of the subscribed topics as they arrive, waiting for each up to ``timeout`` seconds
        (``None``: forever); the iteration ends when a wait times out."""
        while True:
            while self._messages:
                yield self._messages.popleft()
            if self._receive(timeout) is None:
                return
