"""Fast, exactly optimal shortest paths on 8-connected occupancy grids.

:func:`grid_path` is the planning core: a compiled (C) search over a boolean grid, with
octile move costs (1 cell for a straight step, sqrt(2) cells for a diagonal one) and no
inflation. It knows both diagonal rules used in the literature:

* ``corner_cutting=False`` (the default, the MovingAI benchmark rule): a diagonal step needs the
  target cell and both orthogonal neighbours it passes between to be free;
* ``corner_cutting=True``: a diagonal step only needs its target cell free.
"""

from __future__ import annotations

import numbers
import threading
from typing import Any

import numpy as np

from dronenav.planning._kernels import _jps
from dronenav.planning._kernels.jps import successor_table
from dronenav.planning.errors import (
    GoalOccupiedError,
    InvalidMapError,
    InvalidPositionError,
    OutOfMapError,
    StartOccupiedError,
)

Cell = tuple[int, int]


def _cell(value: Any, name: str) -> Cell:
    """``value`` as a (row, col) pair of Python ints, or InvalidPositionError naming ``name``."""
    try:
        items = tuple(value)
    except TypeError:
        raise InvalidPositionError(
            f"{name} must be a (row, col) pair of integers, got {value!r}"
        ) from None
    if len(items) != 2 or not all(
        isinstance(v, numbers.Integral) and not isinstance(v, bool | np.bool_) for v in items
    ):
        raise InvalidPositionError(f"{name} must be a (row, col) pair of integers, got {value!r}")
    return int(items[0]), int(items[1])


def _blocked_grid(grid: Any) -> np.ndarray:
    """``grid`` as a C-contiguous bool array (True = blocked), or InvalidMapError."""
    try:
        arr = np.asarray(grid)
    except ValueError as e:  # ragged nested lists
        raise InvalidMapError(f"grid is not a rectangular array: {e}") from None
    if arr.ndim != 2:
        raise InvalidMapError(f"grid must be a 2-D array, got {arr.ndim} dimension(s)")
    if arr.shape[0] == 0 or arr.shape[1] == 0:
        raise InvalidMapError(f"grid must have at least one cell, got shape {arr.shape}")
    if arr.dtype == np.bool_:
        return np.ascontiguousarray(arr)
    if arr.dtype.kind not in "iuf":
        raise InvalidMapError(f"grid must hold numbers or booleans, got dtype {arr.dtype}")
    if arr.dtype.kind == "f" and np.isnan(arr).any():
        raise InvalidMapError("grid holds NaN cells; every cell must be 0 (free) or non-zero")
    return np.ascontiguousarray(arr != 0)


class _Workspace(threading.local):
    """Search memory kept between calls, one per thread (the compiled core's ``Workspace``).

    A fresh array costs a page fault per 4 KiB touched (about 1 us each, 15 ms for a 2048 x 2048
    search), more than the search itself; a reused one is validated per entry by a call stamp
    instead of being cleared. It holds 16 bytes per cell of the largest grid searched so far.
    """

    def __init__(self) -> None:
        self.core = _jps.Workspace(successor_table(False), successor_table(True))


_WORKSPACE = _Workspace()


class GridPathPlanner:
    """The callable behind :data:`grid_path` (a class only so that its attributes are typed).

    ``corner_cutting`` is the rule used when the caller does not pass one (False), and
    ``last_stats`` describes the most recent call: ``expanded``, the search nodes whose
    successors were generated, split into ``heap_expanded`` (taken off the open list) and
    ``diagonal_expanded`` (diagonal jump points expanded during a diagonal walk).

    The search memory (about 16 bytes per cell of the largest grid seen) is kept per thread
    between calls, so that a call does not pay to page it in again.
    """

    corner_cutting: bool = False

    def __init__(self) -> None:
        self.last_stats: dict[str, int] = {"expanded": 0}

    def __call__(
        self, grid: Any, start: Any, goal: Any, *, corner_cutting: bool = False
    ) -> list[Cell] | None:
        """Shortest 8-connected path from ``start`` to ``goal`` on ``grid``.

        ``grid`` is a 2-D array whose non-zero cells are blocked; ``start`` and ``goal`` are
        (row, col) cell indices. Returns the cells of one optimal path, ``start`` and ``goal``
        included, or None when the goal cannot be reached. The path length is in cells:
        1 per straight step and sqrt(2) per diagonal step.

        Raises :class:`~dronenav.planning.errors.PlanningError` subclasses (all ValueErrors)
        for a grid that is not 2-D numeric, for a start or goal that is not an integer pair,
        lies outside the grid, or sits on a blocked cell.
        """
        blocked = _blocked_grid(grid)
        rows, cols = blocked.shape
        s = _cell(start, "start")
        t = _cell(goal, "goal")
        for name, (r, c) in (("start", s), ("goal", t)):
            if not (0 <= r < rows and 0 <= c < cols):
                raise OutOfMapError(
                    f"{name} {(r, c)} is outside the {rows}x{cols} grid (rows x cols)"
                )
        if blocked[s]:
            raise StartOccupiedError(f"start {s} is a blocked cell")
        if blocked[t]:
            raise GoalOccupiedError(f"goal {t} is a blocked cell")
        if s == t:
            self.last_stats = {"expanded": 0, "heap_expanded": 0, "diagonal_expanded": 0}
            return [s]
        # Node indices are row << shift | col, so that the kernel splits them without a division.
        shift = max(cols - 1, 1).bit_length()
        # Heap keys hold a node index and a fixed-point f (< 1.5 cells per cell of the grid)
        # in 62 bits; keep at least 8 bits for the fraction.
        if (rows << shift).bit_length() + int(
            1.5 * (rows * cols + rows + cols) + 2
        ).bit_length() > 54:
            raise InvalidMapError(f"a {rows}x{cols} grid is too large to search")
        path, popped, inter = _WORKSPACE.core.search(
            blocked, s[0], s[1], t[0], t[1], bool(corner_cutting)
        )
        self.last_stats = {
            "expanded": popped + inter,
            "heap_expanded": popped,
            "diagonal_expanded": inter,
        }
        return path


#: The planner; see :meth:`GridPathPlanner.__call__`.
grid_path = GridPathPlanner()
