"""One WebSocket client of the rosbridge server: sending frames and status messages, receiving
operations and applying them in order, and withdrawing what the client registered when it goes.

What the operations do is in :mod:`~dronenav.web.bridge.topics` and
:mod:`~dronenav.web.bridge.services`; which operation is applied by what is the table in
:mod:`~dronenav.web.bridge.operations`.
"""

from __future__ import annotations

import asyncio
import concurrent.futures
import contextlib
import json
import logging
from collections.abc import Callable, Coroutine
from dataclasses import dataclass
from typing import Any, TypeVar

from websockets.asyncio.server import ServerConnection
from websockets.exceptions import ConnectionClosed

from dronenav.errors import DronenavError
from dronenav.graph import Transport
from dronenav.inputs import clip_line
from dronenav.web.bridge.frames import FrameCache
from dronenav.web.bridge.operations import ON_ARRIVAL, QUEUED, SUPPORTED
from dronenav.web.bridge.protocol import LEVELS, level_field
from dronenav.web.bridge.services import ClientServices
from dronenav.web.bridge.topics import ClientTopics

_log = logging.getLogger(__package__)
T = TypeVar("T")


@dataclass(frozen=True)
class Serving:
    """What the connections of one running server share."""

    graph: Transport
    node: str
    """The server's node name: clients' publishers, subscriptions and services are its."""
    pool: concurrent.futures.ThreadPoolExecutor
    """The threads that touch the graph (never the event loop)."""
    frames: FrameCache
    service_timeout: float
    """Seconds to wait for a client that provides a service to answer a call."""


class Connection:
    """One WebSocket client (``number`` in the log) and everything it registered on the graph."""

    def __init__(self, serving: Serving, ws: ServerConnection, number: int) -> None:
        self.serving, self.ws, self.number = serving, ws, number
        self.loop = asyncio.get_running_loop()
        self.inbox: asyncio.Queue[dict[str, Any] | None] = asyncio.Queue()
        self.tasks: set[asyncio.Task[None]] = set()
        """Frames being sent and service calls being answered, beside the operations."""
        self.send_lock = asyncio.Lock()
        self.status_level = "error"
        self.closed = False
        self.topics: ClientTopics = ClientTopics(self)
        self.services: ClientServices = ClientServices(self)

    # --- sending ----------------------------------------------------------------------------

    async def send(self, text: str | bytes) -> None:
        async with self.send_lock:  # whole frames, in the order they were queued
            await self.ws.send(text)

    async def send_quietly(self, text: str) -> None:
        """Send; a closed connection drops it."""
        with contextlib.suppress(ConnectionClosed):
            await self.send(text)

    def send_soon(self, text: str) -> None:
        """Send from synchronous code on the loop; a closed connection drops it."""
        self.spawn(self.send_quietly(text))

    async def status(self, level: str, text: str, op_id: Any = None) -> None:
        """Log ``text`` and tell the client, if it listens at ``level``."""
        text = clip_line(text)  # it may quote what the client sent
        log = _log.info if level == "error" else _log.debug
        log("client %d: %s", self.number, text)
        if LEVELS[level] < LEVELS[self.status_level]:
            return
        out: dict[str, Any] = {"op": "status", "level": level, "msg": text}
        if op_id is not None:
            out["id"] = op_id
        await self.send_quietly(json.dumps(out))

    def status_soon(self, level: str, text: str, op_id: Any = None) -> None:
        self.spawn(self.status(level, text, op_id))

    def spawn(self, work: Coroutine[Any, Any, None]) -> None:
        """Run ``work`` beside the operations; it is cancelled when the client goes."""
        task = asyncio.ensure_future(work)
        self.tasks.add(task)
        task.add_done_callback(self.tasks.discard)

    async def graph(self, fn: Callable[[], T]) -> T:
        """Run ``fn`` (which touches the graph) on the bridge's threads."""
        return await self.loop.run_in_executor(self.serving.pool, fn)

    # --- life cycle -------------------------------------------------------------------------

    async def run(self) -> None:
        """Serve the client until it disconnects, then withdraw all it registered."""
        worker = asyncio.ensure_future(self._work())
        try:
            async for raw in self.ws:
                self._receive(raw)
        except ConnectionClosed:
            pass
        finally:
            self.closed = True
            self.services.fail_pending()
            await self.inbox.put(None)  # queued operations are applied before the release
            await worker
            for task in [*self.tasks, *self.topics.senders()]:
                task.cancel()
            await self.graph(self._release)

    def _release(self) -> None:
        self.topics.release()
        self.services.release()

    def _receive(self, raw: str | bytes) -> None:
        try:
            msg = json.loads(raw)
        except (ValueError, UnicodeDecodeError, RecursionError) as exc:  # (nested too deep)
            self.status_soon("error", f"not a JSON rosbridge message ({exc}): {str(raw)[:80]!r}")
            return
        if not isinstance(msg, dict) or not isinstance(msg.get("op"), str):
            self.status_soon(
                "error",
                f'a rosbridge message is a JSON object with an "op" string, got {str(raw)[:80]!r}',
            )
            return
        op = msg["op"]
        if op in ON_ARRIVAL:
            ON_ARRIVAL[op](self, msg)
        elif op in QUEUED:
            self.inbox.put_nowait(msg)
        else:
            supported = ", ".join(SUPPORTED)
            self.status_soon(
                "error", f"unknown op {op!r}; supported ops: {supported}", msg.get("id")
            )

    async def _work(self) -> None:
        while (msg := await self.inbox.get()) is not None:
            op = msg["op"]
            try:
                await QUEUED[op](self, msg)
            except (DronenavError, ValueError, TypeError) as exc:
                await self.status("error", f"{op}: {exc}", msg.get("id"))
            except ConnectionClosed:
                pass
            except Exception as exc:  # a bug must not take the connection or server down
                _log.exception("client %d: %s failed", self.number, op)
                await self.status(
                    "error", f"{op}: internal error {type(exc).__name__}: {exc}", msg.get("id")
                )

    async def set_level(self, msg: dict[str, Any]) -> None:
        """``set_level``: the least severe status this client hears from now on."""
        self.status_level = level_field(msg)


__all__ = ["Connection", "Serving"]
