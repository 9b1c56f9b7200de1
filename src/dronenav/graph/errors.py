"""Errors of the topic graph."""

from dronenav.errors import DronenavError


class GraphError(DronenavError):
    """A misuse of topics, services or names: the message names the topic or service."""


class TopicTypeError(GraphError, TypeError):
    """A topic used with two different message types."""


class ServiceError(GraphError):
    """A service that does not exist, or whose handler failed."""


class ParameterError(DronenavError, ValueError):
    """A parameter that is missing, of the wrong type, or out of range."""


class TransportError(GraphError):
    """A transport that cannot be opened: unknown name, bad option, or a broken plug-in."""


class UnknownTransportError(TransportError, LookupError):
    """A transport name nothing registered; the message lists the registered names."""


class TransportOptionError(TransportError, ValueError):
    """An option a transport does not take, or a value of the wrong type or range."""
