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
from scipy import ndimage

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


@dataclass(frozen=True)
class ObstacleField:
    """Obstacle columns of a map, with a distance field computed once for clearance queries.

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
    _nearest: npt.NDArray[np.intp] = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        if self.blocked.ndim != 2 or self.blocked.size == 0:
            raise ValueError(
                f"obstacle grid must be a non-empty 2-D array, got {self.blocked.shape}"
            )
        if not (math.isfinite(self.resolution) and self.resolution > 0):
            raise ValueError(f"resolution must be positive metres per cell, got {self.resolution}")
        if self.blocked.any():
            # For every cell, the indices of the nearest obstacle cell (by centre distance).
            _, nearest = ndimage.distance_transform_edt(~self.blocked, return_indices=True)
        else:
            nearest = np.zeros((2, 0, 0), dtype=np.intp)
        object.__setattr__(self, "_nearest", np.asarray(nearest, dtype=np.intp))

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

        The candidates are the nearest obstacles (from the distance transform computed once)
        of the 3 x 3 cells around the point, which finds the true nearest cell up to a small
        fraction of a cell.
        """
        if self._nearest.size == 0:
            return math.inf
        rows, cols = self.shape
        u, v = self._map_xy(x, y)
        row = min(max(math.floor(v + 0.5), 0), rows - 1)
        col = min(max(math.floor(u + 0.5), 0), cols - 1)
        best = math.inf
        for r in range(max(row - 1, 0), min(row + 1, rows - 1) + 1):
            for c in range(max(col - 1, 0), min(col + 1, cols - 1) + 1):
                orow = int(self._nearest[0, r, c])
                ocol = int(self._nearest[1, r, c])
                best = min(best, _cell_distance(u, v, orow, ocol))
        return best * self.resolution
