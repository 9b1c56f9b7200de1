"""The running system: a launch plan's nodes on one graph, with its clock, sim_control, the
rosbridge endpoint and the page, started in order and stopped in the reverse order."""

from __future__ import annotations

import logging
from collections.abc import Callable, Mapping, Sequence
from types import TracebackType
from typing import TYPE_CHECKING, Any

from dronenav.errors import DronenavError
from dronenav.graph import Clock, LocalGraph, Transport
from dronenav.launch import (
    Launched,
    LaunchPlan,
    NodeTypes,
    RunningNode,
    close_each,
    start_plan,
)
from dronenav.nodes import get_node_type
from dronenav.nodes.sim_control import SimControl
from dronenav.stack.options import DEFAULT_BRIDGE_PORT, HOST, StackOptions
from dronenav.web.access import Access, url_host

if TYPE_CHECKING:  # the servers are imported when a stack starts them: a mission has neither
    from dronenav.web.bridge import RosbridgeServer
    from dronenav.web.server import WebConfig, WebServer

_log = logging.getLogger(__name__)

NodeFactory = Callable[[Transport], RunningNode]
"""Makes a node that no launch file names (``lambda t: FakeGps(t)``); the stack starts it after
the plan's nodes and closes it with them."""


def pick_port(requested: int | None, default: int, host: str = HOST) -> int:
    """The port to listen on: the one asked for, else ``default`` when it is free on ``host``,
    else 0 (any free port)."""
    from dronenav.web.server import port_is_free

    if requested is not None:
        return requested
    return default if port_is_free(host, default) else 0


class Stack:
    """One running system, built from a launch plan and :class:`StackOptions`.

    :meth:`start` sets ``params`` (global names; the plan's own parameters, set next, win on a
    clash), starts the plan's nodes (classes from ``node_types``, by default
    :func:`dronenav.nodes.get_node_type`), then the ``extra_nodes``, the sim_control node, the
    executor thread, the rosbridge endpoint and the page, as the options ask. :meth:`close`
    stops the page, the bridge, the executor and the nodes, in that order; a step that fails
    is logged and the next ones still run. A failed start closes what had started and
    re-raises. A stack starts once: started, or closed (even before its start), it refuses
    another start. Usable as a context manager (which closes it).

    Attributes:
        plan: the launch plan.
        options: how the stack runs.
        sim_control: the sim_control node (None when off or not started).
        bridge: the rosbridge endpoint (None when off or not started).
        web: the page's server (None when off or not started).
        extra_nodes: the nodes ``extra_nodes`` made, in order.
        access: who may connect to the bridge and the page (with the token, made here when the
            options bind beyond loopback without one).
    """

    def __init__(
        self,
        plan: LaunchPlan,
        options: StackOptions | None = None,
        *,
        node_types: NodeTypes = get_node_type,
        params: Mapping[str, Any] | None = None,
        extra_nodes: Sequence[NodeFactory] = (),
    ) -> None:
        self.plan = plan
        self.options = options if options is not None else StackOptions()
        self._graph = LocalGraph(
            Clock(self.options.clock, speed=self.options.speed),
            service_timeout=self.options.service_timeout,
        )
        o = self.options
        self.access = Access.serving(
            o.host, token=o.token, allow_hosts=o.allow_hosts, allow_origins=o.allow_origins
        )
        self._node_types = node_types
        self._params = dict(params or {})
        self._factories = tuple(extra_nodes)
        self._launched: Launched | None = None
        self.extra_nodes: list[RunningNode] = []
        self.sim_control: SimControl | None = None
        self.bridge: RosbridgeServer | None = None
        self.web: WebServer | None = None
        self._started = False
        self._closed = False

    # --- what runs ----------------------------------------------------------------------------

    @property
    def graph(self) -> LocalGraph:
        """The in-process graph every node of the stack runs on."""
        return self._graph

    @property
    def transport(self) -> Transport:
        """The graph, seen as the interface nodes use."""
        return self._graph

    @property
    def launched(self) -> Launched:
        """The plan's started nodes; :class:`DronenavError` before :meth:`start`."""
        if self._launched is None:
            raise DronenavError("stack: not started")
        return self._launched

    @property
    def bridge_url(self) -> str:
        """The rosbridge endpoint's address (``ws://127.0.0.1:9090``), without the token."""
        if self.bridge is None:
            raise DronenavError("stack: no rosbridge endpoint (off, or not started)")
        return f"ws://{url_host(self.options.host)}:{self.bridge.port}"

    @property
    def url(self) -> str:
        """The page's address to open (``http://127.0.0.1:8080/``, with ``?token=...`` when
        the stack has a token)."""
        if self.web is None:
            raise DronenavError("stack: no page (off, or not started)")
        return self.access.with_token(self.web.url)

    @property
    def token(self) -> str | None:
        """The secret clients must give (None: none needed)."""
        return self.access.token

    # --- start and stop -----------------------------------------------------------------------

    def start(self) -> Stack:
        """Start everything the options ask for (see the class); returns the stack."""
        if self._started or self._closed:
            raise DronenavError("stack: already started or closed; a stack starts once")
        self._started = True
        o = self.options
        try:
            for name, value in self._params.items():
                self._graph.set_param(name, value)
            self._launched = start_plan(self.plan, self._graph, node_types=self._node_types)
            for make in self._factories:
                self.extra_nodes.append(make(self._graph))
            if o.sim_control:
                self.sim_control = SimControl(self._graph, self._graph.clock)
            if o.spin_in_background:
                self._graph.start()
            if o.bridge:
                from dronenav.web.bridge import BridgeOptions, RosbridgeServer

                port = pick_port(o.bridge_port, DEFAULT_BRIDGE_PORT, o.host)
                self.bridge = RosbridgeServer(
                    self._graph,
                    o.host,
                    port,
                    access=self.access,
                    options=BridgeOptions(service_timeout=o.service_timeout),
                )
                self.bridge.start()
            if o.page is not None:
                assert self.bridge is not None  # StackOptions: a page needs the bridge
                from dronenav.web.server import WebServer

                self.web = WebServer(self._web_config())
                # The page's origin is known once its port is: the bridge learns it before
                # the page answers anyone, so no page can reach the bridge before it is known.
                self.bridge.access = self.access.with_page_port(self.web.bind())
                self.web.start()
        except BaseException:
            self.close()
            raise
        return self

    def _web_config(self) -> WebConfig:
        from dronenav.web.server import DEFAULT_HTTP_PORT, WebConfig

        page, bridge = self.options.page, self.bridge
        assert page is not None and bridge is not None  # StackOptions: a page needs the bridge
        return WebConfig(
            bridge_port=bridge.port,
            maps_dir=page.maps_dir.expanduser(),
            host=self.options.host,
            port=pick_port(page.http_port, DEFAULT_HTTP_PORT, self.options.host),
            planners=page.planners,
            safe_distance=page.safe_distance,
            planner=page.planner,
            map_file=page.map_file,
            access=self.access,
            current=self._current_settings,
        )

    def _current_settings(self) -> dict[str, Any]:
        """What runs now, for the page's ``/config.json``: the map map_server flies (its
        ``~map_file``, which ``/change_map`` sets) and path_planner's safe distance and planner
        (a refused reconfigure sets them back), each when set and of the right type."""
        wanted = {
            "map_file": ("/map_server/map_file", str),
            "safe_distance": ("/path_planner/safe_distance", int),
            "planner": ("/path_planner/planner", str),
        }
        out: dict[str, Any] = {}
        for key, (name, kind) in wanted.items():
            try:
                value = self._graph.get_param(name)
            except KeyError:
                continue
            if isinstance(value, kind) and not isinstance(value, bool) and value != "":
                out[key] = value
        return out

    def close(self) -> None:
        """Stop the page, the bridge, the executor and the nodes, in that order (idempotent).

        A service handler still hung (its caller gave up) is named in an ERROR line, and not
        waited for: its node closes around it.

        The nodes close in the reverse of their start: sim_control, the extra nodes (last
        first), the plan's nodes (last first). A step that fails is logged and the next ones
        still run; a KeyboardInterrupt in a step is raised once every step has run.
        """
        if self._closed:
            return
        self._closed = True
        for node, service, seconds in self._graph.hung_handlers():
            # Python cannot stop the thread: the stack closes around it, and says so.
            _log.error(
                "stack: %s is still in service %s's handler after %.1f s (its caller gave up "
                "at service_timeout); closing without waiting for it",
                node,
                service,
                seconds,
            )
        steps: list[tuple[str, Callable[[], None]]] = [
            ("the page", self._stop_web),
            ("the rosbridge endpoint", self._stop_bridge),
            ("the executor", self._graph.shutdown),
        ]
        nodes: list[RunningNode] = [self.sim_control] if self.sim_control is not None else []
        nodes.extend(reversed(self.extra_nodes))
        steps.extend((f"node {getattr(node, 'name', node)}", node.close) for node in nodes)
        if self._launched is not None:
            # Launched closes its nodes one step each: one failing or interrupted still lets
            # the others close.
            steps.append(("the plan's nodes", self._launched.close))
        self.sim_control = None
        close_each(steps, _log, "stack")

    def _stop_web(self) -> None:
        web, self.web = self.web, None
        if web is not None:
            web.stop()

    def _stop_bridge(self) -> None:
        bridge, self.bridge = self.bridge, None
        if bridge is not None:
            bridge.stop()

    def __enter__(self) -> Stack:
        return self

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        self.close()
