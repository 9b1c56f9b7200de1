"""The in-process graph: topics, services, timers and parameters in one process, one executor.

Every callback runs on the executor (the thread that calls :meth:`LocalGraph.spin`), one at a
time, in the order messages were published; timers fire in time order. With a simulated clock the
executor jumps from one timer to the next, so a one-minute flight takes as long as its callbacks
take to compute, and two runs of the same inputs give the same result. Other threads (a bridge,
a test) may publish, subscribe and call services at any time: a lock serialises them with the
executor.

A service's handler runs on a thread of its own, and the caller waits at most
``service_timeout`` seconds for it: a handler that never answers fails its call, and never
holds up the executor. A handler runs one at a time with the callbacks (under the lock) unless
its service was advertised ``concurrent``: then it runs beside them, so one that waits (for a
bridge client's answer, for a map file to load) stops neither the clock nor the nodes. A call
made with the lock held (from a callback or a handler) runs its handler at once, in the caller.
"""

from __future__ import annotations

import heapq
import itertools
import logging
import threading
import traceback
from collections import deque
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

from dronenav.graph.clock import Clock, ClockMode
from dronenav.graph.errors import GraphError, ParameterError, ServiceError
from dronenav.graph.hosted import (
    ErrorReporter,
    HandlerError,
    Subscription,
    Timer,
    answer,
    check_period,
    check_publish,
    node_info,
    wrong_type,
)
from dronenav.graph.names import check_name, normalize
from dronenav.graph.params import ParameterServer
from dronenav.graph.transport import (
    Handle,
    NodeInfo,
    PublisherHandle,
    ServiceInfo,
    TopicInfo,
    Transport,
    TransportFactory,
)
from dronenav.msgs import Message, ServiceType

_log = logging.getLogger("dronenav.graph")

#: Seconds a service call waits for its handler by default.
DEFAULT_SERVICE_TIMEOUT = 5.0
#: Service calls whose handlers may run at once; a further call waits for one to end.
MAX_CALLS_IN_FLIGHT = 32


@dataclass(eq=False)
class _Topic:
    name: str
    msg_type: type[Message] | None = None
    publishers: list[_Publisher] = field(default_factory=list)
    subscriptions: list[_Subscription] = field(default_factory=list)

    def check_type(self, msg_type: type[Message]) -> None:
        if self.msg_type is not None and self.msg_type is not msg_type:
            raise wrong_type(self.name, self.msg_type._type, msg_type)
        self.msg_type = msg_type

    def in_use(self) -> bool:
        return bool(self.publishers or self.subscriptions)


class _Publisher(PublisherHandle):
    def __init__(self, graph: LocalGraph, node: str, topic: _Topic, latch: bool) -> None:
        self._graph, self.node, self.topic, self.latch = graph, node, topic, latch
        self.last: Message | None = None
        self.closed = False

    def publish(self, msg: Message) -> None:
        self._graph._publish(self, msg)

    def subscriber_count(self) -> int:
        with self._graph._lock:
            return len(self.topic.subscriptions)

    def close(self) -> None:
        self._graph._close_publisher(self)


_Subscription = Subscription[_Topic]


@dataclass(eq=False)
class _Service(Handle):
    graph: LocalGraph
    node: str
    name: str
    srv_type: ServiceType
    handler: Callable[[Any], Message]
    concurrent: bool

    def close(self) -> None:
        with self.graph._lock:
            if self.graph._services.get(self.name) is self:
                del self.graph._services[self.name]


class LocalGraph(Transport):
    """Topics and services between nodes of one process, run by one executor."""

    def __init__(
        self, clock: Clock | None = None, *, service_timeout: float = DEFAULT_SERVICE_TIMEOUT
    ) -> None:
        check_service_timeout(service_timeout)
        self.clock = clock or Clock(ClockMode.SIM)
        self.service_timeout = service_timeout
        """Seconds a service call waits for its handler before it fails."""
        self._calls = threading.BoundedSemaphore(MAX_CALLS_IN_FLIGHT)
        self.params = ParameterServer()
        self._lock = threading.RLock()
        self._wake = threading.Condition(self._lock)
        self._topics: dict[str, _Topic] = {}
        self._services: dict[str, _Service] = {}
        self._nodes: dict[str, ErrorReporter | None] = {}
        self._ready: deque[_Subscription] = deque()
        self._timers: list[tuple[float, int, Timer]] = []
        self._seq = itertools.count()
        self._stop = False
        self._thread: threading.Thread | None = None

    # --- nodes ------------------------------------------------------------------------------

    def now(self) -> float:
        return self.clock.now()

    def register_node(self, name: str, report_error: ErrorReporter | None = None) -> None:
        check_name(name)
        name = normalize(name)
        with self._lock:
            if name in self._nodes:
                raise GraphError(f"a node named {name} is already running")
            self._nodes[name] = report_error

    def unregister_node(self, name: str) -> None:
        name = normalize(name)
        with self._lock:
            self._nodes.pop(name, None)
            for topic in list(self._topics.values()):
                for pub in [p for p in topic.publishers if p.node == name]:
                    self._close_publisher(pub)
                for sub in [s for s in topic.subscriptions if s.node == name]:
                    self._close_subscription(sub)
            for srv in [s for s in self._services.values() if s.node == name]:
                srv.close()
            for _, _, timer in self._timers:
                if timer.node == name:
                    timer.cancelled = True

    # --- topics -----------------------------------------------------------------------------

    def _topic(self, name: str) -> _Topic:
        check_name(name)
        name = normalize(name)
        topic = self._topics.get(name)
        if topic is None:
            topic = self._topics[name] = _Topic(name)
        return topic

    def advertise(
        self,
        node: str,
        topic: str,
        msg_type: type[Message],
        *,
        latch: bool = False,
        queue_size: int = 10,
    ) -> PublisherHandle:
        with self._lock:
            t = self._topic(topic)
            t.check_type(msg_type)
            pub = _Publisher(self, normalize(node), t, latch)
            t.publishers.append(pub)
            return pub

    def subscribe(
        self,
        node: str,
        topic: str,
        msg_type: type[Message],
        callback: Callable[[Any], None],
        *,
        queue_size: int = 10,
    ) -> Handle:
        with self._lock:
            t = self._topic(topic)
            t.check_type(msg_type)
            sub = _Subscription(self._close_subscription, normalize(node), t, callback, queue_size)
            t.subscriptions.append(sub)
            for pub in t.publishers:
                if pub.latch and pub.last is not None:
                    self._enqueue(sub, pub.last)
            return sub

    def _publish(self, pub: _Publisher, msg: Message) -> None:
        with self._lock:
            check_publish(pub.closed, pub.node, pub.topic.name, pub.topic.msg_type, msg)
            if pub.latch:
                pub.last = msg
            for sub in pub.topic.subscriptions:
                self._enqueue(sub, msg)

    def _enqueue(self, sub: _Subscription, msg: Message) -> None:
        sub.queue.append(msg)  # a full deque drops its oldest message, as ROS queues do
        self._ready.append(sub)
        self._wake.notify_all()

    def _close_publisher(self, pub: _Publisher) -> None:
        with self._lock:
            pub.closed = True
            if pub in pub.topic.publishers:
                pub.topic.publishers.remove(pub)
            self._forget_unused(pub.topic)

    def _close_subscription(self, sub: _Subscription) -> None:
        with self._lock:
            sub.closed = True
            sub.queue.clear()
            if sub in sub.topic.subscriptions:
                sub.topic.subscriptions.remove(sub)
            self._forget_unused(sub.topic)

    def _forget_unused(self, topic: _Topic) -> None:
        if not topic.in_use() and self._topics.get(topic.name) is topic:
            del self._topics[topic.name]

    # --- services ---------------------------------------------------------------------------

    def advertise_service(
        self,
        node: str,
        name: str,
        srv_type: ServiceType,
        handler: Callable[[Any], Message],
        *,
        concurrent: bool = False,
    ) -> Handle:
        check_name(name)
        name = normalize(name)
        with self._lock:
            if name in self._services:
                raise GraphError(
                    f"service {name} is already provided by {self._services[name].node}"
                )
            srv = _Service(self, normalize(node), name, srv_type, handler, concurrent)
            self._services[name] = srv
            return srv

    def call_service(
        self, name: str, srv_type: ServiceType | None, request: Message | None = None
    ) -> Message:
        name = normalize(name)
        # RLock has no public "held by me": Condition asks it the same way.
        inline = self._lock._is_owned()  # type: ignore[attr-defined]
        # Read without the lock, which a long callback may hold: the table is changed under
        # it, and one lookup or copy of a dict is atomic.
        srv = self._services.get(name)
        if srv is None:
            known = ", ".join(sorted(self._services.copy())) or "none"
            raise ServiceError(f"no service {name}; services: {known}")
        if srv_type is not None and srv_type.name != srv.srv_type.name:
            raise ServiceError(f"service {name} is a {srv.srv_type.name}, not {srv_type.name}")
        if request is None:
            request = srv.srv_type.request()
        if not isinstance(request, srv.srv_type.request):
            raise ServiceError(
                f"service {name} takes a {srv.srv_type.request._type}, "
                f"not a {type(request).__name__}"
            )
        if inline:  # a handler on another thread would wait for the lock this caller holds
            return self._answer(srv, request)
        return self._answer_in_time(srv, request)

    def _answer(self, srv: _Service, request: Message) -> Message:
        try:
            return answer(srv, request, self._report)
        except HandlerError as exc:
            cause = exc.__cause__
            raise ServiceError(f"service {srv.name} failed: {cause}") from cause

    def _answer_in_time(self, srv: _Service, request: Message) -> Message:
        """``srv``'s answer from a thread of its own, waited for ``service_timeout`` seconds."""
        timeout = self.service_timeout
        if not self._calls.acquire(timeout=timeout):
            raise ServiceError(
                f"service {srv.name}: {MAX_CALLS_IN_FLIGHT} calls already wait for their "
                f"handlers, none ended within {timeout:g} s"
            )
        call = _Call()

        def run() -> None:
            try:
                if srv.concurrent:
                    call.response = self._answer(srv, request)
                else:
                    with self._lock:
                        if call.abandoned:  # its caller gave up while the executor was busy
                            return
                        call.holding = True
                        call.response = self._answer(srv, request)
                        call.holding = False
                    if call.abandoned:
                        _log.warning(
                            "[%s] service %s's handler ended after its caller gave up; "
                            "the graph waited for it meanwhile",
                            srv.node,
                            srv.name,
                        )
            except BaseException as exc:  # handed to the caller, who raises it
                call.error = exc
            finally:
                self._calls.release()
                call.done.set()

        worker = threading.Thread(target=run, name=f"dronenav-service {srv.name}", daemon=True)
        try:
            worker.start()
        except BaseException:
            self._calls.release()
            raise
        if not call.done.wait(timeout):
            call.abandoned = True
            if call.holding:
                # Python cannot stop a thread: say which handler stops the clock and the nodes.
                _log.error(
                    "[%s] service %s's handler has run for %g s (service_timeout) and holds "
                    "the graph: the clock and every callback wait until it returns (a handler "
                    "that waits on something outside the graph must be advertised concurrent)",
                    srv.node,
                    srv.name,
                    timeout,
                )
            raise ServiceError(
                f"service {srv.name} did not answer within {timeout:g} s (service_timeout)"
            )
        if call.error is not None:
            raise call.error
        assert call.response is not None  # run() set one or the other
        return call.response

    # --- timers -----------------------------------------------------------------------------

    def create_timer(
        self, node: str, period: float, callback: Callable[[], None], *, oneshot: bool = False
    ) -> Handle:
        check_period(period)
        with self._lock:
            timer = Timer(self._lock, normalize(node), period, callback, oneshot)
            heapq.heappush(self._timers, (self.now() + period, next(self._seq), timer))
            self._wake.notify_all()
            return timer

    # --- parameters -------------------------------------------------------------------------

    def get_param(self, name: str) -> Any:
        return self.params.get(name)

    def set_param(self, name: str, value: Any) -> None:
        self.params.set(name, value)

    def has_param(self, name: str) -> bool:
        return self.params.has(name)

    def delete_param(self, name: str) -> None:
        self.params.delete(name)

    def param_names(self) -> list[str]:
        return self.params.names()

    # --- introspection (what rostopic, rosnode and rqt_graph show) ---------------------------

    def node_names(self) -> list[str]:
        with self._lock:
            return sorted(self._nodes)

    def topic_infos(self) -> list[TopicInfo]:
        with self._lock:
            return [self._info(t) for _, t in sorted(self._topics.items())]

    @staticmethod
    def _info(topic: _Topic) -> TopicInfo:
        return TopicInfo(
            name=topic.name,
            type=topic.msg_type._type if topic.msg_type else "",
            publishers=tuple(sorted({p.node for p in topic.publishers})),
            subscribers=tuple(sorted({s.node for s in topic.subscriptions})),
            latched=any(p.latch for p in topic.publishers),
        )

    def service_infos(self) -> list[ServiceInfo]:
        with self._lock:
            return [
                ServiceInfo(name=name, type=srv.srv_type.name, provider=srv.node)
                for name, srv in sorted(self._services.items())
            ]

    def node_info(self, name: str) -> NodeInfo:
        name = normalize(name)
        with self._lock:
            if name not in self._nodes:
                known = ", ".join(sorted(self._nodes)) or "none"
                raise GraphError(f"unknown node {name}; nodes: {known}")
            return node_info(name, self._topics.values(), self._services)

    def latched_message(self, topic: str) -> Message | None:
        """The last message a latched publisher sent on ``topic``, if any."""
        with self._lock:
            t = self._topics.get(normalize(topic))
            if t is None:
                return None
            for pub in reversed(t.publishers):
                if pub.latch and pub.last is not None:
                    return pub.last
            return None

    # --- the executor -----------------------------------------------------------------------

    def _report(self, node: str, where: str, exc: BaseException) -> None:
        text = f"{where}: {type(exc).__name__}: {exc}"
        if isinstance(exc, ServiceError):  # a service the handler waited for said why: a line
            _log.error("[%s] %s", node, text)
        else:
            _log.error("[%s] %s\n%s", node, text, "".join(traceback.format_exception(exc)))
        reporter = self._nodes.get(node)
        if reporter is not None:
            try:
                reporter(text)
            except Exception:  # a failing reporter must not take the executor down
                _log.exception("[%s] could not report an error", node)

    def _deliver_one(self) -> bool:
        sub = self._ready.popleft()
        if sub.closed or not sub.queue:
            return False
        msg = sub.queue.popleft()
        try:
            sub.callback(msg)
        except Exception as exc:
            self._report(sub.node, f"callback on {sub.topic.name} raised", exc)
        return True

    def _fire_next_timer(self) -> None:
        due, _, timer = heapq.heappop(self._timers)
        if timer.cancelled:
            return
        if not timer.oneshot:
            following = due + timer.period
            if self.clock.mode is ClockMode.WALL:
                following = max(following, self.now())  # after a stall, skip missed ticks
            heapq.heappush(self._timers, (following, next(self._seq), timer))
        try:
            timer.callback()
        except Exception as exc:
            self._report(timer.node, "timer callback raised", exc)

    def _next_due(self) -> float | None:
        while self._timers and self._timers[0][2].cancelled:
            heapq.heappop(self._timers)
        return self._timers[0][0] if self._timers else None

    def spin(
        self,
        duration: float | None = None,
        *,
        until: Callable[[], bool] | None = None,
    ) -> None:
        """Run callbacks and timers for ``duration`` clock seconds, until ``until()`` holds,
        or until :meth:`shutdown` (whichever comes first).

        With a simulated clock and nothing left to do (no timer, no message), it returns.
        """
        with self._lock:
            end = None if duration is None else self.now() + duration
            while not self._stop:
                if until is not None and until():
                    return
                if self._ready:
                    self._deliver_one()
                    continue
                due = self._next_due()
                target = min((t for t in (due, end) if t is not None), default=None)
                if self.clock.mode is ClockMode.SIM:
                    if target is None:
                        return
                    self.clock.advance_to(target)
                    if due is not None and due <= target:
                        self._fire_next_timer()
                    else:
                        return
                    continue
                wait = 0.1 if target is None else self.clock.wall_seconds_until(target)
                if wait is None or wait > 0:
                    self._wake.wait(timeout=min(wait or 0.1, 0.1))
                    continue
                if due is not None and due <= self.now():
                    self._fire_next_timer()
                elif end is not None and self.now() >= end:
                    return

    def spin_until_idle(self) -> None:
        """Deliver every queued message (and what those callbacks publish), firing no timer."""
        with self._lock:
            while self._ready and not self._stop:
                self._deliver_one()

    def start(self) -> None:
        """Spin in a background thread until :meth:`shutdown`."""
        if self._thread is not None:
            raise GraphError("the graph is already spinning")
        self._stop = False
        self._thread = threading.Thread(target=self.spin, name="dronenav-executor", daemon=True)
        self._thread.start()

    def shutdown(self) -> None:
        """Stop the executor (and its thread, if started)."""
        with self._lock:
            self._stop = True
            self._wake.notify_all()
        if self._thread is not None and self._thread is not threading.current_thread():
            self._thread.join(timeout=5)
        self._thread = None

    def close(self) -> None:
        """Stop the executor, as :meth:`shutdown`."""
        self.shutdown()

    @property
    def stopped(self) -> bool:
        return self._stop


@dataclass(eq=False)
class _Call:
    """One service call whose handler runs on its own thread."""

    done: threading.Event = field(default_factory=threading.Event)
    response: Message | None = None
    error: BaseException | None = None
    abandoned: bool = False
    holding: bool = False  # its serialized handler runs, under the graph's lock


def check_service_timeout(seconds: float) -> None:
    """Refuse a service timeout that is not positive and finite seconds."""
    if not (seconds > 0 and seconds < float("inf")):
        raise ParameterError(f"service_timeout must be positive finite seconds, got {seconds!r}")


@dataclass(frozen=True)
class LocalOptions:
    """Options of the ``local`` transport: which clock the graph runs on."""

    clock: ClockMode = ClockMode.SIM
    """``sim``: time jumps from timer to timer; ``wall``: it follows the wall clock (then call
    :meth:`LocalGraph.start` to spin in a background thread)."""
    speed: float = 1.0
    """How many times faster than the wall clock a ``wall`` clock runs (a factor)."""
    start_time: float | None = None
    """The clock's first reading in seconds (default: 0 for ``sim``, epoch seconds for ``wall``)."""
    service_timeout: float = DEFAULT_SERVICE_TIMEOUT
    """Seconds a service call waits for its handler before it fails."""

    def __post_init__(self) -> None:
        if not (self.speed > 0 and self.speed < float("inf")):
            raise ValueError(f"speed must be a positive finite factor, got {self.speed!r}")
        check_service_timeout(self.service_timeout)


def _open_local(options: LocalOptions) -> LocalGraph:
    return LocalGraph(
        Clock(options.clock, speed=options.speed, start=options.start_time),
        service_timeout=options.service_timeout,
    )


LOCAL_TRANSPORT = TransportFactory(
    options=LocalOptions,
    open=_open_local,
    summary="every node in this process, one executor, a simulated or wall clock",
)
