"""The topic graph: nodes, topics, services, timers, parameters and one clock.

``LocalGraph`` runs everything in one process; nodes see it only through the small
:class:`Transport` interface, so the same node code can run over another transport.
"""

from dronenav.graph.clock import Clock, ClockMode
from dronenav.graph.errors import GraphError, ParameterError, ServiceError, TopicTypeError
from dronenav.graph.local import LocalGraph
from dronenav.graph.names import resolve
from dronenav.graph.node import Node, NodeLogger
from dronenav.graph.params import ParameterServer, load_params
from dronenav.graph.transport import (
    Handle,
    NodeInfo,
    PublisherHandle,
    ServiceInfo,
    TopicInfo,
    Transport,
)

__all__ = [
    "Clock",
    "ClockMode",
    "GraphError",
    "Handle",
    "LocalGraph",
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
    "load_params",
    "resolve",
]
