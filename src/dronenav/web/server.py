"""The HTTP server of the browser view: the page, its settings, and the map files it may touch.

The page itself talks to the drone through the rosbridge endpoint; this server only gives it what
a WebSocket cannot: the static files, ``/config.json`` (where the bridge listens, the planners,
the defaults), the list of maps (packaged and in the maps folder), the map files themselves, a
map as cells for the editor, and saving an edited map through :func:`dronenav.maps.save_map`.

Only files under the two map folders are ever served, by a path relative to one of them: a path
that leaves its folder (``..``, an absolute path, a symbolic link pointing out) is refused with
403. Saving never overwrites silently: an existing map answers 409 unless the request says
``"overwrite": true`` (the page asks the user first). Those rules, and the checks of an
uploaded map, are pure functions in :mod:`dronenav.web.maps_api`; this module is the HTTP.
Every request passes :class:`dronenav.web.access.Access`'s rule first (``Host``, ``Origin``,
token), as the rosbridge endpoint's handshakes do; a refused one answers 403.

Endpoints (JSON unless noted)::

    GET  /                      the page (static/index.html); /static/... its modules
    GET  /config.json           {"bridge_port", "planners", "safe_distance", "planner", ...}
    GET  /api/maps              [{"id", "name", "root", "path", "map_url", "file_url"}, ...]
    GET  /api/map?id=ROOT/PATH  {"width", "height", "resolution", "origin", "cells"} (cells:
                                base64 of int8 values, index x + width * y)
    POST /api/maps              {"name", "width", "height", "resolution", "origin", "cells",
                                "overwrite"} -> 201 {"id", "map_url", "yaml", "image"}; 409 exists
    GET  /maps/ROOT/PATH        a map file (YAML or image), ROOT is "packaged" or "maps"
"""

from __future__ import annotations

import contextlib
import http.server
import io
import json
import logging
import math
import mimetypes
import socket
import sys
import threading
import time
import urllib.parse
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from dronenav.errors import DronenavError
from dronenav.inputs import json_depth_problem
from dronenav.planning import DEFAULT_PLANNER
from dronenav.web.access import Access, Offered, shown, url_host
from dronenav.web.bridge.defaults import DEFAULT_HOST
from dronenav.web.maps_api import (
    MAP_FILE_SUFFIXES,
    PACKAGED,
    USER,
    WebError,
    list_maps,
    map_as_json,
    packaged_maps_dir,
    parse_upload,
    resolve_under,
    save_upload,
    split_map_id,
)

_log = logging.getLogger("dronenav.web")

#: The page's usual HTTP port (beside rosbridge's 9090, on the same host).
DEFAULT_HTTP_PORT = 8080
#: Largest request body, bytes (a 4000 x 4000 map in base64 with room to spare).
MAX_BODY = 32 * 1024 * 1024
#: Seconds a connection may leave the server waiting for the next bytes of a request.
REQUEST_TIMEOUT = 10.0
#: Slowest upload taken, bytes a second: a body must arrive within REQUEST_TIMEOUT plus its
#: size at this rate, however its sender spaces its bytes.
MIN_UPLOAD_RATE = 1024 * 1024
#: Connections served at once (a thread each); one more is answered 503 and closed.
MAX_CONNECTIONS = 512
#: Connections the kernel holds for the server before it accepts them (a page opening loads a
#: dozen files at once; a burst of hundreds must wait, not be turned away).
LISTEN_BACKLOG = 1024

_CONTENT_TYPES = {
    ".html": "text/html; charset=utf-8",
    ".js": "text/javascript; charset=utf-8",
    ".css": "text/css; charset=utf-8",
    ".json": "application/json",
    ".svg": "image/svg+xml",
    ".png": "image/png",
    ".yaml": "text/plain; charset=utf-8",
    ".yml": "text/plain; charset=utf-8",
    ".pgm": "image/x-portable-graymap",
}


def static_dir() -> Path:
    """The folder of the page's files inside the installed package."""
    return Path(__file__).resolve().parent / "static"


@dataclass(frozen=True)
class WebConfig:
    """What the server serves and tells the page.

    Attributes:
        bridge_port: TCP port of the rosbridge WebSocket endpoint (same host as the page).
        maps_dir: the folder edited maps are saved to and listed from (created on first save).
        host: address to listen on; 127.0.0.1 keeps the page on this machine.
        port: TCP port of the page; 0 picks a free one.
        packaged_dir: the folder of the packaged maps (the installed package's by default).
        planners: planner names the page offers.
        safe_distance: the safe distance the stack started with, cells.
        planner: the planner the stack started with.
        altitude: default goal altitude, metres.
        map_file: the map the stack started with, as map_server was given it (for the page's
            map list; "" when unknown).
        current: what runs now, asked at each ``/config.json``: any of ``map_file``,
            ``safe_distance`` and ``planner`` it gives (map_server's ``~map_file``, which
            ``/change_map`` changes; path_planner's parameters) stand for the values above;
            None: those values.
        access: who may send requests (the page's own origin is added once bound); a ``host``
            beyond loopback needs its token.
        request_timeout: seconds a client may keep the server waiting for the next bytes of a
            request (then its connection is closed, freeing its thread).
    """

    bridge_port: int
    maps_dir: Path
    host: str = DEFAULT_HOST
    port: int = DEFAULT_HTTP_PORT
    packaged_dir: Path = field(default_factory=packaged_maps_dir)
    planners: tuple[str, ...] = (DEFAULT_PLANNER,)
    safe_distance: int = 1
    planner: str = DEFAULT_PLANNER
    altitude: float = 5.0
    map_file: str = ""
    access: Access = field(default_factory=Access)
    current: Callable[[], dict[str, Any]] | None = None
    request_timeout: float = REQUEST_TIMEOUT

    def __post_init__(self) -> None:
        for name in ("bridge_port", "port"):
            value = getattr(self, name)
            if not isinstance(value, int) or not 0 <= value <= 65535:
                raise DronenavError(
                    f"web server: {name} must be a TCP port 0..65535, got {value!r}"
                )
        if not math.isfinite(self.altitude) or self.altitude <= 0:
            raise DronenavError(f"web server: altitude must be > 0 metres, got {self.altitude!r}")
        if not (0 < self.request_timeout < math.inf):
            raise DronenavError(
                f"web server: request_timeout must be positive seconds, got {self.request_timeout!r}"
            )

    def roots(self) -> dict[str, Path]:
        """The map folders by root name."""
        return {PACKAGED: self.packaged_dir, USER: self.maps_dir}

    def page_config(self) -> dict[str, Any]:
        """The settings the page reads from ``/config.json``."""
        return {
            "bridge_port": self.bridge_port,
            "planners": list(self.planners),
            "safe_distance": self.safe_distance,
            "planner": self.planner,
            "altitude": self.altitude,
            "maps_dir": str(self.maps_dir),
            "map_file": self.map_file,
        } | ({} if self.current is None else self.current())


# --- the HTTP server ----------------------------------------------------------------------------


class _Handler(http.server.BaseHTTPRequestHandler):
    server: _Server
    protocol_version = "HTTP/1.1"
    _cookie: str | None = None

    def setup(self) -> None:
        # A request must arrive by a deadline, however its sender spaces its bytes: a stalled
        # client, a trickling one, or an idle kept-alive one gives its thread back.
        super().setup()
        self.connection.settimeout(self.server.config.request_timeout)
        self.rfile.close()  # the file StreamRequestHandler made; the socket stays open
        self._reader = _TimedSocket(self.connection)
        self.rfile = io.BufferedReader(self._reader)

    def handle_one_request(self) -> None:
        self._reader.deadline = time.monotonic() + self.server.config.request_timeout
        super().handle_one_request()

    def log_message(self, format: str, *args: Any) -> None:
        _log.debug("%s %s", self.address_string(), format % args)

    # -- answers --

    def _send(self, status: int, body: bytes, content_type: str, head_only: bool = False) -> None:
        self.send_response(status)
        self.send_header("Content-Type", content_type)
        self.send_header("Content-Length", str(len(body)))
        self.send_header("Cache-Control", "no-cache")
        self.send_header("X-Content-Type-Options", "nosniff")
        if self._cookie is not None:
            self.send_header("Set-Cookie", self._cookie)
        self.end_headers()
        if not head_only:
            self.wfile.write(body)

    def _json(self, status: int, value: Any) -> None:
        self._send(status, json.dumps(value).encode(), "application/json")

    def _error(self, status: int, message: str) -> None:
        self._json(status, {"error": message, "status": status})

    def _file(self, path: Path, head_only: bool = False) -> None:
        if not path.is_file():
            raise WebError(404, f"no file {path.name}")
        kind = _CONTENT_TYPES.get(path.suffix.lower()) or (
            mimetypes.guess_type(path.name)[0] or "application/octet-stream"
        )
        self._send(200, path.read_bytes(), kind, head_only)

    # -- routing --

    def do_GET(self) -> None:
        self._guarded(self._get)

    def do_HEAD(self) -> None:
        self._guarded(lambda: self._get(head_only=True))

    def do_POST(self) -> None:
        self._guarded(self._post)

    def _guarded(self, action: Callable[[], None]) -> None:
        try:
            self._admit()
            action()
        except WebError as exc:
            self._error(exc.status, str(exc))
        except (BrokenPipeError, ConnectionResetError):
            pass
        except TimeoutError:  # a stalled request: its thread goes back, the connection closes
            self.close_connection = True
            _log.info(
                "web server: %s %s from %s timed out",
                self.command,
                shown(self.path),
                self.client_address[0],
            )
        except Exception as exc:  # a bug must answer 500, not hang the page
            _log.exception("web server: %s %s failed", self.command, self.path)
            self._error(500, f"{type(exc).__name__}: {exc}")

    def _admit(self) -> None:
        """Refuse (403) a request the access rule does not let in; remember to set the token
        cookie when the page is opened with a right ``?token=``, so that its files and its
        requests carry it."""
        access, port = self.server.access, int(self.server.server_address[1])
        hosts, origins = self.headers.get_all("Host") or [], self.headers.get_all("Origin") or []
        query = urllib.parse.urlsplit(self.path).query
        offered = Offered.parse(
            hosts,
            origins,
            query=query,
            authorizations=self.headers.get_all("Authorization") or [],
            cookies=self.headers.get_all("Cookie") or [],
            cookie_names=access.cookie_names(),
        )
        self._cookie = None
        reason = access.refusal(offered, bound=self.server.config.host, port=port)
        if reason is not None:
            _log.warning(
                "web server %s; %s %s from %s, Host %s, Origin %s",
                reason,
                self.command,
                shown(self.path),
                self.client_address[0],
                shown(hosts[0] if hosts else None),
                shown(origins[0] if origins else None),
            )
            self.close_connection = True  # a body left unread must not be taken for a request
            raise WebError(403, reason)
        self._cookie = access.cookie_for(query, port)

    def _get(self, head_only: bool = False) -> None:
        url = urllib.parse.urlsplit(self.path)
        path = urllib.parse.unquote(url.path)
        config = self.server.config
        if path in ("/", "/index.html"):
            self._file(static_dir() / "index.html", head_only)
        elif path.startswith("/static/"):
            self._file(resolve_under(static_dir(), path[len("/static/") :]), head_only)
        elif path == "/config.json":
            self._json(200, config.page_config())
        elif path == "/api/maps":
            self._json(200, list_maps(config.roots()))
        elif path == "/api/map":
            query = urllib.parse.parse_qs(url.query)
            ids = query.get("id", [])
            if len(ids) != 1:
                raise WebError(400, "GET /api/map needs one ?id=ROOT/PATH")
            target = split_map_id(ids[0], config.roots())
            if not target.is_file():
                raise WebError(404, f"no map {ids[0]}")
            self._json(200, map_as_json(target))
        elif path.startswith("/maps/"):
            target = split_map_id(path[len("/maps/") :], config.roots())
            if target.suffix.lower() not in MAP_FILE_SUFFIXES:
                raise WebError(403, f"refused {target.name}: not a map file")
            self._file(target, head_only)
        elif path == "/favicon.ico":
            self._send(204, b"", "image/x-icon")
        else:
            raise WebError(404, f"no page {path}")

    def _post(self) -> None:
        path = urllib.parse.urlsplit(self.path).path
        if path != "/api/maps":
            raise WebError(404, f"no POST {path}")
        # Another web site open in the same browser may POST to 127.0.0.1 too: its Origin is
        # refused by _admit, and a JSON body cannot be sent across sites without a CORS
        # preflight, which this server never grants.
        kind = self.headers.get("Content-Type", "").split(";")[0].strip().lower()
        if kind != "application/json":
            raise WebError(415, f"POST /api/maps takes application/json, not {kind or 'nothing'}")
        try:
            length = int(self.headers.get("Content-Length", ""))
        except ValueError:
            raise WebError(411, "POST /api/maps needs a Content-Length") from None
        if not 0 < length <= MAX_BODY:
            raise WebError(413, f"request body of {length} bytes; at most {MAX_BODY}")
        raw = self._body(length)
        try:
            body = json.loads(raw)
        except (json.JSONDecodeError, UnicodeDecodeError) as exc:
            raise WebError(400, f"save map: the body is not JSON: {exc}") from None
        except RecursionError:  # nested thousands deep: a map is a few levels
            raise WebError(
                400,
                f"save map: the body is not a map: {json_depth_problem(raw) or 'JSON nested too deeply'}",
            ) from None
        upload = parse_upload(body)
        with self.server.save_lock:
            entry = save_upload(upload, self.server.config.maps_dir)
        _log.info("saved map %s", entry["yaml"])
        self._json(201, entry)

    def _body(self, length: int) -> bytes:
        """The request's ``length`` bytes, within the request timeout plus length /
        MIN_UPLOAD_RATE seconds (TimeoutError otherwise)."""
        allowed = self.server.config.request_timeout + length / MIN_UPLOAD_RATE
        self._reader.deadline = time.monotonic() + allowed
        raw = self.rfile.read(length)
        if len(raw) < length:
            raise WebError(400, f"the body ended after {len(raw)} of {length} bytes")
        return raw


class _TimedSocket(io.RawIOBase):
    """A connection's reading side that raises TimeoutError once ``deadline`` (monotonic
    seconds) has passed, however many small reads came before."""

    def __init__(self, sock: socket.socket) -> None:
        self.sock = sock
        self.deadline = math.inf
        self.patience = sock.gettimeout() or REQUEST_TIMEOUT

    def readable(self) -> bool:
        return True

    def readinto(self, buffer: Any) -> int:
        left = self.deadline - time.monotonic()
        if left <= 0:
            raise TimeoutError("the request did not arrive in time")
        self.sock.settimeout(min(left, self.patience))
        try:
            return self.sock.recv_into(buffer)
        finally:
            self.sock.settimeout(self.patience)  # writes get the whole timeout


class _Server(http.server.ThreadingHTTPServer):
    daemon_threads = True
    allow_reuse_address = True
    request_queue_size = LISTEN_BACKLOG

    def __init__(self, config: WebConfig) -> None:
        self.config = config
        self.save_lock = threading.Lock()
        self._slots = threading.BoundedSemaphore(MAX_CONNECTIONS)
        super().__init__((config.host, config.port), _Handler)
        self.access = config.access.with_page_port(int(self.server_address[1]))

    def process_request(self, request: Any, client_address: Any) -> None:
        if not self._slots.acquire(blocking=False):
            _log.warning(
                "web server: refused %s: %d connections served already",
                client_address[0],
                MAX_CONNECTIONS,
            )
            with contextlib.suppress(OSError):  # a fresh socket takes a few bytes at once
                request.sendall(_BUSY)
            self.shutdown_request(request)
            return
        try:
            super().process_request(request, client_address)
        except BaseException:  # no thread: its slot is free again
            self._slots.release()
            raise

    def process_request_thread(self, request: Any, client_address: Any) -> None:
        try:
            super().process_request_thread(request, client_address)
        finally:
            self._slots.release()


_BUSY = (
    b"HTTP/1.1 503 Service Unavailable\r\nContent-Type: text/plain\r\n"
    b"Content-Length: 18\r\nConnection: close\r\n\r\nserver too busy.\r\n"
)


class WebServer:
    """The page's HTTP server, in its own thread.

    ``WebServer(config).start()`` listens on ``config.host:config.port`` (port 0: a free one,
    see :attr:`port`) until :meth:`stop`. :meth:`bind` takes the port first without serving
    (requests wait), for a caller that must know the port before any request is answered.
    """

    def __init__(self, config: WebConfig) -> None:
        self.config = config
        self._server: _Server | None = None
        self._thread: threading.Thread | None = None

    def bind(self) -> int:
        """Listen without answering yet; returns the port. :class:`DronenavError` if the port
        is taken, or if the host is beyond loopback and the access rule has no token."""
        if self._server is not None:
            raise DronenavError("web server: already bound")
        reason = self.config.access.unguarded(self.config.host)
        if reason is not None:
            raise DronenavError(f"web server: {reason}")
        try:
            self._server = _Server(self.config)
        except OSError as exc:
            raise DronenavError(
                f"web server: cannot listen on {self.config.host}:{self.config.port}: "
                f"{exc.strerror or exc}"
            ) from None
        return self.port

    def start(self) -> None:
        """Serve in a background thread (binding first unless :meth:`bind` did)."""
        if self._thread is not None:
            raise DronenavError("web server: already started")
        if self._server is None:
            self.bind()
        assert self._server is not None
        thread = threading.Thread(
            target=self._server.serve_forever,
            kwargs={"poll_interval": 0.2},
            name="dronenav-web",
            daemon=True,
        )
        try:
            thread.start()
        except BaseException:  # no thread: nothing will serve, so the socket goes at once
            self._server.server_close()
            self._server = None
            raise
        self._thread = thread

    @property
    def port(self) -> int:
        """The port actually listened on."""
        if self._server is None:
            raise DronenavError("web server: not started")
        return int(self._server.server_address[1])

    @property
    def url(self) -> str:
        """The page's address (without its token)."""
        return f"http://{url_host(self.config.host)}:{self.port}/"

    def stop(self) -> None:
        """Stop serving and close the socket."""
        if self._server is None:
            return
        if self._thread is not None:
            # shutdown() waits for serve_forever to end: only a started thread ever ends it
            self._server.shutdown()
        self._server.server_close()
        if self._thread is not None:
            self._thread.join(timeout=5)
        self._server = None
        self._thread = None


def port_is_free(host: str, port: int) -> bool:
    """Whether nothing listens on ``host:port`` (a bind test; the answer may change at once).

    The test binds the way the page's and the bridge's servers do, with ``SO_REUSEADDR`` on
    POSIX: connections of a server that just stopped linger in TIME_WAIT for a minute, and
    they do not keep those servers from binding, so they must not make the port look taken
    (restarting ``dronenav fly`` would otherwise move to a random port). Windows is left
    out because there the option lets a socket share a port that is in use.
    """
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as sock:
        if sys.platform != "win32":
            sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        try:
            sock.bind((host, port))
        except OSError:
            return False
    return True


__all__ = [
    "DEFAULT_HTTP_PORT",
    "MAX_BODY",
    "MAX_CONNECTIONS",
    "REQUEST_TIMEOUT",
    "WebConfig",
    "WebServer",
    "port_is_free",
    "static_dir",
]
