"""A :class:`~dronenav.graph.Transport` whose operations travel to a remote stack's rosbridge.

Code written for the graph (nodes, the command-line tools) runs unchanged against a stack
served by :class:`~dronenav.web.bridge.server.RosbridgeServer`::

    with open_transport("rosbridge", port=9090) as transport:
        node = Node("teleop", transport)
        node.create_publisher("/uav/input/goal", Vector3).publish(Vector3(x=-2, y=-1, z=5))

Topics, services and parameters go over one WebSocket (rosbridge v2 JSON, through
:class:`~dronenav.web.bridge.client.BridgeClient`); introspection and parameters through the
``/rosapi`` services the server provides. Three threads serve it:

* a reader receives every frame: messages of subscribed topics, answers to service calls, and
  calls of the services this transport provides;
* an executor runs subscription callbacks and timers one at a time, messages in the order they
  arrived and timers in time order, on this process's monotonic clock (:meth:`now` is epoch
  seconds advancing with it; :meth:`graph_time` asks the stack for its own clock);
* a service thread runs the handlers of the services this transport provides, so a handler may
  itself call services while callbacks go on.

What the remote graph cannot say, this transport cannot either: the server joins the graph as
one node (``bridge_node``) that stands for all its clients, so topic publishers and subscribers
name that node beside this transport's own nodes; rosapi reports no latching, so
``TopicInfo.latched`` and :meth:`latched_message` know only this transport's own latched
publishers. The server reports what it refuses (a message it cannot publish) in a status
operation, not an answer: :meth:`sync` raises it. Every topic is one wire subscription, shared
by this transport's subscriptions to it; a second local subscription to a topic that is
already subscribed gets no copy of a remote latched message. rosbridge sends NaN and the
infinities as ``null``: they arrive as NaN.
"""

from __future__ import annotations

import concurrent.futures
import itertools
import json
import logging
import math
import queue
import threading
from collections.abc import Callable
from contextlib import suppress
from dataclasses import dataclass, field
from typing import Any, TypeVar

import numpy as np

from dronenav.graph import (
    GraphError,
    Handle,
    NodeInfo,
    PublisherHandle,
    ServiceError,
    ServiceInfo,
    TopicInfo,
    TransportFactory,
)
from dronenav.graph.hosted import (
    POLL,
    Callback,
    HostedPublisher,
    HostedService,
    HostedSubscription,
    HostedTopic,
    HostedTransport,
    answer,
    service_request,
)
from dronenav.graph.names import normalize
from dronenav.msgs import Message, MessageError, ServiceType, get_message_class
from dronenav.web.bridge.client import DEFAULT_HOST, DEFAULT_PORT, BridgeClient
from dronenav.web.bridge.codec import message_json
from dronenav.web.bridge.errors import BridgeError, RemoteError

__all__ = ["ROSBRIDGE_TRANSPORT", "BridgeTransport", "BridgeTransportOptions"]

_log = logging.getLogger("dronenav.web.bridge")


_FLOATS = ("float32", "float64")
_M = TypeVar("_M", bound=Message)


def _null_to_nan(cls: type[Message], data: Any) -> Any:
    """``data`` (a message as rosbridge JSON decoded, changed in place) with the ``null`` that
    rosbridge sends for NaN and the infinities, in float fields and arrays, read as NaN."""
    if not isinstance(data, dict):
        return data
    for spec in cls._spec.fields:
        value = data.get(spec.name)
        if value is None and spec.name not in data:
            continue
        if spec.base_type in _FLOATS:
            if value is None and not spec.is_array:
                data[spec.name] = math.nan
            elif isinstance(value, list) and None in value:
                data[spec.name] = [math.nan if v is None else v for v in value]
        elif not spec.is_builtin:
            item = get_message_class(spec.type)
            for nested in value if spec.is_array and isinstance(value, list) else [value]:
                _null_to_nan(item, nested)
    return data


def _incoming(cls: type[_M], data: Any) -> _M:
    """A message of type ``cls`` from its rosbridge JSON form."""
    return cls.from_dict(_null_to_nan(cls, data))


def _nonfinite_kept(msg: Message, data: dict[str, Any]) -> dict[str, Any]:
    """``data`` (``msg.to_dict()``, changed in place) with the NaN and infinities that the
    dict form writes as ``None`` put back."""
    for spec in msg._spec.fields:
        value = getattr(msg, spec.name)
        if isinstance(value, float) and not math.isfinite(value):
            data[spec.name] = value
        elif isinstance(value, np.ndarray) and value.dtype.kind == "f":
            data[spec.name] = value.tolist()
        elif isinstance(value, Message):
            _nonfinite_kept(value, data[spec.name])
        elif isinstance(value, list):
            for item, plain in zip(value, data[spec.name], strict=True):
                if isinstance(item, Message):
                    _nonfinite_kept(item, plain)
    return data


def _outgoing_json(msg: Message) -> str:
    """``msg`` as JSON text for the server: rosbridge's form, except that NaN and infinities
    are written as JSON's ``NaN`` / ``Infinity`` (as roslibpy and Python's json write them)
    rather than ``null``, which a server cannot read back as a number."""
    text = message_json(msg)
    if "null" not in text:  # the usual case: every float is finite
        return text
    return json.dumps(_nonfinite_kept(msg, msg.to_dict()))


class _Publisher(HostedPublisher):
    _owner: BridgeTransport

    def publish(self, msg: Message) -> None:
        if not self._check(msg):
            return
        if self.latch:
            self.topic.latched = msg
        self._owner._send_text(
            f'{{"op": "publish", "topic": {json.dumps(self.topic.name)}, '
            f'"msg": {_outgoing_json(msg)}}}'
        )


@dataclass(frozen=True)
class BridgeTransportOptions:
    """Options of the ``rosbridge`` transport: where the stack's rosbridge server listens."""

    host: str = DEFAULT_HOST
    port: int = DEFAULT_PORT
    timeout: float = 5.0
    """Seconds to wait for connecting and for each answer of the server."""
    bridge_node: str = "/rosbridge_websocket"
    """The node the server joins the graph as (it stands for every client's topics)."""
    token: str | None = field(default=None, repr=False)
    """The stack's token, when it has one (see :mod:`dronenav.web.access`)."""

    def __post_init__(self) -> None:
        if not 0 < self.port <= 65535:
            raise ValueError(f"port must be 1..65535, got {self.port}")
        if not (self.timeout > 0 and self.timeout < float("inf")):
            raise ValueError(f"timeout must be positive seconds, got {self.timeout!r}")
        if not self.host:
            raise ValueError("host must not be empty")


class BridgeTransport(HostedTransport):
    """The graph of a stack reached through its rosbridge server at ``host:port``."""

    def __init__(
        self,
        host: str = DEFAULT_HOST,
        port: int = DEFAULT_PORT,
        *,
        timeout: float = 5.0,
        bridge_node: str = "/rosbridge_websocket",
        token: str | None = None,
    ) -> None:
        super().__init__(_log)
        self.timeout = timeout
        self.bridge_node = normalize(bridge_node)
        self._wire = BridgeClient(host, port, timeout=timeout, token=token)
        self.where = f"{host}:{port}"
        self._sids: dict[str, str] = {}  # topic -> its wire subscription, while one is local
        self._pending: dict[str, concurrent.futures.Future[Any]] = {}
        self._jobs: queue.Queue[dict[str, Any] | None] = queue.Queue()
        self._ids = itertools.count(1)
        self._lost: str | None = None
        self._failures: list[str] = []  # errors the server reported since the last sync()
        self._threads = [
            threading.Thread(target=self._read, name="rosbridge-reader", daemon=True),
            threading.Thread(target=self._execute, name="rosbridge-executor", daemon=True),
            threading.Thread(target=self._serve, name="rosbridge-services", daemon=True),
        ]
        for thread in self._threads:
            thread.start()

    # --- the wire ---------------------------------------------------------------------------

    def _next_id(self, op: str) -> str:
        return f"{op}:{next(self._ids)}"

    def _send_text(self, text: str) -> None:
        if self._lost is not None:
            raise BridgeError(self._lost)
        try:
            self._wire.send_text(text)
        except BridgeError as exc:
            # A send that fails has lost the connection, whether or not the reader has seen
            # it yet: later calls (sync among them) must say so, not race the reader.
            self._lose(str(exc))
            raise

    def _withdraw(self, op: dict[str, Any]) -> None:
        """Send an unadvertise or unsubscribe; on a lost connection the server did it already."""
        with suppress(BridgeError):
            self._send_text(json.dumps(op))

    def _call(self, service: str, args_json: str = "{}") -> Any:
        """Call a remote service with its request as JSON text; its response's fields."""
        cid = self._next_id(f"call_service:{service}")
        future: concurrent.futures.Future[Any] = concurrent.futures.Future()
        with self._lock:
            self._pending[cid] = future
        try:
            self._send_text(
                f'{{"op": "call_service", "id": {json.dumps(cid)}, '
                f'"service": {json.dumps(service)}, "args": {args_json}}}'
            )
            return future.result(timeout=self.timeout)
        except BridgeError as exc:
            raise ServiceError(f"service {service}: {exc}") from None
        except concurrent.futures.TimeoutError:
            raise ServiceError(
                f"service {service} did not answer within {self.timeout:g} s "
                f"(rosbridge on {self.where})"
            ) from None
        finally:
            with self._lock:
                self._pending.pop(cid, None)

    def _rosapi(self, api: str, /, **args: Any) -> dict[str, Any]:
        """Call ``/rosapi/<api>`` with ``args``; its response's fields."""
        values = self._call(f"/rosapi/{api}", json.dumps(args))
        if not isinstance(values, dict):
            raise BridgeError(f"/rosapi/{api} answered {values!r}, not its response")
        return values

    def _read(self) -> None:
        while not self._closing:
            try:
                op = self._wire.receive(POLL)
            except BridgeError as exc:
                self._lose(str(exc))
                return
            except ValueError as exc:
                _log.warning("rosbridge on %s sent a frame that is not JSON: %s", self.where, exc)
                continue
            if op is None:
                continue
            try:
                self._dispatch(op)
            except Exception:  # one odd frame must not end the reader
                _log.exception("rosbridge on %s: cannot handle %.200s", self.where, op)

    def _dispatch(self, op: dict[str, Any]) -> None:
        kind = op.get("op")
        if kind == "publish":
            self._on_publish(op)
        elif kind == "service_response":
            with self._lock:
                future = self._pending.get(str(op.get("id")))
            if future is None or future.done():
                return
            values = op.get("values")
            if op.get("result", True) is False:
                service = str(op.get("service"))
                text = str(values)
                future.set_exception(
                    ServiceError(text if service in text else f"service {service} failed: {text}")
                )
            else:
                future.set_result(values if values is not None else {})
        elif kind == "call_service":
            self._jobs.put(op)
        elif kind == "status":
            with self._lock:
                answered = str(op.get("id")) in self._pending  # the response says it again
            if not answered:
                level = logging.WARNING if op.get("level") in ("error", "warning") else logging.INFO
                _log.log(level, "rosbridge on %s: %s", self.where, op.get("msg"))
                if op.get("level") == "error":
                    with self._lock:
                        self._failures.append(str(op.get("msg")))

    def _lose(self, why: str) -> None:
        with self._lock:
            self._lost = why
            pending = list(self._pending.values())
        for future in pending:
            if not future.done():
                future.set_exception(ServiceError(why))
        if not self._closing:
            _log.warning("%s", why)

    # --- the executor: subscription callbacks and timers ------------------------------------

    def _on_publish(self, op: dict[str, Any]) -> None:
        with self._lock:
            topic = self._topics.get(str(op.get("topic")))
            if topic is None or not topic.subscriptions:
                return
            try:
                msg = _incoming(topic.msg_type, op.get("msg", {}))
            except (MessageError, ValueError, TypeError) as exc:
                _log.warning(
                    "rosbridge on %s: a message on %s is not a %s: %s",
                    self.where,
                    topic.name,
                    topic.msg_type._type,
                    exc,
                )
                return
            for sub in topic.subscriptions:
                self._enqueue(sub, msg)

    # --- the service thread: the services this transport provides ---------------------------

    def _serve(self) -> None:
        while not self._closing:
            try:
                op = self._jobs.get(timeout=POLL)
            except queue.Empty:
                continue
            if op is None:
                return
            try:
                self._answer(op)
            except BridgeError:
                pass  # the connection is gone; the reader says so
            except Exception:
                _log.exception("rosbridge on %s: cannot answer %.200s", self.where, op)

    def _answer(self, op: dict[str, Any]) -> None:
        name = str(op.get("service"))
        out = f'{{"op": "service_response", "service": {json.dumps(name)}'
        if op.get("id") is not None:
            out += f', "id": {json.dumps(op["id"])}'
        with self._lock:
            srv = self._services.get(name)
        try:
            if srv is None or srv.closed:
                raise ServiceError(f"this client no longer provides {name}")
            request = _incoming(srv.srv_type.request, op.get("args") or {})
            response = answer(srv, request, self._report)
        except Exception as exc:
            self._send_text(out + f', "values": {json.dumps(str(exc))}, "result": false}}')
            return
        self._send_text(out + f', "values": {_outgoing_json(response)}, "result": true}}')

    # --- nodes ------------------------------------------------------------------------------

    def graph_time(self) -> float:
        """The remote graph's clock, asked through ``/rosapi/get_time`` (:meth:`now` is this
        process's clock, which the timers here run on)."""
        stamp = self._rosapi("get_time")["time"]
        return float(stamp["secs"]) + float(stamp["nsecs"]) * 1e-9

    def sync(self) -> None:
        """Wait for the server's answer to a ``/rosapi/get_time`` call: it applies one client's
        operations in order, so everything sent before is applied then. Raises the first error
        status the server sent since the last ``sync`` (RemoteError), or BridgeError when the
        connection is gone."""
        try:
            self._rosapi("get_time")
        except ServiceError:
            if self._lost is not None:
                raise BridgeError(self._lost) from None
            raise
        with self._lock:
            failures, self._failures = self._failures, []
        if failures:
            more = f" (and {len(failures) - 1} more)" if len(failures) > 1 else ""
            raise RemoteError(failures[0] + more)

    # --- topics -----------------------------------------------------------------------------

    def _remote_topic_type(self, topic: str) -> str:
        return str(self._rosapi("topic_type", topic=topic).get("type") or "")

    def _advertise(
        self, node: str, name: str, msg_type: type[Message], latch: bool, queue_size: int
    ) -> PublisherHandle:
        with self._lock:
            t = self._topic(name, msg_type)
            first = not t.publishers
            pub = _Publisher(self, node, t, latch)
            self._host(pub)
        if first:
            op: dict[str, Any] = {"op": "advertise", "id": self._next_id(f"advertise:{name}")}
            op |= {"topic": name, "type": msg_type._type, "latch": latch}
            self._send_text(json.dumps(op | {"queue_size": max(queue_size, 1)}))
        return pub

    def _close_publisher(self, pub: HostedPublisher) -> None:
        with self._lock:
            if pub.closed:
                return
            last = self._release_publisher(pub)
        if last:
            self._withdraw({"op": "unadvertise", "topic": pub.topic.name})

    def _subscribe(
        self, node: str, name: str, msg_type: type[Message], callback: Callback, queue_size: int
    ) -> Handle:
        with self._lock:
            t = self._topic(name, msg_type)
            sub = HostedSubscription(self._close_subscription, node, t, callback, queue_size)
            self._host(sub)
            sid = None
            if name not in self._sids:
                sid = self._sids[name] = self._next_id(f"subscribe:{name}")
            elif t.latched is not None:  # the wire subscription got it long ago
                self._enqueue(sub, t.latched)
        if sid is not None:
            op = {"op": "subscribe", "id": sid, "topic": name, "type": msg_type._type}
            self._send_text(json.dumps(op | {"queue_length": 0, "throttle_rate": 0}))
        return sub

    def _close_subscription(self, sub: HostedSubscription) -> None:
        with self._running, self._lock:
            if sub.closed:
                return
            last = self._release_subscription(sub)
            sid = self._sids.pop(sub.topic.name, None) if last else None
        if sid is not None:
            self._withdraw({"op": "unsubscribe", "topic": sub.topic.name, "id": sid})

    def _subscriber_count(self, topic: HostedTopic) -> int:
        remote = self._rosapi("subscribers", topic=topic.name).get("subscribers") or []
        with self._lock:
            local = len(topic.subscriptions)
        # The bridge node subscribes for this transport's subscriptions (and maybe others').
        others = [n for n in remote if n != self.bridge_node]
        return local + len(others) if local else len(remote)

    # --- services ---------------------------------------------------------------------------

    def _remote_provider(self, name: str) -> str:
        return str(self._rosapi("service_node", service=name)["node"])

    def _offer(
        self, node: str, name: str, srv_type: ServiceType, handler: Callable[[Any], Message]
    ) -> Handle:
        srv = HostedService(self, node, name, srv_type, handler)
        self._host_service(srv)
        op = {"op": "advertise_service", "service": name, "type": srv_type.name}
        self._send_text(json.dumps(op))
        # Applied in order, so this answers once the service is offered: from here on the
        # stack's own nodes can call it (and a refusal does not pass unnoticed).
        if not self._rosapi("service_node", service=name)["node"]:
            self._close_service(srv)
            raise GraphError(f"the stack on {self.where} did not take service {name}")
        return srv

    def _close_service(self, srv: HostedService) -> None:
        with self._lock:
            if srv.closed:
                return
            self._release_service(srv)
        self._withdraw({"op": "unadvertise_service", "service": srv.name})

    def call_service(
        self, name: str, srv_type: ServiceType | None, request: Message | None = None
    ) -> Message:
        name = normalize(name)
        offered = str(self._rosapi("service_type", service=name).get("type") or "")
        srv, request = service_request(name, offered, self._remote_services, srv_type, request)
        values = self._call(name, _outgoing_json(request))
        try:
            response: Message = _incoming(srv.response, values)
        except (MessageError, ValueError, TypeError) as exc:
            raise ServiceError(
                f"service {name} answered what is not a {srv.name} response: {exc}"
            ) from None
        return response

    # --- parameters (through rosapi, whose values are JSON text) ----------------------------

    def get_param(self, name: str) -> Any:
        name = normalize(name)
        if not self.has_param(name):
            raise KeyError(name)
        return json.loads(self._rosapi("get_param", name=name)["value"])

    def set_param(self, name: str, value: Any) -> None:
        self._rosapi("set_param", name=normalize(name), value=json.dumps(value))

    def has_param(self, name: str) -> bool:
        return bool(self._rosapi("has_param", name=normalize(name))["exists"])

    def delete_param(self, name: str) -> None:
        name = normalize(name)
        if not self.has_param(name):
            raise KeyError(name)
        self._rosapi("delete_param", name=name)

    def param_names(self) -> list[str]:
        return sorted(self._rosapi("get_param_names")["names"])

    # --- introspection (through rosapi, with what this transport knows of its own nodes) ----

    def _remote_nodes(self) -> list[str]:
        return list(self._rosapi("nodes")["nodes"])

    def _remote_services(self) -> list[str]:
        return list(self._rosapi("services")["services"])

    def node_names(self) -> list[str]:
        remote = self._remote_nodes()
        with self._lock:
            return sorted(set(remote) | set(self._nodes))

    def node_info(self, name: str) -> NodeInfo:
        name = normalize(name)
        local = self._local_node_info(name)
        if local is not None:
            return local
        names = self.node_names()
        if name not in names:
            raise GraphError(f"unknown node {name}; nodes: {', '.join(names) or 'none'}")
        details = self._rosapi("node_details", node=name)
        return NodeInfo(
            name=name,
            publications=tuple(sorted(details.get("publishing") or [])),
            subscriptions=tuple(sorted(details.get("subscribing") or [])),
            services=tuple(sorted(details.get("services") or [])),
        )

    def _info(self, name: str, type_name: str) -> TopicInfo:
        publishers = set(self._rosapi("publishers", topic=name).get("publishers") or [])
        subscribers = set(self._rosapi("subscribers", topic=name).get("subscribers") or [])
        latched = False
        with self._lock:
            topic = self._topics.get(name)
            if topic is not None:
                publishers |= {p.node for p in topic.publishers}
                subscribers |= {s.node for s in topic.subscriptions}
                latched = any(p.latch for p in topic.publishers)
        return TopicInfo(
            name, type_name, tuple(sorted(publishers)), tuple(sorted(subscribers)), latched
        )

    def topic_types(self) -> dict[str, str]:
        listed = self._rosapi("topics")
        return dict(sorted(zip(listed["topics"], listed["types"], strict=True)))

    def topic_infos(self) -> list[TopicInfo]:
        listed = self._rosapi("topics")
        pairs = sorted(zip(listed["topics"], listed["types"], strict=True))
        return [self._info(name, type_name) for name, type_name in pairs]

    def topic_info(self, name: str) -> TopicInfo:
        wanted = normalize(name)
        type_name = str(self._rosapi("topic_type", topic=wanted).get("type") or "")
        if not type_name:
            known = ", ".join(sorted(self._rosapi("topics")["topics"])) or "none"
            raise GraphError(f"unknown topic {name}; topics: {known}")
        return self._info(wanted, type_name)

    def _service_info(self, name: str) -> ServiceInfo:
        type_name = str(self._rosapi("service_type", service=name).get("type") or "")
        return ServiceInfo(name, type_name, self._provider(name))

    def service_infos(self) -> list[ServiceInfo]:
        return [self._service_info(name) for name in sorted(self._remote_services())]

    def service_info(self, name: str) -> ServiceInfo:
        wanted = normalize(name)
        info = self._service_info(wanted)
        if not info.type:
            known = ", ".join(sorted(self._remote_services())) or "none"
            raise ServiceError(f"no service {name}; services: {known}")
        return info

    def service_names(self) -> list[str]:
        return sorted(self._remote_services())

    def service_types(self) -> dict[str, str]:
        return {
            name: str(self._rosapi("service_type", service=name).get("type") or "")
            for name in sorted(self._remote_services())
        }

    # --- life cycle -------------------------------------------------------------------------

    def close(self) -> None:
        """Leave the stack: the server withdraws everything this transport registered."""
        if not self._stop_executor():
            return
        self._jobs.put(None)
        self._wire.close()
        for thread in self._threads:
            if thread is not threading.current_thread():
                thread.join(timeout=5)
        self._lose(f"the transport to rosbridge on {self.where} is closed")

    @property
    def closed(self) -> bool:
        return self._closing


def _open_bridge(options: BridgeTransportOptions) -> BridgeTransport:
    return BridgeTransport(
        options.host,
        options.port,
        timeout=options.timeout,
        bridge_node=options.bridge_node,
        token=options.token,
    )


ROSBRIDGE_TRANSPORT = TransportFactory(
    options=BridgeTransportOptions,
    open=_open_bridge,
    summary="a remote stack's graph through its rosbridge server (host, port)",
)
