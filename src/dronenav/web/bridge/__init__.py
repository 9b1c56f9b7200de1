"""The rosbridge v2 endpoint (:class:`RosbridgeServer`) and the client's wire
(:class:`BridgeClient`) that speaks it, with the ``/rosapi`` node they rely on.

The wire formats live beside them: JSON text in :mod:`~dronenav.web.bridge.codec`, CBOR and ROS 1
serialization in :mod:`~dronenav.web.bridge.binary`.
"""

from dronenav.web.bridge.client import DEFAULT_HOST, BridgeClient
from dronenav.web.bridge.errors import BridgeError, NoStackError, RemoteError
from dronenav.web.bridge.rosapi import RosapiNode
from dronenav.web.bridge.server import DEFAULT_PORT, BridgeOptions, ProtocolError, RosbridgeServer

__all__ = [
    "DEFAULT_HOST",
    "DEFAULT_PORT",
    "BridgeClient",
    "BridgeError",
    "BridgeOptions",
    "NoStackError",
    "ProtocolError",
    "RemoteError",
    "RosapiNode",
    "RosbridgeServer",
]
