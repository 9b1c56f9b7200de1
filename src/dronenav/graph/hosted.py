"""What a transport to another process's graph keeps of the nodes this process hosts on it.

A remote transport (rosbridge, ROS 1) carries messages to a graph elsewhere, but the nodes
registered on it live here: their error reporters, their publishers and subscriptions per
topic (with the topic's one message type and the last latched message), their services and
timers. :class:`HostedTransport` keeps those tables and runs this process's executor: one
thread that runs subscription callbacks (in arrival order, each subscription queueing at most
``queue_size`` messages and dropping its oldest) and timers (in time order, on the monotonic
clock unless a transport says otherwise), one at a time, reporting what raises to the node's
reporter. A transport adds only its wire: how to declare, send, withdraw and ask the graph.

The in-process graph shares the pieces that are the same rule everywhere: :class:`Subscription`
(the drop-oldest queue), :class:`Timer`, :func:`check_publish`, :func:`check_period`,
:func:`wrong_type`, :func:`answer` (running a service's handler) and :func:`node_info`.
"""

from __future__ import annotations

import abc
import heapq
import itertools
import logging
import threading
import time
import traceback
from collections import deque
from collections.abc import Callable, Collection, Iterable, Mapping, Sequence
from contextlib import AbstractContextManager
from dataclasses import dataclass, field
from functools import partial
from typing import Any, Generic, Protocol, Self, TypeVar

from dronenav.graph.errors import GraphError, ServiceError, TopicTypeError
from dronenav.graph.names import check_name, normalize
from dronenav.graph.transport import Handle, NodeInfo, PublisherHandle, Transport
from dronenav.msgs import Message, MessageError, ServiceType, get_service_type

ErrorReporter = Callable[[str], None]
Callback = Callable[[Any], None]  # a subscription's: called with each message
POLL = 0.1  # seconds the executor waits before looking whether the transport closed


def wrong_type(topic: str, carried: str, wanted: type[Message]) -> TopicTypeError:
    """The error for declaring ``topic`` with ``wanted`` when it carries type ``carried``."""
    return TopicTypeError(f"topic {topic} carries {carried}, not {wanted._type}")


def check_publish(
    closed: bool, node: str, topic: str, expected: type[Message] | None, msg: Message
) -> None:
    """Refuse publishing ``msg`` on a closed publisher, or on a topic of another type."""
    if closed:
        raise GraphError(f"publisher of {node} on {topic} is closed")
    if expected is not None and not isinstance(msg, expected):
        raise TopicTypeError(
            f"{node} published a {type(msg).__name__} on {topic}, which carries {expected._type}"
        )


def check_period(period: float) -> None:
    """Refuse a timer period (seconds) that is not positive and finite."""
    if not (period > 0 and period < float("inf")):
        raise GraphError(f"timer period must be positive seconds, got {period!r}")


def service_request(
    name: str,
    offered: str,
    known: Callable[[], Iterable[str]],
    srv_type: ServiceType | None,
    request: Message | None,
) -> tuple[ServiceType, Message]:
    """The service type and request for calling ``name``, whose provider offers the type
    named ``offered`` ("" when no one provides it; then ``known()`` names the services):
    :class:`ServiceError` when the call cannot be made."""
    if not offered:
        raise ServiceError(f"no service {name}; services: {', '.join(sorted(known())) or 'none'}")
    if srv_type is not None and srv_type.name != offered:
        raise ServiceError(f"service {name} is a {offered}, not {srv_type.name}")
    try:
        srv = srv_type or get_service_type(offered)
    except MessageError as exc:
        raise ServiceError(f"service {name}: {exc}") from None
    if request is None:
        request = srv.request()
    if not isinstance(request, srv.request):
        raise ServiceError(
            f"service {name} takes a {srv.request._type}, not a {type(request).__name__}"
        )
    return srv, request


class HandlerError(ServiceError):
    """A service's handler raised (the handler's exception is the cause)."""


class _Provided(Protocol):
    @property
    def node(self) -> str: ...
    @property
    def name(self) -> str: ...
    @property
    def srv_type(self) -> ServiceType: ...
    @property
    def handler(self) -> Callable[[Any], Message]: ...


def answer(
    srv: _Provided, request: Message, report: Callable[[str, str, BaseException], None]
) -> Message:
    """``srv``'s handler's response to ``request``. :class:`HandlerError` when the handler
    raises (first reported as ``report(node, where, exc)``), :class:`ServiceError` when it
    answers another type."""
    try:
        response = srv.handler(request)
    except Exception as exc:
        report(srv.node, f"service {srv.name} failed", exc)
        raise HandlerError(f"{type(exc).__name__}: {exc}") from exc
    if not isinstance(response, srv.srv_type.response):
        raise ServiceError(
            f"service {srv.name} answered a {type(response).__name__}, "
            f"not a {srv.srv_type.response._type}"
        )
    return response


class _Endpoint(Protocol):
    @property
    def node(self) -> str: ...


class _Table(Protocol):
    @property
    def name(self) -> str: ...
    @property
    def publishers(self) -> Sequence[_Endpoint]: ...
    @property
    def subscriptions(self) -> Sequence[_Endpoint]: ...


def node_info(name: str, topics: Iterable[_Table], services: Mapping[str, _Endpoint]) -> NodeInfo:
    """What node ``name`` uses among ``topics`` and ``services`` (service name -> provider)."""
    topics = list(topics)
    return NodeInfo(
        name=name,
        publications=tuple(
            sorted(t.name for t in topics if any(p.node == name for p in t.publishers))
        ),
        subscriptions=tuple(
            sorted(t.name for t in topics if any(s.node == name for s in t.subscriptions))
        ),
        services=tuple(sorted(n for n, s in services.items() if s.node == name)),
    )


class _Named(Protocol):
    @property
    def name(self) -> str: ...


TopicT = TypeVar("TopicT", bound=_Named)


class Subscription(Handle, Generic[TopicT]):
    """A node's callback on a topic, with the messages waiting for it: up to ``queue_size``
    (0: any number), a full queue dropping its oldest, as ROS queues do."""

    def __init__(
        self,
        close: Callable[[Self], None],
        node: str,
        topic: TopicT,
        callback: Callable[[Any], None],
        queue_size: int,
    ) -> None:
        self._close: Callable[[Any], None] = close  # typed by the constructor's Self
        self.node, self.topic, self.callback = node, topic, callback
        self.queue: deque[Message] = deque(maxlen=queue_size if queue_size > 0 else None)
        self.closed = False

    def close(self) -> None:
        self._close(self)


@dataclass(eq=False)
class Timer(Handle):
    """A node's timer: ``callback`` every ``period`` seconds (once, when ``oneshot``)."""

    lock: AbstractContextManager[Any]
    """Held by the executor while a callback runs: closing waits for one under way, and no
    callback follows."""
    node: str
    period: float
    callback: Callable[[], None]
    oneshot: bool
    cancelled: bool = False

    def close(self) -> None:
        with self.lock:
            self.cancelled = True


@dataclass(eq=False)
class HostedNode:
    name: str
    report_error: ErrorReporter | None
    handles: list[Handle] = field(default_factory=list)


@dataclass(eq=False)
class HostedTopic:
    name: str
    msg_type: type[Message]
    publishers: list[HostedPublisher] = field(default_factory=list)
    subscriptions: list[HostedSubscription] = field(default_factory=list)
    latched: Message | None = None  # the last message a local latched publisher sent

    def in_use(self) -> bool:
        return bool(self.publishers or self.subscriptions)


HostedSubscription = Subscription[HostedTopic]


class HostedPublisher(PublisherHandle):
    """A hosted node's publisher; a transport's own kind adds :meth:`publish` on its wire."""

    def __init__(self, owner: HostedTransport, node: str, topic: HostedTopic, latch: bool) -> None:
        self._owner, self.node, self.topic, self.latch = owner, node, topic, latch
        self.closed = False

    def _check(self, msg: Message) -> bool:
        """Whether to send ``msg``: False when the transport is stopping and has closed this
        publisher under a callback still in flight (its message has nowhere to go, and that is
        no fault of the node's); refused as :func:`check_publish` says otherwise."""
        if self.closed and self._owner.stopping:
            return False
        check_publish(self.closed, self.node, self.topic.name, self.topic.msg_type, msg)
        return True

    def subscriber_count(self) -> int:
        return self._owner._subscriber_count(self.topic)

    def close(self) -> None:
        self._owner._close_publisher(self)


@dataclass(eq=False)
class HostedService(Handle):
    owner: HostedTransport
    node: str
    name: str
    srv_type: ServiceType
    handler: Callable[[Any], Message]
    closed: bool = False

    def close(self) -> None:
        self.owner._close_service(self)


class HostedTransport(Transport):
    """A transport whose nodes live in this process and whose graph lives elsewhere.

    It keeps the hosted nodes, topics, services and timers under ``_lock`` (never held while
    waiting on the wire) and runs :meth:`_execute`, which a transport starts on a thread of
    its own; ``_running`` is held while a callback runs. A transport names the nodes the
    graph knows (:meth:`_remote_nodes`), a topic's type there (:meth:`_remote_topic_type`),
    how many subscribe to a topic, and how its handles close on its wire.
    """

    def __init__(self, log: logging.Logger) -> None:
        self._log = log
        self._epoch = time.time() - time.monotonic()
        self._lock = threading.RLock()  # the tables below; never held while waiting
        self._wake = threading.Condition(self._lock)
        self._running = threading.RLock()  # held by the executor while a callback runs
        self._nodes: dict[str, HostedNode] = {}
        self._topics: dict[str, HostedTopic] = {}
        self._services: dict[str, HostedService] = {}
        self._ready: deque[HostedSubscription] = deque()
        self._timers: list[tuple[float, int, Timer]] = []
        self._seq = itertools.count(1)
        self._closing = False
        self._close_begun = False  # set first thing in a transport's close()

    @property
    def stopping(self) -> bool:
        """Whether this transport is shutting down (from the start of :meth:`close`)."""
        with self._lock:
            return self._closing or self._close_begun

    # --- what a transport adds ----------------------------------------------------------------

    @abc.abstractmethod
    def _remote_nodes(self) -> Collection[str]:
        """The names of the nodes the graph knows."""

    def _runs_elsewhere(self, name: str) -> bool:
        """Whether the graph knows a node ``name`` (global) that this process does not host."""
        return name in self._remote_nodes()

    @abc.abstractmethod
    def _remote_topic_type(self, topic: str) -> str:
        """The type the graph knows ``topic`` to carry; "" when none."""

    @abc.abstractmethod
    def _advertise(
        self, node: str, name: str, msg_type: type[Message], latch: bool, queue_size: int
    ) -> PublisherHandle:
        """:meth:`advertise` on the wire, with the names global and the type checked."""

    @abc.abstractmethod
    def _subscribe(
        self, node: str, name: str, msg_type: type[Message], callback: Callback, queue_size: int
    ) -> Handle:
        """:meth:`subscribe` on the wire, with the names global and the type checked."""

    @abc.abstractmethod
    def _remote_provider(self, name: str) -> str:
        """The node the graph knows to provide service ``name``; "" when none."""

    @abc.abstractmethod
    def _offer(
        self, node: str, name: str, srv_type: ServiceType, handler: Callable[[Any], Message]
    ) -> Handle:
        """:meth:`advertise_service` on the wire, once no one provides ``name`` (global)."""

    @abc.abstractmethod
    def _subscriber_count(self, topic: HostedTopic) -> int: ...

    @abc.abstractmethod
    def _close_publisher(self, pub: HostedPublisher) -> None: ...

    @abc.abstractmethod
    def _close_service(self, srv: HostedService) -> None: ...

    # --- time ---------------------------------------------------------------------------------

    def now(self) -> float:
        """Epoch seconds, advancing with this process's monotonic clock."""
        return self._epoch + time.monotonic()

    def _wait_for(self, due: float) -> float:
        """Wall seconds the executor may sleep before a timer due at ``due`` (clock seconds)."""
        return due - self.now()

    # --- nodes --------------------------------------------------------------------------------

    def register_node(self, name: str, report_error: ErrorReporter | None = None) -> None:
        check_name(name)
        name = normalize(name)
        with self._lock:
            taken = name in self._nodes
        if taken or self._runs_elsewhere(name):
            raise GraphError(f"a node named {name} is already running")
        with self._lock:
            self._nodes[name] = HostedNode(name, report_error)

    def unregister_node(self, name: str) -> None:
        with self._lock:
            node = self._nodes.pop(normalize(name), None)
        for handle in list(node.handles) if node else []:
            handle.close()

    def _keep(self, node: str, handle: Handle) -> None:
        local = self._nodes.get(node)
        if local is not None:
            local.handles.append(handle)

    def _forget(self, node: str, handle: Handle) -> None:
        local = self._nodes.get(node)
        if local is not None and handle in local.handles:
            local.handles.remove(handle)

    def _local_node_info(self, name: str) -> NodeInfo | None:
        """What a hosted node ``name`` (global) uses; None when this process hosts no such."""
        with self._lock:
            if name not in self._nodes:
                return None
            return node_info(name, self._topics.values(), self._services)

    # --- topics -------------------------------------------------------------------------------

    def advertise(
        self,
        node: str,
        topic: str,
        msg_type: type[Message],
        *,
        latch: bool = False,
        queue_size: int = 10,
    ) -> PublisherHandle:
        name, node = self._declare(node, topic, msg_type)
        return self._advertise(node, name, msg_type, latch, queue_size)

    def subscribe(
        self,
        node: str,
        topic: str,
        msg_type: type[Message],
        callback: Callable[[Any], None],
        *,
        queue_size: int = 10,
    ) -> Handle:
        name, node = self._declare(node, topic, msg_type)
        return self._subscribe(node, name, msg_type, callback, queue_size)

    def _declare(self, node: str, topic: str, msg_type: type[Message]) -> tuple[str, str]:
        """The global names of ``node`` and ``topic``, once ``topic`` may carry ``msg_type``
        (:class:`TopicTypeError` when this process or the graph knows it carries another)."""
        check_name(topic)
        name, node = normalize(topic), normalize(node)
        with self._lock:
            known = self._topics.get(name)
        carried = known.msg_type._type if known is not None else self._remote_topic_type(name)
        if carried and carried != msg_type._type:
            raise wrong_type(name, carried, msg_type)
        return name, node

    def _topic(self, name: str, msg_type: type[Message]) -> HostedTopic:
        """The topic ``name`` (under ``_lock``), added when new."""
        topic = self._topics.get(name)
        if topic is None:
            topic = self._topics[name] = HostedTopic(name, msg_type)
        elif topic.msg_type is not msg_type:  # another thread declared it meanwhile
            raise wrong_type(name, topic.msg_type._type, msg_type)
        return topic

    def _host(self, handle: HostedPublisher | HostedSubscription) -> None:
        """Add a new publisher or subscription to its topic and its node (under ``_lock``)."""
        if isinstance(handle, HostedPublisher):
            handle.topic.publishers.append(handle)
        else:
            handle.topic.subscriptions.append(handle)
        self._keep(handle.node, handle)

    def _release_publisher(self, pub: HostedPublisher) -> bool:
        """Mark ``pub`` closed and drop it from the tables (under ``_lock``); whether it was
        its topic's last publisher."""
        pub.closed = True
        topic = pub.topic
        topic.publishers.remove(pub)
        self._forget(pub.node, pub)
        last = not topic.publishers
        if last:
            topic.latched = None
        self._drop_unused(topic)
        return last

    def _release_subscription(self, sub: HostedSubscription) -> bool:
        """Mark ``sub`` closed, drop its queue and it from the tables (under ``_running`` and
        ``_lock``); whether it was its topic's last subscription."""
        sub.closed = True
        sub.queue.clear()
        topic = sub.topic
        topic.subscriptions.remove(sub)
        self._forget(sub.node, sub)
        self._drop_unused(topic)
        return not topic.subscriptions

    def _drop_unused(self, topic: HostedTopic) -> None:
        if not topic.in_use() and self._topics.get(topic.name) is topic:
            del self._topics[topic.name]

    def latched_message(self, topic: str) -> Message | None:
        """The last message one of this process's latched publishers sent on ``topic``."""
        with self._lock:
            known = self._topics.get(normalize(topic))
            return known.latched if known is not None else None

    # --- services -----------------------------------------------------------------------------

    def advertise_service(
        self,
        node: str,
        name: str,
        srv_type: ServiceType,
        handler: Callable[[Any], Message],
        *,
        concurrent: bool = False,
    ) -> Handle:
        # A hosted service's handler runs on the transport's own thread for each call, never
        # on the executor, so ``concurrent`` changes nothing here.
        check_name(name)
        name, node = normalize(name), normalize(node)
        provider = self._provider(name)
        if provider:
            raise GraphError(f"service {name} is already provided by {provider}")
        return self._offer(node, name, srv_type, handler)

    def _provider(self, name: str) -> str:
        """The node providing service ``name`` (global): a hosted one, or else the one the
        graph knows; "" when none."""
        with self._lock:
            mine = self._services.get(name)
        return mine.node if mine is not None else self._remote_provider(name)

    def _host_service(self, srv: HostedService) -> None:
        """Add a new service to the tables and its node."""
        with self._lock:
            self._services[srv.name] = srv
            self._keep(srv.node, srv)

    def _release_service(self, srv: HostedService) -> None:
        """Mark ``srv`` closed and drop it from the tables (under ``_lock``)."""
        srv.closed = True
        if self._services.get(srv.name) is srv:
            del self._services[srv.name]
        self._forget(srv.node, srv)

    # --- timers -------------------------------------------------------------------------------

    def create_timer(
        self, node: str, period: float, callback: Callable[[], None], *, oneshot: bool = False
    ) -> Handle:
        check_period(period)
        node = normalize(node)
        with self._lock:
            timer = Timer(self._running, node, period, callback, oneshot)
            heapq.heappush(self._timers, (self.now() + period, next(self._seq), timer))
            self._keep(node, timer)
            self._wake.notify_all()
        return timer

    # --- the executor: subscription callbacks and timers --------------------------------------

    def _enqueue(self, sub: HostedSubscription, msg: Message) -> None:
        """Queue ``msg`` for ``sub``'s callback (under ``_lock``)."""
        sub.queue.append(msg)  # a full deque drops its oldest message, as ROS queues do
        self._ready.append(sub)
        self._wake.notify_all()

    def _stop_executor(self) -> bool:
        """Tell the executor to end; False when it was told already."""
        with self._lock:
            if self._closing:
                return False
            self._closing = True
            self._wake.notify_all()
            return True

    def _execute(self) -> None:
        """The executor thread: until the transport closes, run what is ready or due."""
        while True:
            with self._lock:
                if self._closing:
                    return
                due = self._next_due()
                if not self._ready and (due is None or due > self.now()):
                    wait = POLL if due is None else min(POLL, self._wait_for(due))
                    self._wake.wait(timeout=max(wait, 0.0))
                    continue
            with self._running:
                self._run_one()

    def _next_due(self) -> float | None:
        while self._timers and self._timers[0][2].cancelled:
            heapq.heappop(self._timers)
        return self._timers[0][0] if self._timers else None

    def _run_one(self) -> None:
        """Deliver one message, or else fire the timer that is due (holding ``_running``)."""
        with self._lock:
            if self._ready:
                sub = self._ready.popleft()
                if sub.closed or not sub.queue:
                    return
                work: Callable[[], None] = partial(sub.callback, sub.queue.popleft())
                node, where = sub.node, f"callback on {sub.topic.name} raised"
            else:
                due = self._next_due()
                if due is None or due > self.now():
                    return
                _, _, timer = heapq.heappop(self._timers)
                if not timer.oneshot:  # after a stall, skip the missed ticks
                    following = max(due + timer.period, self.now())
                    heapq.heappush(self._timers, (following, next(self._seq), timer))
                work, node, where = timer.callback, timer.node, "timer callback raised"
        try:
            work()
        except Exception as exc:
            self._report(node, where, exc)

    def _report(self, node: str, where: str, exc: BaseException) -> None:
        """Log what raised in ``node`` and tell the node's reporter."""
        text = f"{where}: {type(exc).__name__}: {exc}"
        self._log.error("[%s] %s\n%s", node, text, "".join(traceback.format_exception(exc)))
        with self._lock:
            local = self._nodes.get(node)
        if local is not None and local.report_error is not None:
            try:
                local.report_error(text)
            except Exception:  # a failing reporter must not take the executor down
                self._log.exception("[%s] could not report an error", node)
