"""Numba building blocks shared by the search kernels: the open list, the layered state graph
that keeps the safe distance, line of sight, and path read-back.

States. A search runs on a cost grid of classes (0 free, 1 zone = inflated but free, 2 blocked,
see :mod:`dronenav.planning.costmap`) flattened to ``N`` cells. When the start or the goal is a
free cell inside the inflated zone, a plan may enter the zone only to leave the start or to
reach the goal. That is a shortest path on a layered graph, each state being a cell and a phase:

* phase 0: still in the start's zone (zone cells, only when the start is in the zone);
* phase 1: outside the zone (free cells);
* phase 2: in the goal's zone (zone cells, only when the goal is in the zone); no way back out.

A free cell is always phase 1, so one layer of ``N`` states suffices unless both ends are in the
zone, where zone cells exist in phase 0 and phase 2: then a second layer holds phase 2 (state
``N + cell``). Steps that start or end in the zone add their length to a separate zone cost,
and states compare lexicographically on (zone cost, length): the in-zone part is as short as
possible, then the whole path is. Without zone ends, this is a plain 8-connected grid search.

The open list is a binary min-heap of rows ``(zone key, key, tie, state)`` in a float64 array;
states are exact in float64 (below 2**53). A planner may break ties on the key with ``tie``
(A* uses the distance left to the goal: deeper states first); rows equal on all keys go to the
smaller state, which is the smaller ``(i, j)`` cell in row-major order: with ``tie`` = 0 this
is the order of a priority queue of ``(f, [i, j])``.
"""

from __future__ import annotations

import numpy as np
from numba import njit

FREE = 0
ZONE = 1
BLOCKED = 2

#: The 8 neighbour offsets (di, dj): the 4 straight ones first, then the 4 diagonals.
OFFSETS = np.array(
    [(-1, 0), (0, -1), (0, 1), (1, 0), (-1, -1), (-1, 1), (1, -1), (1, 1)], dtype=np.int64
)
OFFSETS.flags.writeable = False  # a constant table
SQRT2 = np.sqrt(2.0)


@njit(cache=True, inline="always")
def _less(
    a0: float, a1: float, a2: float, a3: float, b0: float, b1: float, b2: float, b3: float
) -> bool:
    """Lexicographic (a0, a1, a2, a3) < (b0, b1, b2, b3)."""
    if a0 != b0:
        return a0 < b0
    if a1 != b1:
        return a1 < b1
    if a2 != b2:
        return a2 < b2
    return a3 < b3


@njit(cache=True)
def heap_push(
    heap: np.ndarray, size: int, zone_key: float, key: float, tie: float, state: int
) -> tuple[np.ndarray, int]:
    """Push the row ``(zone_key, key, tie, state)``; return the (possibly regrown) heap and
    its new size."""
    if size == heap.shape[0]:
        grown = np.empty((2 * heap.shape[0], 4), dtype=np.float64)
        # element by element: a slice assignment would compile numba's shape-mismatch error
        # message (string formatting), three seconds of the first call
        for r in range(size):
            for k in range(4):
                grown[r, k] = heap[r, k]
        heap = grown
    s = float(state)
    pos = size
    # Move parents down into the hole until the new row's place is found.
    while pos > 0:
        up = (pos - 1) >> 1
        if not _less(zone_key, key, tie, s, heap[up, 0], heap[up, 1], heap[up, 2], heap[up, 3]):
            break
        heap[pos, 0] = heap[up, 0]
        heap[pos, 1] = heap[up, 1]
        heap[pos, 2] = heap[up, 2]
        heap[pos, 3] = heap[up, 3]
        pos = up
    heap[pos, 0] = zone_key
    heap[pos, 1] = key
    heap[pos, 2] = tie
    heap[pos, 3] = s
    return heap, size + 1


@njit(cache=True)
def heap_pop(heap: np.ndarray, size: int) -> tuple[int, int]:
    """Remove the smallest row; return its state and the new size."""
    top = int(heap[0, 3])
    size -= 1
    l0, l1, l2, l3 = heap[size, 0], heap[size, 1], heap[size, 2], heap[size, 3]
    pos = 0
    # Move the smaller child up into the hole until the last row fits there.
    while True:
        child = 2 * pos + 1
        if child >= size:
            break
        right = child + 1
        if right < size and _less(
            heap[right, 0],
            heap[right, 1],
            heap[right, 2],
            heap[right, 3],
            heap[child, 0],
            heap[child, 1],
            heap[child, 2],
            heap[child, 3],
        ):
            child = right
        if not _less(
            heap[child, 0], heap[child, 1], heap[child, 2], heap[child, 3], l0, l1, l2, l3
        ):
            break
        heap[pos, 0] = heap[child, 0]
        heap[pos, 1] = heap[child, 1]
        heap[pos, 2] = heap[child, 2]
        heap[pos, 3] = heap[child, 3]
        pos = child
    if size > 0:
        heap[pos, 0], heap[pos, 1], heap[pos, 2], heap[pos, 3] = l0, l1, l2, l3
    return top, size


@njit(cache=True)
def phase_of(state: int, classes: np.ndarray, n_cells: int, start_zone: bool) -> int:
    """Phase (0, 1, 2) of a state; see the module docstring."""
    if state >= n_cells:
        return 2
    if classes[state] == ZONE:
        return 0 if start_zone else 2
    return 1


@njit(cache=True)
def step_target(
    phase: int, cell: int, cell_class: int, goal_zone: bool, layers: int, n_cells: int
) -> int:
    """State reached by stepping into ``cell`` from a state of ``phase``, or -1 if forbidden."""
    if cell_class == BLOCKED:
        return -1
    if phase == 0:
        return cell
    if phase == 1:
        if cell_class == FREE:
            return cell
        if goal_zone:
            return cell + (layers - 1) * n_cells
        return -1
    if cell_class == ZONE:
        return cell + (layers - 1) * n_cells
    return -1


@njit(cache=True)
def corner_class_limit(phase: int, cell_class: int) -> int:
    """Highest class the two orthogonal cells of a diagonal step may have (no corner cutting).

    A step between free cells must not brush the inflated zone; a step into or out of the zone
    must not brush an obstacle.
    """
    if phase == 1 and cell_class == FREE:
        return FREE
    return ZONE


@njit(cache=True)
def line_clear(grid: np.ndarray, i0: int, j0: int, i1: int, j1: int, limit: int) -> bool:
    """Whether the segment between two cell centres touches only cells of class <= ``limit``.

    Walks the supercover of the segment: every cell the segment passes through; where it passes
    exactly through a cell corner, both cells beside that corner count as touched.
    """
    ni = abs(i1 - i0)
    nj = abs(j1 - j0)
    si = 1 if i1 > i0 else -1
    sj = 1 if j1 > j0 else -1
    i, j = i0, j0
    if grid[i, j] > limit:
        return False
    ix = 0
    jx = 0
    while ix < ni or jx < nj:
        # The segment crosses the (ix+1)-th row boundary at t = (0.5 + ix) / ni and the
        # (jx+1)-th column boundary at t = (0.5 + jx) / nj; compare them in integers.
        ti = (1 + 2 * ix) * nj
        tj = (1 + 2 * jx) * ni
        if ti == tj:
            if grid[i + si, j] > limit or grid[i, j + sj] > limit:
                return False
            i += si
            j += sj
            ix += 1
            jx += 1
        elif ti < tj:
            i += si
            ix += 1
        else:
            j += sj
            jx += 1
        if grid[i, j] > limit:
            return False
    return True


@njit(cache=True)
def octile_distance(di: int, dj: int) -> float:
    """Octile distance, in cells: the length of the shortest path on an empty 8-connected grid."""
    a = abs(di)
    b = abs(dj)
    return (SQRT2 - 1.0) * min(a, b) + max(a, b)


@njit(cache=True)
def layered_states(n_cells: int, start_zone: bool, goal_zone: bool) -> tuple[int, int, bool]:
    """``(layers, n_states, zone_mode)`` of the layered state graph (see the module docstring):
    a second layer only when both ends lie in the zone, a zone cost whenever one does."""
    layers = 2 if (start_zone and goal_zone) else 1
    return layers, n_cells * layers, start_zone or goal_zone


@njit(cache=True)
def new_search(
    n_states: int, zone_mode: bool, record: bool, start: int
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Fresh per-query search memory with ``start`` at cost 0 (nothing is stored on the grid):
    ``(g, gz, parent, closed, order, heap)``: lengths and zone costs (cells, ``inf`` unseen; ``gz``
    has one unused entry without ``zone_mode``), parent states (-1 none), closed flags, room for
    the expansion order when ``record``, and room for an empty open list."""
    g = np.full(n_states, np.inf)
    gz = np.full(n_states if zone_mode else 1, np.inf)
    parent = np.full(n_states, -1, dtype=np.int32)
    closed = np.zeros(n_states, dtype=np.bool_)
    order = np.empty(1024 if record else 0, dtype=np.int64)
    heap = np.empty((1024, 4), dtype=np.float64)
    g[start] = 0.0
    gz[start if zone_mode else 0] = 0.0
    return g, gz, parent, closed, order, heap


@njit(cache=True)
def record_cell(order: np.ndarray, count: int, cell: int) -> tuple[np.ndarray, int]:
    """Append ``cell`` to the first ``count`` entries of ``order``; return the (possibly
    regrown) array and the new count."""
    if count == order.shape[0]:
        grown = np.empty(2 * order.shape[0], dtype=np.int64)
        for r in range(count):  # not a slice assignment: see heap_push
            grown[r] = order[r]
        order = grown
    order[count] = cell
    return order, count + 1


@njit(cache=True)
def search_result(
    found: int,
    parent: np.ndarray,
    g: np.ndarray,
    gz: np.ndarray,
    zone_mode: bool,
    n_cells: int,
    expanded: int,
    record: bool,
    order: np.ndarray,
    heap: np.ndarray,
    size: int,
    closed: np.ndarray,
) -> tuple[np.ndarray, float, float, int, np.ndarray, np.ndarray]:
    """A layered search's return value ``(path, length, zone_length, expanded,
    expansion_order, open_cells)`` from its final state; ``found`` is the goal state reached,
    or -1, and ``order`` the recorded expansions (see
    :func:`~dronenav.planning.planners._best_first.best_first_search`)."""
    if found < 0:
        path = np.empty(0, dtype=np.int64)
        length = np.inf
        zone_length = np.inf
    else:
        path = read_path(parent, found, n_cells)
        length = g[found]
        zone_length = gz[found] if zone_mode else 0.0
    if record:
        return path, length, zone_length, expanded, order, open_states(heap, size, closed, n_cells)
    empty = np.empty(0, dtype=np.int64)
    return path, length, zone_length, expanded, empty, empty


@njit(cache=True)
def read_path(parent: np.ndarray, goal_state: int, n_cells: int) -> np.ndarray:
    """Flat cell indices from the start to ``goal_state``, following ``parent`` links."""
    count = 0
    s = goal_state
    while s >= 0:
        count += 1
        s = parent[s]
    cells = np.empty(count, dtype=np.int64)
    s = goal_state
    for k in range(count - 1, -1, -1):
        cells[k] = s % n_cells
        s = parent[s]
    return cells


@njit(cache=True)
def open_states(heap: np.ndarray, size: int, closed: np.ndarray, n_cells: int) -> np.ndarray:
    """Cells of the heap rows whose state is not closed (may repeat; callers deduplicate)."""
    out = np.empty(size, dtype=np.int64)
    count = 0
    for k in range(size):
        s = int(heap[k, 3])
        if not closed[s]:
            out[count] = s % n_cells
            count += 1
    return out[:count]
