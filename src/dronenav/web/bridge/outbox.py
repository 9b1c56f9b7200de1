"""The frames waiting to be written to one client, bounded in count and bytes.

Topic frames may be dropped (the oldest first, as a ROS queue drops): a slow client sees fewer
messages. Replies may not: when one does not fit, :class:`Overflow` tells the connection to
close. The event loop is the only thread that touches an outbox.
"""

from __future__ import annotations

import asyncio
from collections import deque
from dataclasses import dataclass, field


class Overflow(Exception):
    """A reply did not fit: the client does not read what it is sent."""


@dataclass(eq=False)
class Outgoing:
    """One frame to write; ``written`` is resolved True once written, False if dropped."""

    data: str | bytes
    size: int
    droppable: bool
    written: asyncio.Future[bool] | None = None

    def settle(self, written: bool) -> None:
        if self.written is not None and not self.written.done():
            self.written.set_result(written)


@dataclass(eq=False)
class Outbox:
    """Frames for one client, at most ``max_frames`` of them, ``max_bytes`` in all (one frame
    larger than that alone still fits)."""

    max_frames: int
    max_bytes: int
    dropped: int = 0
    """Topic frames dropped so far."""
    _frames: deque[Outgoing] = field(default_factory=deque)
    _bytes: int = 0
    _ready: asyncio.Event = field(default_factory=asyncio.Event)
    _closed: bool = False

    def __len__(self) -> int:
        return len(self._frames)

    @property
    def queued_bytes(self) -> int:
        return self._bytes

    def topic(self, data: str | bytes) -> asyncio.Future[bool]:
        """Queue a topic frame; the future says when it was written (True) or dropped."""
        written: asyncio.Future[bool] = asyncio.get_running_loop().create_future()
        if self._closed:
            written.set_result(False)
            return written
        self._add(Outgoing(data, len(data), True, written))
        return written

    def reply(self, data: str | bytes) -> None:
        """Queue a reply; :class:`Overflow` when it does not fit beside the other replies."""
        if self._closed:
            return
        self._add(Outgoing(data, len(data), False))
        if self._over() and len(self._frames) > 1:
            raise Overflow(
                f"the client does not read its replies: {len(self._frames)} frames of "
                f"{self._bytes} bytes wait (at most {self.max_frames}, {self.max_bytes} bytes)"
            )

    def _over(self) -> bool:
        return len(self._frames) > self.max_frames or self._bytes > self.max_bytes

    def _add(self, out: Outgoing) -> None:
        self._frames.append(out)
        self._bytes += out.size
        while self._over() and len(self._frames) > 1:
            victim = next((f for f in self._frames if f.droppable), None)
            if victim is None:
                break
            self._frames.remove(victim)
            self._bytes -= victim.size
            self.dropped += 1
            victim.settle(False)
        self._ready.set()

    async def take(self) -> Outgoing:
        """The oldest waiting frame, once there is one."""
        while not self._frames:
            self._ready.clear()
            await self._ready.wait()
        out = self._frames.popleft()
        self._bytes -= out.size
        return out

    def close(self) -> None:
        """Drop what waits and take nothing more (the connection is going)."""
        self._closed = True
        for out in self._frames:
            out.settle(False)
        self._frames.clear()
        self._bytes = 0


__all__ = ["Outbox", "Outgoing", "Overflow"]
