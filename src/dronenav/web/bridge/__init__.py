"""The rosbridge v2 endpoint (:class:`RosbridgeServer`), the client's wire that speaks it
(:class:`BridgeClient`, which the ``rosbridge`` transport in ``transport`` builds on), and the
``/rosapi`` node beside the endpoint (:class:`RosapiNode`).

The server's parts, each a module: ``server`` (starting and stopping, the event loop thread),
``options`` (its tuning and each connection's limits), ``connection`` (one client: sending
through its bounded ``outbox``, status messages, applying its operations in order),
``operations`` (which operation is applied by what), ``topics`` and ``services`` (the
operations themselves), ``protocol`` (an operation's fields, checked), ``frames`` (``publish``
frames, encoded once per message), and the wire formats: JSON text in ``codec``, CBOR and ROS 1
serialization in ``binary``.
"""

from dronenav.web.bridge.client import BridgeClient
from dronenav.web.bridge.errors import BridgeError, NoStackError, ProtocolError, RemoteError
from dronenav.web.bridge.options import BridgeOptions
from dronenav.web.bridge.protocol import DEFAULT_HOST, DEFAULT_PORT
from dronenav.web.bridge.rosapi import RosapiNode
from dronenav.web.bridge.server import RosbridgeServer
from dronenav.web.bridge.transport import BridgeTransport, BridgeTransportOptions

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
