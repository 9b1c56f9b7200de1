"""The page's HTTP server under load, as an attack would try it: hundreds of stalled or
trickling uploads, hundreds of GETs at once. Loopback only, on free ports, bounded in time."""

from __future__ import annotations

import asyncio
import socket
import threading
import time
from collections.abc import Iterator
from contextlib import ExitStack
from pathlib import Path

import pytest

from dronenav.errors import DronenavError
from dronenav.web import server as server_module
from dronenav.web.server import WebConfig, WebServer
from tests.web.bridge_stack import wait_for


def _serve(tmp_path: Path, request_timeout: float) -> WebServer:
    web = WebServer(
        WebConfig(
            bridge_port=9191, maps_dir=tmp_path / "maps", port=0, request_timeout=request_timeout
        )
    )
    web.start()
    return web


@pytest.fixture
def web(tmp_path: Path) -> Iterator[WebServer]:
    server = _serve(tmp_path, request_timeout=1.0)
    yield server
    server.stop()


def _request_threads() -> int:
    return sum("process_request_thread" in t.name for t in threading.enumerate())


def _upload_head(port: int, length: int) -> bytes:
    return (
        f"POST /api/maps HTTP/1.1\r\nHost: 127.0.0.1:{port}\r\n"
        f"Content-Type: application/json\r\nContent-Length: {length}\r\n\r\n"
    ).encode()


def test_stalled_uploads_give_their_threads_back(web: WebServer) -> None:
    # 300 uploads that send their headers and 10 bytes of a 1000-byte body, then nothing:
    # each held a thread for as long as its client liked.
    base = _request_threads()
    with ExitStack() as held:
        socks = []
        for _ in range(300):
            sock = held.enter_context(socket.create_connection(("127.0.0.1", web.port), 5))
            sock.sendall(_upload_head(web.port, 1000) + b'{"name": "')
            socks.append(sock)
        assert wait_for(lambda: _request_threads() >= base + 250, timeout=10)
        began = time.monotonic()
        assert wait_for(lambda: _request_threads() <= base, timeout=10)
        assert time.monotonic() - began < 5  # a 1 s timeout, under load
        for sock in socks[:20]:  # the server closed them
            sock.settimeout(5)
            assert sock.recv(100) == b""


def test_a_trickling_request_is_cut_off_at_its_deadline(web: WebServer) -> None:
    # one byte every 0.3 s never lets a read time out; the request's deadline still comes
    with socket.create_connection(("127.0.0.1", web.port), 5) as sock:
        began, closed = time.monotonic(), False
        for byte in _upload_head(web.port, 1000).decode():
            try:
                sock.sendall(byte.encode())
            except OSError:
                closed = True
                break
            if time.monotonic() - began > 8:
                break
            sock.settimeout(0.3)
            try:
                if sock.recv(100) == b"":
                    closed = True
                    break
            except TimeoutError:
                pass
        assert closed and time.monotonic() - began < 4


def test_three_hundred_gets_at_once_are_all_answered(tmp_path: Path) -> None:
    # with a listen backlog of 5, dozens of 300 clients got no answer within 10 s
    web = _serve(tmp_path, request_timeout=10)
    request = (
        f"GET /config.json HTTP/1.1\r\nHost: 127.0.0.1:{web.port}\r\nConnection: close\r\n\r\n"
    )

    async def get() -> bytes:
        reader, writer = await asyncio.open_connection("127.0.0.1", web.port)
        writer.write(request.encode())
        answer = await reader.read()
        writer.close()
        return answer.split(b"\r\n", 1)[0]

    async def all_at_once() -> list[bytes | BaseException]:
        return await asyncio.wait_for(
            asyncio.gather(*(get() for _ in range(300)), return_exceptions=True), 10
        )

    try:
        began = time.monotonic()
        answers = asyncio.run(all_at_once())
        assert answers == [b"HTTP/1.1 200 OK"] * 300
        assert time.monotonic() - began < 10
    finally:
        web.stop()


def test_the_request_timeout_is_positive_seconds(tmp_path: Path) -> None:
    with pytest.raises(DronenavError, match="request_timeout must be positive seconds, got 0"):
        WebConfig(bridge_port=9191, maps_dir=tmp_path, request_timeout=0)


def test_connections_beyond_the_limit_are_answered_busy(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setattr(server_module, "MAX_CONNECTIONS", 5)
    web = _serve(tmp_path, request_timeout=1.0)
    try:
        base = _request_threads()
        with ExitStack() as held:
            for _ in range(5):
                sock = held.enter_context(socket.create_connection(("127.0.0.1", web.port), 5))
                sock.sendall(b"GET / HTTP/1.1\r\n")  # and the rest never comes
            assert wait_for(lambda: _request_threads() >= base + 5)
            with socket.create_connection(("127.0.0.1", web.port), 5) as extra:
                assert extra.recv(200).startswith(b"HTTP/1.1 503 Service Unavailable")
            assert _request_threads() == base + 5  # the refused one took no thread
        # once the stalled ones are cut off at their deadline, the server serves again
        assert wait_for(lambda: _request_threads() <= base, timeout=10)
        with socket.create_connection(("127.0.0.1", web.port), 5) as again:
            again.sendall(
                f"GET /config.json HTTP/1.1\r\nHost: 127.0.0.1:{web.port}\r\n\r\n".encode()
            )
            assert again.recv(200).startswith(b"HTTP/1.1 200 OK")
    finally:
        web.stop()
