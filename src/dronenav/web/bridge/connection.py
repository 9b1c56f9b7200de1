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
import time
from collections.abc import Callable, Coroutine
from dataclasses import dataclass
from typing import Any, TypeVar

from websockets.asyncio.server import ServerConnection
from websockets.exceptions import ConnectionClosed

from dronenav.errors import DronenavError
from dronenav.graph import Transport
from dronenav.inputs import clip_line
from dronenav.web.bridge.errors import ProtocolError
from dronenav.web.bridge.frames import FrameCache
from dronenav.web.bridge.operations import ON_ARRIVAL, QUEUED, SUPPORTED
from dronenav.web.bridge.options import BridgeOptions
from dronenav.web.bridge.outbox import Outbox, Overflow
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
    options: BridgeOptions
    """The server's tuning and each connection's limits."""

    @property
    def service_timeout(self) -> float:
        """Seconds to wait for a client that provides a service to answer a call."""
        return self.options.service_timeout


class _LogBudget:
    """At most ``rate`` lines a second (``burst`` at once) of one client's errors in the log;
    the next line logged counts those left out."""

    def __init__(self, rate: float = 5.0, burst: int = 20) -> None:
        self.rate, self.burst = rate, burst
        self.tokens = float(burst)
        self.last = time.monotonic()
        self.skipped = 0

    def take(self) -> int | None:
        """None: do not log; else how many lines were left out before this one."""
        now = time.monotonic()
        self.tokens = min(self.burst, self.tokens + (now - self.last) * self.rate)
        self.last = now
        if self.tokens < 1:
            self.skipped += 1
            return None
        self.tokens -= 1
        skipped, self.skipped = self.skipped, 0
        return skipped


def nesting_depth(value: Any, limit: int) -> int:
    """How deep ``value`` (parsed JSON) nests lists and objects, counted up to ``limit + 1``."""
    deepest, level = 0, [(value, 1)]
    while level:
        item, depth = level.pop()
        if isinstance(item, dict | list):
            deepest = max(deepest, depth)
            if deepest > limit:
                return deepest
            children = item.values() if isinstance(item, dict) else item
            level.extend((c, depth + 1) for c in children if isinstance(c, dict | list))
    return deepest


class Connection:
    """One WebSocket client (``number`` in the log) and everything it registered on the graph."""

    def __init__(self, serving: Serving, ws: ServerConnection, number: int) -> None:
        self.serving, self.ws, self.number = serving, ws, number
        options = serving.options
        self.loop = asyncio.get_running_loop()
        self.inbox: asyncio.Queue[dict[str, Any] | None] = asyncio.Queue(options.max_pending_ops)
        self.outbox = Outbox(options.max_queued_frames, options.max_queued_bytes)
        self.calls = asyncio.Semaphore(options.max_calls)
        """Service calls of this client under way (each holds one)."""
        self.tasks: set[asyncio.Task[None]] = set()
        """Service calls being answered, beside the operations."""
        self.status_level = "error"
        self.closed = False
        self._closing: asyncio.Future[None] | None = None
        self._tokens = float(options.max_burst)
        self._filled = self.loop.time()
        self._log_budget = _LogBudget()
        self.topics: ClientTopics = ClientTopics(self)
        self.services: ClientServices = ClientServices(self)

    # --- sending ----------------------------------------------------------------------------

    def reply(self, text: str) -> None:
        """Queue a frame the client must get (a status, a service's response or call); a
        client that lets too many wait is disconnected."""
        try:
            self.outbox.reply(text)
        except Overflow as exc:
            self.abandon(str(exc))

    def publish(self, data: str | bytes) -> asyncio.Future[bool]:
        """Queue a topic frame; the future says once it is written (True) or dropped."""
        return self.outbox.topic(data)

    def status(self, level: str, text: str, op_id: Any = None) -> None:
        """Log ``text`` and tell the client, if it listens at ``level``."""
        text = clip_line(text)  # it may quote what the client sent
        if level == "error":
            skipped = self._log_budget.take()
            if skipped is not None:
                more = f" ({skipped} earlier errors of this client not logged)" if skipped else ""
                _log.info("client %d: %s%s", self.number, text, more)
        else:
            _log.debug("client %d: %s", self.number, text)
        if LEVELS[level] < LEVELS[self.status_level]:
            return
        out: dict[str, Any] = {"op": "status", "level": level, "msg": text}
        if op_id is not None:
            out["id"] = op_id
        self.reply(json.dumps(out))

    def abandon(self, reason: str) -> None:
        """Close the connection at once with ``reason`` (code 1008): the client broke a limit."""
        if self.closed:
            return
        self.closed = True
        self.outbox.close()
        self.services.fail_pending()
        _log.warning("client %d disconnected: %s", self.number, reason)
        self._closing = asyncio.ensure_future(self._close(1008, reason))

    async def _close(self, code: int, reason: str) -> None:
        text = (
            reason
            if len(reason.encode()) <= 120
            else reason.encode()[:117].decode(errors="ignore") + "..."
        )
        try:
            await asyncio.wait_for(self.ws.close(code, text), self.serving.options.close_timeout)
        except (TimeoutError, ConnectionClosed):
            pass
        finally:
            self.ws.transport.abort()

    async def _write(self) -> None:
        """Write the outbox's frames, in order, as fast as the client reads them."""
        with contextlib.suppress(ConnectionClosed):
            while True:
                out = await self.outbox.take()
                await self.ws.send(out.data)
                out.settle(True)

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
        writer = asyncio.ensure_future(self._write())
        try:
            async for raw in self.ws:
                if self.closed:
                    break
                await self._pace()
                await self._receive(raw)
        except ConnectionClosed:
            pass
        finally:
            self.closed = True
            self.services.fail_pending()
            self.outbox.close()
            for task in list(self.tasks):  # its calls: no one is left to answer
                task.cancel()
            try:
                self.inbox.put_nowait(None)  # queued operations are applied before the release
            except asyncio.QueueFull:  # a client that left a full inbox: the rest is dropped
                worker.cancel()
            await asyncio.gather(worker, return_exceptions=True)
            for task in [writer, *self.tasks, *self.topics.senders()]:
                task.cancel()
            if self._closing is not None:  # the close frame with the reason, or the timeout
                await self._closing
            await self.graph(self._release)

    async def _pace(self) -> None:
        """Hold the reading back to ``max_rate`` frames a second (``max_burst`` at once)."""
        options = self.serving.options
        now = self.loop.time()
        self._tokens = min(
            options.max_burst, self._tokens + (now - self._filled) * options.max_rate
        )
        self._filled = now
        if self._tokens < 1:
            await asyncio.sleep((1 - self._tokens) / options.max_rate)
            self._tokens, self._filled = 1.0, self.loop.time()
        self._tokens -= 1

    def check_room(self, what: str) -> None:
        """Refuse one more subscription, publisher or service beyond ``max_registrations``."""
        limit = self.serving.options.max_registrations
        held = len(self.topics.subs) + len(self.topics.publishers) + len(self.services.services)
        if held >= limit:
            raise ProtocolError(
                f"{what}: this client already holds {held} subscriptions, publishers and "
                f"services (at most {limit})"
            )

    def _release(self) -> None:
        self.topics.release()
        self.services.release()

    def _parse(self, raw: str | bytes) -> dict[str, Any] | None:
        """The operation in ``raw``; None (the client told why) when there is none."""
        try:
            msg = json.loads(raw)
        except (ValueError, UnicodeDecodeError) as exc:
            self.status("error", f"not a JSON rosbridge message ({exc}): {str(raw)[:80]!r}")
            return None
        except RecursionError:
            msg = None
        limit = self.serving.options.max_depth
        opened = (
            raw.count("[") + raw.count("{")
            if isinstance(raw, str)
            else raw.count(b"[") + raw.count(b"{")
        )
        if msg is None or (opened > limit and nesting_depth(msg, limit) > limit):
            self.status(
                "error",
                f"a rosbridge message nests at most {limit} levels deep, got a deeper one: "
                f"{str(raw)[:80]!r}",
            )
            return None
        if not isinstance(msg, dict) or not isinstance(msg.get("op"), str):
            self.status(
                "error",
                f'a rosbridge message is a JSON object with an "op" string, got {str(raw)[:80]!r}',
            )
            return None
        return msg

    async def _receive(self, raw: str | bytes) -> None:
        msg = self._parse(raw)
        if msg is None:
            return
        op = msg["op"]
        if op in ON_ARRIVAL:
            ON_ARRIVAL[op](self, msg)
        elif op in QUEUED:
            await self.inbox.put(msg)  # a full inbox stops the reading: TCP holds the client
        else:
            supported = ", ".join(SUPPORTED)
            self.status("error", f"unknown op {op!r}; supported ops: {supported}", msg.get("id"))

    async def _work(self) -> None:
        while (msg := await self.inbox.get()) is not None:
            op = msg["op"]
            try:
                await QUEUED[op](self, msg)
            except (DronenavError, ValueError, TypeError) as exc:
                self.status("error", f"{op}: {exc}", msg.get("id"))
            except ConnectionClosed:
                pass
            except Exception as exc:  # a bug must not take the connection or server down
                _log.exception("client %d: %s failed", self.number, op)
                self.status(
                    "error", f"{op}: internal error {type(exc).__name__}: {exc}", msg.get("id")
                )

    async def set_level(self, msg: dict[str, Any]) -> None:
        """``set_level``: the least severe status this client hears from now on."""
        self.status_level = level_field(msg)


__all__ = ["Connection", "Serving", "nesting_depth"]
