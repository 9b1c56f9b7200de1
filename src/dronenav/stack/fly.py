"""The stack ``dronenav fly`` runs: ``fly.launch`` on the wall clock, sim_control, the rosbridge
endpoint and the page.

``fly.launch`` starts map_server, path_planner, state_safety, position_controller and
quadrotor_sim with the map, safe distance and planner given; the bridge listens on 9090 and the
page on 8080 (127.0.0.1), or on free ports when those are taken.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

from dronenav.bags import Recorder, recording_format
from dronenav.errors import DronenavError
from dronenav.graph import DEFAULT_SERVICE_TIMEOUT, ClockMode
from dronenav.inputs import quote
from dronenav.launch import LaunchPlan, load_launch
from dronenav.maps import data_dir, load_map, resolve_map
from dronenav.planning import DEFAULT_PLANNER, UnknownPlannerError
from dronenav.planning.bugs import BUG_ALGORITHMS
from dronenav.planning.planners.registry import check_planner, planner_names
from dronenav.planning.planners.spec import PlannerSpecError, parse_planner_spec
from dronenav.stack.assembly import Stack
from dronenav.stack.options import HOST, PageOptions, StackOptions, check_service_timeout

#: The map ``dronenav fly`` flies when none is given.
DEFAULT_MAP = "medium0.yaml"


def default_maps_dir() -> Path:
    """Where edited maps are saved unless ``--maps-dir`` says otherwise: ``~/dronenav-maps``."""
    return Path.home() / "dronenav-maps"


@dataclass(frozen=True)
class FlyOptions:
    """What ``dronenav fly`` starts.

    Attributes:
        map_file: a packaged map's name (``medium0.yaml``) or a path to a map YAML file.
        safe_distance: cells the planner keeps between the path and obstacles.
        planner: a planner's name, ``FILE.py:CLASS`` or ``MODULE:CLASS`` (a file's path is
            made absolute here).
        bridge_port: the rosbridge WebSocket port; None: 9090, or a free one when it is taken.
        http_port: the page's port; None: 8080, or a free one when it is taken. 0: any.
        maps_dir: where the page's editor saves maps and where the page lists them from.
        speed: the clock's speed factor (1.0: real time).
        open_browser: whether the command opens the page in a web browser when there is a
            display (the stack itself never does).
        host: the address the bridge and the page listen on (beyond loopback: a token).
        token: the secret clients must give; None: none on loopback, else a new one.
        allow_hosts: more names accepted in ``Host`` (``--allow-host``).
        allow_origins: more web origins accepted (``--allow-origin``).
        navigator: "planner" (path_planner), or a Bug algorithm flying on the range sensor
            alone (``fly.launch navigator:=bug1``): bug0, bug1, bug2 or tangent.
        service_timeout: seconds a service call waits for its handler (``--service-timeout``).
        record: a ``.bag`` or ``.mcap`` file to record every topic to while flying; None: none.
        map_source: where ``/map`` comes from, as fly.launch's ``map_source``: "file" (the map
            file) or "sensed" (slam_mapping builds it in flight from the range sensor; the map
            file is then the world the sensor sees and the drone can hit).
    """

    map_file: str = DEFAULT_MAP
    safe_distance: int = 1
    planner: str = DEFAULT_PLANNER
    bridge_port: int | None = None
    http_port: int | None = None
    maps_dir: Path = field(default_factory=default_maps_dir)
    speed: float = 1.0
    open_browser: bool = True
    host: str = HOST
    token: str | None = field(default=None, repr=False)
    allow_hosts: tuple[str, ...] = ()
    allow_origins: tuple[str, ...] = ()
    navigator: str = "planner"
    service_timeout: float = DEFAULT_SERVICE_TIMEOUT
    record: Path | None = None
    map_source: str = "file"

    def __post_init__(self) -> None:
        if self.map_source not in MAP_SOURCES:
            raise DronenavError(
                f"--map-source must be {' or '.join(MAP_SOURCES)}, got {quote(self.map_source)}"
            )
        if self.navigator not in ("planner", *BUG_ALGORITHMS):
            raise DronenavError(
                f"--navigator must be planner, {', '.join(BUG_ALGORITHMS)}; got {self.navigator!r}"
            )
        check_service_timeout(self.service_timeout)
        if self.record is not None:
            recording_format(Path(self.record))
        if not isinstance(self.safe_distance, int) or self.safe_distance < 0:
            raise DronenavError(
                f"--safe-distance must be a whole number of cells >= 0, got {self.safe_distance}"
            )
        object.__setattr__(self, "planner", planner_argument(self.planner))
        if not (math.isfinite(self.speed) and 0.01 <= self.speed <= 100):
            raise DronenavError(f"--speed must be a factor in 0.01 .. 100, got {self.speed}")
        for flag, port in (("--port", self.bridge_port), ("--http-port", self.http_port)):
            if port is not None and not 0 <= port <= 65535:
                raise DronenavError(f"{flag} must be a TCP port 0..65535, got {port}")


def planner_argument(planner: str) -> str:
    """``planner`` as fly.launch's path_planner takes it: a name as is, a file's path made
    absolute (the node, the page and the log then name the same file whatever the folder).
    Nothing is imported: the user's code runs only in the path_planner's worker.

    Raises:
        DronenavError: an unknown name (listing the known ones), a missing file, a bad spec.
    """
    try:
        check_planner(planner)
    except PlannerSpecError as exc:
        raise DronenavError(f"--planner: {exc}") from None
    except UnknownPlannerError:
        known = ", ".join(planner_names())
        raise DronenavError(
            f"--planner {quote(planner)} is unknown; known: {known}; or a class in a file or a "
            "module: my_astar.py:AStarPlanner, mypkg.planning:MyPlanner"
        ) from None
    return parse_planner_spec(planner).absolute().text


def page_planners(planner: str) -> tuple[str, ...]:
    """The planners the page offers: every name (entry points included) and ``planner``."""
    names = planner_names()
    return names if planner in names else (*names, planner)


def map_argument(map_file: str, maps_dir: Path | None = None) -> str:
    """``map_file`` as fly.launch's map_server takes it: a packaged name as is, a path or a
    map saved in ``maps_dir`` by name (``my_trap``) made absolute (so the page's /change_map
    and the log show where it came from)."""
    # MapError names the file, lists the packaged maps and suggests the nearest names
    path = resolve_map(map_file, () if maps_dir is None else (maps_dir,))
    load_map(path)  # a bad map is its own one-line error here, not a node failing to start
    if Path(map_file).expanduser().is_file() or path.parent.resolve() != data_dir().resolve():
        return str(path.resolve())
    return map_file


#: fly.launch's ``map_source`` choices: the map file on /map, or the map built in flight.
MAP_SOURCES = ("file", "sensed")


def fly_plan(
    map_file: str,
    safe_distance: int,
    planner: str,
    *,
    map_source: str = "file",
    extra_args: dict[str, str] | None = None,
) -> LaunchPlan:
    """``fly.launch`` with its ``map_file``, ``safe_distance``, ``planner`` and
    ``map_source`` args, and any ``extra_args`` (``unknown``, ``beams``, ...)."""
    if map_source not in MAP_SOURCES:
        raise DronenavError(
            f"map_source must be {' or '.join(MAP_SOURCES)}, got {quote(map_source)}"
        )
    args = {
        "map_file": map_file,
        "safe_distance": str(safe_distance),
        "planner": planner,
        **({"map_source": map_source} if map_source != MAP_SOURCES[0] else {}),
        **(extra_args or {}),
    }
    return load_launch("fly.launch", args)


def fly_page(options: FlyOptions, map_file: str) -> PageOptions:
    """The page ``dronenav fly`` serves for ``options``, flying ``map_file`` (as
    :func:`map_argument` gives it)."""
    return PageOptions(
        maps_dir=options.maps_dir,
        http_port=options.http_port,
        planners=page_planners(options.planner),
        safe_distance=options.safe_distance,
        planner=options.planner,
        map_file=map_file,
    )


def fly_stack(options: FlyOptions) -> Stack:
    """The (not yet started) stack of ``dronenav fly`` for ``options``; the map is checked
    here, so a bad one is a one-line :class:`DronenavError` before anything starts."""
    map_file = map_argument(options.map_file, options.maps_dir)
    page = fly_page(options, map_file)
    stack_options = StackOptions(
        clock=ClockMode.WALL,
        speed=options.speed,
        sim_control=True,
        bridge=True,
        bridge_port=options.bridge_port,
        page=page,
        host=options.host,
        token=options.token,
        allow_hosts=options.allow_hosts,
        allow_origins=options.allow_origins,
        service_timeout=options.service_timeout,
    )
    record = options.record
    extra = [] if record is None else [lambda t: Recorder(t, record)]
    # A Bug navigator's boundary following needs a denser scan than the lab's 8 beams.
    bug = {} if options.navigator == "planner" else {"navigator": options.navigator, "beams": "72"}
    plan = fly_plan(
        map_file,
        options.safe_distance,
        options.planner,
        map_source=options.map_source,
        extra_args=bug,
    )
    return Stack(plan, stack_options, extra_nodes=extra)
