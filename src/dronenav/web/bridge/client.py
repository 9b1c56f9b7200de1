"""The rosbridge wire: one WebSocket connection to a rosbridge server, operation by operation.

:class:`~dronenav.web.bridge.transport.BridgeTransport` builds the graph's
:class:`~dronenav.graph.Transport` interface on it (topics, services, parameters, introspection
through ``/rosapi``); code that wants the graph opens that transport instead::

    with open_transport("rosbridge", port=9090) as transport:
        print(transport.topic_types())

The client only connects, sends and receives rosbridge v2 JSON operations; it needs only
``websockets``. A stack that is not there or a lost connection raise a
:class:`~dronenav.web.bridge.errors.BridgeError` subclass whose message is one clear line.
"""

from __future__ import annotations

import json
import threading
from http import HTTPStatus
from typing import Any

from websockets.exceptions import ConnectionClosed, InvalidHandshake, InvalidStatus, InvalidURI
from websockets.sync.client import ClientConnection, connect

from dronenav.web.bridge.errors import BridgeError, NoStackError
from dronenav.web.bridge.protocol import DEFAULT_HOST, DEFAULT_PORT


class BridgeClient:
    """One WebSocket connection to a rosbridge server at ``host:port``.

    ``timeout`` (seconds) bounds connecting; ``token`` is the stack's, when it has one (sent
    as ``Authorization: token ...``). Several threads may send at once; one at a time
    receives.
    """

    def __init__(
        self,
        host: str = DEFAULT_HOST,
        port: int = DEFAULT_PORT,
        *,
        timeout: float = 5.0,
        token: str | None = None,
    ) -> None:
        self.host, self.port, self.timeout = host, port, timeout
        self._send_lock = threading.Lock()
        where = f"[{host}]:{port}" if ":" in host else f"{host}:{port}"  # IPv6 in brackets
        try:
            connection = connect(
                f"ws://{where}",
                open_timeout=timeout,
                max_size=None,  # a 1000 x 1000 map is megabytes of JSON
                compression=None,
                proxy=None,
                additional_headers={"Authorization": f"token {token}"} if token else None,
            )
            # Entered as a context manager (closed by close()): websockets 17 asks for that.
            self._ws: ClientConnection = connection.__enter__()
        except InvalidStatus as exc:
            if exc.response.status_code != HTTPStatus.FORBIDDEN:
                raise NoStackError(f"no rosbridge server answers on {where}: {exc}") from None
            # the stack's one line: a foreign Origin or Host, no token or a wrong one
            reason = bytes(exc.response.body or b"").decode(errors="replace").strip()
            raise BridgeError(
                f"the stack on {where} {reason or 'refused the connection'} "
                "(the tools take --token or DRONENAV_TOKEN)"
            ) from None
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

    def _closed(self) -> BridgeError:
        return BridgeError(f"the stack on {self.host}:{self.port} closed the connection")

    def send_text(self, text: str) -> None:
        """Send one operation already written as JSON text."""
        try:
            with self._send_lock:
                self._ws.send(text)
        except (ConnectionClosed, OSError, RuntimeError):
            raise self._closed() from None

    def receive(self, timeout: float | None) -> dict[str, Any] | None:
        """The next operation from the server as it came (``None`` when ``timeout`` seconds
        pass first, or when the frame is JSON but not an operation); ValueError for a frame
        that is not JSON."""
        try:
            raw = self._ws.recv(timeout=timeout)
        except TimeoutError:
            return None
        except (ConnectionClosed, OSError, RuntimeError):
            raise self._closed() from None
        op = json.loads(raw)
        return op if isinstance(op, dict) else None
