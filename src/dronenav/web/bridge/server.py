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

Who may connect is :class:`dronenav.web.access.Access`'s rule, checked on every opening
handshake (``Host``, ``Origin``, token); a refused client gets a 403 answer naming the reason.
"""

from __future__ import annotations

import asyncio
import concurrent.futures
import contextlib
import errno
import itertools
import logging
import threading
import urllib.parse
from http import HTTPStatus
from typing import Any

from websockets.asyncio.server import Server, ServerConnection, serve
from websockets.http11 import Request, Response

from dronenav.graph import Node, Transport
from dronenav.web.access import Access, Offered, shown, url_host
from dronenav.web.bridge.connection import Connection, Serving
from dronenav.web.bridge.errors import BridgeError
from dronenav.web.bridge.frames import FrameCache
from dronenav.web.bridge.options import BridgeOptions
from dronenav.web.bridge.protocol import DEFAULT_HOST, DEFAULT_PORT
from dronenav.web.bridge.rosapi import RosapiNode

_log = logging.getLogger(__package__)


class _QuietLogger(logging.LoggerAdapter[logging.Logger]):
    """websockets' per-connection INFO lines ("connection open") as DEBUG: every command-line
    call is a connection, and a running stack's log is for its nodes."""

    def log(self, level: int, msg: object, *args: Any, **kwargs: Any) -> None:
        super().log(logging.DEBUG if level == logging.INFO else level, msg, *args, **kwargs)


class RosbridgeServer:
    """rosbridge v2 over WebSocket for ``graph``, on ``host:port`` (``port=0``: any free port).

    ``start()`` returns once the port is listening (or raises :class:`BridgeError`); the server
    joins the graph as the node ``/rosbridge_websocket`` (whose publishers, subscriptions and
    services stand for its clients') and ``/rosapi``. ``access`` says who may connect (by
    default this machine's clients without a token; a ``host`` beyond loopback needs one).
    """

    def __init__(
        self,
        graph: Transport,
        host: str = DEFAULT_HOST,
        port: int = DEFAULT_PORT,
        *,
        node_name: str = "rosbridge_websocket",
        rosapi_name: str = "rosapi",
        options: BridgeOptions | None = None,
        access: Access | None = None,
    ) -> None:
        if not 0 <= port <= 65535:
            raise BridgeError(f"port must be 0..65535, got {port}")
        self.graph, self.host, self._port = graph, host, port
        self.node_name, self.rosapi_name = node_name, rosapi_name
        self.options = options or BridgeOptions()
        self._access = access if access is not None else Access()
        self._thread: threading.Thread | None = None
        self._loop: asyncio.AbstractEventLoop | None = None
        self._stopping: asyncio.Event | None = None
        self._ready = threading.Event()
        self._error: BaseException | None = None
        self._serving: Serving | None = None
        self._client_numbers = itertools.count(1)
        self._clients = 0  # connections being served (counted on the loop only)
        self._node: Node | None = None
        self._rosapi: RosapiNode | None = None

    @property
    def port(self) -> int:
        """The port served (the one picked, after ``start()`` with ``port=0``)."""
        return self._port

    @property
    def url(self) -> str:
        return f"ws://{url_host(self.host)}:{self._port}"

    @property
    def client_count(self) -> int:
        """The connections being served now."""
        return self._clients

    @property
    def access(self) -> Access:
        """Who may connect (see :mod:`dronenav.web.access`)."""
        return self._access

    @access.setter
    def access(self, access: Access) -> None:
        # One immutable value swapped whole: a handshake reads either the old rule or the
        # new. The stack adds the page's port here once the page is bound, before it serves.
        reason = access.unguarded(self.host)
        if reason is not None:
            raise BridgeError(f"rosbridge: {reason}")
        self._access = access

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
        reason = self._access.unguarded(self.host)
        if reason is not None:
            raise BridgeError(f"rosbridge: {reason}")
        self._node = Node(self.node_name, self.graph)
        try:
            self._rosapi = RosapiNode(self.graph, self.rosapi_name)
        except BaseException:
            self._node.close()
            self._node = None
            raise
        pool = concurrent.futures.ThreadPoolExecutor(self.options.workers, "rosbridge")
        self._serving = Serving(
            graph=self.graph,
            node=self._node.name,
            pool=pool,
            frames=FrameCache(pool, self.graph.now),
            options=self.options,
        )
        self._ready.clear()
        self._error = None
        self._thread = thread = threading.Thread(target=self._run, name="rosbridge", daemon=True)
        try:
            thread.start()
            self._ready.wait()
        except BaseException:  # no thread, or a Ctrl-C while it binds: undo, then re-raise
            if thread.ident is None:  # it never ran
                self._thread = None
                self._close_nodes()
            else:
                self.stop()
            raise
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
        # The loop thread makes its stop event before it says it is ready (or has failed):
        # a stop asked for while it still binds must not be lost.
        self._ready.wait(timeout=15)
        loop, stopping = self._loop, self._stopping
        if loop is not None and stopping is not None:
            with contextlib.suppress(RuntimeError):  # the loop already ended
                loop.call_soon_threadsafe(stopping.set)
        self._thread.join(timeout=15)
        self._thread = None
        self._close_nodes()

    def _close_nodes(self) -> None:
        if self._serving is not None:
            self._serving.pool.shutdown(wait=False, cancel_futures=True)
            self._serving = None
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
            process_request=self._admit,
            compression=None,  # deflating megabytes of map JSON costs more CPU than loopback saves
            max_size=self.options.max_message_bytes,
            max_queue=4,  # frames read ahead of the connection's pace, max_message_bytes each
            close_timeout=self.options.close_timeout,
            logger=_QuietLogger(logging.getLogger("dronenav.web.websockets"), {}),
        )
        self._port = server.sockets[0].getsockname()[1] if server.sockets else self._port
        self._ready.set()
        try:
            await self._stopping.wait()
        finally:
            server.close()
            await server.wait_closed()

    def _admit(self, ws: ServerConnection, request: Request) -> Response | None:
        """The opening handshake's check: None lets it go on, a 403 answer refuses it."""
        headers, access = request.headers, self._access
        hosts, origins = headers.get_all("Host"), headers.get_all("Origin")
        offered = Offered.parse(
            hosts,
            origins,
            query=urllib.parse.urlsplit(request.path).query,
            authorizations=headers.get_all("Authorization"),
            cookies=headers.get_all("Cookie"),
            cookie_names=access.cookie_names(),
        )
        reason = access.refusal(offered, bound=self.host, port=self._port)
        if reason is None:
            limit = self.options.max_clients
            if self._clients < limit:
                return None
            _log.warning(
                "rosbridge refused client %s: %d clients connected (at most %d)",
                ws.remote_address,
                self._clients,
                limit,
            )
            return ws.respond(
                HTTPStatus.SERVICE_UNAVAILABLE, f"refused: {limit} clients already connected\n"
            )
        _log.warning(
            "rosbridge %s; client %s, Host %s, Origin %s",
            reason,
            ws.remote_address,
            shown(hosts[0] if hosts else None),
            shown(origins[0] if origins else None),
        )
        return ws.respond(HTTPStatus.FORBIDDEN, reason + "\n")

    async def _handle(self, ws: ServerConnection) -> None:
        assert self._serving is not None  # start() made it before serving
        conn = Connection(self._serving, ws, next(self._client_numbers))
        _log.debug("client %d connected from %s", conn.number, ws.remote_address)
        self._clients += 1
        try:
            await conn.run()
        finally:
            self._clients -= 1
            _log.debug("client %d disconnected", conn.number)
