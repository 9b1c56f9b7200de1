"""From an occupancy grid to the planning cost grid: obstacles, inflation, distance field.

The occupancy grid is what a map says (``-1`` unknown, ``0..100`` occupancy, as in a ROS
``nav_msgs/OccupancyGrid``); the cost grid is what a planner searches: every cell is
:data:`FREE`, :data:`ZONE` (free, but within the safe distance of an obstacle) or
:data:`BLOCKED` (an obstacle). The two are kept apart: planning never writes into the map.

Arrays are indexed ``grid[i, j]``: row ``i``, column ``j``; distances are in cells.
Inflation is a distance transform cut off at the radius (:mod:`dronenav.planning._kernels.inflate`),
linear in the number of cells whatever the radius; :func:`obstacle_distance` is scipy's full
transform (chessboard or Euclidean).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from dronenav.maps import DEFAULT_OCCUPIED_THRESHOLD
from dronenav.planning._kernels.inflate import inflate_cutoff
from dronenav.planning.errors import InvalidMapError, InvalidOptionError
from dronenav.planning.options import (
    Inflation,
    PlanOptions,
    Unknown,
    parse_inflation,
    parse_unknown,
)

#: Cost-grid class of a cell that is free and farther than the safe distance from obstacles.
FREE = np.uint8(0)
#: Cost-grid class of a free cell within the safe distance of an obstacle (the inflated zone).
ZONE = np.uint8(1)
#: Cost-grid class of an obstacle cell.
BLOCKED = np.uint8(2)

BoolGrid = npt.NDArray[np.bool_]


def _as_array(value: npt.ArrayLike, name: str) -> np.ndarray:
    """``np.asarray(value)``, or InvalidMapError when it is not a rectangular array."""
    try:
        return np.asarray(value)
    except (ValueError, TypeError) as exc:  # ragged nested lists, odd objects
        raise InvalidMapError(f"{name} is not a rectangular array: {exc}") from None


def as_occupancy(grid: npt.ArrayLike) -> npt.NDArray[np.int16]:
    """Check an occupancy grid and return it as a 2-D int16 array (a copy).

    Raises:
        InvalidMapError: not 2-D, empty, not integral, or a value outside ``-1..100``.
    """
    array = _as_array(grid, "occupancy grid")
    if array.ndim != 2:
        raise InvalidMapError(f"occupancy grid must be 2-D, got shape {array.shape}")
    if array.size == 0:
        raise InvalidMapError(f"occupancy grid is empty (shape {array.shape})")
    if array.dtype == np.bool_ or not np.issubdtype(array.dtype, np.number):
        raise InvalidMapError(f"occupancy grid must hold integers, got dtype {array.dtype}")
    if not np.issubdtype(array.dtype, np.integer) and (
        not np.all(np.isfinite(array)) or np.any(array != np.round(array))
    ):
        raise InvalidMapError(
            f"occupancy grid must hold integers -1..100, got dtype {array.dtype} "
            "with fractional or non-finite values"
        )
    low, high = array.min(), array.max()
    if low < -1 or high > 100:
        bad = array[(array < -1) | (array > 100)]
        where = np.argwhere((array < -1) | (array > 100))[0]
        raise InvalidMapError(
            f"occupancy values must be -1 (unknown) or 0..100, got {bad[0]} at cell "
            f"(i={where[0]}, j={where[1]}) ({bad.size} bad cells)"
        )
    return array.astype(np.int16)


def occupancy_blocked(
    grid: npt.ArrayLike,
    occupied_threshold: int = DEFAULT_OCCUPIED_THRESHOLD,
    unknown: Unknown | str = Unknown.OBSTACLE,
) -> BoolGrid:
    """Obstacle mask of an occupancy grid.

    A known cell is an obstacle when its occupancy is ``>= occupied_threshold`` (default 65,
    map_server's ``occupied_thresh`` 0.65); an unknown cell (-1) is one when
    ``unknown == "obstacle"``.
    """
    options = PlanOptions(occupied_threshold=occupied_threshold, unknown=parse_unknown(unknown))
    occupancy = as_occupancy(grid)
    blocked = occupancy >= options.occupied_threshold
    if options.unknown is Unknown.OBSTACLE:
        blocked |= occupancy < 0
    return blocked


def _check_blocked(blocked: npt.ArrayLike) -> BoolGrid:
    array = _as_array(blocked, "obstacle mask")
    if array.ndim != 2:
        raise InvalidMapError(f"obstacle mask must be 2-D, got shape {array.shape}")
    return array.astype(bool, copy=False)


def obstacle_distance(
    blocked: npt.ArrayLike, shape: Inflation | str = Inflation.CIRCLE
) -> npt.NDArray[np.float64]:
    """Distance from every cell centre to the nearest obstacle cell centre, in cells.

    ``shape`` picks the metric: ``"circle"`` Euclidean, ``"square"`` Chebyshev (chessboard).
    Obstacle cells are 0; with no obstacle at all every cell is ``inf``. A visualiser uses this
    to shade the inflated zone darker near the obstacles.
    """
    mask = _check_blocked(blocked)
    metric = parse_inflation(shape)
    if not mask.any():
        return np.full(mask.shape, np.inf)
    from scipy import ndimage  # scipy.ndimage takes ~0.3 s to import: only where it is used

    if metric is Inflation.SQUARE:
        # The chamfer transform is exact for the chessboard metric and runs in integers.
        return ndimage.distance_transform_cdt(~mask, metric="chessboard").astype(np.float64)
    return np.asarray(ndimage.distance_transform_edt(~mask), dtype=np.float64)


def inflate_obstacles(
    blocked: npt.ArrayLike, radius_cells: int, shape: Inflation | str = Inflation.SQUARE
) -> BoolGrid:
    """Obstacles grown by ``radius_cells``: every cell within that distance becomes blocked.

    ``"square"`` uses the Chebyshev distance (a (2r+1) x (2r+1) square around each obstacle
    cell, the lab's rule), ``"circle"`` the Euclidean distance between cell centres.
    Returns a new boolean array; the input is never modified.
    """
    mask = _check_blocked(blocked)
    if isinstance(radius_cells, bool) or not isinstance(radius_cells, int | np.integer):
        raise InvalidOptionError(f"radius_cells must be an integer, got {radius_cells!r}")
    if radius_cells < 0:
        raise InvalidOptionError(f"radius_cells must be >= 0, got {radius_cells}")
    metric = parse_inflation(shape)
    if radius_cells == 0 or not mask.any():
        return mask.copy()
    # scipy's transforms give the same answer (the tests check it) but compute every distance,
    # which takes seconds on a 4000 x 4000 map; the cut-off transform only answers "<= r".
    disc = metric is Inflation.CIRCLE
    return np.asarray(inflate_cutoff(np.ascontiguousarray(mask), int(radius_cells), disc))


@dataclass(frozen=True, slots=True)
class CostGrid:
    """What a planner searches, derived from an occupancy grid (which it never modifies).

    Attributes:
        blocked: obstacle mask before inflation.
        inflated: obstacle mask after inflation (obstacles and their safety zone).
        classes: uint8 grid of :data:`FREE`, :data:`ZONE` and :data:`BLOCKED`.
        safe_distance: inflation radius used, in cells.
        inflation: shape of the inflation.
    """

    blocked: BoolGrid
    inflated: BoolGrid
    classes: npt.NDArray[np.uint8]
    safe_distance: int
    inflation: Inflation

    @property
    def shape(self) -> tuple[int, int]:
        """(rows, columns) of the grid, in cells."""
        return (int(self.classes.shape[0]), int(self.classes.shape[1]))


def cost_grid_from_blocked(
    blocked: npt.ArrayLike, safe_distance: int, inflation: Inflation | str = Inflation.SQUARE
) -> CostGrid:
    """Build the cost grid of an obstacle mask inflated by ``safe_distance`` cells."""
    mask = _check_blocked(blocked).copy()
    inflated = inflate_obstacles(mask, safe_distance, inflation)
    classes = np.where(inflated, ZONE, FREE).astype(np.uint8)
    classes[mask] = BLOCKED
    for array in (mask, inflated, classes):
        array.flags.writeable = False
    return CostGrid(mask, inflated, classes, int(safe_distance), parse_inflation(inflation))


def build_cost_grid(grid: npt.ArrayLike, options: PlanOptions) -> CostGrid:
    """The cost grid of an occupancy grid under ``options`` (threshold, unknown, inflation)."""
    blocked = occupancy_blocked(grid, options.occupied_threshold, options.unknown)
    return cost_grid_from_blocked(blocked, options.safe_distance, options.inflation)
