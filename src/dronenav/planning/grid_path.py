"""Fast, exactly optimal shortest paths on 8-connected occupancy grids.

:func:`grid_search` is the planning core: a compiled (C) search over a boolean grid (or its
pure-Python reference where the package was installed without a compiler), with
octile move costs (1 cell for a straight step, sqrt(2) cells for a diagonal one) and no
inflation. It knows both diagonal rules used in the literature:

* ``corner_cutting=False`` (the default, the MovingAI benchmark rule): a diagonal step needs the
  target cell and both orthogonal neighbours it passes between to be free;
* ``corner_cutting=True``: a diagonal step only needs its target cell free.

It returns a :class:`GridSearch`: the path and the counts of that search. :data:`grid_path`
is the same search returning the path alone.
"""

from __future__ import annotations

import numbers
import threading
from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np

from dronenav.planning._kernels.jps import Workspace, successor_table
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
    """Search memory kept between calls, one per thread (the search core's ``Workspace``).

    A fresh array costs a page fault per 4 KiB touched (about 1 us each, 15 ms for a 2048 x 2048
    search), more than the search itself; a reused one is validated per entry by a call stamp
    instead of being cleared. It holds 16 bytes per cell of the largest grid searched so far.
    """

    def __init__(self) -> None:
        self.core = Workspace(successor_table(False), successor_table(True))


_WORKSPACE = _Workspace()


@dataclass(frozen=True, slots=True)
class GridSearch:
    """What one :func:`grid_search` call found, and the work it took.

    Attributes:
        path: the cells ``(row, col)`` of one optimal path, start and goal included, or None
            when the goal cannot be reached.
        heap_expanded: search nodes taken off the open list and expanded.
        diagonal_expanded: diagonal jump points expanded during a diagonal walk (never queued).
    """

    path: list[Cell] | None
    heap_expanded: int
    diagonal_expanded: int

    @property
    def expanded(self) -> int:
        """All search nodes whose successors were generated: heap plus diagonal expansions."""
        return self.heap_expanded + self.diagonal_expanded

    @property
    def stats(self) -> dict[str, int]:
        """The counts as ``{"expanded", "heap_expanded", "diagonal_expanded"}`` (a new dict)."""
        return {
            "expanded": self.expanded,
            "heap_expanded": self.heap_expanded,
            "diagonal_expanded": self.diagonal_expanded,
        }


def grid_search(grid: Any, start: Any, goal: Any, *, corner_cutting: bool = False) -> GridSearch:
    """Shortest 8-connected path from ``start`` to ``goal`` on ``grid``, with its search counts.

    ``grid`` is a 2-D array whose non-zero cells are blocked; ``start`` and ``goal`` are
    (row, col) cell indices. The path (:attr:`GridSearch.path`) holds the cells of one optimal
    path, ``start`` and ``goal`` included, or is None when the goal cannot be reached. Its
    length is in cells: 1 per straight step and sqrt(2) per diagonal step.

    The counts belong to this call alone, so that calls on several threads at once (the search
    runs without the GIL) each get their own.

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
            raise OutOfMapError(f"{name} {(r, c)} is outside the {rows}x{cols} grid (rows x cols)")
    if blocked[s]:
        raise StartOccupiedError(f"start {s} is a blocked cell")
    if blocked[t]:
        raise GoalOccupiedError(f"goal {t} is a blocked cell")
    if s == t:
        return GridSearch(path=[s], heap_expanded=0, diagonal_expanded=0)
    # Node indices are row << shift | col, so that the kernel splits them without a division.
    shift = max(cols - 1, 1).bit_length()
    # Heap keys hold a node index and a fixed-point f (< 1.5 cells per cell of the grid)
    # in 62 bits; keep at least 8 bits for the fraction.
    if (rows << shift).bit_length() + int(1.5 * (rows * cols + rows + cols) + 2).bit_length() > 54:
        raise InvalidMapError(f"a {rows}x{cols} grid is too large to search")
    path, popped, inter = _WORKSPACE.core.search(
        blocked, s[0], s[1], t[0], t[1], bool(corner_cutting)
    )
    return GridSearch(path=path, heap_expanded=popped, diagonal_expanded=inter)


class GridPathPlanner:
    """The callable behind :data:`grid_path`: :func:`grid_search`'s path alone.

    ``corner_cutting`` declares the rule used when the caller does not pass one (False, the
    MovingAI rule), for benchmark harnesses that read it. The object holds no state: the
    search counts of a call come with :func:`grid_search`'s result.
    """

    __slots__ = ()

    corner_cutting: ClassVar[bool] = False

    def __call__(
        self, grid: Any, start: Any, goal: Any, *, corner_cutting: bool = False
    ) -> list[Cell] | None:
        """Shortest 8-connected path from ``start`` to ``goal`` on ``grid`` (see
        :func:`grid_search`): its cells ``(row, col)``, or None when the goal cannot be
        reached."""
        return grid_search(grid, start, goal, corner_cutting=corner_cutting).path


#: The planner; see :meth:`GridPathPlanner.__call__`.
grid_path = GridPathPlanner()
