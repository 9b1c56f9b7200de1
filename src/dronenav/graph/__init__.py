"""The topic graph: nodes, topics, services, timers, parameters and one clock.

``LocalGraph`` runs everything in one process; nodes see it only through the small
:class:`Transport` interface, so the same node code can run over another transport. Transports
are opened by name (:func:`open_transport`, :func:`transport_names`); other distributions add
theirs through the entry-point group ``dronenav.transports``.
"""

from dronenav.graph.clock import Clock, ClockMode
from dronenav.graph.errors import (
    GraphError,
    ParameterError,
    ServiceError,
    TopicTypeError,
    TransportError,
    TransportOptionError,
    UnknownTransportError,
)
from dronenav.graph.local import DEFAULT_SERVICE_TIMEOUT, LocalGraph, LocalOptions
from dronenav.graph.names import resolve
from dronenav.graph.node import Node, NodeLogger
from dronenav.graph.params import ParameterServer, load_params
from dronenav.graph.registry import (
    ENTRY_POINT_GROUP,
    TransportRegistry,
    get_transport_factory,
    open_transport,
    transport_names,
)
from dronenav.graph.transport import (
    Handle,
    NodeInfo,
    PublisherHandle,
    ServiceInfo,
    TopicInfo,
    Transport,
    TransportFactory,
)

__all__ = [
    "DEFAULT_SERVICE_TIMEOUT",
    "ENTRY_POINT_GROUP",
    "Clock",
    "ClockMode",
    "GraphError",
    "Handle",
    "LocalGraph",
    "LocalOptions",
    "Node",
    "NodeInfo",
    "NodeLogger",
    "ParameterError",
    "ParameterServer",
    "PublisherHandle",
    "ServiceError",
    "ServiceInfo",
    "TopicInfo",
    "TopicTypeError",
    "Transport",
    "TransportError",
    "TransportFactory",
    "TransportOptionError",
    "TransportRegistry",
    "UnknownTransportError",
    "get_transport_factory",
    "load_params",
    "open_transport",
    "resolve",
    "transport_names",
]
