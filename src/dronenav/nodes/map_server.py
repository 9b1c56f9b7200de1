"""map_server: reads a map file and publishes it, as ROS's map_server does.

The map is the launch file's ``args`` (``args="medium0.yaml"``: a path, or the bare name of a
packaged map) or the ``~map_file`` parameter. It is published latched on ``/map``
(nav_msgs/OccupancyGrid) and ``/map_metadata`` (nav_msgs/MapMetaData), logging
``Read a 20 X 20 map @ 1.000 m/cell``. Services: ``change_map`` (nav_msgs/LoadMap, in the
node's namespace, so ``/change_map``) loads another map at run time and sets ``~map_file`` to
it, so the parameter names the map flown; a map that cannot be read is answered with LoadMap's
result code and logged, and the old map (and the parameter) stays; ``static_map``
(nav_msgs/GetMap) returns the current map.

``change_map`` loads beside the graph's callbacks (a ``concurrent`` service): a big map file
stops neither the clock, nor the simulator, nor the planner while it is read, and the old map
stays published until the new one is ready. Changes are applied one at a time, in the order
asked. A change whose caller has given up (its service timeout ran out: it was told the call
failed) is dropped, never applied later: a map read after that is not published, a change
still queued behind another is not read, the old map stays, and a warning says so.
"""

from __future__ import annotations

import threading
from dataclasses import dataclass

from dronenav.graph import ParameterError
from dronenav.maps import MapError, NotAMapFileError, load_map, read_metadata, resolve_map
from dronenav.msgs import (
    GetMap,
    LoadMap,
    LoadMapRequest,
    LoadMapResponse,
    MapMetaData,
    OccupancyGrid,
)
from dronenav.msgs.srvs import GetMapRequest, GetMapResponse
from dronenav.nodes._common import StackNode


@dataclass(frozen=True)
class MapServerParams:
    """Parameters of map_server (private, ``~name``).

    Attributes:
        map_file: the map YAML (a path or a packaged map's name), when not given as args.
        frame_id: the frame of the published map.
    """

    map_file: str | None = None
    frame_id: str = "map"

    def __post_init__(self) -> None:
        if not self.frame_id:
            raise ValueError("frame_id must not be empty")


#: What ``change_map`` says of a path that names no map file, whatever is there.
NO_MAP_FILE = "no map file there (a map YAML file or a packaged map's name)"


class MapLoadError(MapError):
    """A map that could not be loaded, with the LoadMap result code that says why."""

    def __init__(self, message: str, code: int) -> None:
        super().__init__(message)
        self.code = code


class MapServer(StackNode):
    """Publishes a map file on /map and /map_metadata (see the module docstring).

    ``change_map`` can be called by any client of the graph, with any path: where the path
    names no map YAML file (missing, a folder, a device, unreadable, not YAML), the answer and
    the log line are the same whatever is there, so that the service tells nothing about the
    machine's files; a map file's own errors are reported as they are.
    """

    DEFAULT_NAME = "map_server"

    def setup(self, args: tuple[str, ...]) -> None:
        self.params = self.load_params(MapServerParams)
        if len(args) > 1:
            raise ParameterError(f"{self.name}: args must be one map file, got {' '.join(args)!r}")
        source = args[0] if args else self.params.map_file
        if source is None:
            raise ParameterError(
                f"{self.name}: parameter map_file is not set and no map file was given as args"
            )
        try:
            grid = self._load(source)
        except MapLoadError as exc:
            raise ParameterError(f"{self.name}: parameter map_file: {exc}") from None
        self.map_file = source
        self.map_pub = self.create_publisher("/map", OccupancyGrid, latch=True, queue_size=1)
        self.meta_pub = self.create_publisher(
            "/map_metadata", MapMetaData, latch=True, queue_size=1
        )
        self._changing = threading.Lock()  # one change_map at a time
        self.create_service("change_map", LoadMap, self._on_change_map, concurrent=True)
        self.create_service("static_map", GetMap, self._on_static_map)
        self._publish(grid)

    def _load(self, source: str) -> OccupancyGrid:
        """Load ``source``, or raise :class:`MapLoadError` with the LoadMap result code and
        what is wrong."""
        try:
            path = resolve_map(source)
            read_metadata(path)
        except NotAMapFileError as exc:
            raise MapLoadError(str(exc), LoadMapResponse.RESULT_MAP_DOES_NOT_EXIST) from None
        except MapError as exc:
            raise MapLoadError(str(exc), LoadMapResponse.RESULT_INVALID_MAP_METADATA) from None
        try:
            return load_map(path, frame_id=self.params.frame_id, stamp=self.stamp())
        except MapError as exc:
            raise MapLoadError(str(exc), LoadMapResponse.RESULT_INVALID_MAP_DATA) from None

    def _read(self, source: str) -> OccupancyGrid:
        """:meth:`_load` for a request from the graph: where ``source`` names no map file, the
        error says only that, whatever is there (see the module docstring)."""
        try:
            return self._load(source)
        except MapLoadError as exc:
            if exc.code != LoadMapResponse.RESULT_MAP_DOES_NOT_EXIST:
                raise
            raise MapLoadError(NO_MAP_FILE, exc.code) from None

    def _publish(self, grid: OccupancyGrid) -> None:
        info = grid.info
        self.log.info(f"Read a {info.width} X {info.height} map @ {info.resolution:.3f} m/cell")
        self.grid = grid
        self.map_pub.publish(grid)
        self.meta_pub.publish(info)

    def _on_change_map(self, request: LoadMapRequest) -> LoadMapResponse:
        # Beside the callbacks: this reads files and publishes, and touches no state a callback
        # changes; the current map is one reference, swapped once the new one is whole.
        with self._changing:
            if not self.caller_waits():  # queued behind another change past its timeout
                return self._dropped(request.map_url, "before it was read")
            try:
                grid = self._read(request.map_url)
            except MapLoadError as exc:
                self.log.error(
                    f"change_map: cannot load {request.map_url!r}, keeping the map: {exc}"
                )
                return LoadMapResponse(result=exc.code)
            # The caller was told the call failed once its time ran out: a map it no longer
            # waits for must not replace the one flown. Past this point it gets the answer.
            if not self.caller_waits(commit=True):
                return self._dropped(request.map_url, "once read")
            self.log.info(f"change_map: loading {request.map_url}")
            self.map_file = request.map_url
            self.set_param("~map_file", request.map_url)
            self._publish(grid)
        return LoadMapResponse(map=grid, result=LoadMapResponse.RESULT_SUCCESS)

    def _dropped(self, map_url: str, when: str) -> LoadMapResponse:
        self.log.warn(
            f"change_map: {map_url!r} dropped {when}: its caller gave up waiting "
            "(service_timeout), keeping the map"
        )
        return LoadMapResponse(result=LoadMapResponse.RESULT_UNDEFINED_FAILURE)

    def _on_static_map(self, request: GetMapRequest) -> GetMapResponse:
        return GetMapResponse(map=self.grid)
