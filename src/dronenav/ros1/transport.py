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
import logging
import os
import re
import threading
import time
import xmlrpc.client
from collections.abc import Callable
from dataclasses import dataclass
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
    TransportError,
)
from dronenav.graph.hosted import (
    POLL,
    Callback,
    HostedPublisher,
    HostedService,
    HostedSubscription,
    HostedTopic,
    HostedTransport,
    answer,
    service_request,
)
from dronenav.graph.names import normalize
from dronenav.msgs import Message, MessageError, ServiceType
from dronenav.ros1 import Ros1Options
from dronenav.ros1._convert import Converter
from dronenav.ros1._master import Master, MasterError
from dronenav.ros1._roscore import DEFAULT_MASTER_URI
from dronenav.ros1._rospy import RosModules, init_node, load

__all__ = ["Ros1Transport"]

_log = logging.getLogger("dronenav.ros1")


#: rospy's own logger of refused connections (a publisher of another type on a topic).
_ROSPY_INTERNAL = "rospy.internal"
_SOCKET_TO = re.compile(r"Unable to initiate TCP/IP socket to \S+ \((\S+)\)")
_SOCKET_CLOSED = re.compile(r"^Traceback[\s\S]*(OSError: \[Errno 9\] Bad file descriptor)")
_TYPES_DIFFER = re.compile(r"topic types do not match: \[([^\]]*)\] vs\. \[([^\]]*)\]")


class _RefusedPublishers(logging.Filter):
    """Turns rospy's report of a refused connection (a publisher of another type on a topic
    this process subscribes; rospy logs a traceback and retries with back-off) into one line
    per publisher, through the subscribing dronenav nodes' logs (and /rosout); and leaves out
    the traceback of a connection whose socket rospy closed under its reader as it stopped."""

    def __init__(self, owner: Ros1Transport) -> None:
        super().__init__()
        self._owner = owner
        self._pending: dict[int, str] = {}  # rospy's connecting thread -> the publisher's URI
        self._told: set[tuple[str, str, str]] = set()

    def filter(self, record: logging.LogRecord) -> bool:
        text = record.getMessage()
        if self._owner.stopping and _SOCKET_CLOSED.search(text):
            # rospy closes its connections' sockets under their reader threads as it shuts
            # down (rosnode kill, Ctrl-C) and logs the reader's traceback: a race of rospy's
            # shutdown, not a fault of the node's
            return False
        if "topic types do not match" not in text:
            return True
        uri = _SOCKET_TO.search(text)
        if uri is not None:  # rospy's first line, with the publisher's address
            self._pending[threading.get_ident()] = uri[1]
            return False
        types = _TYPES_DIFFER.search(text)
        publisher_uri = self._pending.pop(threading.get_ident(), "")
        if types is not None:
            self._owner._refused(publisher_uri, types[1], types[2])
        return False


class _Publisher(HostedPublisher):
    _owner: Ros1Transport

    def __init__(
        self, owner: Ros1Transport, node: str, topic: HostedTopic, latch: bool, ros_pub: Any
    ) -> None:
        super().__init__(owner, node, topic, latch)
        self.ros_pub = ros_pub

    def publish(self, msg: Message) -> None:
        if not self._check(msg):
            return
        ros_msg = self._owner._convert.to_ros(msg)
        if self.latch:
            self.topic.latched = msg
        try:
            self.ros_pub.publish(ros_msg)
        except Exception as exc:  # rospy's serialization and closed-publisher errors
            if self._owner.stopping:
                # rosnode kill or Ctrl-C closed rospy's publishers under a callback still in
                # flight: its message has nowhere to go, and that is no fault of the node's
                return
            raise GraphError(f"cannot publish on {self.topic.name}: {exc}") from None


class _Subscription(HostedSubscription):
    ros_sub: Any = None


@dataclass(eq=False)
class _Service(HostedService):
    ros_srv: Any = None


class Ros1Transport(HostedTransport):
    """dronenav's nodes as guests of this process's rospy node, on the graph of a ROS master."""

    def __init__(self, options: Ros1Options | None = None) -> None:
        super().__init__(_log)
        options = options or Ros1Options()
        self.options = options
        self._ros: RosModules = load()
        self.master_uri = (
            options.master_uri or os.environ.get("ROS_MASTER_URI") or DEFAULT_MASTER_URI
        )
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
        self._serving = threading.Lock()  # service handlers run one at a time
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
        self._refusals = _RefusedPublishers(self)
        logging.getLogger(_ROSPY_INTERNAL).addFilter(self._refusals)
        self._executor = threading.Thread(target=self._execute, name="ros1-executor", daemon=True)
        self._executor.start()

    def _join_ros(self, options: Ros1Options) -> str:
        """The name of this process's rospy node, started here unless it runs already."""
        rospy = self._ros.rospy
        if rospy.core.is_initialized():
            running = os.environ.get("ROS_MASTER_URI") or DEFAULT_MASTER_URI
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
            self._close_begun = True
            nodes = list(self._nodes)
        for name in nodes:
            self.unregister_node(name)
        self._stop_executor()
        logging.getLogger(_ROSPY_INTERNAL).removeFilter(self._refusals)
        if self._clock_sub is not None:
            self._clock_sub.unregister()
        self._executor.join(timeout=5.0)

    # --- time ---------------------------------------------------------------------------------

    def now(self) -> float:
        if self._sim_time is not None:
            return self._sim_time
        return super().now()

    def _wait_for(self, due: float) -> float:
        # /clock may jump past ``due`` at any moment: look again at each poll
        return POLL if self._sim_time is not None else super()._wait_for(due)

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
            self._enqueue(sub, msg)

    def _refused(self, publisher_uri: str, wanted: str, offered: str) -> None:
        """On a rospy thread: ROS refused a publisher of ``offered`` at ``publisher_uri`` on a
        topic this process subscribes as ``wanted``; tell the subscribing nodes once."""
        topics = self._publications(publisher_uri, offered)
        with self._lock:
            mine = [
                (name, sorted({s.node for s in t.subscriptions}))
                for name, t in self._topics.items()
                if t.msg_type._type == wanted and t.subscriptions and (name in topics or not topics)
            ]
        publisher = self._node_at(publisher_uri, [name for name, _ in mine]) or publisher_uri
        for topic, nodes in mine:
            key = (topic, publisher_uri, offered)
            if key in self._refusals._told:
                continue
            self._refusals._told.add(key)
            text = (
                f"refused a publisher on {topic}: {publisher} publishes {offered}, the topic "
                f"carries {wanted} (ROS does not connect them; its messages are dropped)"
            )
            for node in nodes:
                with self._lock:
                    local = self._nodes.get(node)
                if local is not None and local.report_error is not None:
                    local.report_error(text)
                else:
                    _log.error("[%s] %s", node, text)

    def _publications(self, uri: str, msg_type: str) -> set[str]:
        """The topics the node at ``uri`` publishes as ``msg_type`` (empty when it does not
        answer)."""
        if not uri:
            return set()
        try:
            with xmlrpc.client.ServerProxy(uri) as proxy:
                reply: Any = proxy.getPublications(self.host)
            code, _, topics = reply
        except (OSError, xmlrpc.client.Error):
            return set()
        return {t for t, ty in topics if ty == msg_type} if code == 1 else set()

    def _node_at(self, uri: str, topics: list[str]) -> str:
        """The name of the node publishing one of ``topics`` from ``uri`` ("" if unknown)."""
        try:
            pubs = self._master.system_state()[0]
            for topic in topics:
                for node in pubs.get(topic, []):
                    if self._master.call("lookupNode", node).rstrip("/") == uri.rstrip("/"):
                        return node
        except GraphError:
            pass
        return ""

    # --- topics -------------------------------------------------------------------------------

    def _remote_topic_type(self, topic: str) -> str:
        pubs, subs, _ = self._master.system_state()
        live = bool(pubs.get(topic) or subs.get(topic))  # the master keeps old types
        carried = self._master.topic_types().get(topic, "") if live else ""
        return "" if carried == "*" else carried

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

    def _advertise(
        self, node: str, name: str, msg_type: type[Message], latch: bool, queue_size: int
    ) -> PublisherHandle:
        ros_class = self._convert.ros_class(msg_type)
        ros_pub = self._ros.rospy.Publisher(
            name, ros_class, latch=latch, queue_size=max(queue_size, 0)
        )
        with self._lock:
            t = self._topic(name, msg_type)
            first = not t.publishers
            pub = _Publisher(self, node, t, latch, ros_pub)
            self._host(pub)
            mine = bool(t.subscriptions)
        if first:
            self._await_connections(
                ros_pub.impl,
                lambda: self._peer_nodes(self._master.system_state()[1], name, mine),
                f"publisher on {name}",
            )
        return pub

    def _close_publisher(self, pub: HostedPublisher) -> None:
        assert isinstance(pub, _Publisher)  # the only kind this transport hands out
        with self._lock:
            if pub.closed:
                return
            self._release_publisher(pub)
        pub.ros_pub.unregister()

    def _subscribe(
        self, node: str, name: str, msg_type: type[Message], callback: Callback, queue_size: int
    ) -> Handle:
        ros_class = self._convert.ros_class(msg_type)
        with self._lock:
            t = self._topic(name, msg_type)
            sub = _Subscription(self._close_subscription, node, t, callback, queue_size)
            self._host(sub)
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
                if isinstance(local_pub, _Publisher):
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
            self._release_subscription(sub)
        if sub.ros_sub is not None:
            sub.ros_sub.unregister()

    def _subscriber_count(self, topic: HostedTopic) -> int:
        others = self._peer_nodes(self._master.system_state()[1], topic.name, mine=False)
        with self._lock:
            return len(topic.subscriptions) + others

    # --- services -----------------------------------------------------------------------------

    def _remote_provider(self, name: str) -> str:
        providers = self._master.system_state()[2].get(name)
        return providers[0] if providers else ""

    def _offer(
        self, node: str, name: str, srv_type: ServiceType, handler: Callable[[Any], Message]
    ) -> Handle:
        ros_class = self._convert.ros_service_class(srv_type)
        srv = _Service(self, node, name, srv_type, handler)
        self._host_service(srv)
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
                response = answer(srv, request, self._report)
            except ServiceError as exc:
                raise self._ros.rospy.ServiceException(str(exc)) from exc.__cause__
            return self._convert.to_ros(response)

    def _close_service(self, srv: HostedService) -> None:
        assert isinstance(srv, _Service)  # the only kind this transport hands out
        with self._lock:
            if srv.closed:
                return
            self._release_service(srv)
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
        srv, request = service_request(
            name, offered, lambda: self._master.system_state()[2], srv_type, request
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

    def _runs_elsewhere(self, name: str) -> bool:
        # One process per node (``dronenav launch --ros1``, the ROS package's executables):
        # the process's rospy node carries the name of the one dronenav node it hosts.
        return name != self.host and name in self._remote_nodes()

    @property
    def shutdown_requested(self) -> bool:
        """Whether ROS asked this process's rospy node to stop (``rosnode kill``)."""
        return bool(self._ros.rospy.core.is_shutdown_requested())

    @property
    def stopping(self) -> bool:
        """Whether this transport or its rospy node is shutting down."""
        return (
            super().stopping or self.shutdown_requested or bool(self._ros.rospy.core.is_shutdown())
        )

    def node_names(self) -> list[str]:
        with self._lock:
            mine = set(self._nodes)
        return sorted(self._remote_nodes() | mine)

    def node_info(self, name: str) -> NodeInfo:
        wanted = normalize(name)
        local = self._local_node_info(wanted)
        if local is not None:
            return local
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
