"""A client's topic operations: ``advertise``, ``unadvertise``, ``publish``, ``subscribe`` and
``unsubscribe``, and the subscriptions that send it messages.

A subscription is a graph subscription feeding a bounded queue, and a task on the event loop
that sends what the queue holds, no faster than the client's ``throttle_rate``.
"""

from __future__ import annotations

import asyncio
import contextlib
import itertools
import logging
from collections import deque
from typing import TYPE_CHECKING, Any

from websockets.exceptions import ConnectionClosed

from dronenav.graph import Handle, PublisherHandle, Transport
from dronenav.msgs import Message, fill_stamp, get_message_class
from dronenav.web.bridge.errors import ProtocolError
from dronenav.web.bridge.protocol import (
    compression_field,
    count_field,
    graph_name,
    text_field,
)

if TYPE_CHECKING:
    from dronenav.web.bridge.connection import Connection

_log = logging.getLogger(__package__)

#: queue_length 0 and no throttle: keep up to this many messages, the oldest dropped.
UNQUEUED_BACKLOG = 100
#: The queue of a publisher a client did not give a queue_size.
PUBLISHER_QUEUE = 100


def graph_type(graph: Transport, topic: str, advice: str) -> type[Message]:
    """The message class the graph knows ``topic`` by; ``advice`` ends the error without one."""
    infos = {t.name: t for t in graph.topic_infos()}
    if topic not in infos or not infos[topic].type:
        known = ", ".join(sorted(infos)) or "none"
        raise ProtocolError(
            f"cannot tell the type of {topic}: no such topic (topics: {known}); {advice}"
        )
    return get_message_class(infos[topic].type)


class Subscription:
    """One client subscription: a graph subscription feeding a bounded queue and a sender."""

    def __init__(
        self,
        conn: Connection,
        sid: str,
        topic: str,
        throttle_ms: int,
        queue_length: int,
        compression: str,
    ) -> None:
        self.conn, self.sid, self.topic, self.compression = conn, sid, topic, compression
        self.throttle = throttle_ms / 1000.0
        # rosbridge's "no queueing" (queue_length 0): with a throttle only the newest waits
        backlog = 1 if throttle_ms > 0 else UNQUEUED_BACKLOG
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
        frames = self.conn.serving.frames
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
                    data = await frames.frame(self.topic, msg, self.compression)
                except Exception as exc:  # one message that cannot be encoded ends nothing
                    _log.exception("cannot encode a message of %s", self.topic)
                    text = f"subscribe {self.topic}: cannot send a message: {exc}"
                    self.conn.status("error", text, self.sid)
                    continue
                # One frame of this subscription waits in the connection's outbox at a time;
                # meanwhile new messages replace the oldest in this subscription's queue.
                await self.conn.publish(data)
                last_sent = loop.time()


class ClientTopics:
    """One client's publishers and subscriptions, and the topic operations that change them."""

    def __init__(self, conn: Connection) -> None:
        self.conn = conn
        self.subs: dict[str, Subscription] = {}
        self.publishers: dict[str, tuple[PublisherHandle, type[Message]]] = {}
        self._sub_ids = itertools.count(1)

    def _publisher(
        self, topic: str, cls: type[Message] | None, latch: bool, queue: int
    ) -> type[Message]:
        """Make sure this client publishes on ``topic`` (graph side); return the topic's class."""
        graph = self.conn.serving.graph
        if topic in self.publishers:
            handle, known = self.publishers[topic]
            if cls is not None and cls is not known:
                raise ProtocolError(f"{topic} is advertised as {known._type}, not {cls._type}")
            return known
        self.conn.check_room(f"advertise {topic}")
        if cls is None:
            cls = graph_type(graph, topic, "advertise it with a type first")
        handle = graph.advertise(self.conn.serving.node, topic, cls, latch=latch, queue_size=queue)
        self.publishers[topic] = (handle, cls)
        return cls

    async def advertise(self, msg: dict[str, Any]) -> None:
        topic = graph_name(msg, "topic")
        cls = get_message_class(text_field(msg, "type"))
        latch = bool(msg.get("latch", False))
        queue = count_field(msg, "queue_size") or PUBLISHER_QUEUE
        await self.conn.graph(lambda: self._publisher(topic, cls, latch, queue))

    async def unadvertise(self, msg: dict[str, Any]) -> None:
        topic = graph_name(msg, "topic")
        entry = self.publishers.pop(topic, None)
        if entry is None:
            self.conn.status(
                "warning", f"unadvertise: this client does not advertise {topic}", msg.get("id")
            )
            return
        await self.conn.graph(entry[0].close)

    async def publish(self, msg: dict[str, Any]) -> None:
        topic = graph_name(msg, "topic")
        data = msg.get("msg", {})
        latch = bool(msg.get("latch", False))
        graph = self.conn.serving.graph

        def work() -> list[str]:
            cls = self._publisher(topic, None, latch, PUBLISHER_QUEUE)
            filled = fill_stamp(cls, data, graph.now())
            message = cls.from_dict(filled)
            self.publishers[topic][0].publish(message)
            given = filled if isinstance(filled, dict) else {}
            return [s.name for s in cls._spec.fields if s.name not in given]

        left_out = await self.conn.graph(work)
        if left_out:  # as rosbridge: published with defaults, and a warning
            text = f"publish {topic}: fields left out took their defaults: {', '.join(left_out)}"
            self.conn.status("warning", text, msg.get("id"))

    async def subscribe(self, msg: dict[str, Any]) -> None:
        topic = graph_name(msg, "topic")
        type_name = text_field(msg, "type", required=False)
        compression = compression_field(msg)
        sid = str(msg.get("id") or f"subscribe:{topic}:{next(self._sub_ids)}")
        if sid not in self.subs:
            self.conn.check_room(f"subscribe {topic}")
        sub = Subscription(
            self.conn,
            sid,
            topic,
            count_field(msg, "throttle_rate"),
            min(count_field(msg, "queue_length"), self.conn.serving.options.max_queued_frames),
            compression,
        )
        graph = self.conn.serving.graph
        node = self.conn.serving.node

        def work() -> Handle:
            if type_name:
                cls = get_message_class(type_name)
            else:
                cls = graph_type(graph, topic, "subscribe with a type to wait for it")
            return graph.subscribe(
                node, topic, cls, sub.on_graph_message, queue_size=max(sub.queue.maxlen or 1, 10)
            )

        old = self.subs.pop(sid, None)
        if old is not None:
            await self._drop(old)
        sub.handle = await self.conn.graph(work)
        sub.task = asyncio.ensure_future(sub.run())
        self.subs[sid] = sub

    async def _drop(self, sub: Subscription) -> None:
        if sub.task is not None:
            sub.task.cancel()
        if sub.handle is not None:
            await self.conn.graph(sub.handle.close)

    async def unsubscribe(self, msg: dict[str, Any]) -> None:
        topic = graph_name(msg, "topic")
        sid = msg.get("id")
        if sid is not None and str(sid) in self.subs:
            gone = [self.subs.pop(str(sid))]
        else:
            gone = [s for s in self.subs.values() if s.topic == topic]
            for s in gone:
                del self.subs[s.sid]
        if not gone:
            self.conn.status("warning", f"unsubscribe: no subscription to {topic}", sid)
        for sub in gone:
            await self._drop(sub)

    def senders(self) -> list[asyncio.Task[None]]:
        """The tasks that send the subscriptions' messages."""
        return [s.task for s in self.subs.values() if s.task is not None]

    def release(self) -> None:
        """Close every subscription and publisher on the graph (a graph thread)."""
        for sub in self.subs.values():
            if sub.handle is not None:
                sub.handle.close()
        for handle, _ in self.publishers.values():
            handle.close()
        self.subs.clear()
        self.publishers.clear()


__all__ = ["PUBLISHER_QUEUE", "UNQUEUED_BACKLOG", "ClientTopics", "Subscription", "graph_type"]
