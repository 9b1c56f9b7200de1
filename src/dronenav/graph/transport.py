"""The one interface between code and whatever carries its messages.

Nodes, the rosbridge server, rosapi and the command-line tools only ever talk to a
:class:`Transport`. The in-process graph (:class:`dronenav.graph.local.LocalGraph`) is one; a
ROS 1 transport over ``rospy`` is another shape of the same interface, so the same code runs on
both. Besides what a node needs (topics, services, timers, parameters, time), a transport
answers what ``rostopic``, ``rosnode``, ``rosservice``, ``rosparam`` and rqt_graph ask: the
graph's nodes, topics with their types, publishers, subscribers and latching, services with
their types and providers, and parameters.
"""

from __future__ import annotations

import abc
import dataclasses
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any, Generic, Self, TypeVar

from dronenav.graph.errors import GraphError, ParameterError, ServiceError, TransportOptionError
from dronenav.graph.names import normalize
from dronenav.graph.params import load_params, param_name
from dronenav.msgs import Message, ServiceType


class Handle(abc.ABC):
    """Something a node registered (publisher, subscription, service, timer) and can withdraw."""

    @abc.abstractmethod
    def close(self) -> None: ...


class PublisherHandle(Handle):
    @abc.abstractmethod
    def publish(self, msg: Message) -> None: ...

    @abc.abstractmethod
    def subscriber_count(self) -> int: ...


@dataclass(frozen=True)
class TopicInfo:
    """A topic as ``rostopic info`` shows it; ``type`` is "" while nothing declared one."""

    name: str
    type: str
    publishers: tuple[str, ...]
    subscribers: tuple[str, ...]
    latched: bool


@dataclass(frozen=True)
class NodeInfo:
    """A node as ``rosnode info`` shows it: the topics and services it uses, by global name."""

    name: str
    publications: tuple[str, ...]
    subscriptions: tuple[str, ...]
    services: tuple[str, ...]


@dataclass(frozen=True)
class ServiceInfo:
    """A service as ``rosservice info`` shows it: its type name and the node providing it."""

    name: str
    type: str
    provider: str


class Transport(abc.ABC):
    """Topics, services, timers, parameters and time, for nodes. All names are global.

    A transport is a context manager: leaving the ``with`` block calls :meth:`close`.
    """

    def close(self) -> None:  # noqa: B027 - optional: not every transport holds something
        """Release what carries the messages (an executor thread, a connection). Closing twice
        is harmless; the base transport holds nothing."""

    def __enter__(self) -> Self:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    @abc.abstractmethod
    def now(self) -> float:
        """Seconds on the graph's clock."""

    def graph_time(self) -> float:
        """Seconds on the graph's clock as the graph itself reads it now, for stamps a user
        asks for (``rostopic pub``'s ``now``). The default is :meth:`now`: a transport on the
        graph's own clock. A transport whose :meth:`now` is a local stand-in for a remote
        graph's clock asks the graph instead, a round trip: not for every tick of a loop."""
        return self.now()

    def sync(self) -> None:  # noqa: B027 - optional, as close()
        """Return once the graph has applied everything this transport sent (advertisements,
        messages, services, parameters), raising what the graph reported failing in it since
        the last ``sync``, or that the graph can no longer be reached. The default has nothing
        to wait for: an in-process transport applies each operation before returning."""

    @abc.abstractmethod
    def register_node(self, name: str, report_error: Callable[[str], None] | None = None) -> None:
        """Join the graph as ``name``; ``report_error`` hears of the node's failing callbacks."""

    @abc.abstractmethod
    def unregister_node(self, name: str) -> None: ...

    @abc.abstractmethod
    def advertise(
        self, node: str, topic: str, msg_type: type[Message], *, latch: bool, queue_size: int
    ) -> PublisherHandle:
        """Publish ``msg_type`` on ``topic`` for ``node``; a latched publisher's last message
        reaches every later subscriber. :class:`TopicTypeError` when the topic carries another
        type."""

    @abc.abstractmethod
    def subscribe(
        self,
        node: str,
        topic: str,
        msg_type: type[Message],
        callback: Callable[[Any], None],
        *,
        queue_size: int,
    ) -> Handle:
        """Call ``callback`` with each message on ``topic``, in publishing order, never inside
        ``publish``. Up to ``queue_size`` messages wait for a busy callback (0: any number); a
        full queue drops its oldest. A raising callback is reported to the node's
        ``report_error`` and the others still get the message."""

    @abc.abstractmethod
    def advertise_service(
        self,
        node: str,
        name: str,
        srv_type: ServiceType,
        handler: Callable[[Any], Message],
        *,
        concurrent: bool = False,
    ) -> Handle:
        """Serve ``name`` with ``handler``. By default a handler runs one at a time with the
        node's callbacks; ``concurrent`` says it may run beside them (it waits for something
        elsewhere, or guards what it shares), so a slow one holds up no callback."""

    @abc.abstractmethod
    def call_service(self, name: str, srv_type: ServiceType | None, request: Message) -> Message:
        """Call a service and return its response; :class:`ServiceError` when it fails."""

    def caller_waits(self, *, commit: bool = False) -> bool:
        """Whether the caller of the service handler running on this thread still waits for
        its answer (False: it gave up, its time ran out). With ``commit`` a True answer also
        promises the caller the answer, even when it comes after the caller's timeout (it then
        waits one more ``service_timeout``): a handler asks so right before it does what it
        cannot take back and what takes a moment (a caller told that its call failed must not
        find it done). The default knows no caller that gives up."""
        return True

    @abc.abstractmethod
    def create_timer(
        self, node: str, period: float, callback: Callable[[], None], *, oneshot: bool = False
    ) -> Handle: ...

    @abc.abstractmethod
    def get_param(self, name: str) -> Any:
        """The value of a global parameter name; KeyError when unset."""

    @abc.abstractmethod
    def set_param(self, name: str, value: Any) -> None: ...

    @abc.abstractmethod
    def has_param(self, name: str) -> bool: ...

    @abc.abstractmethod
    def delete_param(self, name: str) -> None:
        """Remove a parameter (and, for a namespace, everything under it); KeyError when unset."""

    @abc.abstractmethod
    def param_names(self) -> list[str]: ...

    # --- introspection: what rostopic, rosnode, rosservice and rqt_graph show ----------------

    @abc.abstractmethod
    def node_names(self) -> list[str]:
        """Global names of the nodes on the graph, sorted."""

    @abc.abstractmethod
    def node_info(self, name: str) -> NodeInfo:
        """One node's topics and services; :class:`GraphError` naming the known nodes when
        there is no such node."""

    @abc.abstractmethod
    def topic_infos(self) -> list[TopicInfo]:
        """Every topic that has a publisher or a subscriber, sorted by name."""

    def topic_info(self, name: str) -> TopicInfo:
        """One topic; :class:`GraphError` naming the known topics when there is no such topic."""
        wanted = normalize(name)
        infos = self.topic_infos()
        for info in infos:
            if info.name == wanted:
                return info
        known = ", ".join(t.name for t in infos) or "none"
        raise GraphError(f"unknown topic {name}; topics: {known}")

    def topic_types(self) -> dict[str, str]:
        """Topic name -> message type name ("" while nothing declared one), sorted by name:
        the topics of :meth:`topic_infos` without asking who publishes and subscribes them."""
        return {t.name: t.type for t in self.topic_infos()}

    @abc.abstractmethod
    def service_infos(self) -> list[ServiceInfo]:
        """Every service offered on the graph, sorted by name."""

    def service_info(self, name: str) -> ServiceInfo:
        """One service; :class:`ServiceError` naming the known services when there is none."""
        wanted = normalize(name)
        infos = self.service_infos()
        for info in infos:
            if info.name == wanted:
                return info
        known = ", ".join(s.name for s in infos) or "none"
        raise ServiceError(f"no service {name}; services: {known}")

    def service_names(self) -> list[str]:
        """Names of the services offered on the graph, sorted: :meth:`service_infos` without
        asking each service's type and provider."""
        return [s.name for s in self.service_infos()]

    def service_types(self) -> dict[str, str]:
        """Service name -> service type name."""
        return {s.name: s.type for s in self.service_infos()}

    @abc.abstractmethod
    def latched_message(self, topic: str) -> Message | None:
        """The last message a latched publisher sent on ``topic``, if any (what a new
        subscriber receives at once)."""


OptionsT = TypeVar("OptionsT")


@dataclass(frozen=True)
class TransportFactory(Generic[OptionsT]):
    """How to open one kind of transport.

    ``options`` is a frozen dataclass whose fields are the options ``open_transport`` takes
    (typed, with defaults; ``__post_init__`` may refuse values out of range with ValueError);
    ``open`` turns validated options into an open transport.
    """

    options: type[OptionsT]
    open: Callable[[OptionsT], Transport]
    summary: str

    def __post_init__(self) -> None:
        if not dataclasses.is_dataclass(self.options):
            raise TypeError(f"transport options must be a dataclass, got {self.options!r}")

    def option_names(self) -> list[str]:
        return sorted(param_name(f) for f in dataclasses.fields(self.options))  # type: ignore[arg-type]

    def parse(self, name: str, values: Mapping[str, Any]) -> OptionsT:
        """The options for transport ``name`` from ``values``; :class:`TransportOptionError`
        naming the transport, the option and the value when one is unknown or wrong."""
        known = self.option_names()
        unknown = sorted(set(values) - set(known))
        if unknown:
            raise TransportOptionError(
                f"transport {name} has no option {', '.join(unknown)}; "
                f"options: {', '.join(known) or 'none'}"
            )
        try:
            return load_params(self.options, values, f"transport {name}")
        except ParameterError as exc:
            raise TransportOptionError(str(exc)) from None
