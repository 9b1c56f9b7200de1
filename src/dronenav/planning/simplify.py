"""Thinning a grid path into flight waypoints.

* :func:`drop_collinear` keeps only the cells where the path turns (and its two ends): the
  same polyline with fewer vertices.
* :func:`shortcut_path` replaces runs of cells by straight segments wherever the segment's
  supercover (every cell it passes through, both cells at an exact corner crossing) avoids the
  given mask, typically the inflated obstacles: the polyline gets shorter and never gets closer
  to an obstacle than the safe distance. Parts of the path inside the mask (leaving a start or
  reaching a goal in the inflated zone) are kept step by step.
* :func:`simplify_path` does both.

Cells are ``(i, j)`` rows of an int array; masks are indexed ``mask[i, j]``.
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

from dronenav.planning._kernels.shortcut import line_of_sight as _line_of_sight
from dronenav.planning._kernels.shortcut import shortcut_keep
from dronenav.planning.errors import InvalidMapError, InvalidPositionError


def _as_cells(cells: npt.ArrayLike) -> npt.NDArray[np.int64]:
    try:
        array = np.asarray(cells)
    except (ValueError, TypeError) as exc:
        raise InvalidPositionError(f"a path must be an (N, 2) array of cells: {exc}") from None
    if array.size == 0:
        return np.empty((0, 2), dtype=np.int64)
    if array.ndim != 2 or array.shape[1] != 2 or not np.issubdtype(array.dtype, np.integer):
        raise InvalidPositionError(
            f"a path must be an (N, 2) array of integer cells, got shape {array.shape} "
            f"and dtype {array.dtype}"
        )
    return array.astype(np.int64)


def _as_mask(mask: npt.ArrayLike, cells: npt.NDArray[np.int64]) -> npt.NDArray[np.uint8]:
    try:
        array = np.asarray(mask)
    except (ValueError, TypeError) as exc:
        raise InvalidMapError(f"mask is not a rectangular array: {exc}") from None
    if array.ndim != 2:
        raise InvalidMapError(f"mask must be 2-D, got shape {array.shape}")
    if len(cells) and (cells.min() < 0 or np.any(cells.max(axis=0) >= np.asarray(array.shape))):
        raise InvalidPositionError(f"path leaves the {array.shape[0]} x {array.shape[1]} mask")
    return np.ascontiguousarray(array != 0, dtype=np.uint8)


def drop_collinear(cells: npt.ArrayLike) -> npt.NDArray[np.int64]:
    """The path's ends and the cells where its direction changes; repeated cells are dropped."""
    path = _as_cells(cells)
    if len(path) <= 2:
        return path.copy()
    keep_moving = np.any(np.diff(path, axis=0) != 0, axis=1)
    path = np.concatenate([path[:1], path[1:][keep_moving]])
    if len(path) <= 2:
        return path
    steps = np.diff(path, axis=0)
    # A vertex is a turn when its incoming and outgoing steps are not parallel, or reverse.
    cross = steps[:-1, 0] * steps[1:, 1] - steps[:-1, 1] * steps[1:, 0]
    dot = np.sum(steps[:-1] * steps[1:], axis=1)
    turn = (cross != 0) | (dot <= 0)
    return np.concatenate([path[:1], path[1:-1][turn], path[-1:]])


def line_of_sight(mask: npt.ArrayLike, a: tuple[int, int], b: tuple[int, int]) -> bool:
    """Whether the segment between the centres of cells ``a`` and ``b`` touches no masked cell."""
    ends = _as_cells([a, b])
    grid = _as_mask(mask, ends)
    (i0, j0), (i1, j1) = ends.tolist()
    return bool(_line_of_sight(grid, i0, j0, i1, j1, 0))


def shortcut_path(cells: npt.ArrayLike, mask: npt.ArrayLike) -> npt.NDArray[np.int64]:
    """Shorten a path with straight segments that touch no cell of ``mask`` (e.g. inflated)."""
    path = _as_cells(cells)
    if len(path) <= 2:
        return path.copy()
    return path[shortcut_keep(_as_mask(mask, path), np.ascontiguousarray(path))]


def simplify_path(cells: npt.ArrayLike, mask: npt.ArrayLike | None = None) -> npt.NDArray[np.int64]:
    """Flight waypoints of a path: shortcut against ``mask`` when given, then collinear cells
    dropped."""
    path = _as_cells(cells)
    if mask is not None:
        path = shortcut_path(path, mask)
    return drop_collinear(path)
