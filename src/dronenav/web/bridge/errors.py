"""Errors of the rosbridge endpoint and of its clients."""

from dronenav.errors import DronenavError


class BridgeError(DronenavError):
    """The rosbridge server could not start, or a request to it failed (the message says why)."""


class NoStackError(BridgeError):
    """Nothing answers rosbridge on the given host and port."""


class RemoteError(BridgeError):
    """The server answered a request with an error (a status message or a failed service)."""


class ProtocolError(DronenavError, ValueError):
    """A client's operation that is malformed or names something that cannot be used."""
