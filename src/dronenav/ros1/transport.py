"""The ``ros1`` transport: dronenav's nodes on a real ROS 1 graph, through Debian's rospy.

rospy allows one node per process, so this process's one rospy node (``/dronenav_<pid>_...``
unless ``node_name`` says otherwise) hosts every dronenav node registered on the transport.
Towards ROS, the rospy node publishes, subscribes and provides services for all of them; this
transport keeps which dronenav node did what, so its own introspection names the dronenav nodes
in place of the rospy node (other ROS tools see the rospy node). Node names are checked against
the master's graph and the transport's own nodes.

Messages are converted field by field to genpy's classes (:mod:`dronenav.ros1._convert`).
Threads: rospy's own receive messages and serve services; one executor thread runs subscription
callbacks (in arrival order, each subscription queueing at most ``queue_size`` messages and
dropping its oldest) and timers, one at a time, as every dronenav transport does; service
handlers run one at a time on rospy's threads. Introspection and parameters are calls on the
master's XML-RPC API. Time is the wall clock, or /clock when ``/use_sim_time`` is set.
"""

from __future__ import annotations

import concurrent.futures
import heapq
import itertools
import logging
import os
import threading
import time
import traceback
from collections import deque
from collections.abc import Callable
from dataclasses import dataclass, field
from functools import partial
from typing import Any

from dronenav.graph import (
    GraphError,
    Handle,
    NodeInfo,
    PublisherHandle,
    ServiceError,
    ServiceInfo,
    TopicInfo,
    TopicTypeError,
    Transport,
    TransportError,
)
from dronenav.graph.names import check_name, normalize
from dronenav.msgs import Message, MessageError, ServiceType, get_service_type
from dronenav.ros1 import Ros1Options
from dronenav.ros1._convert import Converter
from dronenav.ros1._master import Master, MasterError
from dronenav.ros1._rospy import RosModules, init_node, load

__all__ = ["Ros1Transport"]

_log = logging.getLogger("dronenav.ros1")

ErrorReporter = Callable[[str], None]
_POLL = 0.1  # seconds the executor waits before looking whether the transport closed
_DEFAULT_MASTER = "http://localhost:11311"


@dataclass(eq=False)
class _LocalNode:
    name: str
    report_error: ErrorReporter | None
    handles: list[Handle] = field(default_factory=list)


@dataclass(eq=False)
class _Topic:
    name: str
    msg_type: type[Message]
    publishers: list[_Publisher] = field(default_factory=list)
    subscriptions: list[_Subscription] = field(default_factory=list)
    latched: Message | None = None  # the last message a local latched publisher sent

    def in_use(self) -> bool:
        return bool(self.publishers or self.subscriptions)


class _Publisher(PublisherHandle):
    def __init__(
        self, owner: Ros1Transport, node: str, topic: _Topic, latch: bool, ros_pub: Any
    ) -> None:
        self._owner, self.node, self.topic, self.latch = owner, node, topic, latch
        self.ros_pub = ros_pub
        self.closed = False

    def publish(self, msg: Message) -> None:
        if self.closed:
            raise GraphError(f"publisher of {self.node} on {self.topic.name} is closed")
        expected = self.topic.msg_type
        if not isinstance(msg, expected):
            raise TopicTypeError(
                f"{self.node} published a {type(msg).__name__} on {self.topic.name}, "
                f"which carries {expected._type}"
            )
        ros_msg = self._owner._convert.to_ros(msg)
        if self.latch:
            self.topic.latched = msg
        try:
            self.ros_pub.publish(ros_msg)
        except Exception as exc:  # rospy's serialization and closed-publisher errors
            raise GraphError(f"cannot publish on {self.topic.name}: {exc}") from None

    def subscriber_count(self) -> int:
        return self._owner._subscriber_count(self.topic)

    def close(self) -> None:
        self._owner._close_publisher(self)


class _Subscription(Handle):
    def __init__(
        self,
        owner: Ros1Transport,
        node: str,
        topic: _Topic,
        callback: Callable[[Any], None],
        queue_size: int,
    ) -> None:
        self._owner, self.node, self.topic, self.callback = owner, node, topic, callback
        self.queue: deque[Message] = deque(maxlen=queue_size if queue_size > 0 else None)
        self.ros_sub: Any = None
        self.closed = False

    def close(self) -> None:
        self._owner._close_subscription(self)


@dataclass(eq=False)
class _Service(Handle):
    owner: Ros1Transport
    node: str
    name: str
    srv_type: ServiceType
    handler: Callable[[Any], Message]
    ros_srv: Any = None
    closed: bool = False

    def close(self) -> None:
        self.owner._close_service(self)


@dataclass(eq=False)
class _Timer(Handle):
    owner: Ros1Transport
    node: str
    period: float
    callback: Callable[[], None]
    oneshot: bool
    cancelled: bool = False

    def close(self) -> None:
        with self.owner._running:  # a callback under way finishes first, and none follows
            self.cancelled = True


class Ros1Transport(Transport):
    """dronenav's nodes as guests of this process's rospy node, on the graph of a ROS master."""

    def __init__(self, options: Ros1Options | None = None) -> None:
        options = options or Ros1Options()
        self.options = options
        self._ros: RosModules = load()
        self.master_uri = options.master_uri or os.environ.get("ROS_MASTER_URI") or _DEFAULT_MASTER
        probe = Master(self.master_uri, "/dronenav_probe", options.timeout)
        try:
            probe.call("getPid")
        except GraphError:
            raise TransportError(
                f"no ROS master answers at {self.master_uri} (start one with roscore, or set "
                "master_uri / ROS_MASTER_URI)"
            ) from None
        self.host = self._join_ros(options)
        self._master = Master(self.master_uri, self.host, options.timeout)
        self._convert = Converter(self._ros)
        self._epoch = time.time() - time.monotonic()
        self._lock = threading.RLock()  # the tables below; never held while waiting
        self._wake = threading.Condition(self._lock)
        self._running = threading.RLock()  # held by the executor while a callback runs
        self._serving = threading.Lock()  # service handlers run one at a time
        self._nodes: dict[str, _LocalNode] = {}
        self._topics: dict[str, _Topic] = {}
        self._services: dict[str, _Service] = {}
        self._ready: deque[_Subscription] = deque()
        self._timers: list[tuple[float, int, _Timer]] = []
        self._ids = itertools.count(1)
        self._closing = False
        self._sim_time: float | None = None
        self._clock_sub: Any = None
        use_sim = options.use_sim_time
        if use_sim is None:
            use_sim = self._param_or("/use_sim_time", False) is True
        if use_sim:
            self._sim_time = 0.0
            self._clock_sub = self._ros.rospy.Subscriber(
                "/clock", self._ros.rosgraph_msgs.Clock, self._on_clock, queue_size=1
            )
        self._executor = threading.Thread(target=self._execute, name="ros1-executor", daemon=True)
        self._executor.start()

    def _join_ros(self, options: Ros1Options) -> str:
        """The name of this process's rospy node, started here unless it runs already."""
        rospy = self._ros.rospy
        if rospy.core.is_initialized():
            running = os.environ.get("ROS_MASTER_URI") or _DEFAULT_MASTER
            if running.rstrip("/") != self.master_uri.rstrip("/"):
                raise TransportError(
                    f"this process's rospy node {rospy.get_name()} is on the master at "
                    f"{running}, not {self.master_uri} (rospy has one node per process)"
                )
            name = str(rospy.get_name())
            if options.node_name and name != normalize(options.node_name):
                raise TransportError(
                    f"this process's rospy node is {name}, not /{options.node_name} "
                    "(rospy has one node per process)"
                )
            return name
        os.environ["ROS_MASTER_URI"] = self.master_uri  # where rospy looks for it
        try:
            init_node(self._ros, options.node_name or "dronenav", not options.node_name)
        except Exception as exc:  # rospy raises ROSInitException, ValueError, ...
            raise TransportError(f"rospy could not start its node: {exc}") from None
        return str(rospy.get_name())

    def close(self) -> None:
        with self._lock:
            if self._closing:
                return
            nodes = list(self._nodes)
        for name in nodes:
            self.unregister_node(name)
        with self._lock:
            self._closing = True
            self._wake.notify_all()
        if self._clock_sub is not None:
            self._clock_sub.unregister()
        self._executor.join(timeout=5.0)

    # --- time ---------------------------------------------------------------------------------

    def now(self) -> float:
        if self._sim_time is not None:
            return self._sim_time
        return self._epoch + time.monotonic()

    def _on_clock(self, msg: Any) -> None:
        stamp = msg.clock.secs + msg.clock.nsecs * 1e-9
        with self._lock:
            if self._sim_time is not None and stamp > self._sim_time:
                self._sim_time = stamp
                self._wake.notify_all()

    def _param_or(self, name: str, default: Any) -> Any:
        try:
            return self.get_param(name)
        except KeyError:
            return default

    # --- the executor: subscription callbacks and timers --------------------------------------

    def _on_message(self, sub: _Subscription, ros_msg: Any) -> None:
        """On a rospy thread: convert, and queue for the executor."""
        if sub.closed:
            return
        try:
            msg = self._convert.from_ros(sub.topic.msg_type, ros_msg)
        except (MessageError, ValueError, TypeError, AttributeError) as exc:
            _log.warning(
                "a message on %s is not a %s: %s", sub.topic.name, sub.topic.msg_type._type, exc
            )
            return
        with self._lock:
            if sub.closed:
                return
            sub.queue.append(msg)  # a full deque drops its oldest message, as ROS queues do
            self._ready.append(sub)
            self._wake.notify_all()

    def _execute(self) -> None:
        while True:
            with self._lock:
                if self._closing:
                    return
                due = self._next_due()
                if not self._ready and (due is None or due > self.now()):
                    wait = _POLL
                    if due is not None and self._sim_time is None:
                        wait = min(_POLL, due - self.now())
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
                    heapq.heappush(self._timers, (following, next(self._ids), timer))
                work, node, where = timer.callback, timer.node, "timer callback raised"
        try:
            work()
        except Exception as exc:
            self._report(node, where, exc)

    def _report(self, node: str, where: str, exc: BaseException) -> None:
        text = f"{where}: {type(exc).__name__}: {exc}"
        _log.error("[%s] %s\n%s", node, text, "".join(traceback.format_exception(exc)))
        with self._lock:
            local = self._nodes.get(node)
        if local is not None and local.report_error is not None:
            try:
                local.report_error(text)
            except Exception:  # a failing reporter must not take the executor down
                _log.exception("[%s] could not report an error", node)

    # --- nodes --------------------------------------------------------------------------------

    def register_node(self, name: str, report_error: ErrorReporter | None = None) -> None:
        check_name(name)
        name = normalize(name)
        with self._lock:
            taken = name in self._nodes
        if taken or name in self._remote_nodes():
            raise GraphError(f"a node named {name} is already running")
        with self._lock:
            self._nodes[name] = _LocalNode(name, report_error)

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

    # --- topics -------------------------------------------------------------------------------

    def _check_type(self, topic: str, msg_type: type[Message]) -> None:
        with self._lock:
            known = self._topics.get(topic)
        if known is not None:
            carried = known.msg_type._type
        else:
            pubs, subs, _ = self._master.system_state()
            live = bool(pubs.get(topic) or subs.get(topic))  # the master keeps old types
            carried = self._master.topic_types().get(topic, "") if live else ""
        if carried and carried != "*" and carried != msg_type._type:
            raise TopicTypeError(f"topic {topic} carries {carried}, not {msg_type._type}")

    def _topic(self, name: str, msg_type: type[Message]) -> _Topic:
        topic = self._topics.get(name)
        if topic is None:
            topic = self._topics[name] = _Topic(name, msg_type)
        elif topic.msg_type is not msg_type:  # another thread declared it meanwhile
            raise TopicTypeError(
                f"topic {name} carries {topic.msg_type._type}, not {msg_type._type}"
            )
        return topic

    def _await_connections(self, impl: Any, peers: Callable[[], int], what: str) -> None:
        """Wait (at most ``connect_timeout``) until rospy holds a connection to each peer the
        master announced, so that what is published next reaches them."""
        deadline = time.monotonic() + self.options.connect_timeout
        wanted = peers()
        while impl.get_num_connections() < wanted:
            if time.monotonic() >= deadline:
                _log.debug(
                    "%s: %d of %d connections after %g s",
                    what,
                    impl.get_num_connections(),
                    wanted,
                    self.options.connect_timeout,
                )
                return
            time.sleep(0.002)

    def _peer_nodes(self, table: dict[str, list[str]], topic: str, mine: bool) -> int:
        """How many nodes a rospy endpoint on ``topic`` connects to: the other processes' ones
        in ``table``, and this process's rospy node when it holds the other side (``mine``)."""
        others = [n for n in table.get(topic, []) if n != self.host]
        return len(others) + (1 if mine else 0)

    def advertise(
        self,
        node: str,
        topic: str,
        msg_type: type[Message],
        *,
        latch: bool = False,
        queue_size: int = 10,
    ) -> PublisherHandle:
        check_name(topic)
        name, node = normalize(topic), normalize(node)
        self._check_type(name, msg_type)
        ros_class = self._convert.ros_class(msg_type)
        ros_pub = self._ros.rospy.Publisher(
            name, ros_class, latch=latch, queue_size=max(queue_size, 0)
        )
        with self._lock:
            t = self._topic(name, msg_type)
            first = not t.publishers
            pub = _Publisher(self, node, t, latch, ros_pub)
            t.publishers.append(pub)
            self._keep(node, pub)
            mine = bool(t.subscriptions)
        if first:
            self._await_connections(
                ros_pub.impl,
                lambda: self._peer_nodes(self._master.system_state()[1], name, mine),
                f"publisher on {name}",
            )
        return pub

    def _close_publisher(self, pub: _Publisher) -> None:
        with self._lock:
            if pub.closed:
                return
            pub.closed = True
            topic = pub.topic
            topic.publishers.remove(pub)
            self._forget(pub.node, pub)
            if not topic.publishers:
                topic.latched = None
            self._drop_unused(topic)
        pub.ros_pub.unregister()

    def subscribe(
        self,
        node: str,
        topic: str,
        msg_type: type[Message],
        callback: Callable[[Any], None],
        *,
        queue_size: int = 10,
    ) -> Handle:
        check_name(topic)
        name, node = normalize(topic), normalize(node)
        self._check_type(name, msg_type)
        ros_class = self._convert.ros_class(msg_type)
        with self._lock:
            t = self._topic(name, msg_type)
            sub = _Subscription(self, node, t, callback, queue_size)
            t.subscriptions.append(sub)
            self._keep(node, sub)
            first = len(t.subscriptions) == 1
            mine = bool(t.publishers)
        sub.ros_sub = self._ros.rospy.Subscriber(
            name,
            ros_class,
            partial(self._on_message, sub),
            queue_size=queue_size if queue_size > 0 else None,
        )
        if first:
            self._await_connections(
                sub.ros_sub.impl,
                lambda: self._peer_nodes(self._master.system_state()[0], name, mine),
                f"subscription to {name}",
            )
            if mine:  # this process publishes too: its publisher counts a connection only
                # once the handshake is done, the subscriber as soon as it starts one
                with self._lock:
                    local_pub = t.publishers[0] if t.publishers else None
                if local_pub is not None:
                    self._await_connections(
                        local_pub.ros_pub.impl,
                        lambda: self._peer_nodes(self._master.system_state()[1], name, True),
                        f"publisher on {name}",
                    )
        return sub

    def _close_subscription(self, sub: _Subscription) -> None:
        with self._running, self._lock:
            if sub.closed:
                return
            sub.closed = True
            sub.queue.clear()
            topic = sub.topic
            topic.subscriptions.remove(sub)
            self._forget(sub.node, sub)
            self._drop_unused(topic)
        if sub.ros_sub is not None:
            sub.ros_sub.unregister()

    def _drop_unused(self, topic: _Topic) -> None:
        if not topic.in_use() and self._topics.get(topic.name) is topic:
            del self._topics[topic.name]

    def _subscriber_count(self, topic: _Topic) -> int:
        others = self._peer_nodes(self._master.system_state()[1], topic.name, mine=False)
        with self._lock:
            return len(topic.subscriptions) + others

    # --- services -----------------------------------------------------------------------------

    def advertise_service(
        self, node: str, name: str, srv_type: ServiceType, handler: Callable[[Any], Message]
    ) -> Handle:
        check_name(name)
        name, node = normalize(name), normalize(node)
        with self._lock:
            mine = self._services.get(name)
        if mine is not None:
            raise GraphError(f"service {name} is already provided by {mine.node}")
        _, _, services = self._master.system_state()
        if services.get(name):
            raise GraphError(f"service {name} is already provided by {services[name][0]}")
        ros_class = self._convert.ros_service_class(srv_type)
        srv = _Service(self, node, name, srv_type, handler)
        with self._lock:
            self._services[name] = srv
            self._keep(node, srv)
        try:
            srv.ros_srv = self._ros.rospy.Service(name, ros_class, partial(self._answer, srv))
        except Exception as exc:
            self._close_service(srv)
            raise GraphError(f"rospy did not take service {name}: {exc}") from None
        return srv

    def _answer(self, srv: _Service, ros_request: Any) -> Any:
        """On a rospy thread: one call of a service this transport provides."""
        with self._serving:
            if srv.closed:
                raise self._ros.rospy.ServiceException(f"{srv.name} is no longer provided")
            request = self._convert.from_ros(srv.srv_type.request, ros_request)
            try:
                response = srv.handler(request)
            except Exception as exc:
                self._report(srv.node, f"service {srv.name} failed", exc)
                raise self._ros.rospy.ServiceException(f"{type(exc).__name__}: {exc}") from exc
            if not isinstance(response, srv.srv_type.response):
                raise self._ros.rospy.ServiceException(
                    f"service {srv.name} answered a {type(response).__name__}, "
                    f"not a {srv.srv_type.response._type}"
                )
            return self._convert.to_ros(response)

    def _close_service(self, srv: _Service) -> None:
        with self._lock:
            if srv.closed:
                return
            srv.closed = True
            if self._services.get(srv.name) is srv:
                del self._services[srv.name]
            self._forget(srv.node, srv)
        if srv.ros_srv is not None:
            srv.ros_srv.shutdown()

    def _offered_type(self, name: str) -> str:
        """The type of the service ``name`` (from its provider's connection header); ""
        when no one provides it."""
        with self._lock:
            mine = self._services.get(name)
        if mine is not None:
            return mine.srv_type.name
        try:
            uri = self._master.call("lookupService", name)
        except MasterError:
            return ""
        try:
            headers = self._ros.rosservice.get_service_headers(name, uri)
        except Exception as exc:  # ROSServiceIOException, socket errors
            raise ServiceError(f"service {name} at {uri} does not answer: {exc}") from None
        return str(headers.get("type", ""))

    def call_service(
        self, name: str, srv_type: ServiceType | None, request: Message | None = None
    ) -> Message:
        name = normalize(name)
        offered = self._offered_type(name)
        if not offered:
            known = ", ".join(sorted(self._master.system_state()[2])) or "none"
            raise ServiceError(f"no service {name}; services: {known}")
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
        proxy = self._ros.rospy.ServiceProxy(name, self._convert.ros_service_class(srv))
        ros_request = self._convert.to_ros(request)
        future: concurrent.futures.Future[Any] = concurrent.futures.Future()

        def call() -> None:  # rospy's call has no timeout: a daemon thread waits instead
            try:
                future.set_result(proxy.call(ros_request))
            except BaseException as exc:
                future.set_exception(exc)

        threading.Thread(target=call, name=f"ros1-call {name}", daemon=True).start()
        try:
            ros_response = future.result(timeout=self.options.timeout)
        except concurrent.futures.TimeoutError:
            raise ServiceError(
                f"service {name} did not answer within {self.options.timeout:g} s"
            ) from None
        except Exception as exc:  # rospy.ServiceException and transport errors
            raise ServiceError(f"service {name} failed: {exc}") from None
        try:
            return self._convert.from_ros(srv.response, ros_response)
        except (MessageError, ValueError, TypeError, AttributeError) as exc:
            raise ServiceError(
                f"service {name} answered what is not a {srv.name} response: {exc}"
            ) from None

    # --- timers -------------------------------------------------------------------------------

    def create_timer(
        self, node: str, period: float, callback: Callable[[], None], *, oneshot: bool = False
    ) -> Handle:
        if not (period > 0 and period < float("inf")):
            raise GraphError(f"timer period must be positive seconds, got {period!r}")
        node = normalize(node)
        with self._lock:
            timer = _Timer(self, node, period, callback, oneshot)
            heapq.heappush(self._timers, (self.now() + period, next(self._ids), timer))
            self._keep(node, timer)
            self._wake.notify_all()
        return timer

    # --- parameters: the master's parameter server --------------------------------------------

    def get_param(self, name: str) -> Any:
        try:
            return self._master.call("getParam", normalize(name))
        except MasterError:
            raise KeyError(normalize(name)) from None

    def set_param(self, name: str, value: Any) -> None:
        try:
            self._master.call("setParam", normalize(name), value)
        except (TypeError, OverflowError) as exc:
            raise GraphError(
                f"parameter {normalize(name)}: a ROS parameter cannot hold {value!r} ({exc})"
            ) from None

    def has_param(self, name: str) -> bool:
        return bool(self._master.call("hasParam", normalize(name)))

    def delete_param(self, name: str) -> None:
        try:
            self._master.call("deleteParam", normalize(name))
        except MasterError:
            raise KeyError(normalize(name)) from None

    def param_names(self) -> list[str]:
        return sorted(str(n) for n in self._master.call("getParamNames"))

    # --- introspection ------------------------------------------------------------------------

    def _remote_nodes(self) -> set[str]:
        pubs, subs, srvs = self._master.system_state()
        return {n for table in (pubs, subs, srvs) for nodes in table.values() for n in nodes}

    def node_names(self) -> list[str]:
        with self._lock:
            mine = set(self._nodes)
        return sorted(self._remote_nodes() | mine)

    def node_info(self, name: str) -> NodeInfo:
        wanted = normalize(name)
        with self._lock:
            local = self._nodes.get(wanted)
            if local is not None:
                pubs = {h.topic.name for h in local.handles if isinstance(h, _Publisher)}
                subs = {h.topic.name for h in local.handles if isinstance(h, _Subscription)}
                srvs = {h.name for h in local.handles if isinstance(h, _Service)}
                return NodeInfo(
                    wanted, tuple(sorted(pubs)), tuple(sorted(subs)), tuple(sorted(srvs))
                )
        pub_table, sub_table, srv_table = self._master.system_state()
        every = self._remote_nodes() | set(self._nodes)
        if wanted not in every:
            raise GraphError(f"unknown node {name}; nodes: {', '.join(sorted(every)) or 'none'}")

        def of(table: dict[str, list[str]]) -> tuple[str, ...]:
            return tuple(sorted(t for t, nodes in table.items() if wanted in nodes))

        return NodeInfo(wanted, of(pub_table), of(sub_table), of(srv_table))

    def topic_infos(self) -> list[TopicInfo]:
        pub_table, sub_table, _ = self._master.system_state()
        types = self._master.topic_types()
        with self._lock:
            local = {n: t for n, t in self._topics.items()}
            names = set(pub_table) | set(sub_table) | set(local)
            infos = []
            for name in sorted(names):
                topic = local.get(name)
                pubs = {n for n in pub_table.get(name, []) if n != self.host}
                subs = {n for n in sub_table.get(name, []) if n != self.host}
                latched = False
                if topic is not None:  # this process's rospy node stands for these nodes
                    pubs |= {p.node for p in topic.publishers}
                    subs |= {s.node for s in topic.subscriptions}
                    latched = any(p.latch for p in topic.publishers)
                if not pubs and not subs:
                    continue
                kind = topic.msg_type._type if topic is not None else types.get(name, "")
                infos.append(
                    TopicInfo(
                        name,
                        "" if kind == "*" else kind,
                        tuple(sorted(pubs)),
                        tuple(sorted(subs)),
                        latched,
                    )
                )
        return infos

    def service_infos(self) -> list[ServiceInfo]:
        _, _, srv_table = self._master.system_state()
        with self._lock:
            mine = dict(self._services)
        infos = []
        for name in sorted(set(srv_table) | set(mine)):
            if name in mine:
                infos.append(ServiceInfo(name, mine[name].srv_type.name, mine[name].node))
                continue
            try:
                kind = self._offered_type(name)
            except ServiceError:
                kind = ""  # listed by the master, but its provider does not answer
            infos.append(ServiceInfo(name, kind, srv_table[name][0]))
        return infos

    def service_names(self) -> list[str]:
        _, _, srv_table = self._master.system_state()
        with self._lock:
            return sorted(set(srv_table) | set(self._services))

    def latched_message(self, topic: str) -> Message | None:
        with self._lock:
            known = self._topics.get(normalize(topic))
            return known.latched if known is not None else None
