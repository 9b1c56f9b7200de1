"""slam_mapping: builds the map from the range sensor's scans, as gmapping's slam_gmapping does
(with the pose given by the simulator instead of estimated).

Subscribes ``/uav/sensors/scan`` (sensor_msgs/LaserScan), ``/uav/sensors/gps`` (the pose each
scan is taken from: the latest one) and, unless the grid's geometry is given as parameters,
``/map_metadata`` (nav_msgs/MapMetaData: the map file's size, resolution and origin, never its
cells). Publishes ``/map`` (nav_msgs/OccupancyGrid, latched) every ``~map_update_interval``
seconds when scans have changed it: 0..100 where beams have been (the probability of occupied,
percent), -1 elsewhere. The planner, the page and every other ``/map`` reader use it unchanged.
With each map, while anyone subscribes, ``~frontiers`` (nav_msgs/GridCells, latched, frame of
the map): the centres of the frontier cells the drone can reach from its cell, by
:func:`dronenav.maps.exploration.frontier_cells` (the rule ``dronenav mission --explore`` flies
by), keeping ``~frontier_clearance`` cells from obstacles (fly.launch gives it the planner's
safe distance).

The grid is log-odds with an inverse sensor model (:class:`dronenav.maps.logodds.LogOddsGrid`):
cells along each beam free, the cell where it ended occupied, the rest unknown. A scan that
cannot be used (its ranges' count disagrees with its angles, a range that is NaN or negative,
angles that are not finite, a pose outside the map) is logged and skipped; the map stays.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass

import numpy as np

from dronenav.maps import (
    DEFAULT_MAX_PIXELS,
    cells_to_world,
    geometry_problem,
    world_to_cell,
    world_to_map,
)
from dronenav.maps.exploration import frontier_cells
from dronenav.maps.logodds import InverseSensorModel, LogOddsGrid
from dronenav.msgs import (
    GridCells,
    LaserScan,
    MapMetaData,
    OccupancyGrid,
    Point,
    Pose,
    PoseStamped,
)
from dronenav.nodes._common import StackNode


@dataclass(frozen=True)
class SlamMappingParams:
    """Parameters of slam_mapping (private, ``~name``).

    Attributes:
        map_update_interval: seconds between publications of ``/map`` (gmapping's name).
        resolution: metres per cell; 0: take the geometry from ``/map_metadata``.
        width, height: the grid's size, cells (with ``resolution``).
        origin_x, origin_y: the world position of cell (0, 0)'s lower-left corner, metres.
        l_free, l_occ: the log-odds one reading adds to a crossed cell, and to the cell a beam
            ended in.
        l_clamp: the log-odds are kept within [-l_clamp, l_clamp].
        frame_id: the frame of the published map.
        frontier_clearance: cells the frontiers on ``~frontiers`` keep from obstacles (and the
            drone's way to them), as the planner's safe distance.
    """

    map_update_interval: float = 1.0
    resolution: float = 0.0
    width: int = 0
    height: int = 0
    origin_x: float = 0.0
    origin_y: float = 0.0
    l_free: float = -0.4
    l_occ: float = 0.85
    l_clamp: float = 4.0
    frame_id: str = "map"
    frontier_clearance: int = 0

    def __post_init__(self) -> None:
        if not (math.isfinite(self.map_update_interval) and self.map_update_interval > 0):
            raise ValueError(
                f"map_update_interval must be a positive number of seconds, "
                f"got {self.map_update_interval}"
            )
        if not (math.isfinite(self.resolution) and self.resolution >= 0):
            raise ValueError(f"resolution must be >= 0 m/cell, got {self.resolution}")
        if self.resolution > 0:
            if not (self.width > 0 and self.height > 0):
                raise ValueError(
                    f"width and height must be at least 1 cell with a resolution, "
                    f"got {self.width} x {self.height}"
                )
            problem = mapped_geometry_problem(
                self.width, self.height, self.resolution, (self.origin_x, self.origin_y, 0.0)
            )
            if problem is not None:
                raise ValueError(problem)
        if not all(math.isfinite(v) for v in (self.origin_x, self.origin_y)):
            raise ValueError(f"origin ({self.origin_x}, {self.origin_y}) must be finite")
        self.model  # noqa: B018 -- checks l_free, l_occ and l_clamp
        if not self.frame_id:
            raise ValueError("frame_id must not be empty")
        if not 0 <= self.frontier_clearance <= 1000:
            raise ValueError(
                f"frontier_clearance must be 0 .. 1000 cells, got {self.frontier_clearance}"
            )

    @property
    def model(self) -> InverseSensorModel:
        """The inverse sensor model these parameters describe."""
        return InverseSensorModel(self.l_free, self.l_occ, self.l_clamp)


def mapped_geometry_problem(
    width: int, height: int, resolution: float, origin: tuple[float, float, float]
) -> str | None:
    """Why a grid of this geometry cannot be mapped (outside a map's physical ranges, or more
    cells than a map image may hold), or None."""
    problem = geometry_problem(width, height, resolution, origin)
    if problem is None and width * height > DEFAULT_MAX_PIXELS:
        problem = f"{width} x {height} cells is more than the {DEFAULT_MAX_PIXELS:,} a map may hold"
    return problem


def scan_problem(scan: LaserScan) -> str | None:
    """Why ``scan`` cannot be mapped, or None when it can."""
    angles = (scan.angle_min, scan.angle_max, scan.angle_increment, scan.range_max)
    if not all(math.isfinite(a) for a in angles):
        return f"angles or range_max are not finite: {angles}"
    if not scan.range_max > 0:
        return f"range_max {scan.range_max} is not a positive number of metres"
    if scan.angle_increment == 0:
        expected = 1
    else:
        expected = round((scan.angle_max - scan.angle_min) / scan.angle_increment) + 1
    ranges = np.asarray(scan.ranges)
    if expected != ranges.size:
        return (
            f"{ranges.size} ranges, but angle_min {scan.angle_min:.4f}, angle_max "
            f"{scan.angle_max:.4f} and angle_increment {scan.angle_increment:.4f} make "
            f"{expected} beams"
        )
    if np.isnan(ranges).any():
        return f"range {int(np.flatnonzero(np.isnan(ranges))[0])} is NaN"
    if (ranges < 0).any():
        index = int(np.flatnonzero(ranges < 0)[0])
        return f"range {index} is {float(ranges[index])} m, below 0"
    return None


class SlamMapping(StackNode):
    """The mapper (see the module docstring)."""

    DEFAULT_NAME = "slam_mapping"

    def setup(self, args: tuple[str, ...]) -> None:
        self.reject_args(args)
        self.params = p = self.load_params(SlamMappingParams)
        self.grid: LogOddsGrid | None = None
        self.info: MapMetaData | None = None
        self.pose: tuple[float, float, float] | None = None
        self.scans = 0  # scans mapped
        self.skipped = 0  # scans refused
        self._dirty = False
        self.map_pub = self.create_publisher("/map", OccupancyGrid, latch=True, queue_size=1)
        self.frontier_pub = self.create_publisher("~frontiers", GridCells, latch=True, queue_size=1)
        if p.resolution > 0:
            self._start_grid(
                MapMetaData(
                    resolution=p.resolution,
                    width=p.width,
                    height=p.height,
                    origin=Pose(position=Point(x=p.origin_x, y=p.origin_y)),
                )
            )
        else:
            self.create_subscription("/map_metadata", MapMetaData, self._on_metadata)
        self.create_subscription("/uav/sensors/gps", PoseStamped, self._on_gps, queue_size=1)
        self.create_subscription("/uav/sensors/scan", LaserScan, self._on_scan, queue_size=5)
        self.create_timer(p.map_update_interval, self._publish_if_changed)

    def _start_grid(self, info: MapMetaData) -> None:
        self.info = MapMetaData(
            map_load_time=self.stamp(),
            resolution=info.resolution,
            width=info.width,
            height=info.height,
            origin=info.origin,
        )
        self.grid = LogOddsGrid(info.height, info.width, self.params.model)
        self.log.info(f"mapping a {info.width} X {info.height} map @ {info.resolution:.3f} m/cell")
        self._dirty = True
        self._publish_if_changed()

    def _on_metadata(self, info: MapMetaData) -> None:
        position = info.origin.position
        problem = (
            f"{info.width} x {info.height} cells"
            if not (info.width > 0 and info.height > 0)
            else mapped_geometry_problem(
                info.width,
                info.height,
                info.resolution,
                (position.x, position.y, info.origin.orientation.yaw()),
            )
        )
        if problem is not None:
            self.log.error(f"ignoring /map_metadata: {problem}")
            return
        old = self.info
        same = old is not None and (
            (old.width, old.height, old.resolution, old.origin)
            == (info.width, info.height, info.resolution, info.origin)
        )
        if not same:  # a new map file: a new, empty map
            self._start_grid(info)

    def _on_gps(self, msg: PoseStamped) -> None:
        position = self.pose_position(msg, "/uav/sensors/gps")
        if position is not None:
            yaw = msg.pose.orientation.yaw()
            self.pose = (position[0], position[1], yaw if math.isfinite(yaw) else 0.0)

    def _skip(self, text: str) -> None:
        self.skipped += 1
        # Logged once per kind of fault (its text without the numbers): scans come at 10 Hz.
        kind = re.sub(r"-?[\d.]+(e-?\d+)?", "#", text)
        self.warn_once(f"scan:{kind}", f"skipping a scan on /uav/sensors/scan: {text}; map kept")

    def _on_scan(self, scan: LaserScan) -> None:
        problem = scan_problem(scan)
        if problem is not None:
            self._skip(problem)
            return
        if self.grid is None or self.info is None or self.pose is None:
            return  # nothing to map onto, or from, yet
        x, y, yaw = self.pose
        info = self.info
        origin = info.origin
        map_yaw = origin.orientation.yaw()
        u, v = world_to_map(x, y, info.resolution, (origin.position.x, origin.position.y, map_yaw))
        if not (-0.5 <= u < info.width - 0.5 and -0.5 <= v < info.height - 0.5):
            self._skip(f"the pose ({x:.2f}, {y:.2f}) m is outside the map")
            return
        ranges = np.asarray(scan.ranges, dtype=np.float64)
        angles = scan.angle_min + scan.angle_increment * np.arange(ranges.size)
        use = ranges >= scan.range_min  # shorter readings are to be discarded (LaserScan)
        self.grid.integrate(
            u,
            v,
            (angles + yaw - map_yaw)[use],
            ranges[use] / info.resolution,
            scan.range_max / info.resolution,
        )
        self.scans += 1
        self._dirty = True

    def occupancy_grid(self) -> OccupancyGrid | None:
        """The map as built so far, or None before its geometry is known."""
        if self.grid is None or self.info is None:
            return None
        return OccupancyGrid(
            header=self.header(self.params.frame_id),
            info=self.info,
            data=self.grid.occupancy().ravel(),
        )

    def _publish_if_changed(self) -> None:
        if not self._dirty:
            return
        grid = self.occupancy_grid()
        if grid is not None:
            self._dirty = False
            self.map_pub.publish(grid)
            if self.frontier_pub.subscriber_count() > 0:
                self.frontier_pub.publish(self.frontiers(grid))

    def frontiers(self, grid: OccupancyGrid) -> GridCells:
        """The frontier cells of ``grid`` the drone can reach from where it is (none before a
        pose, or with the drone off the map), as cell centres in metres."""
        info = grid.info
        cells = GridCells(
            header=grid.header, cell_width=info.resolution, cell_height=info.resolution
        )
        if self.pose is None:
            return cells
        col, row = world_to_cell(info, self.pose[0], self.pose[1], check=False)
        occupancy = np.asarray(grid.data).reshape(info.height, info.width)
        found = frontier_cells(occupancy, (row, col), self.params.frontier_clearance)
        centres = cells_to_world(info, found[:, ::-1]).tolist()
        cells.cells = [Point(x=x, y=y) for x, y in centres]
        return cells
