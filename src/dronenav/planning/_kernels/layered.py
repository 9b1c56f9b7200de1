"""Building blocks of the planners' searches, in plain Python: cell classes, the layered state
graph that keeps the safe distance, line of sight.

These are the rules that :mod:`best_first`, :mod:`theta_star` and :mod:`recorded_jps` (the
reference implementations, beside this file) are written with, and that ``_search.c`` states
again in C.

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

The open list holds rows ``(zone key, key, tie, state)`` compared as tuples: a planner may break
ties on the key with ``tie`` (A* uses the distance left to the goal: deeper states first); rows
equal on all keys go to the smaller state, which is the smaller ``(i, j)`` cell in row-major
order: with ``tie`` = 0 this is the order of a priority queue of ``(f, [i, j])``. Since the
order is total, any correct heap pops the same rows in the same order: the C kernels use their
own heap and still expand exactly what the references expand.

Lengths. Euclidean distances are ``sqrt`` of exact integer sums (correctly rounded on every
platform, unlike ``hypot``); every other length is computed by the same operations in the same
order in Python and in C (built without fused multiply-adds).
"""

from __future__ import annotations

import math

FREE = 0
ZONE = 1
BLOCKED = 2

#: The 8 neighbour offsets (di, dj): the 4 straight ones first, then the 4 diagonals.
OFFSETS = ((-1, 0), (0, -1), (0, 1), (1, 0), (-1, -1), (-1, 1), (1, -1), (1, 1))
SQRT2 = math.sqrt(2.0)


def phase_of(state: int, classes: list[int], n_cells: int, start_zone: bool) -> int:
    """Phase (0, 1, 2) of a state; see the module docstring."""
    if state >= n_cells:
        return 2
    if classes[state] == ZONE:
        return 0 if start_zone else 2
    return 1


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


def corner_class_limit(phase: int, cell_class: int) -> int:
    """Highest class the two orthogonal cells of a diagonal step may have (no corner cutting).

    A step between free cells must not brush the inflated zone; a step into or out of the zone
    must not brush an obstacle.
    """
    if phase == 1 and cell_class == FREE:
        return FREE
    return ZONE


def layered_states(n_cells: int, start_zone: bool, goal_zone: bool) -> tuple[int, int, bool]:
    """``(layers, n_states, zone_mode)`` of the layered state graph (see the module docstring):
    a second layer only when both ends lie in the zone, a zone cost whenever one does."""
    layers = 2 if (start_zone and goal_zone) else 1
    return layers, n_cells * layers, start_zone or goal_zone


def octile_distance(di: int, dj: int) -> float:
    """Octile distance, in cells: the length of the shortest path on an empty 8-connected grid."""
    a = abs(di)
    b = abs(dj)
    return (SQRT2 - 1.0) * min(a, b) + max(a, b)


def euclid(di: int, dj: int) -> float:
    """Euclidean length, in cells, of the offset (di, dj)."""
    return math.sqrt(float(di * di + dj * dj))


def counted_length(straight: int, diagonal: int) -> float:
    """A length kept as step counts, as a float, converted the same way every time (so equal
    lengths reached in different orders compare equal)."""
    return float(straight) + float(diagonal) * SQRT2


def line_clear(grid: list[int], width: int, i0: int, j0: int, i1: int, j1: int, limit: int) -> bool:
    """Whether the segment between two cell centres touches only cells of class <= ``limit``
    (``grid`` flat, row-major, ``width`` cells a row).

    Walks the supercover of the segment: every cell the segment passes through; where it passes
    exactly through a cell corner, both cells beside that corner count as touched.
    """
    ni = abs(i1 - i0)
    nj = abs(j1 - j0)
    si = 1 if i1 > i0 else -1
    sj = 1 if j1 > j0 else -1
    i, j = i0, j0
    if grid[i * width + j] > limit:
        return False
    ix = 0
    jx = 0
    while ix < ni or jx < nj:
        # The segment crosses the (ix+1)-th row boundary at t = (0.5 + ix) / ni and the
        # (jx+1)-th column boundary at t = (0.5 + jx) / nj; compare them in integers.
        ti = (1 + 2 * ix) * nj
        tj = (1 + 2 * jx) * ni
        if ti == tj:
            if grid[(i + si) * width + j] > limit or grid[i * width + j + sj] > limit:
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
        if grid[i * width + j] > limit:
            return False
    return True


def read_path(parent: dict[int, int], goal_state: int, n_cells: int) -> list[int]:
    """Flat cell indices from the start to ``goal_state``, following ``parent`` links (the
    start's parent is -1)."""
    cells = []
    s = goal_state
    while s >= 0:
        cells.append(s % n_cells)
        s = parent[s]
    cells.reverse()
    return cells
