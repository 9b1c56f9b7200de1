"""Obstacle inflation in two linear passes: a distance transform cut off at ``r``.

scipy's ``distance_transform_edt`` computes the full feature transform (the nearest obstacle of
every cell) and takes 2-3 s on a 4000 x 4000 grid on the project's machines, and its chessboard
``distance_transform_cdt`` 0.4-1.3 s; inflating by a radius ``r`` only needs to know whether a
distance is ``<= r``. This is the separable scheme of the exact distance transforms (as in
Felzenszwalb and Huttenlocher's), cut off at ``r``:

1. down and up each column, ``g`` = the distance to the nearest obstacle in the same column
   (capped at ``r + 1``, which already means "too far");
2. along each row, a column ``q`` with ``g(q) <= r`` inflates an interval of cells ``j``
   around it, marked with a difference array and a running sum: for the Euclidean distance
   (a disc) those with ``g(q)^2 + (j - q)^2 <= r^2``, that is
   ``|j - q| <= isqrt(r^2 - g(q)^2)``; for the Chebyshev distance (a square) ``|j - q| <= r``.

A cell is within ``r`` of an obstacle exactly when the nearest obstacle of some column is, so
the result is exact (integer arithmetic throughout). The cost is linear in the number of cells
whatever ``r``. :func:`reference_inflate_cutoff` is the scheme in numpy, whole arrays at a
time; :func:`inflate_cutoff` is the same loops in C (``_raster.c``), or the reference when the
compiled core was not built (:data:`COMPILED`). The tests compare both with scipy's transform.
"""

from __future__ import annotations

import math

import numpy as np
import numpy.typing as npt

from dronenav.planning._kernels import warn_reference


def chord_half_widths(radius: int, disc: bool) -> npt.NDArray[np.int64]:
    """``half[d]``: the half-width, in cells, of the shape's chord at vertical offset ``d``."""
    if not disc:
        return np.full(radius + 1, radius, dtype=np.int64)
    return np.array([math.isqrt(radius * radius - d * d) for d in range(radius + 1)], np.int64)


def reference_inflate_cutoff(
    blocked: npt.NDArray[np.bool_], radius: int, disc: bool
) -> npt.NDArray[np.bool_]:
    """Cells whose centre lies within ``radius`` cells of a True cell: Euclidean distance when
    ``disc``, else Chebyshev distance."""
    height, width = blocked.shape
    far = radius + 1
    if blocked.size == 0:
        return np.zeros(blocked.shape, dtype=np.bool_)
    # 1. Distance to the nearest obstacle above and below in the column, capped at far.
    rows = np.arange(height, dtype=np.int64)[:, None]
    never = -(2 * far + height)
    above = np.maximum.accumulate(np.where(blocked, rows, never), axis=0)
    below = np.minimum.accumulate(np.where(blocked, rows, height + 2 * far + height)[::-1], axis=0)[
        ::-1
    ]
    g = np.minimum(np.minimum(rows - above, below - rows), far)
    # 2. Each cell with g <= r inflates the interval |j - q| <= half[g] of its row: +1 at its
    # start, -1 past its end, and a running sum along the row.
    half = chord_half_widths(radius, disc)
    i, q = np.nonzero(g <= radius)
    w = half[g[i, q]]
    marks = np.zeros((height, width + 1), dtype=np.int64)
    np.add.at(marks, (i, np.maximum(q - w, 0)), 1)
    np.add.at(marks, (i, np.minimum(q + w + 1, width)), -1)
    return np.cumsum(marks[:, :width], axis=1) > 0


def compiled_inflate_cutoff(
    blocked: npt.NDArray[np.bool_], radius: int, disc: bool
) -> npt.NDArray[np.bool_]:
    """:func:`reference_inflate_cutoff` in C."""
    mask = np.ascontiguousarray(blocked, dtype=np.bool_)
    out = _raster.inflate_cutoff(mask, radius, disc)
    return np.frombuffer(out, dtype=np.bool_).reshape(mask.shape)


try:
    from dronenav.planning._kernels import _raster
except ImportError:  # the compiled core was not built: the reference is the kernel
    warn_reference()
    COMPILED = False
    inflate_cutoff = reference_inflate_cutoff
else:
    COMPILED = True
    inflate_cutoff = compiled_inflate_cutoff
