"""Fast, exactly optimal shortest paths on 8-connected occupancy grids.

:func:`grid_path` is the planning core: a compiled (numba) search over a boolean grid, with
octile move costs (1 cell for a straight step, sqrt(2) cells for a diagonal one) and no
inflation. It knows both diagonal rules used in the literature:

* ``corner_cutting=False`` (the default, the MovingAI benchmark rule): a diagonal step needs the
  target cell and both orthogonal neighbours it passes between to be free;
* ``corner_cutting=True``: a diagonal step only needs its target cell free.
"""

from __future__ import annotations

import functools
import gc
import numbers
import threading
from typing import Any

import numpy as np

from dronenav.planning._kernels.jps import jps, pack, packed_layout, path_cells, successor_table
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
    """Search memory kept between calls, one per thread.

    A fresh array costs a page fault per 4 KiB touched (about 1 us each, 15 ms for a 2048 x 2048
    search), more than the search itself; a reused one is validated per entry by a call stamp
    instead of being cleared. It holds 16 bytes per cell of the largest grid searched so far.
    """

    def __init__(self) -> None:
        self.state = np.zeros((0, 2), np.int64)
        self.stamp = 0
        self.heap = np.empty(1 << 12, np.int64)
        self.bits = np.empty(0, np.int64)
        self.buf = np.empty((4, 0), np.int64)
        self.gbuf = np.empty((2, 0), np.float64)

    def bits_for(self, rows: int, cols: int) -> np.ndarray:
        """A buffer for the packed rows x cols grid (see ``_kernels.jps.pack``)."""
        words = packed_layout(rows, cols)[3]
        if self.bits.shape[0] < words:
            self.bits = np.empty(words, np.int64)
        return self.bits

    def heap_for(self, cells: int) -> np.ndarray:
        """The open list of a search on ``cells`` cells: room for one entry per 8 cells to
        begin with (untouched room costs nothing), grown when a search runs out of it."""
        if self.heap.shape[0] < cells // 8:
            self.heap = np.empty(cells // 8, np.int64)
        return self.heap

    def successor_buffers(self, rows: int, cols: int) -> tuple[np.ndarray, np.ndarray]:
        """Room for the successors of one expansion (at most two per diagonal step)."""
        n = 4 * (rows + cols) + 16
        if self.gbuf.shape[1] < n:
            self.buf = np.empty((4, n), np.int64)
            self.gbuf = np.empty((2, n), np.float64)
        return self.buf, self.gbuf

    def begin(self, cells: int) -> int:
        """Makes room for ``cells`` nodes and returns the stamp of a new search."""
        if self.state.shape[0] < cells:
            self.state = np.zeros((cells, 2), np.int64)
            self.stamp = 0
        self.stamp += 1
        if self.stamp >= 2**31 - 1:
            self.state[:] = 0
            self.stamp = 1
        return self.stamp


_WORKSPACE = _Workspace()


@functools.cache
def _successors(corner_cutting: bool) -> np.ndarray:
    """The jump point search successor table of a corner rule (a constant, built once)."""
    return successor_table(corner_cutting)


def _as_cells(jump_points: np.ndarray, shift: int, count: int) -> list[Cell]:
    """The ``count`` cells of the path through ``jump_points`` (node indices, goal first)."""
    cells = np.empty((2, count), np.int64)
    path_cells(jump_points, shift, cells)
    # Python ints for the coordinates, made once per value rather than once per cell: half the
    # new objects, and half the fresh memory to page in.
    ints = np.arange(int(cells.max()) + 1).astype(object)
    rows, cols = ints[cells[0]].tolist(), ints[cells[1]].tolist()
    # A long path is tens of thousands of new tuples: with the cyclic GC on, a young-generation
    # collection would run every 700 of them, a third of the time spent here. None can be
    # part of a cycle, so collections pause while they are made (and resume as they were).
    enabled = gc.isenabled()
    gc.disable()
    try:
        return list(zip(rows, cols, strict=True))
    finally:
        if enabled:
            gc.enable()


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
        ws = _WORKSPACE
        bits = ws.bits_for(rows, cols)
        pack(blocked, bits)
        w0, w1, base1, _ = packed_layout(rows, cols)
        cut = bool(corner_cutting)
        layout = np.array([rows, cols, w0, w1, base1, shift, -1 if cut else 0], np.int64)
        ends = np.array([s[0], s[1], t[0], t[1]], np.int64)
        buf, gbuf = ws.successor_buffers(rows, cols)
        while True:
            stamp = ws.begin(rows << shift)
            heap = ws.heap_for(rows * cols)
            count, cells, popped, inter = jps(
                bits,
                layout,
                ends,
                _successors(cut),
                ws.state,
                ws.state.view(np.float64),
                stamp,
                heap,
                buf,
                gbuf,
            )
            if count >= 0:
                break
            ws.heap = np.empty(2 * heap.shape[0], np.int64)  # ran out of room: search again
        self.last_stats = {
            "expanded": int(popped + inter),
            "heap_expanded": int(popped),
            "diagonal_expanded": int(inter),
        }
        if count == 0:
            return None
        return _as_cells(heap[:count], shift, cells)


#: The planner; see :meth:`GridPathPlanner.__call__`.
grid_path = GridPathPlanner()
