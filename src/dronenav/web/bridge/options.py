"""The rosbridge server's tuning, and the limits each of its connections lives within.

Every limit but the first is per connection, so one client that floods, never reads, or nests
deeply costs the server a bounded amount of memory and time, and the other clients nothing:

* at most ``max_clients`` connections are served at once; one more is answered 503;

* a frame the client sends is at most ``max_message_bytes`` and nests JSON at most
  ``max_depth`` deep (a deeper one is answered with a status error);
* the client's frames are read at most ``max_rate`` a second (``max_burst`` at once): a faster
  client is read more slowly, so TCP holds it back;
* at most ``max_pending_ops`` operations wait to be applied and ``max_calls`` of its service
  calls run at once; beyond that the server stops reading the client until they drain;
* it holds at most ``max_registrations`` subscriptions, publishers and services in all (one
  more is a status error), and a subscription queues at most ``max_queued_frames`` messages
  whatever its ``queue_length``;
* at most ``max_queued_frames`` frames, ``max_queued_bytes`` in all, wait to be written to the
  client. A topic frame that does not fit drops the oldest waiting topic frame; a reply (a
  status, a service response, a call of a service the client provides) that does not fit
  closes the connection (code 1008, with the reason), since a client that does not read its
  replies is not following the protocol.
"""

from __future__ import annotations

from dataclasses import dataclass, fields

from dronenav.web.bridge.errors import BridgeError


@dataclass(frozen=True)
class BridgeOptions:
    """Tuning of the rosbridge server, and the limits of each connection (see the module)."""

    service_timeout: float = 5.0
    """Seconds to wait for a client that provides a service to answer a call."""
    max_message_bytes: int = 32 * 2**20
    """Largest frame a client may send, bytes (a 2000 x 2000 map is about 16 MB of JSON)."""
    max_depth: int = 32
    """Deepest JSON nesting of a client's frame (a message nests a few levels)."""
    max_rate: float = 2000.0
    """Frames a second read from one client, on average."""
    max_burst: int = 2000
    """Frames read from one client at once, before ``max_rate`` holds it back."""
    max_pending_ops: int = 256
    """Operations of one client read but not yet applied."""
    max_calls: int = 16
    """Service calls of one client under way at once."""
    max_registrations: int = 1000
    """Subscriptions, publishers and services one client holds in all."""
    max_queued_frames: int = 1000
    """Frames waiting to be written to one client."""
    max_queued_bytes: int = 64 * 2**20
    """Bytes waiting to be written to one client (a frame larger than that alone still goes)."""
    close_timeout: float = 1.0
    """Seconds to wait for a client to answer the closing handshake before dropping it."""
    workers: int = 4
    """Threads that apply clients' operations to the graph."""
    max_clients: int = 256
    """Connections served at once (a page is one, each command-line call one)."""

    def __post_init__(self) -> None:
        for seconds in ("service_timeout", "max_rate", "close_timeout"):
            value = getattr(self, seconds)
            if not (isinstance(value, int | float) and 0 < value < float("inf")):
                raise BridgeError(f"{seconds} must be positive seconds, got {value}")
        if self.max_message_bytes < 1024:
            raise BridgeError(f"max_message_bytes must be >= 1024, got {self.max_message_bytes}")
        for count in (f.name for f in fields(self)):
            if count.startswith("max_") and count not in ("max_rate", "max_message_bytes"):
                value = getattr(self, count)
                if not isinstance(value, int) or value < 1:
                    raise BridgeError(f"{count} must be >= 1, got {value!r}")
        if self.workers < 1:
            raise BridgeError(f"workers must be >= 1, got {self.workers}")


__all__ = ["BridgeOptions"]
