"""A node: the one way code joins the graph (topics, services, timers, parameters, logging)."""

from __future__ import annotations

import dataclasses
import logging
from collections.abc import Callable, Mapping
from typing import Any, TypeVar

from dronenav.graph.errors import ParameterError
from dronenav.graph.names import check_name, join, normalize, resolve
from dronenav.graph.params import load_params, param_name
from dronenav.graph.transport import Handle, PublisherHandle, Transport
from dronenav.inputs import clip_line
from dronenav.msgs import Header, Log, Message, ServiceType, Time

M = TypeVar("M", bound=Message)
P = TypeVar("P")
H = TypeVar("H", bound=Handle)

_MISSING: Any = object()
_PY_LEVELS = {Log.DEBUG: logging.DEBUG, Log.INFO: logging.INFO, Log.WARN: logging.WARNING}
_PY_LEVELS |= {Log.ERROR: logging.ERROR, Log.FATAL: logging.CRITICAL}


class NodeLogger:
    """rospy-style logging: to Python's ``logging`` and, as rosgraph_msgs/Log, to /rosout."""

    def __init__(self, node: Node) -> None:
        self._node = node
        self._py = logging.getLogger("dronenav" + node.name.replace("/", "."))

    def _emit(self, level: int, text: str) -> None:
        text = clip_line(text)  # a line may quote input: /rosout gets a few KB of it at most
        self._py.log(_PY_LEVELS[level], "[%s] %s", self._node.name, text)
        self._node._publish_log(level, text)

    def debug(self, text: str) -> None:
        self._emit(Log.DEBUG, text)

    def info(self, text: str) -> None:
        self._emit(Log.INFO, text)

    def warn(self, text: str) -> None:
        self._emit(Log.WARN, text)

    def error(self, text: str) -> None:
        self._emit(Log.ERROR, text)

    def fatal(self, text: str) -> None:
        self._emit(Log.FATAL, text)


class Node:
    """A named participant in the graph.

    ``name`` is relative to ``namespace``; ``remaps`` maps resolved names to resolved names
    (``<remap from to>``). Subclasses create their publishers and subscriptions in ``__init__``
    and read their parameters once with :meth:`load_params`.
    """

    def __init__(
        self,
        name: str,
        transport: Transport,
        *,
        namespace: str = "/",
        remaps: Mapping[str, str] | None = None,
    ) -> None:
        check_name(name.lstrip("/"))
        self.transport = transport
        self.namespace = normalize(namespace)
        self.name = normalize(name) if name.startswith("/") else join(self.namespace, name)
        self.remaps = {
            resolve(k, self.namespace, self.name): resolve(v, self.namespace, self.name)
            for k, v in (remaps or {}).items()
        }
        self._handles: list[Handle] = []
        self._closed = False
        transport.register_node(self.name, self._report_error)
        self._rosout = transport.advertise(self.name, "/rosout", Log, latch=False, queue_size=100)
        self.log = NodeLogger(self)

    # --- names and time ---------------------------------------------------------------------

    def resolve(self, name: str) -> str:
        """The global name of ``name`` for this node (namespace, ``~private``, remaps)."""
        return resolve(name, self.namespace, self.name, self.remaps)

    def now(self) -> float:
        """Seconds on the graph's clock."""
        return self.transport.now()

    def stamp(self) -> Time:
        return Time.from_sec(self.now())

    def header(self, frame_id: str = "map") -> Header:
        """A header stamped now in ``frame_id``."""
        return Header(stamp=self.stamp(), frame_id=frame_id)

    # --- topics, services, timers -----------------------------------------------------------

    def _keep(self, handle: H) -> H:
        self._handles.append(handle)
        return handle

    def create_publisher(
        self, topic: str, msg_type: type[Message], *, latch: bool = False, queue_size: int = 10
    ) -> PublisherHandle:
        handle = self.transport.advertise(
            self.name, self.resolve(topic), msg_type, latch=latch, queue_size=queue_size
        )
        return self._keep(handle)

    def create_subscription(
        self,
        topic: str,
        msg_type: type[M],
        callback: Callable[[M], None],
        *,
        queue_size: int = 10,
    ) -> Handle:
        handle = self.transport.subscribe(
            self.name, self.resolve(topic), msg_type, callback, queue_size=queue_size
        )
        return self._keep(handle)

    def create_service(
        self,
        name: str,
        srv_type: ServiceType,
        handler: Callable[[Any], Message],
        *,
        concurrent: bool = False,
    ) -> Handle:
        """Serve ``name``; ``concurrent``: the handler may run beside the node's callbacks
        (see :meth:`Transport.advertise_service`)."""
        handle = self.transport.advertise_service(
            self.name, self.resolve(name), srv_type, handler, concurrent=concurrent
        )
        return self._keep(handle)

    def call_service(
        self, name: str, request: Message, srv_type: ServiceType | None = None
    ) -> Message:
        return self.transport.call_service(self.resolve(name), srv_type, request)

    def caller_waits(self, *, commit: bool = False) -> bool:
        """From a service handler: whether its caller still waits for the answer (see
        :meth:`Transport.caller_waits`)."""
        return self.transport.caller_waits(commit=commit)

    def create_timer(
        self, period: float, callback: Callable[[], None], *, oneshot: bool = False
    ) -> Handle:
        """Call ``callback`` every ``period`` seconds of graph time (once with ``oneshot``)."""
        handle = self.transport.create_timer(self.name, period, callback, oneshot=oneshot)
        return self._keep(handle)

    def create_rate(self, hz: float, callback: Callable[[], None]) -> Handle:
        """A rate loop: ``callback`` at ``hz`` times per second of graph time."""
        if not hz > 0:
            raise ParameterError(f"{self.name}: rate must be positive Hz, got {hz!r}")
        return self.create_timer(1.0 / hz, callback)

    # --- parameters -------------------------------------------------------------------------

    def get_param(self, name: str, default: Any = _MISSING) -> Any:
        try:
            return self.transport.get_param(self.resolve(name))
        except KeyError:
            if default is _MISSING:
                raise ParameterError(
                    f"{self.name}: parameter {self.resolve(name)} is not set"
                ) from None
            return default

    def set_param(self, name: str, value: Any) -> None:
        self.transport.set_param(self.resolve(name), value)

    def load_params(self, cls: type[P]) -> P:
        """Read this node's private parameters (``~name``) into the dataclass ``cls``, validated.

        A private parameter that ``cls`` does not declare is reported as a warning (a typo must
        not pass silently).
        """
        prefix = self.name + "/"
        private = {
            n[len(prefix) :]: self.transport.get_param(n)
            for n in self.transport.param_names()
            if n.startswith(prefix)
        }
        known = {param_name(f) for f in dataclasses.fields(cls)}  # type: ignore[arg-type]
        # A namespace (a dict parameter, e.g. ~planner_parameters) is stored as its leaves:
        # a field of that name takes them all, as one dict.
        for name in known:
            leaves = [k for k in private if k.startswith(name + "/")]
            if leaves and name not in private:
                for leaf in leaves:
                    del private[leaf]
                private[name] = self.transport.get_param(prefix + name)
        params = load_params(cls, private, self.name)
        for extra in sorted(set(private) - known):
            self.log.warn(f"ignoring unknown parameter ~{extra}; known: {', '.join(sorted(known))}")
        return params

    # --- logging and life cycle -------------------------------------------------------------

    def _publish_log(self, level: int, text: str) -> None:
        if self._closed:
            return
        self._rosout.publish(Log(header=self.header(""), level=level, name=self.name, msg=text))

    def _report_error(self, text: str) -> None:
        self.log.error(text)

    def close(self) -> None:
        """Withdraw everything this node registered and leave the graph."""
        if self._closed:
            return
        self._closed = True
        # last made first: timers and subscriptions (made after the publishers they use)
        # stop before those publishers close, so no callback publishes on a closed one
        for handle in reversed(self._handles):
            handle.close()
        self._rosout.close()
        self.transport.unregister_node(self.name)
