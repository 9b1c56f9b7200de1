"""The rosbridge v2 endpoint: JSON over WebSocket, as roslibpy, roslibjs and Foxglove speak it.

``RosbridgeServer(graph).start()`` serves the graph on ``ws://127.0.0.1:9090`` from its own
thread (asyncio + websockets), with the ``/rosapi`` services beside it. Supported operations:
``advertise``, ``unadvertise``, ``publish``, ``subscribe`` (``throttle_rate`` in ms,
``queue_length``), ``unsubscribe``, ``call_service``, ``service_response``,
``advertise_service``, ``unadvertise_service`` and ``set_level``; the server sends ``publish``,
``service_response``, ``call_service`` (to clients that provide a service) and ``status``.
Subscriptions may ask for ``compression`` ``"cbor"`` or ``"cbor-raw"`` (binary frames, see
:mod:`dronenav.web.bridge.binary`). Fragmentation and PNG compression are not implemented (a
WebSocket frame carries any size); asking for PNG answers a status error.

Threads: the event loop only moves bytes. Everything that touches the graph runs on a small
thread pool, so a graph lock held by a slow service never stalls the loop; graph callbacks (on
the executor) only hand messages to the loop with ``call_soon_threadsafe``. A client's topic
operations are applied in the order it sent them; its service calls run beside them.
"""

from __future__ import annotations

import asyncio
import concurrent.futures
import contextlib
import errno
import itertools
import json
import logging
import threading
from collections import OrderedDict, deque
from collections.abc import Awaitable, Callable
from dataclasses import dataclass, field
from functools import partial
from typing import Any, TypeVar

from websockets.asyncio.server import Server, ServerConnection, serve
from websockets.exceptions import ConnectionClosed

from dronenav.errors import DronenavError
from dronenav.graph import Handle, Node, PublisherHandle, ServiceError, Transport, resolve
from dronenav.msgs import Message, MessageError, Time, get_message_class, get_service_type
from dronenav.web.bridge.binary import publish_cbor, publish_cbor_raw
from dronenav.web.bridge.codec import message_json, publish_json
from dronenav.web.bridge.errors import BridgeError
from dronenav.web.bridge.rosapi import RosapiNode

_log = logging.getLogger("dronenav.web.bridge")
T = TypeVar("T")

DEFAULT_PORT = 9090
# Status levels, least to most severe; a client hears those at or above its set_level.
_LEVELS = {"info": 0, "warning": 1, "error": 2, "none": 3}
_UNQUEUED_BACKLOG = 100  # queue_length 0 and no throttle: keep up to this many, oldest dropped
_COMPRESSIONS = ("none", "cbor", "cbor-raw")
_ENCODED_CACHE = 8  # recent messages whose JSON text is kept, shared by all subscribers


class _QuietLogger(logging.LoggerAdapter[logging.Logger]):
    """websockets' per-connection INFO lines ("connection open") as DEBUG: every command-line
    call is a connection, and a running stack's log is for its nodes."""

    def log(self, level: int, msg: object, *args: Any, **kwargs: Any) -> None:
        super().log(logging.DEBUG if level == logging.INFO else level, msg, *args, **kwargs)


class ProtocolError(DronenavError, ValueError):
    """A client's operation that is malformed or names something that cannot be used."""


@dataclass(frozen=True)
class BridgeOptions:
    """Tuning of the rosbridge server."""

    service_timeout: float = 10.0
    """Seconds to wait for a client that provides a service to answer a call."""
    max_message_bytes: int = 256 * 2**20
    """Largest frame a client may send (a 1000 x 1000 map is about 4 MB of JSON)."""
    workers: int = 4
    """Threads that apply clients' operations to the graph."""

    def __post_init__(self) -> None:
        if not self.service_timeout > 0:
            raise BridgeError(
                f"service_timeout must be positive seconds, got {self.service_timeout}"
            )
        if self.max_message_bytes < 1024:
            raise BridgeError(f"max_message_bytes must be >= 1024, got {self.max_message_bytes}")
        if self.workers < 1:
            raise BridgeError(f"workers must be >= 1, got {self.workers}")


def _text(msg: dict[str, Any], key: str, *, required: bool = True) -> str:
    value = msg.get(key)
    if value is None and not required:
        return ""
    if not isinstance(value, str) or (required and not value):
        raise ProtocolError(f'"{msg["op"]}" needs a "{key}" string, got {value!r}')
    return value


def _count(msg: dict[str, Any], key: str) -> int:
    value = msg.get(key, 0)
    if value is None:
        return 0
    if isinstance(value, bool) or not isinstance(value, int | float) or value < 0:
        raise ProtocolError(f'"{msg["op"]}": "{key}" must be a number >= 0, got {value!r}')
    return int(value)


def _graph_name(msg: dict[str, Any], key: str) -> str:
    """The global graph name in ``msg[key]`` (relative names resolve against ``/``)."""
    return resolve(_text(msg, key), "/")


def _fill_header(cls: type[Message], data: Any, now: float) -> Any:
    """rosbridge's rule: a ``header`` (or its ``stamp``) left out is stamped with the time now."""
    if not isinstance(data, dict):
        return data
    if not any(s.name == "header" and s.type == "std_msgs/Header" for s in cls._spec.fields):
        return data
    stamp = Time.from_sec(now)
    header = data.get("header")
    if header is None:
        return {**data, "header": {"stamp": stamp}}
    if isinstance(header, dict) and "stamp" not in header:
        return {**data, "header": {**header, "stamp": stamp}}
    return data


def _graph_type(graph: Transport, topic: str, advice: str) -> type[Message]:
    """The message class the graph knows ``topic`` by; ``advice`` ends the error without one."""
    infos = {t.name: t for t in graph.topic_infos()}
    if topic not in infos or not infos[topic].type:
        known = ", ".join(sorted(infos)) or "none"
        raise ProtocolError(
            f"cannot tell the type of {topic}: no such topic (topics: {known}); {advice}"
        )
    return get_message_class(infos[topic].type)


class _Subscription:
    """One client subscription: a graph subscription feeding a bounded queue and a sender."""

    def __init__(
        self,
        conn: _Connection,
        sid: str,
        topic: str,
        throttle_ms: int,
        queue_length: int,
        compression: str,
    ) -> None:
        self.conn, self.sid, self.topic, self.compression = conn, sid, topic, compression
        self.throttle = throttle_ms / 1000.0
        # rosbridge's "no queueing" (queue_length 0): with a throttle only the newest waits
        backlog = 1 if throttle_ms > 0 else _UNQUEUED_BACKLOG
        size = queue_length if queue_length > 0 else backlog
        self.queue: deque[Message] = deque(maxlen=size)  # full: the oldest is dropped
        self.wake = asyncio.Event()
        self.handle: Handle | None = None
        self.task: asyncio.Task[None] | None = None

    def on_graph_message(self, msg: Message) -> None:
        """Graph callback (executor thread): hand over to the loop, never block."""
        with contextlib.suppress(RuntimeError):  # a closed loop: the server is stopping
            self.conn.loop.call_soon_threadsafe(self._push, msg)

    def _push(self, msg: Message) -> None:
        self.queue.append(msg)
        self.wake.set()

    async def run(self) -> None:
        with contextlib.suppress(ConnectionClosed):
            await self._send_forever()

    async def _send_forever(self) -> None:
        loop = self.conn.loop
        last_sent = -float("inf")
        while True:
            await self.wake.wait()
            self.wake.clear()
            while self.queue:
                delay = last_sent + self.throttle - loop.time()
                if delay > 0:
                    await asyncio.sleep(delay)  # meanwhile the queue drops its oldest
                msg = self.queue.popleft()
                try:
                    data = await self.conn.server._encode(self.topic, msg, self.compression)
                except Exception as exc:  # one message that cannot be encoded ends nothing
                    _log.exception("cannot encode a message of %s", self.topic)
                    text = f"subscribe {self.topic}: cannot send a message: {exc}"
                    await self.conn.status("error", text, self.sid)
                    continue
                await self.conn.send(data)
                last_sent = loop.time()


@dataclass(eq=False)
class _PendingCall:
    service: str
    future: concurrent.futures.Future[Any] = field(default_factory=concurrent.futures.Future)


class _Connection:
    """One WebSocket client and everything it registered on the graph."""

    def __init__(self, server: RosbridgeServer, ws: ServerConnection) -> None:
        self.server, self.ws = server, ws
        self.loop = asyncio.get_running_loop()
        self.number = next(server._client_numbers)
        self.inbox: asyncio.Queue[dict[str, Any] | None] = asyncio.Queue()
        self.subs: dict[str, _Subscription] = {}
        self.publishers: dict[str, tuple[PublisherHandle, type[Message]]] = {}
        self.services: dict[str, Handle] = {}
        self.pending: dict[str, _PendingCall] = {}
        self.calls: set[asyncio.Task[None]] = set()
        self.send_lock = asyncio.Lock()
        self.status_level = "error"
        self.closed = False
        self._call_ids = itertools.count(1)
        self._sub_ids = itertools.count(1)

    # --- sending ----------------------------------------------------------------------------

    async def send(self, text: str | bytes) -> None:
        async with self.send_lock:  # whole frames, in the order they were queued
            await self.ws.send(text)

    def send_soon(self, text: str) -> None:
        """Send from synchronous code on the loop; a closed connection drops it."""
        task = asyncio.ensure_future(self._send_quietly(text))
        self.calls.add(task)
        task.add_done_callback(self.calls.discard)

    async def _send_quietly(self, text: str) -> None:
        with contextlib.suppress(ConnectionClosed):
            await self.send(text)

    async def status(self, level: str, text: str, op_id: Any = None) -> None:
        log = _log.info if level == "error" else _log.debug
        log("client %d: %s", self.number, text)
        if _LEVELS[level] < _LEVELS[self.status_level]:
            return
        out: dict[str, Any] = {"op": "status", "level": level, "msg": text}
        if op_id is not None:
            out["id"] = op_id
        await self._send_quietly(json.dumps(out))

    def status_soon(self, level: str, text: str, op_id: Any = None) -> None:
        task = asyncio.ensure_future(self.status(level, text, op_id))
        self.calls.add(task)
        task.add_done_callback(self.calls.discard)

    async def graph(self, fn: Callable[[], T]) -> T:
        """Run ``fn`` (which touches the graph) on the bridge's threads."""
        return await self.loop.run_in_executor(self.server._pool, fn)

    # --- life cycle -------------------------------------------------------------------------

    async def run(self) -> None:
        worker = asyncio.ensure_future(self._work())
        try:
            async for raw in self.ws:
                self._receive(raw)
        except ConnectionClosed:
            pass
        finally:
            self.closed = True
            for call in list(self.pending.values()):
                if not call.future.done():
                    call.future.set_exception(
                        ServiceError(f"the client that provides {call.service} disconnected")
                    )
            self.pending.clear()
            await self.inbox.put(None)  # queued operations are applied before the release
            await worker
            for task in [*self.calls, *(s.task for s in self.subs.values() if s.task)]:
                task.cancel()
            await self.graph(self._release)

    def _release(self) -> None:
        for sub in self.subs.values():
            if sub.handle is not None:
                sub.handle.close()
        for handle, _ in self.publishers.values():
            handle.close()
        for srv in self.services.values():
            srv.close()
        self.subs.clear()
        self.publishers.clear()
        self.services.clear()

    def _receive(self, raw: str | bytes) -> None:
        try:
            msg = json.loads(raw)
        except (ValueError, UnicodeDecodeError) as exc:
            self.status_soon("error", f"not a JSON rosbridge message ({exc}): {str(raw)[:80]!r}")
            return
        if not isinstance(msg, dict) or not isinstance(msg.get("op"), str):
            self.status_soon(
                "error",
                f'a rosbridge message is a JSON object with an "op" string, got {str(raw)[:80]!r}',
            )
            return
        op = msg["op"]
        if op == "service_response":  # answered here: a graph thread may be waiting for it
            self._service_response(msg)
        elif op in _OPS:
            self.inbox.put_nowait(msg)
        else:
            supported = ", ".join(sorted([*_OPS, "service_response"]))
            self.status_soon(
                "error", f"unknown op {op!r}; supported ops: {supported}", msg.get("id")
            )

    async def _work(self) -> None:
        while (msg := await self.inbox.get()) is not None:
            op = msg["op"]
            try:
                await _OPS[op](self, msg)
            except (DronenavError, ValueError, TypeError) as exc:
                await self.status("error", f"{op}: {exc}", msg.get("id"))
            except ConnectionClosed:
                pass
            except Exception as exc:  # a bug must not take the connection or server down
                _log.exception("client %d: %s failed", self.number, op)
                await self.status(
                    "error", f"{op}: internal error {type(exc).__name__}: {exc}", msg.get("id")
                )

    async def _set_level(self, msg: dict[str, Any]) -> None:
        level = msg.get("level")
        if level not in _LEVELS:
            raise ProtocolError(f"level must be one of {', '.join(_LEVELS)}, got {level!r}")
        self.status_level = level

    # --- topics -----------------------------------------------------------------------------

    def _publisher(
        self, topic: str, cls: type[Message] | None, latch: bool, queue: int
    ) -> type[Message]:
        """Make sure this client publishes on ``topic`` (graph side); return the topic's class."""
        graph = self.server.graph
        if topic in self.publishers:
            handle, known = self.publishers[topic]
            if cls is not None and cls is not known:
                raise ProtocolError(f"{topic} is advertised as {known._type}, not {cls._type}")
            return known
        if cls is None:
            cls = _graph_type(graph, topic, "advertise it with a type first")
        handle = graph.advertise(self.server.node.name, topic, cls, latch=latch, queue_size=queue)
        self.publishers[topic] = (handle, cls)
        return cls

    async def _advertise(self, msg: dict[str, Any]) -> None:
        topic = _graph_name(msg, "topic")
        cls = get_message_class(_text(msg, "type"))
        latch = bool(msg.get("latch", False))
        queue = _count(msg, "queue_size") or 100
        await self.graph(lambda: self._publisher(topic, cls, latch, queue))

    async def _unadvertise(self, msg: dict[str, Any]) -> None:
        topic = _graph_name(msg, "topic")
        entry = self.publishers.pop(topic, None)
        if entry is None:
            await self.status(
                "warning", f"unadvertise: this client does not advertise {topic}", msg.get("id")
            )
            return
        await self.graph(entry[0].close)

    async def _publish(self, msg: dict[str, Any]) -> None:
        topic = _graph_name(msg, "topic")
        data = msg.get("msg", {})
        latch = bool(msg.get("latch", False))
        graph = self.server.graph

        def work() -> list[str]:
            cls = self._publisher(topic, None, latch, 100)
            filled = _fill_header(cls, data, graph.now())
            message = cls.from_dict(filled)
            self.publishers[topic][0].publish(message)
            given = filled if isinstance(filled, dict) else {}
            return [s.name for s in cls._spec.fields if s.name not in given]

        left_out = await self.graph(work)
        if left_out:  # as rosbridge: published with defaults, and a warning
            text = f"publish {topic}: fields left out took their defaults: {', '.join(left_out)}"
            await self.status("warning", text, msg.get("id"))

    async def _subscribe(self, msg: dict[str, Any]) -> None:
        topic = _graph_name(msg, "topic")
        type_name = _text(msg, "type", required=False)
        compression = msg.get("compression") or "none"
        if compression not in _COMPRESSIONS:
            raise ProtocolError(
                f"compression {compression!r} is not supported by this server; "
                f"use one of {', '.join(_COMPRESSIONS)}"
            )
        sid = str(msg.get("id") or f"subscribe:{topic}:{next(self._sub_ids)}")
        sub = _Subscription(
            self,
            sid,
            topic,
            _count(msg, "throttle_rate"),
            _count(msg, "queue_length"),
            compression,
        )
        graph = self.server.graph
        node = self.server.node.name

        def work() -> Handle:
            if type_name:
                cls = get_message_class(type_name)
            else:
                cls = _graph_type(graph, topic, "subscribe with a type to wait for it")
            return graph.subscribe(
                node, topic, cls, sub.on_graph_message, queue_size=max(sub.queue.maxlen or 1, 10)
            )

        old = self.subs.pop(sid, None)
        if old is not None:
            await self._drop(old)
        sub.handle = await self.graph(work)
        sub.task = asyncio.ensure_future(sub.run())
        self.subs[sid] = sub

    async def _drop(self, sub: _Subscription) -> None:
        if sub.task is not None:
            sub.task.cancel()
        if sub.handle is not None:
            await self.graph(sub.handle.close)

    async def _unsubscribe(self, msg: dict[str, Any]) -> None:
        topic = _graph_name(msg, "topic")
        sid = msg.get("id")
        if sid is not None and str(sid) in self.subs:
            gone = [self.subs.pop(str(sid))]
        else:
            gone = [s for s in self.subs.values() if s.topic == topic]
            for s in gone:
                del self.subs[s.sid]
        if not gone:
            await self.status("warning", f"unsubscribe: no subscription to {topic}", sid)
        for sub in gone:
            await self._drop(sub)

    # --- services ---------------------------------------------------------------------------

    async def _call_service(self, msg: dict[str, Any]) -> None:
        service = _text(msg, "service")
        name = resolve(service, "/")  # a bad name fails here, answered as a status error
        task = asyncio.ensure_future(self._answer_call(msg, service, name))
        self.calls.add(task)  # a slow service holds up none of this client's topic operations
        task.add_done_callback(self.calls.discard)

    async def _answer_call(self, msg: dict[str, Any], service: str, name: str) -> None:
        args = msg.get("args")
        graph = self.server.graph

        def work() -> str:
            types = graph.service_types()
            if name not in types:
                raise ServiceError(f"no service {name}; services: {', '.join(types) or 'none'}")
            srv = get_service_type(types[name])
            request = srv.request.from_dict(self._args(srv.request, args))
            return message_json(graph.call_service(name, srv, request))

        out = f'{{"op": "service_response", "service": {json.dumps(service)}'
        if msg.get("id") is not None:
            out += f', "id": {json.dumps(msg["id"])}'
        try:
            values = await self.graph(work)
        except Exception as exc:  # every call is answered, a failure with its reason
            if not isinstance(exc, DronenavError | ValueError | TypeError):
                _log.exception("call_service %s failed", service)
            await self.status("error", f"call_service {service}: {exc}", msg.get("id"))
            await self._send_quietly(out + f', "values": {json.dumps(str(exc))}, "result": false}}')
            return
        await self._send_quietly(out + f', "values": {values}, "result": true}}')

    @staticmethod
    def _args(cls: type[Message], args: Any) -> Any:
        """rosbridge allows args as a list, filled into the request's fields in order."""
        if not isinstance(args, list):
            return args
        names = [s.name for s in cls._spec.fields]
        if len(args) > len(names):
            raise MessageError(
                f"{cls._type} takes {len(names)} args ({', '.join(names)}), got {len(args)}"
            )
        return dict(zip(names, args, strict=False))

    async def _advertise_service(self, msg: dict[str, Any]) -> None:
        service = _graph_name(msg, "service")
        srv = get_service_type(_text(msg, "type"))
        graph = self.server.graph
        timeout = self.server.options.service_timeout

        def handler(request: Message) -> Message:
            # Runs on whichever graph thread calls the service, never on the loop: it waits for
            # the client's service_response, which the loop resolves as soon as it arrives.
            if self.closed:
                raise ServiceError(f"the client that provides {service} disconnected")
            cid = f"service_request:{service}:{next(self._call_ids)}"
            pending = self.pending[cid] = _PendingCall(service)
            text = (
                f'{{"op": "call_service", "id": {json.dumps(cid)}, "service": {json.dumps(service)}, '
                f'"args": {message_json(request)}}}'
            )
            self.loop.call_soon_threadsafe(self.send_soon, text)
            try:
                values = pending.future.result(timeout=timeout)
            except concurrent.futures.TimeoutError:
                raise ServiceError(
                    f"the client that provides {service} did not answer within {timeout:g} s"
                ) from None
            finally:
                self.pending.pop(cid, None)
            return srv.response.from_dict(values)

        def work() -> None:
            old = self.services.pop(service, None)
            if old is not None:
                old.close()
            self.services[service] = graph.advertise_service(
                self.server.node.name, service, srv, handler
            )

        await self.graph(work)

    async def _unadvertise_service(self, msg: dict[str, Any]) -> None:
        service = _graph_name(msg, "service")
        handle = self.services.pop(service, None)
        if handle is None:
            await self.status(
                "warning",
                f"unadvertise_service: this client does not provide {service}",
                msg.get("id"),
            )
            return
        await self.graph(handle.close)

    def _service_response(self, msg: dict[str, Any]) -> None:
        cid = msg.get("id")
        pending = self.pending.get(str(cid)) if cid is not None else None
        if pending is None:
            self.status_soon("warning", f"service_response for no pending call (id {cid!r})", cid)
            return
        if pending.future.done():
            return
        values = msg.get("values")
        if msg.get("result", True) is False:
            pending.future.set_exception(
                ServiceError(f"{pending.service} failed in the client: {values}")
            )
        else:
            pending.future.set_result(values if values is not None else {})


_OPS: dict[str, Callable[[_Connection, dict[str, Any]], Awaitable[None]]] = {
    "advertise": _Connection._advertise,
    "unadvertise": _Connection._unadvertise,
    "publish": _Connection._publish,
    "subscribe": _Connection._subscribe,
    "unsubscribe": _Connection._unsubscribe,
    "call_service": _Connection._call_service,
    "advertise_service": _Connection._advertise_service,
    "unadvertise_service": _Connection._unadvertise_service,
    "set_level": _Connection._set_level,
}


class RosbridgeServer:
    """rosbridge v2 over WebSocket for ``graph``, on ``host:port`` (``port=0``: any free port).

    ``start()`` returns once the port is listening (or raises :class:`BridgeError`); the server
    joins the graph as the node ``/rosbridge_websocket`` (whose publishers, subscriptions and
    services stand for its clients') and ``/rosapi``.
    """

    def __init__(
        self,
        graph: Transport,
        host: str = "127.0.0.1",
        port: int = DEFAULT_PORT,
        *,
        node_name: str = "rosbridge_websocket",
        rosapi_name: str = "rosapi",
        options: BridgeOptions | None = None,
    ) -> None:
        if not 0 <= port <= 65535:
            raise BridgeError(f"port must be 0..65535, got {port}")
        self.graph, self.host, self._port = graph, host, port
        self.node_name, self.rosapi_name = node_name, rosapi_name
        self.options = options or BridgeOptions()
        self._thread: threading.Thread | None = None
        self._loop: asyncio.AbstractEventLoop | None = None
        self._stopping: asyncio.Event | None = None
        self._ready = threading.Event()
        self._error: BaseException | None = None
        self._pool: concurrent.futures.ThreadPoolExecutor | None = None
        self._encoded: OrderedDict[
            tuple[int, str, str], tuple[Message, asyncio.Future[str | bytes]]
        ] = OrderedDict()
        self._client_numbers = itertools.count(1)
        self._node: Node | None = None
        self._rosapi: RosapiNode | None = None

    @property
    def port(self) -> int:
        """The port served (the one picked, after ``start()`` with ``port=0``)."""
        return self._port

    @property
    def url(self) -> str:
        host = f"[{self.host}]" if ":" in self.host else self.host  # an IPv6 address
        return f"ws://{host}:{self._port}"

    @property
    def node(self) -> Node:
        if self._node is None:
            raise BridgeError("the rosbridge server is not running")
        return self._node

    @property
    def running(self) -> bool:
        return self._thread is not None

    def start(self) -> None:
        """Listen and serve in a background thread."""
        if self._thread is not None:
            raise BridgeError(f"the rosbridge server already serves {self.url}")
        self._node = Node(self.node_name, self.graph)
        try:
            self._rosapi = RosapiNode(self.graph, self.rosapi_name)
        except DronenavError:
            self._node.close()
            self._node = None
            raise
        self._pool = concurrent.futures.ThreadPoolExecutor(self.options.workers, "rosbridge")
        self._ready.clear()
        self._error = None
        self._thread = threading.Thread(target=self._run, name="rosbridge", daemon=True)
        self._thread.start()
        self._ready.wait()
        if self._error is not None:
            error = self._error
            self._thread.join()
            self._thread = None
            self._close_nodes()
            if isinstance(error, OSError) and error.errno == errno.EADDRINUSE:
                raise BridgeError(
                    f"cannot serve rosbridge on {self.host}:{self._port}: the port is in use "
                    "(is another stack running?); choose another with --port"
                ) from None
            raise BridgeError(
                f"cannot serve rosbridge on {self.host}:{self._port}: {error}"
            ) from None
        _log.info("rosbridge serving %s", self.url)

    def stop(self) -> None:
        """Close every connection (withdrawing what its clients registered) and stop serving."""
        if self._thread is None:
            return
        loop, stopping = self._loop, self._stopping
        if loop is not None and stopping is not None:
            with contextlib.suppress(RuntimeError):  # the loop already ended
                loop.call_soon_threadsafe(stopping.set)
        self._thread.join(timeout=15)
        self._thread = None
        self._close_nodes()

    def _close_nodes(self) -> None:
        if self._pool is not None:
            self._pool.shutdown(wait=False, cancel_futures=True)
            self._pool = None
        if self._rosapi is not None:
            self._rosapi.close()
            self._rosapi = None
        if self._node is not None:
            self._node.close()
            self._node = None

    def __enter__(self) -> RosbridgeServer:
        self.start()
        return self

    def __exit__(self, *exc: object) -> None:
        self.stop()

    # --- the event loop thread --------------------------------------------------------------

    def _run(self) -> None:
        loop = asyncio.new_event_loop()
        self._loop = loop
        try:
            loop.run_until_complete(self._serve())
        except BaseException as exc:  # reported to start(); nothing else may see it
            if not self._ready.is_set():
                self._error = exc
            else:
                _log.exception("rosbridge server stopped on an error")
        finally:
            self._ready.set()
            loop.run_until_complete(loop.shutdown_asyncgens())
            loop.close()
            self._loop = None

    async def _serve(self) -> None:
        self._stopping = asyncio.Event()
        server: Server = await serve(
            self._handle,
            self.host,
            self._port,
            compression=None,  # deflating megabytes of map JSON costs more CPU than loopback saves
            max_size=self.options.max_message_bytes,
            max_queue=64,
            logger=_QuietLogger(logging.getLogger("dronenav.web.websockets"), {}),
        )
        self._port = server.sockets[0].getsockname()[1] if server.sockets else self._port
        self._ready.set()
        try:
            await self._stopping.wait()
        finally:
            server.close()
            await server.wait_closed()

    async def _handle(self, ws: ServerConnection) -> None:
        conn = _Connection(self, ws)
        _log.debug("client %d connected from %s", conn.number, ws.remote_address)
        try:
            await conn.run()
        finally:
            _log.debug("client %d disconnected", conn.number)

    async def _encode(self, topic: str, msg: Message, compression: str) -> str | bytes:
        """The ``publish`` frame for ``msg``, made once however many clients receive it."""
        key = (id(msg), topic, compression)
        hit = self._encoded.get(key)
        if hit is not None and hit[0] is msg:
            return await hit[1]
        assert self._loop is not None and self._pool is not None
        encode: Callable[[], str | bytes]
        if compression == "cbor":
            encode = partial(publish_cbor, topic, msg)
        elif compression == "cbor-raw":
            encode = partial(publish_cbor_raw, topic, msg, Time.from_sec(self.graph.now()))
        else:
            encode = partial(publish_json, topic, msg)
        future: asyncio.Future[str | bytes] = self._loop.run_in_executor(self._pool, encode)
        self._encoded[key] = (msg, future)  # holding msg keeps its id from being reused
        while len(self._encoded) > _ENCODED_CACHE:
            self._encoded.popitem(last=False)
        return await future
