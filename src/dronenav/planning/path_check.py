"""Checking a path a planner returned before anything flies it.

A planner that is not dronenav's own may return anything. :func:`check_path` accepts a path only
when it is one: cells on the map, starting at the start and ending at the goal, each step to one
of the 8 neighbours (or, for an any-angle planner, a straight segment that crosses no obstacle),
no cell on an obstacle, and no cell inside the safe distance except while leaving a start or
reaching a goal that lies there (the rule of :func:`dronenav.planning.plan`). The first broken
rule is named with the path's own indices and cells, e.g. ``step 7 -> 8 jumps from [3, 4] to
[5, 4]`` or ``cell [6, 2] is an obstacle (path index 5)``.

Diagonal steps past a corner are not checked: the lab's rule (only the target cell counts) and
dronenav's stricter default both keep the safe distance, which is what is checked.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

import numpy as np
import numpy.typing as npt

from dronenav.planning.costmap import BLOCKED, ZONE
from dronenav.planning.errors import InvalidPathError
from dronenav.planning.simplify import line_of_sight

#: Formats a cell for a message: ``(3, 4) -> "[3, 4]"`` for the lab, ``"(i=3, j=4)"`` here.
CellFormat = Callable[[Sequence[int]], str]


def ij_format(cell: Sequence[int]) -> str:
    """A cell ``(i, j)`` as dronenav's messages name it."""
    return f"(i={int(cell[0])}, j={int(cell[1])})"


def xy_format(cell: Sequence[int]) -> str:
    """A cell ``[x, y]`` as the lab's lists print it."""
    return f"[{int(cell[0])}, {int(cell[1])}]"


def as_path_array(cells: object, fmt: CellFormat = ij_format) -> npt.NDArray[np.int64]:
    """``cells`` as an ``(N, 2)`` int64 array, or :class:`InvalidPathError` saying what it is."""
    try:
        array = np.asarray(cells)
    except (ValueError, TypeError) as exc:
        raise InvalidPathError(f"the path is not an (N, 2) array of cells: {exc}") from None
    if array.ndim != 2 or array.shape[1] != 2 or not np.issubdtype(array.dtype, np.integer):
        raise InvalidPathError(
            f"the path must be an (N, 2) array of integer cells, got shape {array.shape} "
            f"and dtype {array.dtype}"
        )
    return array.astype(np.int64, copy=False)


def check_path(
    classes: npt.NDArray[np.uint8],
    cells: npt.NDArray[np.int64],
    start: Sequence[int],
    goal: Sequence[int],
    *,
    any_angle: bool = False,
    fmt: CellFormat = ij_format,
    axes: tuple[str, str] = ("i", "j"),
) -> None:
    """Raise :class:`InvalidPathError` naming the first rule ``cells`` breaks; else return.

    Args:
        classes: the cost grid's FREE / ZONE / BLOCKED cells, indexed like ``cells``.
        cells: ``(N, 2)`` int path, start first.
        start, goal: the end points, indexed like ``cells``.
        any_angle: the path is turning points joined by straight segments.
        fmt: how cells are written in the message.
        axes: the names of the two indices, for the off-map message.
    """
    n = len(cells)
    if n == 0:
        raise InvalidPathError("the path is empty; a planner with no path returns None")
    rows, cols = classes.shape
    off = (cells[:, 0] < 0) | (cells[:, 0] >= rows) | (cells[:, 1] < 0) | (cells[:, 1] >= cols)
    if off.any():
        k = int(np.argmax(off))
        raise InvalidPathError(
            f"cell {fmt(cells[k])} is off the map (path index {k}; {axes[0]} must be in "
            f"0..{rows - 1} and {axes[1]} in 0..{cols - 1})"
        )
    if tuple(cells[0]) != tuple(start):
        raise InvalidPathError(
            f"the path starts at {fmt(cells[0])}, not at the drone's cell {fmt(start)}"
        )
    if tuple(cells[-1]) != tuple(goal):
        raise InvalidPathError(f"the path ends at {fmt(cells[-1])}, not at the goal {fmt(goal)}")
    kinds = classes[cells[:, 0], cells[:, 1]]
    blocked = kinds == BLOCKED
    if blocked.any():
        k = int(np.argmax(blocked))
        raise InvalidPathError(f"cell {fmt(cells[k])} is an obstacle (path index {k})")
    _check_steps(classes, cells, any_angle, fmt)
    zone = kinds == ZONE
    if zone.any():
        # Zone cells are allowed in a leading run (leaving the start) and a trailing run
        # (reaching the goal), nowhere between.
        lead = int(np.argmin(zone)) if not zone.all() else n
        trail = int(np.argmin(zone[::-1])) if not zone.all() else n
        middle = zone.copy()
        middle[:lead] = False
        middle[n - trail :] = False
        if middle.any():
            k = int(np.argmax(middle))
            raise InvalidPathError(
                f"cell {fmt(cells[k])} is inside the safe distance of an obstacle (path index "
                f"{k}); a path may be there only while leaving the start or reaching the goal"
            )


def _check_steps(
    classes: npt.NDArray[np.uint8], cells: npt.NDArray[np.int64], any_angle: bool, fmt: CellFormat
) -> None:
    if len(cells) < 2:
        return
    steps = np.abs(np.diff(cells, axis=0)).max(axis=1)
    still = steps == 0
    if still.any():
        k = int(np.argmax(still))
        raise InvalidPathError(f"step {k} -> {k + 1} stays on {fmt(cells[k])} (a repeated cell)")
    if not any_angle:
        jumps = steps > 1
        if jumps.any():
            k = int(np.argmax(jumps))
            raise InvalidPathError(
                f"step {k} -> {k + 1} jumps from {fmt(cells[k])} to {fmt(cells[k + 1])}"
            )
        return
    mask = classes == BLOCKED
    for long in np.flatnonzero(steps > 1).tolist():
        a, b = cells[long], cells[long + 1]
        if not line_of_sight(mask, (int(a[0]), int(a[1])), (int(b[0]), int(b[1]))):
            raise InvalidPathError(
                f"segment {long} -> {long + 1} from {fmt(a)} to {fmt(b)} crosses an obstacle"
            )
