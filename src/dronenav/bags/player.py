"""The player: ``rosbag play`` into any :class:`~dronenav.graph.Transport`."""

from __future__ import annotations

import logging
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

from dronenav.bags.files import Channel, Entry, RecordingError, read_recording
from dronenav.graph import Node, PublisherHandle, Transport
from dronenav.msgs import Message, MessageError, get_message_class
from dronenav.msgs.wire import deserialize

_log = logging.getLogger(__name__)

#: How often the player publishes what has come due, graph seconds.
TICK_S = 0.01


@dataclass(frozen=True)
class Recording:
    """A recording read and checked: its messages as dronenav messages, in time order.

    Attributes:
        path: the file.
        messages: (seconds from the first message, channel, message).
        skipped: "topic (type): why" for each topic left out (a type dronenav does not
            know, or whose definition differs from dronenav's).
        duration_s: seconds from the first message to the last.
    """

    path: Path
    messages: tuple[tuple[float, Channel, Message], ...]
    skipped: tuple[str, ...]

    @property
    def duration_s(self) -> float:
        return self.messages[-1][0] if self.messages else 0.0

    def topics(self) -> dict[str, Channel]:
        """The topics played, by name."""
        return {channel.topic: channel for _, channel, _ in self.messages}


def _message_type(channel: Channel) -> type[Message] | str:
    """The class for ``channel``, or why it is left out."""
    try:
        cls = get_message_class(channel.type)
    except MessageError:
        return "a type dronenav does not know"
    if channel.md5sum and channel.md5sum != cls.md5sum():
        return f"MD5 {channel.md5sum}, dronenav's {channel.type} is {cls.md5sum()}"
    return cls


def load_recording(path: str | Path) -> Recording:
    """Read ``path`` and turn its messages into dronenav messages.

    Raises:
        RecordingError: an unreadable file (see :func:`read_recording`), a message whose
            bytes do not fit its type (naming the topic and the time), or no topic left to play.
    """
    path = Path(path)
    entries: list[Entry] = read_recording(path)
    types: dict[str, type[Message] | str] = {}
    messages: list[tuple[float, Channel, Message]] = []
    start = entries[0].stamp_ns if entries else 0
    for entry in entries:
        channel = entry.channel
        cls = types.get(channel.topic)
        if cls is None:
            cls = types[channel.topic] = _message_type(channel)
        if isinstance(cls, str):
            continue
        offset = (entry.stamp_ns - start) * 1e-9
        try:
            msg = deserialize(cls, entry.data)
        except MessageError as exc:
            raise RecordingError(
                f"{path}: the message on {channel.topic} at {offset:.3f} s is damaged: {exc}"
            ) from None
        messages.append((offset, channel, msg))
    skipped = tuple(f"{topic} ({why})" for topic, why in types.items() if isinstance(why, str))
    if not messages:
        detail = f"; left out: {', '.join(skipped)}" if skipped else ""
        raise RecordingError(f"{path}: no message dronenav can play{detail}")
    if messages[0][0] != 0.0:  # the first played may come after a left-out one
        first = messages[0][0]
        messages = [(t - first, c, m) for t, c, m in messages]
    return Recording(path, tuple(messages), skipped)


class Player:
    """A node (``/dronenav_play``) that publishes ``recording`` on its topics at its recorded
    times on the graph's clock (a clock at ``speed`` 2 plays twice as fast; a paused one
    pauses), latched where the recording was; with ``loop`` it starts over at the end.
    ``on_end`` is called once each time the last message is out."""

    def __init__(
        self,
        transport: Transport,
        recording: Recording,
        *,
        loop: bool = False,
        on_end: Callable[[], None] | None = None,
        name: str = "/dronenav_play",
    ) -> None:
        self.recording = recording
        self.loop = loop
        self._on_end = on_end
        self.node = Node(name, transport)
        self.name = self.node.name
        self.published = 0
        self.rounds = 0
        self._next = 0
        self._pubs: dict[str, PublisherHandle] = {}
        for topic, channel in recording.topics().items():
            cls = type(next(m for _, c, m in recording.messages if c.topic == topic))
            self._pubs[topic] = self.node.create_publisher(
                topic, cls, latch=channel.latched, queue_size=0
            )
        for why in recording.skipped:
            self.node.log.warn(f"playing {recording.path.name}: left out {why}")
        self._start = self.node.now()
        self.node.create_timer(TICK_S, self._tick)
        self._tick()

    def _tick(self) -> None:
        if self._next >= len(self.recording.messages):
            return
        elapsed = self.node.now() - self._start
        messages = self.recording.messages
        while self._next < len(messages) and messages[self._next][0] <= elapsed:
            _, channel, msg = messages[self._next]
            self._pubs[channel.topic].publish(msg)
            self._next += 1
            self.published += 1
        if self._next >= len(messages):
            self.rounds += 1
            self.node.log.info(
                f"played {self.recording.path.name} to the end "
                f"({len(messages)} messages, {self.recording.duration_s:.1f} s)"
            )
            if self._on_end is not None:
                self._on_end()
            if self.loop:
                self._next = 0
                self._start = self.node.now()

    def close(self) -> None:
        self.node.close()
