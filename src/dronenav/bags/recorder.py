"""The recorder: ``rosbag record -a`` over any :class:`~dronenav.graph.Transport`."""

from __future__ import annotations

import functools
from pathlib import Path

from dronenav.bags.files import Channel, RecordingWriter
from dronenav.graph import Node, Transport
from dronenav.msgs import Message, MessageError, get_message_class
from dronenav.msgs.wire import serialize

#: How often the recorder looks for topics that appeared since, graph seconds.
SCAN_PERIOD_S = 0.25


class Recorder:
    """A node (``/dronenav_record``) that records every topic of ``transport`` to ``path``.

    It subscribes to each topic the transport's introspection lists with a type (every
    :data:`SCAN_PERIOD_S` it looks for new ones; a latched topic's last message arrives on
    subscribing), with an unbounded queue, and writes each message with its receipt time.
    Receipt times are the graph's clock plus ``time_offset`` seconds: a simulated clock starts
    at 0, which ``rosbag play`` would not play, so a caller on one gives the wall time it
    started at. A topic of a type dronenav does not know is logged once and left out.
    :meth:`close` stops and finishes the file.
    """

    def __init__(
        self,
        transport: Transport,
        path: str | Path,
        *,
        time_offset: float = 0.0,
        name: str = "/dronenav_record",
    ) -> None:
        self.path = Path(path)
        self._writer = RecordingWriter(self.path)
        self._offset = time_offset
        self._seen: set[str] = set()
        try:
            self.node = Node(name, transport)
        except BaseException:
            self._writer.close()
            raise
        self.name = self.node.name
        try:
            self._scan()
            self.node.create_timer(SCAN_PERIOD_S, self._scan)
        except BaseException:
            self.close()
            raise

    @property
    def count(self) -> int:
        """Messages written so far."""
        return self._writer.count

    def _scan(self) -> None:
        for info in self.node.transport.topic_infos():
            if info.name in self._seen or not info.type:
                continue
            self._seen.add(info.name)
            try:
                msg_type = get_message_class(info.type)
            except MessageError:
                self.node.log.warn(
                    f"recording {self.path.name}: topic {info.name} is {info.type}, "
                    "a type dronenav does not know: not recorded"
                )
                continue
            channel = Channel.of(info.name, msg_type, info.latched, self.name)
            self._writer.add_channel(channel)
            callback = functools.partial(self._on_message, info.name)
            self.node.create_subscription(info.name, msg_type, callback, queue_size=0)

    def _on_message(self, topic: str, msg: Message) -> None:
        stamp_ns = round((self.node.now() + self._offset) * 1e9)
        self._writer.write(topic, stamp_ns, serialize(msg))

    def close(self) -> None:
        """Stop recording and finish the file (idempotent)."""
        try:
            self.node.close()
        finally:
            self._writer.close()
