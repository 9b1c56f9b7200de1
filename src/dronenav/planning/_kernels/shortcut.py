"""Greedy string pulling of a grid path against a mask: the kernel of
:func:`dronenav.planning.simplify.shortcut_path`.

From each kept vertex the path goes as far along itself as line of sight allows (the segment's
supercover touches no masked cell, :func:`~dronenav.planning._kernels.layered.line_clear`),
and that vertex is kept next. :func:`reference_shortcut_keep` is the loop in plain Python;
:func:`shortcut_keep` is the same loop in C (``_raster.c``), or the reference when the compiled
core was not built (:data:`COMPILED`); :func:`line_of_sight` likewise.
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

from dronenav.planning._kernels import warn_reference
from dronenav.planning._kernels.layered import line_clear


def reference_line_of_sight(
    grid: npt.NDArray[np.uint8], i0: int, j0: int, i1: int, j1: int, limit: int
) -> bool:
    """Whether the segment between two cells of ``grid`` touches only values <= ``limit``."""
    return line_clear(grid.ravel().tolist(), grid.shape[1], i0, j0, i1, j1, limit)


def reference_shortcut_keep(
    mask: npt.NDArray[np.uint8], path: npt.NDArray[np.int64]
) -> npt.NDArray[np.bool_]:
    """Which vertices of ``path`` ((N, 2) cells inside ``mask``, 1 = masked) string pulling
    keeps."""
    cells = mask.ravel().tolist()
    width = mask.shape[1]
    points = path.tolist()
    n = len(points)
    keep = [False] * n
    if n == 0:
        return np.zeros(0, dtype=np.bool_)
    keep[0] = True
    anchor = 0
    while anchor < n - 1:
        k = anchor + 1
        a = points[anchor]
        while k + 1 < n and line_clear(
            cells, width, a[0], a[1], points[k + 1][0], points[k + 1][1], 0
        ):
            k += 1
        keep[k] = True
        anchor = k
    return np.array(keep, dtype=np.bool_)


def compiled_line_of_sight(
    grid: npt.NDArray[np.uint8], i0: int, j0: int, i1: int, j1: int, limit: int
) -> bool:
    """:func:`reference_line_of_sight` in C."""
    return _raster.line_clear(grid, i0, j0, i1, j1, limit)


def compiled_shortcut_keep(
    mask: npt.NDArray[np.uint8], path: npt.NDArray[np.int64]
) -> npt.NDArray[np.bool_]:
    """:func:`reference_shortcut_keep` in C."""
    keep = _raster.shortcut(mask, np.ascontiguousarray(path, dtype=np.int64))
    return np.frombuffer(keep, dtype=np.bool_)


try:
    from dronenav.planning._kernels import _raster
except ImportError:  # the compiled core was not built: the reference is the kernel
    warn_reference()
    COMPILED = False
    line_of_sight = reference_line_of_sight
    shortcut_keep = reference_shortcut_keep
else:
    COMPILED = True
    line_of_sight = compiled_line_of_sight
    shortcut_keep = compiled_shortcut_keep
