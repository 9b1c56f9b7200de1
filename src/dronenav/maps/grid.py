"""Occupancy grids as arrays, and map cells <-> world coordinates (REP 103).

Conventions (those of ROS ``nav_msgs/OccupancyGrid`` and map_server):

- Map cell ``(i, j)``: ``i`` is the cell's x index (image column, left to right), ``j`` its y
  index (image row counted from the *bottom*). Cell (0, 0) is the image's bottom-left pixel.
- ``data[i + width * j]`` is cell ``(i, j)``; as an array, ``array[j, i]``, shape
  ``(height, width)``, row 0 the bottom row.
- The origin pose ``(x, y, yaw)`` (metres, radians) is where cell (0, 0)'s outer corner lies in
  the world; the grid is rotated by ``yaw`` about it. The centre of cell ``(i, j)`` is
  ``origin + R(yaw) @ ((i + 0.5) * resolution, (j + 0.5) * resolution)``.

:func:`map_to_world` and :func:`world_to_map` are that rule and its inverse; every other
conversion here (and the planner's and the simulator's) goes through them.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import TypeVar

import numpy as np
import numpy.typing as npt

from dronenav.inputs import quote
from dronenav.maps.errors import MapError
from dronenav.maps.metadata import check_resolution
from dronenav.msgs import Header, MapMetaData, OccupancyGrid, Point, Pose, Quaternion, Time

GridLike = OccupancyGrid | MapMetaData
#: A coordinate: one number, or an array of them (converted element by element).
Coordinate = TypeVar("Coordinate", float, npt.NDArray[np.float64])


def map_to_world(
    i: Coordinate, j: Coordinate, resolution: float, origin: Sequence[float]
) -> tuple[Coordinate, Coordinate]:
    """World position ``(x, y)`` in metres of map coordinates ``(i, j)`` (REP 103).

    ``i`` counts cells along the map's x axis (image columns), ``j`` along its y axis (image
    rows from the bottom); whole numbers are cell centres, so cell ``(i, j)`` spans
    ``i - 0.5 .. i + 0.5``. ``origin`` is ``(x, y, yaw)`` of cell (0, 0)'s outer corner (metres,
    radians): ``world = origin + R(yaw) @ ((i + 0.5, j + 0.5) * resolution)``. Numbers give
    numbers, arrays give arrays.
    """
    ox, oy, yaw = origin
    c, s = math.cos(yaw), math.sin(yaw)
    lx = (i + 0.5) * resolution
    ly = (j + 0.5) * resolution
    return ox + c * lx - s * ly, oy + s * lx + c * ly


def world_to_map(
    x: Coordinate, y: Coordinate, resolution: float, origin: Sequence[float]
) -> tuple[Coordinate, Coordinate]:
    """The inverse of :func:`map_to_world`: map coordinates ``(i, j)`` of world ``(x, y)``.

    The cell holding the point is ``(floor(i + 0.5), floor(j + 0.5))``; a point on a cell
    border belongs to the cell above / to the right.
    """
    ox, oy, yaw = origin
    c, s = math.cos(yaw), math.sin(yaw)
    dx, dy = x - ox, y - oy
    return (c * dx + s * dy) / resolution - 0.5, (-s * dx + c * dy) / resolution - 0.5


def _info(grid: GridLike) -> MapMetaData:
    return grid.info if isinstance(grid, OccupancyGrid) else grid


def origin_pose(grid: GridLike) -> tuple[float, float, float]:
    """The map origin as ``(x, y, yaw)``: metres, metres, radians."""
    origin = _info(grid).origin
    return origin.position.x, origin.position.y, origin.orientation.yaw()


def make_grid(
    cells: npt.ArrayLike,
    resolution: float,
    origin: Sequence[float] = (0.0, 0.0, 0.0),
    *,
    frame_id: str = "map",
    stamp: Time | None = None,
) -> OccupancyGrid:
    """Build an ``OccupancyGrid`` from a ``(height, width)`` array in ROS order (row 0 = bottom).

    Args:
        cells: cell values (-1 unknown, 0..100 occupancy; any int8 for raw maps).
        resolution: metres per cell (finite, > 0).
        origin: ``(x, y, yaw)`` of cell (0, 0)'s outer corner, metres and radians.
        frame_id: the header's frame.
        stamp: header stamp and ``info.map_load_time`` (zero when not given).

    Raises:
        MapError: not a non-empty 2-D array of int8-sized integers, bad resolution or origin.
    """
    array = np.asarray(cells)
    if array.ndim != 2 or array.size == 0:
        raise MapError(f"map cells must be a non-empty 2-D array, got shape {array.shape}")
    if array.dtype != np.int8:
        if array.dtype.kind not in "iu":
            raise MapError(f"map cells must be integers, got dtype {array.dtype}")
        if array.min() < -128 or array.max() > 127:
            raise MapError(
                f"map cells must fit int8 (-1 unknown, 0..100), got [{array.min()}, {array.max()}]"
            )
        array = array.astype(np.int8)
    check_resolution(float(resolution), "map")
    if len(origin) != 3 or not all(math.isfinite(float(v)) for v in origin):
        raise MapError(f"map origin must be three finite numbers (x, y, yaw), got {quote(origin)}")
    x, y, yaw = (float(v) for v in origin)
    when = stamp if stamp is not None else Time()
    height, width = array.shape
    info = MapMetaData(
        map_load_time=when,
        resolution=float(resolution),
        width=int(width),
        height=int(height),
        origin=Pose(position=Point(x=x, y=y, z=0.0), orientation=Quaternion.from_yaw(yaw)),
    )
    data = np.ascontiguousarray(array).reshape(-1)
    return OccupancyGrid(header=Header(frame_id=frame_id, stamp=when), info=info, data=data)


#: The inverse of :func:`grid_to_array` (``array[y, x]``, row 0 the bottom row): :func:`make_grid`.
array_to_grid = make_grid


def grid_to_array(grid: OccupancyGrid) -> npt.NDArray[np.int8]:
    """The grid's cells as a ``(height, width)`` int8 array: ``array[y, x]``, row 0 = bottom.

    The array is a read-only view of ``grid.data`` (no copy); copy it before writing.

    Raises:
        MapError: ``data`` does not hold ``width * height`` cells.
    """
    info = grid.info
    data = np.asarray(grid.data)
    if data.size != info.width * info.height:
        raise MapError(
            f"map data has {data.size} cells, but width x height is "
            f"{info.width} x {info.height} = {info.width * info.height}"
        )
    view = data.reshape(info.height, info.width).view()
    view.flags.writeable = False
    return view


def cell_to_world(grid: GridLike, i: float, j: float) -> tuple[float, float]:
    """World position (metres) of the centre of cell ``(i, j)``.

    ``i`` is the cell's x index (column), ``j`` its y index (row from the bottom). Indices
    outside the map are converted too (no check).
    """
    info = _info(grid)
    return map_to_world(float(i), float(j), info.resolution, origin_pose(info))


def world_to_cell(grid: GridLike, x: float, y: float, *, check: bool = True) -> tuple[int, int]:
    """The cell ``(i, j)`` containing world point ``(x, y)`` (metres).

    ``i`` is the column (x index), ``j`` the row from the bottom (y index); points on a cell
    border belong to the cell above / to the right (floor).

    Args:
        check: raise :class:`MapError` when the point is outside the map; with
            ``check=False`` out-of-map indices are returned as they are.

    Raises:
        MapError: ``x`` or ``y`` is NaN or infinite (with or without ``check``: such a point
            has no cell), or the point is outside the map and ``check`` is set.
    """
    if not (math.isfinite(x) and math.isfinite(y)):
        raise MapError(f"world point ({x:g}, {y:g}) m is not a finite position")
    info = _info(grid)
    u, v = world_to_map(float(x), float(y), info.resolution, origin_pose(info))
    i, j = math.floor(u + 0.5), math.floor(v + 0.5)
    if check and not (0 <= i < info.width and 0 <= j < info.height):
        x0, y0, x1, y1 = world_bounds(info)
        raise MapError(
            f"world point ({x:g}, {y:g}) m is outside the map (cell ({i}, {j}) of "
            f"{info.width} x {info.height}; map spans x {x0:g}..{x1:g} m, y {y0:g}..{y1:g} m)"
        )
    return i, j


def cells_to_world(grid: GridLike, cells: npt.ArrayLike) -> npt.NDArray[np.float64]:
    """Vectorised :func:`cell_to_world`: ``(N, 2)`` cells ``(i, j)`` -> ``(N, 2)`` metres."""
    info = _info(grid)
    ij = np.asarray(cells, dtype=np.float64).reshape(-1, 2)
    x, y = map_to_world(ij[:, 0], ij[:, 1], info.resolution, origin_pose(info))
    return np.stack([x, y], axis=1)


def world_to_cells(grid: GridLike, points: npt.ArrayLike) -> npt.NDArray[np.int64]:
    """Vectorised :func:`world_to_cell` without the bounds check: ``(N, 2)`` -> ``(N, 2)``."""
    info = _info(grid)
    xy = np.asarray(points, dtype=np.float64).reshape(-1, 2)
    u, v = world_to_map(xy[:, 0], xy[:, 1], info.resolution, origin_pose(info))
    return np.floor(np.stack([u, v], axis=1) + 0.5).astype(np.int64)


def in_bounds(grid: GridLike, i: int, j: int) -> bool:
    """Whether cell ``(i, j)`` (column, row from the bottom) lies on the map."""
    info = _info(grid)
    return 0 <= i < info.width and 0 <= j < info.height


def world_bounds(grid: GridLike) -> tuple[float, float, float, float]:
    """``(x_min, y_min, x_max, y_max)`` in metres: the world box around the map's four corners."""
    info = _info(grid)
    # The outer corners of the corner cells, in map coordinates (cell centres are whole).
    i = np.array([0, info.width, 0, info.width], dtype=np.float64) - 0.5
    j = np.array([0, 0, info.height, info.height], dtype=np.float64) - 0.5
    xs, ys = map_to_world(i, j, info.resolution, origin_pose(info))
    return float(xs.min()), float(ys.min()), float(xs.max()), float(ys.max())


def cell_counts(grid: OccupancyGrid) -> dict[str, int]:
    """How many cells are free (0), occupied (100), unknown (-1), in between (1..99), or
    hold another value (only raw maps have those)."""
    data = np.asarray(grid.data)
    free = int(np.count_nonzero(data == 0))
    occupied = int(np.count_nonzero(data == 100))
    unknown = int(np.count_nonzero(data == -1))
    between = int(np.count_nonzero((data > 0) & (data < 100)))
    return {
        "free": free,
        "occupied": occupied,
        "unknown": unknown,
        "partial": between,
        "other": int(data.size) - free - occupied - unknown - between,
    }
