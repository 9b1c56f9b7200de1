"""The rosbridge operations a client may send, and what applies each of them.

Operations in :data:`QUEUED` are applied one after another, in the order the client sent them
(``call_service`` only starts its call there: the call runs beside the client's later
operations). :data:`ON_ARRIVAL` ones are answered as soon as they are read, because a graph
thread may be waiting for them.
"""

from __future__ import annotations

from collections.abc import Awaitable, Callable, Mapping
from types import MappingProxyType
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from dronenav.web.bridge.connection import Connection

Operation = Callable[["Connection", dict[str, Any]], Awaitable[None]]
Answer = Callable[["Connection", dict[str, Any]], None]

QUEUED: Mapping[str, Operation] = MappingProxyType(
    {
        "advertise": lambda conn, msg: conn.topics.advertise(msg),
        "unadvertise": lambda conn, msg: conn.topics.unadvertise(msg),
        "publish": lambda conn, msg: conn.topics.publish(msg),
        "subscribe": lambda conn, msg: conn.topics.subscribe(msg),
        "unsubscribe": lambda conn, msg: conn.topics.unsubscribe(msg),
        "call_service": lambda conn, msg: conn.services.call_service(msg),
        "advertise_service": lambda conn, msg: conn.services.advertise_service(msg),
        "unadvertise_service": lambda conn, msg: conn.services.unadvertise_service(msg),
        "set_level": lambda conn, msg: conn.set_level(msg),
    }
)
ON_ARRIVAL: Mapping[str, Answer] = MappingProxyType(
    {"service_response": lambda conn, msg: conn.services.service_response(msg)}
)
#: Every operation a client may send, sorted.
SUPPORTED = tuple(sorted([*QUEUED, *ON_ARRIVAL]))

__all__ = ["ON_ARRIVAL", "QUEUED", "SUPPORTED", "Answer", "Operation"]
