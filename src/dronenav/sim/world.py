"""The world the quadrotor flies in: obstacle columns from an occupancy grid, metres.

Every occupied cell of the map is a column from the ground up to the sky, so whether the drone
touches an obstacle depends only on its x, y. Cells are squares of side ``resolution`` whose
lower-left corner (cell 0, 0) sits at the map origin, as in a ROS ``nav_msgs/OccupancyGrid``
(an origin with a yaw rotates the whole grid about that corner); world and cells convert with
:func:`dronenav.maps.world_to_map`, the map's own rule.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import numpy.typing as npt

from dronenav.maps import DEFAULT_OCCUPIED_THRESHOLD, world_to_map

#: Occupancy (0..100) from which a cell is an obstacle: the planner's, map_server's 0.65.
OCCUPIED_THRESHOLD = DEFAULT_OCCUPIED_THRESHOLD


def box_distance(px: float, py: float, x0: float, y0: float, size: float) -> float:
    """Distance in metres from the point (px, py) to the square [x0, x0+size] x [y0, y0+size]
    (0 inside or on it)."""
    dx = max(x0 - px, 0.0, px - (x0 + size))
    dy = max(y0 - py, 0.0, py - (y0 + size))
    return math.hypot(dx, dy)


def _cell_distance(u: float, v: float, row: int, col: int) -> float:
    """Distance, in cells, from map coordinates (u, v) to the square of cell (row, col)."""
    return box_distance(u, v, col - 0.5, row - 0.5, 1.0)


#: The squared distance of "no obstacle in this column": more than any on a grid, and room to
#: add a squared column offset without overflow.
_NONE = np.int64(np.iinfo(np.int64).max // 4)


@dataclass(frozen=True)
class _ColumnIndex:
    """The obstacle cells of a grid sorted by column, then row, for binary searches.

    Attributes:
        rows: each obstacle's row.
        keys: each obstacle's ``col * height + row`` (ascending).
        starts, ends: per column, the slice of ``rows`` and ``keys`` its obstacles take.
        bases: per column, ``col * height``.
    """

    rows: npt.NDArray[np.int64]
    keys: npt.NDArray[np.int64]
    starts: npt.NDArray[np.intp]
    ends: npt.NDArray[np.intp]
    bases: npt.NDArray[np.int64]

    @classmethod
    def of(cls, blocked: npt.NDArray[np.bool_]) -> _ColumnIndex:
        height, width = blocked.shape
        cols, rows = np.nonzero(blocked.T)  # the transpose's C order: by column, then row
        columns = np.arange(width, dtype=np.int64)
        return cls(
            rows=rows.astype(np.int64),
            keys=cols.astype(np.int64) * height + rows,
            starts=np.searchsorted(cols, columns, side="left"),
            ends=np.searchsorted(cols, columns, side="right"),
            bases=columns * height,
        )


class _NearestObstacles:
    """The nearest obstacle cell of a cell, found when first asked for and then kept.

    The answer is the one of scipy's exact Euclidean feature transform
    (``distance_transform_edt(~blocked, return_indices=True)``, Maurer's algorithm), ties
    included, without computing it for every cell of the map. That transform runs in two
    passes: down each column, every cell takes the column's nearest obstacle (the smaller row
    on a tie); then along each row, the nearest of those candidates (the smaller column on a
    tie). So the nearest cell of (r, c) is, among the obstacle cells at the least squared
    distance ``(row - r)**2 + (col - c)**2``, the one of the smallest column, then the smallest
    row. Here the first pass is a binary search per column in the obstacles sorted by column
    and row (for one row at a time, kept), the second a minimum over the columns close enough
    to matter: none farther than the nearest obstacle of the cell's own column. Integer
    arithmetic throughout, so the distances compare exactly.
    """

    def __init__(self, blocked: npt.NDArray[np.bool_]) -> None:
        self._blocked = blocked
        self._index: _ColumnIndex | None = None  # built at the first question
        # row -> (the column pass's candidate row per column, its squared distance)
        self._passes: dict[int, tuple[npt.NDArray[np.int64], npt.NDArray[np.int64]]] = {}
        self._cells: dict[tuple[int, int], tuple[int, int]] = {}
        self._around: dict[tuple[int, int], tuple[tuple[int, int], ...]] = {}

    def _column_pass(self, row: int) -> tuple[npt.NDArray[np.int64], npt.NDArray[np.int64]]:
        """For every column, the row of its obstacle nearest to ``row`` (the smaller one on a
        tie) and that squared distance in cells (:data:`_NONE` for a column without one)."""
        known = self._passes.get(row)
        if known is not None:
            return known
        if self._index is None:
            self._index = _ColumnIndex.of(self._blocked)
        index = self._index
        last = max(index.rows.size - 1, 0)
        keys = index.bases + row
        above = np.searchsorted(index.keys, keys, side="right") - 1  # last obstacle <= row
        below = np.searchsorted(index.keys, keys, side="left")  # first obstacle >= row
        has_above = above >= index.starts
        has_below = below < index.ends
        up = index.rows[np.clip(above, 0, last)]
        down = index.rows[np.clip(below, 0, last)]
        take_up = has_above & (~has_below | (row - up <= down - row))
        nearest = np.where(take_up, up, down)
        squared = np.where(has_above | has_below, (nearest - row) ** 2, _NONE)
        self._passes[row] = (nearest, squared)
        return nearest, squared

    def around(self, row: int, col: int) -> tuple[tuple[int, int], ...]:
        """The nearest obstacle cells of the (up to) 3 x 3 cells of the grid around cell
        (row, col), each once, in the order first found."""
        known = self._around.get((row, col))
        if known is not None:
            return known
        height, width = self._blocked.shape
        found = tuple(
            dict.fromkeys(
                self.cell(r, c)
                for r in range(max(row - 1, 0), min(row + 1, height - 1) + 1)
                for c in range(max(col - 1, 0), min(col + 1, width - 1) + 1)
            )
        )
        self._around[(row, col)] = found
        return found

    def cell(self, row: int, col: int) -> tuple[int, int]:
        """(row, col) of the obstacle cell nearest to cell (row, col), which must be on the
        grid; the grid must hold an obstacle."""
        known = self._cells.get((row, col))
        if known is not None:
            return known
        nearest, squared = self._column_pass(row)
        width = squared.shape[0]
        if squared[col] < _NONE:
            reach = math.isqrt(int(squared[col]))  # no farther column can be nearer
            lo, hi = max(col - reach, 0), min(col + reach, width - 1)
        else:
            lo, hi = 0, width - 1
        offsets = np.arange(lo - col, hi - col + 1, dtype=np.int64)
        best = lo + int(np.argmin(squared[lo : hi + 1] + offsets * offsets))  # first: smallest
        found = (int(nearest[best]), best)
        self._cells[(row, col)] = found
        return found


@dataclass(frozen=True)
class ObstacleField:
    """Obstacle columns of a map, with the nearest obstacle of a cell found (and kept) when a
    clearance query first needs it.

    Attributes:
        blocked: boolean array ``blocked[row, col]`` where row is the map's y index (row 0 at
            the origin, the bottom of the map) and col its x index.
        resolution: side of a cell, metres.
        origin_x, origin_y: world position of the lower-left corner of cell (0, 0), metres.
        yaw: rotation of the grid about that corner, radians.
    """

    blocked: npt.NDArray[np.bool_]
    resolution: float
    origin_x: float = 0.0
    origin_y: float = 0.0
    yaw: float = 0.0
    _nearest: _NearestObstacles | None = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        if self.blocked.ndim != 2 or self.blocked.size == 0:
            raise ValueError(
                f"obstacle grid must be a non-empty 2-D array, got {self.blocked.shape}"
            )
        if not (math.isfinite(self.resolution) and self.resolution > 0):
            raise ValueError(f"resolution must be positive metres per cell, got {self.resolution}")
        nearest = _NearestObstacles(self.blocked) if self.blocked.any() else None
        object.__setattr__(self, "_nearest", nearest)

    @classmethod
    def from_occupancy(
        cls,
        data: npt.ArrayLike,
        width: int,
        height: int,
        resolution: float,
        origin_x: float = 0.0,
        origin_y: float = 0.0,
        yaw: float = 0.0,
        threshold: int = OCCUPIED_THRESHOLD,
    ) -> ObstacleField:
        """From an OccupancyGrid's row-major ``data`` (-1 unknown counts as free: only what the
        map marks occupied is solid)."""
        cells = np.asarray(data).reshape(height, width)
        return cls(
            cells >= threshold, float(resolution), float(origin_x), float(origin_y), float(yaw)
        )

    @property
    def shape(self) -> tuple[int, int]:
        return (int(self.blocked.shape[0]), int(self.blocked.shape[1]))

    def _map_xy(self, x: float, y: float) -> tuple[float, float]:
        """World point (metres) in map coordinates, in cells: cell (row, col)'s centre is
        (col, row), its square spans col - 0.5 .. col + 0.5 and row - 0.5 .. row + 0.5."""
        return world_to_map(x, y, self.resolution, (self.origin_x, self.origin_y, self.yaw))

    def cell_of(self, x: float, y: float) -> tuple[int, int]:
        """(row, col) of the cell holding world point (x, y); may lie outside the grid."""
        u, v = self._map_xy(x, y)
        return math.floor(v + 0.5), math.floor(u + 0.5)

    def collides(self, x: float, y: float, radius: float = 0.0) -> bool:
        """Whether a disc of ``radius`` metres at (x, y) overlaps an obstacle cell."""
        if not (math.isfinite(x) and math.isfinite(y)):
            return False
        rows, cols = self.shape
        u, v = self._map_xy(x, y)
        reach = radius / self.resolution  # cells
        r0, c0 = math.floor(v + 0.5 - reach), math.floor(u + 0.5 - reach)
        r1, c1 = math.floor(v + 0.5 + reach), math.floor(u + 0.5 + reach)
        for row in range(max(r0, 0), min(r1, rows - 1) + 1):
            for col in range(max(c0, 0), min(c1, cols - 1) + 1):
                if self.blocked[row, col] and _cell_distance(u, v, row, col) <= reach:
                    return True
        return False

    def clearance(self, x: float, y: float) -> float:
        """Distance in metres from (x, y) to the boundary of the nearest obstacle cell
        (0 inside one, ``inf`` on a map without obstacles).

        The candidates are the nearest obstacles (:meth:`nearest_obstacle`) of the 3 x 3 cells
        around the point, which finds the true nearest cell up to a small fraction of a cell.
        """
        if self._nearest is None:
            return math.inf
        rows, cols = self.shape
        u, v = self._map_xy(x, y)
        row = min(max(math.floor(v + 0.5), 0), rows - 1)
        col = min(max(math.floor(u + 0.5), 0), cols - 1)
        best = min(_cell_distance(u, v, r, c) for r, c in self._nearest.around(row, col))
        return best * self.resolution

    def nearest_obstacle(self, row: int, col: int) -> tuple[int, int] | None:
        """(row, col) of the obstacle cell whose centre is nearest to the centre of cell
        (row, col) of the grid, or None on a grid without obstacles.

        Of several at the same distance, the one of the smallest column, then of the smallest
        row: the cell scipy's ``distance_transform_edt(~blocked, return_indices=True)`` gives.

        Raises:
            IndexError: (row, col) is not a cell of the grid.
        """
        rows, cols = self.shape
        if not (0 <= row < rows and 0 <= col < cols):
            raise IndexError(f"cell (row={row}, col={col}) is outside the {rows} x {cols} grid")
        return None if self._nearest is None else self._nearest.cell(row, col)
