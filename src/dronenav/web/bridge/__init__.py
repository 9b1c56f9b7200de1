"""The rosbridge v2 endpoint (:class:`RosbridgeServer`), the client's wire that speaks it
(:class:`BridgeClient`, which the ``rosbridge`` transport in ``transport`` builds on), and the
``/rosapi`` node beside the endpoint (:class:`RosapiNode`).

The server's parts, each a module: ``server`` (starting and stopping, the event loop thread),
``connection`` (one client: sending, status messages, applying its operations in order),
``operations`` (which operation is applied by what), ``topics`` and ``services`` (the
operations themselves), ``protocol`` (an operation's fields, checked), ``frames`` (``publish``
frames, encoded once per message), and the wire formats: JSON text in ``codec``, CBOR and ROS 1
serialization in ``binary``. Each name below is imported from its module when first used, so
that the client, or the defaults, come without the server.
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from dronenav.web.bridge.client import BridgeClient
    from dronenav.web.bridge.errors import BridgeError, NoStackError, ProtocolError, RemoteError
    from dronenav.web.bridge.protocol import DEFAULT_HOST, DEFAULT_PORT
    from dronenav.web.bridge.rosapi import RosapiNode
    from dronenav.web.bridge.server import BridgeOptions, RosbridgeServer
    from dronenav.web.bridge.transport import BridgeTransport, BridgeTransportOptions

#: The module of each name below: a name is imported when first asked for, so that the
#: bridge's client or its defaults come without the server (asyncio, websockets).
_HOMES = {
    "DEFAULT_HOST": "protocol",
    "DEFAULT_PORT": "protocol",
    "BridgeClient": "client",
    "BridgeError": "errors",
    "BridgeOptions": "server",
    "BridgeTransport": "transport",
    "BridgeTransportOptions": "transport",
    "NoStackError": "errors",
    "ProtocolError": "errors",
    "RemoteError": "errors",
    "RosapiNode": "rosapi",
    "RosbridgeServer": "server",
}


def __getattr__(name: str) -> Any:
    home = _HOMES.get(name)
    if home is None:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    return getattr(importlib.import_module(f"{__name__}.{home}"), name)


def __dir__() -> list[str]:
    return sorted([*globals(), *_HOMES])


__all__ = [
    "DEFAULT_HOST",
    "DEFAULT_PORT",
    "BridgeClient",
    "BridgeError",
    "BridgeOptions",
    "BridgeTransport",
    "BridgeTransportOptions",
    "NoStackError",
    "ProtocolError",
    "RemoteError",
    "RosapiNode",
    "RosbridgeServer",
]
