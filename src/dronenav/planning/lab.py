"""The lab's planner interface, ``AStarPlanner``, so that the lab's code and tests run as-is.

The lab's map is a 2-D array indexed ``map_data[x][y]``: ``0`` is free and any other value
(the lab uses 100 and 255, and -1 for unknown) an obstacle. Positions are ``[x, y]`` lists of
ints and paths are lists of such lists, start and goal included.

:meth:`AStarPlanner.plan` validates its input, grows every obstacle by ``safe_distance`` cells
(Chebyshev distance: a square), and runs A* with 8-connected moves (step 1 or sqrt(2), a
diagonal step needing only its target cell free), the Euclidean distance to the goal as the
heuristic, and the tie-breaking of a priority queue of ``(f, [x, y])`` entries: among equal
``f`` the smaller ``[x, y]`` is expanded first, a cell's parent changes only for a strictly
cheaper cost, and the goal test is made when the goal is taken off the queue. The search runs
in the compiled best-first kernel shared with the ``astar`` plugin.

This class keeps the lab's strict rule: a goal inside the grown obstacles is unreachable
(``None``). The safe-distance-aware planning of the rest of the stack is
:func:`dronenav.planning.plan`.
"""

from __future__ import annotations

from collections.abc import Sequence
from numbers import Integral

import numpy as np
import numpy.typing as npt

from dronenav.planning.costmap import BLOCKED, FREE
from dronenav.planning.errors import (
    GoalOccupiedError,
    InvalidMapError,
    InvalidOptionError,
    InvalidPositionError,
    OutOfMapError,
    SameStartGoalError,
    StartOccupiedError,
)
from dronenav.planning.planners._best_first import BestFirstSettings

# The lab's A*: Euclidean heuristic, float lengths, ties to the smaller cell.
_LAB_SEARCH = BestFirstSettings(w_g=1.0, w_h=1.0, reopen=True, exact=False)

# The lab's validate_data used ``assert``; its errors are also AssertionErrors so that tests
# written against it (``assertRaises(AssertionError)``) keep passing.


class LabInvalidMapError(InvalidMapError, AssertionError):
    """The lab's map is not a 2-D array."""


class LabInvalidPositionError(InvalidPositionError, AssertionError):
    """A lab position is not a list of two ints."""


class LabOutOfMapError(OutOfMapError, AssertionError):
    """A lab position lies outside the map."""


class LabSameStartGoalError(SameStartGoalError, AssertionError):
    """The lab's planner refuses a goal equal to the drone's position."""


class LabStartOccupiedError(StartOccupiedError, AssertionError):
    """The drone's position is not a free (0) cell."""


class LabGoalOccupiedError(GoalOccupiedError, AssertionError):
    """The goal is not a free (0) cell."""


def _as_map(map_data: npt.ArrayLike, name: str = "map_data") -> np.ndarray:
    try:
        array = np.asarray(map_data)
    except (ValueError, TypeError) as exc:  # ragged nested lists
        raise LabInvalidMapError(f"{name} is not a rectangular 2-D array: {exc}") from None
    if array.ndim != 2:
        raise LabInvalidMapError(
            f"{name} must be a 2-D array indexed [x][y], got {array.ndim} dimension(s) "
            f"(shape {array.shape})"
        )
    return array


def _as_position(position: object, name: str) -> tuple[int, int]:
    if isinstance(position, str | bytes) or not isinstance(position, Sequence | np.ndarray):
        raise LabInvalidPositionError(f"{name} must be a list [x, y] of two ints, got {position!r}")
    values = list(position)
    if len(values) != 2:
        raise LabInvalidPositionError(
            f"{name} must hold exactly two values [x, y], got {len(values)}: {position!r}"
        )
    for value in values:
        if isinstance(value, bool | np.bool_) or not isinstance(value, Integral):
            raise LabInvalidPositionError(
                f"{name} must hold ints, got {value!r} ({type(value).__name__}) in {position!r}"
            )
    return int(values[0]), int(values[1])


def _check_distance(distance: object) -> int:
    if isinstance(distance, bool) or not isinstance(distance, Integral) or int(distance) < 0:
        raise InvalidOptionError(f"safe distance must be an int >= 0 (cells), got {distance!r}")
    return int(distance)


def _as_lists(path: npt.NDArray[np.int64], ny: int, largest: int) -> list[list[int]]:
    """Flat indices -> ``[[x, y], ...]`` of Python ints, lean on memory for long paths.

    Every coordinate refers to one shared int object per value (a 500 000-cell path then costs
    its lists alone, about 36 MB, instead of twice that), and the conversion runs in chunks so
    that no full-length temporary lists exist beside the result.
    """
    values = list(range(largest))
    out: list[list[int]] = []
    chunk = 1 << 16
    for begin in range(0, len(path), chunk):
        xs, ys = np.divmod(path[begin : begin + chunk], ny)
        out.extend([values[x], values[y]] for x, y in zip(xs.tolist(), ys.tolist(), strict=True))
    return out


class AStarPlanner:
    """A* on the lab's ``map_data[x][y]`` arrays, with obstacles grown by ``safe_distance``.

    Args:
        safe_distance: how far, in cells (Chebyshev distance), obstacles are grown before
            planning; 0 plans on the map as it is.
    """

    def __init__(self, safe_distance: int = 1) -> None:
        self.safe_distance = _check_distance(safe_distance)

    def plan(
        self,
        map_data: npt.ArrayLike,
        drone_position: Sequence[int],
        goal_position: Sequence[int],
    ) -> list[list[int]] | None:
        """Plan from ``drone_position`` to ``goal_position`` (``[x, y]`` lists of ints).

        Returns:
            The path as ``[[x, y], ...]`` from the drone's position to the goal inclusive, or
            ``None`` when no path exists on the map with its obstacles grown.

        Raises:
            PlanningError: the input breaks a rule of :meth:`validate_data`.
        """
        self.validate_data(map_data, drone_position, goal_position)
        grown = self.expand_obstacles(map_data, self.safe_distance)
        classes = np.ascontiguousarray(np.where(grown != 0, BLOCKED, FREE).astype(np.uint8))
        # Flat index x * (number of y values) + y: ties then go to the smaller [x, y].
        ny = classes.shape[1]
        sx, sy = _as_position(drone_position, "drone_position")
        gx, gy = _as_position(goal_position, "goal_position")
        path, _, _, _, _, _ = _LAB_SEARCH.search(
            classes, sx * ny + sy, gx * ny + gy, corner_cutting=True
        )
        if len(path) == 0:
            return None
        return _as_lists(path, ny, max(classes.shape))

    def get_neighbors(self, node_in: Sequence[int], map_in: npt.ArrayLike) -> list[list[int]]:
        """The free (0) 8-neighbours ``[x, y]`` of ``node_in`` inside ``map_in``.

        They come in the order dx = -1, 0, 1, then dy = -1, 0, 1 (the node itself excluded);
        a diagonal neighbour needs only itself to be free.
        """
        grid = _as_map(map_in, "map_in")
        x, y = _as_position(node_in, "node_in")
        neighbors: list[list[int]] = []
        for dx in (-1, 0, 1):
            for dy in (-1, 0, 1):
                if dx == 0 and dy == 0:
                    continue
                nx, ny = x + dx, y + dy
                if 0 <= nx < grid.shape[0] and 0 <= ny < grid.shape[1] and grid[nx, ny] == 0:
                    neighbors.append([nx, ny])
        return neighbors

    def validate_data(
        self,
        map_data: npt.ArrayLike,
        drone_position: Sequence[int],
        goal_position: Sequence[int],
    ) -> None:
        """Check the input of :meth:`plan`; return ``None`` or raise naming the broken rule.

        Rules, in order: the map is 2-D; each position is two ints; both lie inside the map;
        they differ; both are free (0) cells of the map as given (before growing obstacles).
        Each error is a :class:`~dronenav.planning.PlanningError` (a ``ValueError``) and also an
        ``AssertionError``, as the lab's asserts raised.
        """
        grid = _as_map(map_data)
        start = _as_position(drone_position, "drone_position")
        goal = _as_position(goal_position, "goal_position")
        for name, (x, y) in (("drone_position", start), ("goal_position", goal)):
            if not (0 <= x < grid.shape[0] and 0 <= y < grid.shape[1]):
                raise LabOutOfMapError(
                    f"{name} [{x}, {y}] is outside the map: x must be in 0..{grid.shape[0] - 1} "
                    f"and y in 0..{grid.shape[1] - 1}"
                )
        if start == goal:
            raise LabSameStartGoalError(
                f"goal_position {list(goal)} is the drone_position: nothing to plan"
            )
        if grid[start] != 0:
            raise LabStartOccupiedError(
                f"drone_position {list(start)} is not free: map value {grid[start]!r}"
            )
        if grid[goal] != 0:
            raise LabGoalOccupiedError(
                f"goal_position {list(goal)} is not free: map value {grid[goal]!r}"
            )

    def expand_obstacles(self, map_data: npt.ArrayLike, distance: int) -> np.ndarray:
        """A new map in which every cell within Chebyshev distance ``distance`` of an obstacle
        (a non-zero cell) is an obstacle too; ``map_data`` is left unchanged.

        Grown cells take the value of an obstacle within ``distance`` (the last one in row-major
        order, as the lab's cell-by-cell loop left them), so 100 stays 100 and 255 stays 255.
        The dtype is kept.
        """
        grid = _as_map(map_data)
        radius = _check_distance(distance)
        grown = np.array(grid, copy=True)
        obstacle = grid != 0
        if radius == 0 or not obstacle.any():
            return grown
        # The last obstacle (in row-major order) within each cell's (2r+1)^2 window is the one
        # with the largest flat index: a maximum filter over the obstacles' indices finds it.
        from scipy import ndimage  # scipy.ndimage takes ~0.3 s to import: only where it is used

        dtype = np.int32 if grid.size < 2**31 else np.int64
        index = np.where(obstacle.ravel(), np.arange(grid.size, dtype=dtype), -1).astype(dtype)
        last = ndimage.maximum_filter(
            index.reshape(grid.shape), size=2 * radius + 1, mode="constant", cval=-1
        )
        hit = last >= 0
        grown[hit] = grid.ravel()[last[hit]]
        return grown
