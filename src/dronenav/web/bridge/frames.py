"""The ``publish`` frames the server sends subscribers: each message encoded once, however many
clients receive it, in the form each subscription asked for."""

from __future__ import annotations

import asyncio
import concurrent.futures
from collections import OrderedDict
from collections.abc import Callable
from functools import partial

from dronenav.msgs import Message, Time
from dronenav.web.bridge.binary import publish_cbor, publish_cbor_raw
from dronenav.web.bridge.codec import publish_json

#: Recent messages whose frames are kept, shared by all subscribers.
RECENT = 8


class FrameCache:
    """Encodes ``publish`` frames on ``pool`` (off the event loop) and keeps the most recent.

    ``clock`` gives graph seconds, for the receive stamp of ``cbor-raw`` frames.
    """

    def __init__(
        self, pool: concurrent.futures.Executor, clock: Callable[[], float], recent: int = RECENT
    ) -> None:
        self.pool, self.clock, self.recent = pool, clock, recent
        self._frames: OrderedDict[
            tuple[int, str, str], tuple[Message, asyncio.Future[str | bytes]]
        ] = OrderedDict()

    async def frame(self, topic: str, msg: Message, compression: str) -> str | bytes:
        """The ``publish`` frame of ``msg`` on ``topic``: JSON text, or CBOR bytes for the
        compressions ``"cbor"`` and ``"cbor-raw"``."""
        key = (id(msg), topic, compression)
        hit = self._frames.get(key)
        if hit is not None and hit[0] is msg:
            return await hit[1]
        encode: Callable[[], str | bytes]
        if compression == "cbor":
            encode = partial(publish_cbor, topic, msg)
        elif compression == "cbor-raw":
            encode = partial(publish_cbor_raw, topic, msg, Time.from_sec(self.clock()))
        else:
            encode = partial(publish_json, topic, msg)
        future: asyncio.Future[str | bytes] = asyncio.get_running_loop().run_in_executor(
            self.pool, encode
        )
        self._frames[key] = (msg, future)  # holding msg keeps its id from being reused
        while len(self._frames) > self.recent:
            self._frames.popitem(last=False)
        return await future


__all__ = ["RECENT", "FrameCache"]
