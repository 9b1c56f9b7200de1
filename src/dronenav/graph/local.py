"""The in-process graph: topics, services, timers and parameters in one process, one executor.

Every callback runs on the executor (the thread that calls :meth:`LocalGraph.spin`), one at a
time, in the order messages were published; timers fire in time order. With a simulated clock the
executor jumps from one timer to the next, so a one-minute flight takes as long as its callbacks
take to compute, and two runs of the same inputs give the same result. Other threads (a bridge,
a test) may publish, subscribe and call services at any time: a lock guards the graph's tables,
held only while they are read or changed, never while a callback or a handler runs.

A service's handler runs on a thread of its own, and the caller waits at most
``service_timeout`` seconds for it: a handler that never answers fails its call, and never
holds up the executor. Serialisation is per node, as ROS executors give it: a node's callbacks
and its handlers never run at the same time, unless its service was advertised ``concurrent``
(then the handler runs beside them). While a handler runs, its node's messages wait in their
queues and its timers wait; the other nodes run on. With a simulated clock, time does not pass
a busy node's next timer, nor its waiting messages, until the node is free again: a handler
runs at one instant of simulated time, and the node misses no tick. A handler whose caller has
given up (it outlasted ``service_timeout``) is hung: it is named in one ERROR line, and from
then on the graph (and the simulated clock) goes on without its node, whose timer ticks are
skipped until it returns. A call made from a callback or a handler runs its handler at once,
in the caller, once the handler's node is free (waiting at most ``service_timeout``).
"""

from __future__ import annotations

import heapq
import itertools
import logging
import threading
import time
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
#: Wall seconds the executor waits at most before it looks again (a stop, a paused clock).
_POLL_S = 0.1
#: Wall seconds a handler waits at most for the executor to take a node it wants first.
_TURN_S = 0.05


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
        self._lock = threading.RLock()  # the tables below; never held while user code runs
        self._wake = threading.Condition(self._lock)
        self._topics: dict[str, _Topic] = {}
        self._services: dict[str, _Service] = {}
        self._nodes: dict[str, ErrorReporter | None] = {}
        self._serials: dict[str, _Serial] = {}
        self._ready: deque[_Subscription] = deque()
        self._timers: list[tuple[float, int, Timer]] = []
        self._seq = itertools.count()
        self._stop = False
        self._thread: threading.Thread | None = None
        self._running: tuple[threading.Thread, str] | None = None  # the executor's callback
        self._in_flight: set[_Call] = set()  # calls whose handlers run on threads of their own
        self._call_state = threading.Lock()  # a call's abandoned / committed, decided once
        self._here = threading.local()  # per thread: the nodes it serves, the call it answers
        self._sleepers = 0  # threads waiting on _wake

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
        with _Quiet(self, name):
            self._nodes.pop(name, None)
            self._serials.pop(name, None)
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
        full = sub.queue.maxlen is not None and len(sub.queue) == sub.queue.maxlen
        sub.queue.append(msg)  # a full deque drops its oldest message, as ROS queues do
        if not full:  # a full queue has its turns in _ready already: a busy node's stay bounded
            self._ready.append(sub)
        self._notify()

    def _close_publisher(self, pub: _Publisher) -> None:
        with self._lock:
            pub.closed = True
            if pub in pub.topic.publishers:
                pub.topic.publishers.remove(pub)
            self._forget_unused(pub.topic)

    def _close_subscription(self, sub: _Subscription) -> None:
        with _Quiet(self, sub.node):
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
        # Read without the lock: the table is changed under it, and one lookup or copy of a
        # dict is atomic.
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
        if self._serving():  # from a callback or a handler: its node waits for this call
            return self._answer_here(srv, request)
        return self._answer_in_time(srv, request)

    def caller_waits(self, *, commit: bool = False) -> bool:
        call: _Call | None = getattr(self._here, "call", None)
        if call is None:  # a call from a callback or a handler: its caller always waits
            return True
        with self._call_state:
            if call.abandoned:
                return False
            call.committed = call.committed or commit
            return True

    def _answer(self, srv: _Service, request: Message) -> Message:
        try:
            return answer(srv, request, self._report)
        except HandlerError as exc:
            cause = exc.__cause__
            raise ServiceError(f"service {srv.name} failed: {cause}") from cause

    def _answer_here(self, srv: _Service, request: Message) -> Message:
        """``srv``'s answer on this thread, once its node is free (for a caller that serves
        a node itself: a callback or a handler)."""
        # The nested handler's caller (the one on this thread) waits for it: caller_waits()
        # speaks of this call, not of the outer one this thread may be answering.
        outer = getattr(self._here, "call", None)
        self._here.call = None
        try:
            if srv.concurrent:
                return self._answer(srv, request)
            serial = self._serial(srv.node)
            if not self._enter(serial, timeout=self.service_timeout):
                raise ServiceError(
                    f"service {srv.name} did not answer within {self.service_timeout:g} s "
                    f"(service_timeout): {self._busy_with(srv.node, serial)}"
                )
            try:
                return self._answer(srv, request)
            finally:
                self._leave(serial)
        finally:
            self._here.call = outer

    def _answer_in_time(self, srv: _Service, request: Message) -> Message:
        """``srv``'s answer from a thread of its own, waited for ``service_timeout`` seconds."""
        timeout = self.service_timeout
        if not self._calls.acquire(timeout=timeout):
            raise ServiceError(
                f"service {srv.name}: {MAX_CALLS_IN_FLIGHT} calls already wait for their "
                f"handlers, none ended within {timeout:g} s"
            )
        call = _Call(srv.node, srv.name, not srv.concurrent, time.monotonic(), timeout)
        worker = threading.Thread(
            target=self._run_handler,
            args=(srv, request, call),
            name=f"dronenav-service {srv.name}",
            daemon=True,
        )
        with self._call_state:
            self._in_flight.add(call)
        try:
            worker.start()
        except BaseException:
            with self._call_state:
                self._in_flight.discard(call)
            self._calls.release()
            raise
        finished = call.done.wait(timeout)
        if not finished and not self._give_up(call):
            # its handler had committed to its answer when the time ran out: wait for that
            finished = call.done.wait(timeout)
            if not finished:
                self._give_up(call, whatever=True)
        if not finished:
            if srv.concurrent or not call.running:
                raise self._unanswered(srv)
            # Python cannot stop a thread: say which handler holds which node.
            _log.error(
                "[%s] service %s's handler has run for %g s (service_timeout) and holds "
                "its node: %s's callbacks and timers wait until it returns, the other "
                "nodes run on (a handler that waits on something outside the graph must "
                "be advertised concurrent)",
                srv.node,
                srv.name,
                timeout,
                srv.node,
            )
            raise ServiceError(
                f"service {srv.name} did not answer within {timeout:g} s (service_timeout)"
            )
        if call.error is not None:
            raise call.error
        assert call.response is not None  # _run_handler set one or the other
        return call.response

    def _give_up(self, call: _Call, *, whatever: bool = False) -> bool:
        """Mark ``call`` abandoned by its caller, unless its handler has committed to its
        answer (and not ``whatever``); whether it is abandoned now."""
        with self._call_state:
            if call.committed and not whatever:
                return False
            call.abandoned = True
        with self._lock:
            self._notify()  # the executor goes on without a hung handler's node
        return True

    def _run_handler(self, srv: _Service, request: Message, call: _Call) -> None:
        """The thread of one call: ``srv``'s handler, once its node is free (unless it is
        ``concurrent``); what it answers or raises is left in ``call``."""
        self._here.call = call
        try:
            if srv.concurrent:
                with self._call_state:
                    call.running = True
                call.response = self._answer(srv, request)
                return
            serial = self._serial(srv.node)
            left = call.started + call.timeout - time.monotonic()
            if not self._enter(serial, timeout=max(left, 0.0)):
                self._give_up(call)
                call.error = self._unanswered(srv)
                return
            try:
                with self._call_state:
                    if call.abandoned:  # its caller gave up while the node was busy
                        return
                    call.running = True
                call.response = self._answer(srv, request)
            finally:
                self._leave(serial)
            if call.abandoned:
                _log.warning(
                    "[%s] service %s's handler ended after its caller gave up; "
                    "the node's callbacks waited for it meanwhile",
                    srv.node,
                    srv.name,
                )
        except BaseException as exc:  # handed to the caller, who raises it
            call.error = exc
        finally:
            self._here.call = None
            with self._call_state:
                self._in_flight.discard(call)
            self._calls.release()
            call.done.set()

    def hung_handlers(self) -> list[tuple[str, str, float]]:
        """The serialized handlers whose callers gave up and that still run: ``(node,
        service, wall seconds since the call)`` each; their nodes' callbacks and timers wait
        for them."""
        now = time.monotonic()
        with self._call_state:
            hung = [c for c in self._in_flight if c.abandoned and c.running and c.serialized]
        return sorted((c.node, c.service, now - c.started) for c in hung)

    # --- serialisation per node ---------------------------------------------------------------

    def _serial(self, node: str) -> _Serial:
        serial = self._serials.get(node)
        if serial is None:
            with self._lock:
                serial = self._serials.setdefault(node, _Serial())
        return serial

    def _held(self) -> list[_Serial]:
        held: list[_Serial] | None = getattr(self._here, "held", None)
        if held is None:
            held = self._here.held = []
        return held

    def _serving(self) -> bool:
        """Whether this thread runs a node's callback or handler now."""
        return bool(getattr(self._here, "held", None))

    def _enter(self, serial: _Serial, *, blocking: bool = True, timeout: float = -1) -> bool:
        """Take ``serial`` for this thread (its node's callbacks and handlers wait meanwhile);
        False when it stayed busy for ``timeout`` seconds (or at once, not ``blocking``)."""
        held = self._held()
        if not blocking:
            if not serial.lock.acquire(False):
                return False
        elif not self._enter_in_turn(serial, timeout, again=serial in held):
            return False
        if serial not in held:
            serial.call = getattr(self._here, "call", None)
        held.append(serial)
        return True

    def _enter_in_turn(self, serial: _Serial, timeout: float, *, again: bool) -> bool:
        """Take ``serial``'s lock (waiting ``timeout`` seconds at most, -1: no end), letting
        the executor go first once when it waits for the node: calls coming one after the
        other would otherwise keep the node's callbacks from ever getting it."""
        deadline = None if timeout < 0 else time.monotonic() + timeout
        yielded = again  # a thread that holds it already takes it at once
        while True:
            left = -1.0 if deadline is None else max(deadline - time.monotonic(), 0.0)
            if not serial.lock.acquire(True, left):
                return False
            if yielded or not serial.wanted:
                return True
            serial.lock.release()
            yielded, serial.wanted = True, False
            with self._lock:
                self._notify()
                self._sleep(min(_TURN_S, _POLL_S if left < 0 else left))

    def _leave(self, serial: _Serial, *, wake: bool = True) -> None:
        held = self._held()
        held.remove(serial)
        if serial not in held:
            serial.call = None
        serial.lock.release()
        if wake and serial not in held:
            with self._lock:
                self._notify()  # the executor may run the node's waiting work now

    @staticmethod
    def _hung(serial: _Serial) -> bool:
        call = serial.call
        return call is not None and call.abandoned

    def _unanswered(self, srv: _Service) -> ServiceError:
        """The error of a call whose time ran out before ``srv``'s handler could start."""
        busy = "" if srv.concurrent else f": {self._busy_with(srv.node)}"
        return ServiceError(
            f"service {srv.name} did not answer within {self.service_timeout:g} s "
            f"(service_timeout){busy}"
        )

    def _busy_with(self, node: str, serial: _Serial | None = None) -> str:
        """What keeps ``node`` busy, for an error line."""
        call = (serial or self._serial(node)).call
        if call is not None:
            return f"{node} is still in service {call.service}'s handler"
        return f"{node} was in a callback all that time"

    # --- timers -----------------------------------------------------------------------------

    def create_timer(
        self, node: str, period: float, callback: Callable[[], None], *, oneshot: bool = False
    ) -> Handle:
        check_period(period)
        node = normalize(node)
        with self._lock:
            timer = Timer(_Quiet(self, node), node, period, callback, oneshot)
            heapq.heappush(self._timers, (self.now() + period, next(self._seq), timer))
            self._notify()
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
        self._spin(duration, until, idle_returns=True, timers=True)

    def spin_until_idle(self) -> None:
        """Deliver every queued message (and what those callbacks publish), firing no timer."""
        self._spin(None, None, idle_returns=True, timers=False)

    def _spin(
        self,
        duration: float | None,
        until: Callable[[], bool] | None,
        *,
        idle_returns: bool,
        timers: bool,
    ) -> None:
        end = None if duration is None else self.now() + duration
        me, held = threading.current_thread(), self._held()
        ran = False  # the last step ran a callback: the next one says it is over
        try:
            while True:
                if until is not None and until():
                    return
                work = self._next_step(end, me, held, ran, idle_returns, timers)
                ran = False
                if work is _DONE:
                    return
                if not isinstance(work, _Work):
                    continue
                ran = True
                try:
                    if work.arg is _NO_ARG:
                        work.callback()
                    else:
                        work.callback(work.arg)
                except Exception as exc:
                    self._report(work.node, work.where(), exc)
                finally:
                    held.pop()  # the callback's own takes and leaves balance: this is its node's
                    work.serial.lock.release()
        finally:
            if ran:
                with self._lock:
                    self._running = None
                    self._notify()

    def _notify(self) -> None:
        """Wake whoever waits on the graph (under ``_lock``); nothing to do when no one does."""
        if self._sleepers:
            self._wake.notify_all()

    def _sleep(self, seconds: float) -> None:
        """Wait on the graph for at most ``seconds`` (under ``_lock``, which it lets go)."""
        self._sleepers += 1
        try:
            self._wake.wait(seconds)
        finally:
            self._sleepers -= 1

    def _next_step(
        self,
        end: float | None,
        me: threading.Thread,
        held: list[_Serial],
        ran: bool,
        idle_returns: bool,
        timers: bool,
    ) -> _Work | _Done | None:
        """The next callback to run (its node taken, and marked running), or :data:`_DONE`,
        or None once the executor waited a little (then ``until`` is asked again). ``ran``:
        the executor's previous callback has just ended."""
        with self._lock:
            if ran:
                self._running = None
                if self._sleepers:  # a close waiting for that callback goes on
                    self._wake.notify_all()
            if self._stop:
                return _DONE
            ready = self._ready
            if ready:  # the usual case first: the first message's node is free
                sub = ready[0]
                serial = self._serials.get(sub.node)
                if (
                    serial is not None
                    and not sub.closed
                    and sub.queue
                    and serial.lock.acquire(False)
                ):
                    serial.wanted = False
                    held.append(serial)
                    ready.popleft()
                    work = _Work(
                        serial, sub.callback, sub.queue.popleft(), sub.node, sub.topic.name
                    )
                    self._running = (me, sub.node)
                    return work
            message, blocked = self._take_message(held)
            step: _Work | _Wait
            if message is not None:
                step = message
            elif not timers:
                step = _WAIT if blocked else _DONE
            elif self.clock.mode is ClockMode.SIM:
                step = self._sim_timer(end, blocked, held)
            else:
                step = self._wall_timer(end, held)
            if isinstance(step, _Work):
                self._running = (me, step.node)
                return step
            if step is _DONE or (step is _IDLE and idle_returns):
                return _DONE
            self._sleep(step if isinstance(step, float) else _POLL_S)
            return None

    def _take(self, node: str, held: list[_Serial]) -> _Serial | None:
        """``node``'s serialisation, taken by the executor if the node is free (``held`` is
        the executor's list); else None, and the node's next handler lets it go first."""
        serial = self._serials.get(node) or self._serial(node)
        if serial.lock.acquire(False):
            serial.wanted = False
            held.append(serial)
            return serial
        serial.wanted = True
        return None

    def _take_message(self, held: list[_Serial]) -> tuple[_Work | None, bool]:
        """The first waiting message whose node is free, as work; and whether a message
        waits for a busy node that is not hung."""
        ready, i, blocked = self._ready, 0, False
        while i < len(ready):
            sub = ready[i]
            if sub.closed or not sub.queue:
                del ready[i]
                continue
            serial = self._take(sub.node, held)
            if serial is not None:
                del ready[i]
                msg = sub.queue.popleft()
                return _Work(serial, sub.callback, msg, sub.node, sub.topic.name), False
            blocked = blocked or not self._hung(self._serial(sub.node))
            i += 1
        return None, blocked

    def _due_order(self) -> list[tuple[float, int, Timer]]:
        """The timers in the order they are due (when the first one cannot fire)."""
        return sorted(self._timers)

    def _drop_timer(self, entry: tuple[float, int, Timer]) -> None:
        if self._timers and self._timers[0] is entry:
            heapq.heappop(self._timers)
        else:
            self._timers.remove(entry)
            heapq.heapify(self._timers)

    def _fire(self, entry: tuple[float, int, Timer], serial: _Serial, now: float) -> _Work:
        """Work that fires the timer of ``entry`` (its node taken) at ``now``, rescheduled
        first."""
        self._drop_timer(entry)
        due, _, timer = entry
        if not timer.oneshot:  # after a stall, or its node busy, the missed ticks are skipped
            following = max(due + timer.period, now)
            heapq.heappush(self._timers, (following, next(self._seq), timer))
        return _Work(serial, timer.callback, _NO_ARG, timer.node, None)

    def _sim_timer(self, end: float | None, blocked: bool, held: list[_Serial]) -> _Work | _Wait:
        """On the simulated clock: the next timer to fire, the clock advanced to it; a busy
        node that is not hung holds the clock until it is free (its messages and its next
        tick come first), a hung one is passed by."""
        now = self.clock.now()
        timers = self._timers
        if timers and not blocked:  # the usual case: the first timer fires
            entry = timers[0]
            due, _, timer = entry
            if not timer.cancelled and (end is None or due <= end):
                serial = self._take(timer.node, held)
                if serial is not None:
                    self.clock.advance_to(due)
                    return self._fire(entry, serial, max(now, due))
        for entry in self._due_order():
            due, _, timer = entry
            if timer.cancelled:
                self._drop_timer(entry)
                continue
            if blocked and due > now:
                return _WAIT
            if end is not None and due > end:
                break
            serial = self._take(timer.node, held)
            if serial is not None:
                self.clock.advance_to(due)
                return self._fire(entry, serial, max(now, due))
            if not self._hung(self._serial(timer.node)):
                return _WAIT
        if blocked:
            return _WAIT
        if end is None:
            return _IDLE
        self.clock.advance_to(end)
        return _DONE

    def _wall_timer(self, end: float | None, held: list[_Serial]) -> _Work | _Wait:
        """On the wall clock: a due timer whose node is free; else how long to wait."""
        now, following = self.clock.now(), None
        timers = self._timers
        if timers and timers[0][0] <= now and not timers[0][2].cancelled:  # the usual case
            serial = self._take(timers[0][2].node, held)
            if serial is not None:
                return self._fire(timers[0], serial, now)
        for entry in self._due_order() if timers else ():
            due, _, timer = entry
            if timer.cancelled:
                self._drop_timer(entry)
                continue
            if due > now:
                following = due
                break
            serial = self._take(timer.node, held)
            if serial is not None:
                return self._fire(entry, serial, now)
            # its node is busy: the tick waits (and a hung node's ticks are skipped)
        if end is not None and now >= end:
            return _DONE
        target = min((t for t in (following, end) if t is not None), default=None)
        wait = None if target is None else self.clock.wall_seconds_until(target)
        return _POLL_S if wait is None else min(max(wait, 0.0), _POLL_S)

    def start(self) -> None:
        """Spin in a background thread until :meth:`shutdown`."""
        if self._thread is not None:
            raise GraphError("the graph is already spinning")
        self._stop = False
        self._thread = threading.Thread(
            target=self._spin,
            args=(None, None),
            kwargs={"idle_returns": False, "timers": True},  # an idle graph waits for work
            name="dronenav-executor",
            daemon=True,
        )
        self._thread.start()

    def shutdown(self) -> None:
        """Stop the executor (and its thread, if started)."""
        with self._lock:
            self._stop = True
            self._notify()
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

    node: str
    service: str
    serialized: bool  # its handler takes its node
    started: float  # monotonic seconds
    timeout: float  # seconds its caller waits
    done: threading.Event = field(default_factory=threading.Event)
    response: Message | None = None
    error: BaseException | None = None
    running: bool = False  # its handler runs (a serialized one has taken its node)
    abandoned: bool = False  # its caller gave up
    committed: bool = False  # its handler answers for sure: its caller waits for it


@dataclass(eq=False)
class _Serial:
    """What makes one node's callbacks and serialized handlers run one at a time."""

    lock: threading.RLock = field(default_factory=threading.RLock)
    call: _Call | None = None  # the call whose handler holds the node, on a thread of its own
    wanted: bool = False  # the executor found the node busy, with work for it


class _Work:
    """One callback for the executor, with the node's serialisation it has taken: a
    subscription's (``arg`` its message, on ``topic``) or a timer's (``_NO_ARG``, no topic)."""

    __slots__ = ("arg", "callback", "node", "serial", "topic")

    def __init__(
        self,
        serial: _Serial,
        callback: Callable[..., None],
        arg: Any,
        node: str,
        topic: str | None,
    ) -> None:
        self.serial, self.callback, self.arg, self.node, self.topic = (
            serial,
            callback,
            arg,
            node,
            topic,
        )

    def where(self) -> str:
        """Where it raised, for the error line."""
        return "timer callback raised" if self.topic is None else f"callback on {self.topic} raised"


_NO_ARG: Any = object()


class _Quiet:
    """Holds the graph's lock at a moment when no callback of ``node`` runs (unless the
    thread entering is that callback's own): closing a timer or a subscription waits for a
    callback under way, and no callback follows. A node's handler is not waited for."""

    def __init__(self, graph: LocalGraph, node: str) -> None:
        self._graph, self._node = graph, node

    def __enter__(self) -> None:
        graph = self._graph
        graph._lock.acquire()
        me = threading.current_thread()
        while (running := graph._running) is not None and running[1] == self._node:
            if running[0] is me:
                break
            graph._sleep(_POLL_S)

    def __exit__(self, *exc: object) -> None:
        self._graph._lock.release()


class _Done:
    """The executor has nothing more to do in this spin."""


class _Idle:
    """Nothing is due or waiting: a spin returns, a background executor waits."""


_DONE = _Done()
_IDLE = _Idle()
_WAIT = _POLL_S
_Wait = float | _Done | _Idle  # seconds to wait, or done, or idle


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
