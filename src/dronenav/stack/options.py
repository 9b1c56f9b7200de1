"""How a running stack is assembled: clock, sim_control, rosbridge endpoint and page."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

from dronenav.errors import DronenavError
from dronenav.graph import DEFAULT_SERVICE_TIMEOUT, ClockMode
from dronenav.inputs import range_problem
from dronenav.planning import DEFAULT_PLANNER
from dronenav.web.access import Access
from dronenav.web.bridge import DEFAULT_HOST
from dronenav.web.bridge import DEFAULT_PORT as DEFAULT_BRIDGE_PORT

#: The address the rosbridge endpoint and the page listen on: this machine only.
HOST = DEFAULT_HOST


def check_service_timeout(seconds: float) -> None:
    """Refuse a service timeout that is not 0.1 .. 3600 seconds (``--service-timeout``)."""
    if isinstance(seconds, bool) or not isinstance(seconds, int | float):
        raise DronenavError(f"--service-timeout must be seconds, got {seconds!r}")
    problem = range_problem("--service-timeout", seconds, 0.1, 3600.0, "s")
    if problem is not None:
        raise DronenavError(problem)


def _check_port(what: str, port: int | None) -> None:
    if port is None:
        return
    if isinstance(port, bool) or not isinstance(port, int) or not 0 <= port <= 65535:
        raise DronenavError(f"stack: {what} must be a TCP port 0..65535 or None, got {port!r}")


@dataclass(frozen=True)
class PageOptions:
    """The page's HTTP server and what it tells the page.

    Attributes:
        maps_dir: where the page's editor saves maps and where the page lists them from.
        http_port: the page's TCP port; None: 8080, or any free one when 8080 is taken;
            0: any free one.
        planners: the planner names the page offers.
        safe_distance: the safe distance the stack started with, cells (shown by the page).
        planner: the planner the stack started with.
        map_file: the map the stack started with, as map_server was given it ("" unknown).
    """

    maps_dir: Path
    http_port: int | None = None
    planners: tuple[str, ...] = (DEFAULT_PLANNER,)
    safe_distance: int = 1
    planner: str = DEFAULT_PLANNER
    map_file: str = ""

    def __post_init__(self) -> None:
        _check_port("the page's http_port", self.http_port)


@dataclass(frozen=True)
class StackOptions:
    """What runs around a launch plan's nodes.

    Attributes:
        clock: ``ClockMode.WALL`` (wall time times ``speed``, for people and browsers) or
            ``ClockMode.SIM`` (simulated time, as fast as the CPU allows).
        speed: the wall clock's speed factor (1.0: real time).
        spin_in_background: spin the graph in its own thread from ``start()`` on; False: the
            caller spins it (``stack.graph.spin(...)``), as a mission does.
        sim_control: add the sim_control node (``/sim/pause``, ``/sim/speed``, ``/sim/status``).
        bridge: serve the rosbridge WebSocket endpoint on ``host:bridge_port``.
        bridge_port: None: 9090, or any free port when 9090 is taken; 0: any free port;
            otherwise exactly that port (taken: the start fails).
        page: serve the web page (it needs the bridge); None: no page.
        host: the address the bridge and the page listen on.
        token: the secret clients must give (see :mod:`dronenav.web.access`); None: none on
            loopback, a new one when ``host`` is beyond loopback.
        allow_hosts: more names accepted in ``Host`` (``--allow-host``).
        allow_origins: more web origins accepted (``--allow-origin``).
        service_timeout: seconds a service call waits for its handler (a node's or a bridge
            client's) before it fails (``--service-timeout``).
    """

    clock: ClockMode = ClockMode.WALL
    speed: float = 1.0
    spin_in_background: bool = True
    sim_control: bool = False
    bridge: bool = True
    bridge_port: int | None = None
    page: PageOptions | None = None
    host: str = HOST
    token: str | None = field(default=None, repr=False)
    allow_hosts: tuple[str, ...] = ()
    allow_origins: tuple[str, ...] = ()
    service_timeout: float = DEFAULT_SERVICE_TIMEOUT

    def __post_init__(self) -> None:
        Access(self.allow_hosts, self.allow_origins, self.token)  # one line naming a bad value
        check_service_timeout(self.service_timeout)
        if not isinstance(self.clock, ClockMode):
            raise DronenavError(
                f"stack: clock must be a ClockMode (sim or wall), got {self.clock!r}"
            )
        if not (
            isinstance(self.speed, int | float) and math.isfinite(self.speed) and self.speed > 0
        ):
            raise DronenavError(
                f"stack: speed must be a positive finite factor, got {self.speed!r}"
            )
        _check_port("bridge_port", self.bridge_port)
        if self.page is not None and not self.bridge:
            raise DronenavError(
                "stack: the page talks to the stack through the bridge: give bridge=True"
            )


@dataclass(frozen=True)
class RunOptions:
    """What ``dronenav launch`` and ``dronenav run`` ask for: ``speed`` times wall time, and
    the rosbridge endpoint on ``host:port`` unless ``bridge`` is false (``port=0``: any free
    port; a taken port is an error, not a silent move), open to the clients ``token``,
    ``allow_hosts`` and ``allow_origins`` let in (as :class:`StackOptions`); with ``page``
    (``dronenav launch --page``) the page too, and the sim_control node its Pause and Speed
    need."""

    speed: float = 1.0
    bridge: bool = True
    host: str = HOST
    port: int = DEFAULT_BRIDGE_PORT
    token: str | None = field(default=None, repr=False)
    allow_hosts: tuple[str, ...] = ()
    allow_origins: tuple[str, ...] = ()
    page: PageOptions | None = None
    service_timeout: float = DEFAULT_SERVICE_TIMEOUT

    def __post_init__(self) -> None:
        check_service_timeout(self.service_timeout)
        if self.page is not None and not self.bridge:
            raise DronenavError("--page talks to the stack through the bridge: drop --no-bridge")
        if not (self.speed > 0 and self.speed < float("inf")):
            raise DronenavError(f"--speed must be a positive factor, got {self.speed!r}")
        if not 0 <= self.port <= 65535:
            raise DronenavError(f"--port must be 0..65535, got {self.port}")

    def stack_options(self) -> StackOptions:
        """The wall-clock stack these options describe (sim_control and the page with
        ``page``)."""
        return StackOptions(
            clock=ClockMode.WALL,
            speed=self.speed,
            sim_control=self.page is not None,
            bridge=self.bridge,
            bridge_port=self.port,
            page=self.page,
            host=self.host,
            token=self.token,
            allow_hosts=self.allow_hosts,
            allow_origins=self.allow_origins,
            service_timeout=self.service_timeout,
        )
