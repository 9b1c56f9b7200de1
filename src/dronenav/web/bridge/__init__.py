"""The rosbridge v2 endpoint (:class:`RosbridgeServer`), the client's wire that speaks it
(:class:`BridgeClient`, which the ``rosbridge`` transport in ``transport`` builds on), and the
``/rosapi`` node beside the endpoint (:class:`RosapiNode`).

The server's parts, each a module: ``server`` (starting and stopping, the event loop thread),
``options`` (its tuning and each connection's limits), ``connection`` (one client: sending
through its bounded ``outbox``, status messages, applying its operations in order),
``operations`` (which operation is applied by what), ``topics`` and ``services`` (the
operations themselves), ``protocol`` (an operation's fields, checked), ``frames`` (``publish``
frames, encoded once per message), and the wire formats: JSON text in ``codec``, CBOR and ROS 1
serialization in ``binary``. Each name below is imported from its module when first used, so
that the client, or the defaults, come without the server.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from dronenav.web.bridge.client import BridgeClient
    from dronenav.web.bridge.defaults import DEFAULT_HOST, DEFAULT_PORT
    from dronenav.web.bridge.errors import BridgeError, NoStackError, ProtocolError, RemoteError
    from dronenav.web.bridge.options import BridgeOptions
    from dronenav.web.bridge.rosapi import RosapiNode
    from dronenav.web.bridge.server import RosbridgeServer
    from dronenav.web.bridge.transport import BridgeTransport, BridgeTransportOptions


def __getattr__(name: str) -> Any:
    # Each name is imported from its module when first asked for, so that the bridge's client
    # or its defaults come without the server (asyncio, websockets).
    if name in ("DEFAULT_HOST", "DEFAULT_PORT"):
        from dronenav.web.bridge import defaults

        return getattr(defaults, name)
    if name == "BridgeClient":
        from dronenav.web.bridge import client

        return getattr(client, name)
    if name in ("BridgeError", "NoStackError", "ProtocolError", "RemoteError"):
        from dronenav.web.bridge import errors

        return getattr(errors, name)
    if name == "RosapiNode":
        from dronenav.web.bridge import rosapi

        return getattr(rosapi, name)
    if name == "BridgeOptions":
        from dronenav.web.bridge import options

        return getattr(options, name)
    if name == "RosbridgeServer":
        from dronenav.web.bridge import server

        return getattr(server, name)
    if name in ("BridgeTransport", "BridgeTransportOptions"):
        from dronenav.web.bridge import transport

        return getattr(transport, name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted({*globals(), *__all__})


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
