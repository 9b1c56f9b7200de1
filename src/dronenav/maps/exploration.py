"""Measures of a map that is being discovered: its frontiers, and how much and how well it
matches the true map.

Every function takes occupancy arrays indexed ``[row, col]`` (row = y index) holding an
OccupancyGrid's values: -1 unknown, 0..100 the probability of occupied (percent).
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

from dronenav.maps.metadata import DEFAULT_OCCUPIED_THRESHOLD

__all__ = ["frontier_cells", "map_accuracy", "map_coverage", "reachable_free"]

Occupancy = npt.NDArray[np.integer]
Mask = npt.NDArray[np.bool_]

#: The 4-neighbourhood (a cross) and the 8-neighbourhood (a 3 x 3 square), as scipy's
#: ``generate_binary_structure(2, 1)`` and ``(2, 2)`` (read-only).
_FOUR = np.array([[0, 1, 0], [1, 1, 1], [0, 1, 0]], dtype=np.bool_)
_EIGHT = np.ones((3, 3), dtype=np.bool_)
_FOUR.flags.writeable = _EIGHT.flags.writeable = False


def _free(occupancy: Occupancy, threshold: int) -> Mask:
    return (occupancy >= 0) & (occupancy < threshold)


def reachable_free(
    occupancy: Occupancy,
    start: tuple[int, int],
    clearance: int = 0,
    *,
    unknown_free: bool = False,
    threshold: int = DEFAULT_OCCUPIED_THRESHOLD,
) -> Mask:
    """The free cells connected (8-neighbours) to cell ``start`` (row, col), keeping
    ``clearance`` cells (a square) from every occupied cell; with ``unknown_free`` unknown
    cells count as free. Empty when ``start`` is not such a cell."""
    from scipy import ndimage  # scipy.ndimage takes ~0.3 s to import: only where it is used

    occupied = occupancy >= threshold
    free = (occupancy < threshold) if unknown_free else _free(occupancy, threshold)
    if clearance > 0 and occupied.any():
        free &= ~ndimage.binary_dilation(occupied, _EIGHT, iterations=clearance)
    rows, cols = occupancy.shape
    r, c = start
    if not (0 <= r < rows and 0 <= c < cols):
        return np.zeros(occupancy.shape, dtype=np.bool_)
    labels, _ = ndimage.label(free, _EIGHT)
    # A start within the clearance of an obstacle (a drone that flew up to a wall) reaches
    # what the clear cells around it reach.
    reach = clearance + 1
    window = labels[max(r - reach, 0) : r + reach + 1, max(c - reach, 0) : c + reach + 1]
    found = np.unique(window[window > 0])
    return np.isin(labels, found)


def frontier_cells(
    occupancy: Occupancy,
    start: tuple[int, int],
    clearance: int = 0,
    threshold: int = DEFAULT_OCCUPIED_THRESHOLD,
) -> npt.NDArray[np.intp]:
    """The frontier cells the drone in cell ``start`` can reach: known free cells, at least
    ``clearance`` cells from every occupied one and connected to ``start`` through such cells,
    that touch an unknown cell (4-neighbours). Returns an ``(n, 2)`` array of (row, col).

    Only the box around the known cells is searched (a map being discovered is mostly
    unknown): the answer is the same as over the whole grid, at the cost of the part known."""
    from scipy import ndimage  # scipy.ndimage takes ~0.3 s to import: only where it is used

    rows, cols = occupancy.shape
    known = occupancy >= 0
    known_rows = np.flatnonzero(known.any(axis=1))
    if known_rows.size == 0:
        return np.zeros((0, 2), dtype=np.intp)
    known_cols = np.flatnonzero(known.any(axis=0))
    # Beyond the box every cell is unknown: two cells of it (one for the 4-neighbours that
    # touch the unknown, one more for a start just outside), and the start's own reach
    # (``clearance`` + 1, see reachable_free), give the same labels and the same touching.
    pad = clearance + 2
    r0, r1 = max(int(known_rows[0]) - pad, 0), min(int(known_rows[-1]) + pad + 1, rows)
    c0, c1 = max(int(known_cols[0]) - pad, 0), min(int(known_cols[-1]) + pad + 1, cols)
    box = occupancy[r0:r1, c0:c1]
    reach = reachable_free(box, (start[0] - r0, start[1] - c0), clearance, threshold=threshold)
    touching = ndimage.binary_dilation(box < 0, _FOUR)
    return np.argwhere(reach & touching) + np.array([r0, c0], dtype=np.intp)


def map_coverage(sensed: Occupancy, truth_reachable: Mask) -> float:
    """The fraction (0..1) of the true map's reachable free cells (``truth_reachable``,
    e.g. :func:`reachable_free` of the true map) that the sensed map knows."""
    total = int(truth_reachable.sum())
    if total == 0:
        return 1.0
    return float((truth_reachable & (sensed >= 0)).sum()) / total


def map_accuracy(
    sensed: Occupancy, truth: Occupancy, threshold: int = DEFAULT_OCCUPIED_THRESHOLD
) -> float:
    """The fraction (0..1) of the cells known in both maps on which they agree (occupied or
    free, at ``threshold`` percent); 1 when no cell is known in both."""
    known = (sensed >= 0) & (truth >= 0)
    total = int(known.sum())
    if total == 0:
        return 1.0
    agree = (sensed >= threshold) == (truth >= threshold)
    return float((agree & known).sum()) / total
