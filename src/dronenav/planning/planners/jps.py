"""The ``jps`` planner: jump point search, optimal 8-connected paths with few expansions.

Jump point search (Harabor and Grastien, 2011) is A* on a uniform-cost grid that, instead of
pushing every neighbour, runs straight or diagonally until it meets the goal or a cell with a
*forced* neighbour (one that no equally short path could reach without passing that cell);
only those jump points enter the open list. Both corner rules have their own forced-neighbour
tests:

* no corner cutting (a diagonal step needs both orthogonal cells free): a straight run stops
  where a side cell is free but the side cell behind it is not; diagonal runs have no forced
  neighbours of their own;
* corner cutting (only the target of a step must be free): a straight run stops beside a
  blocked side cell whose diagonal successor is free; a diagonal run stops where a cell behind
  it on one side is blocked.

Without zones and without a recorded search, the fast core :func:`dronenav.planning.grid_path`
(the same algorithm over bit-packed rows) does the search; this module's kernel runs when the
expansion order is wanted. Jumps run on the free cells only (the inflated zone counts as blocked). When the start or the
goal lies in the zone, the layered search that leaves/enters the zone is A*'s, since jumping
assumes every traversable cell has the same rules.
"""

from __future__ import annotations

from typing import ClassVar

import numpy as np
from numba import njit

from dronenav.planning.grid_path import grid_search
from dronenav.planning.planners._common import (
    FREE,
    SQRT2,
    heap_pop,
    heap_push,
    new_search,
    octile_distance,
    open_states,
    record_cell,
)
from dronenav.planning.planners.astar import AStar
from dronenav.planning.planners.base import Planner, SearchProblem, outcome_from_kernel
from dronenav.planning.planners.registry import register_planner
from dronenav.planning.result import SearchOutcome


@njit(cache=True)
def _free(grid: np.ndarray, i: int, j: int) -> bool:
    return 0 <= i < grid.shape[0] and 0 <= j < grid.shape[1] and grid[i, j] == FREE


@njit(cache=True)
def _can_step(grid: np.ndarray, i: int, j: int, di: int, dj: int, corner_cutting: bool) -> bool:
    """Whether the single step (i, j) -> (i + di, j + dj) is allowed."""
    if not _free(grid, i + di, j + dj):
        return False
    if di != 0 and dj != 0 and not corner_cutting:
        return _free(grid, i + di, j) and _free(grid, i, j + dj)
    return True


@njit(cache=True)
def _forced(grid: np.ndarray, i: int, j: int, di: int, dj: int, corner_cutting: bool) -> bool:
    """Whether (i, j), entered in direction (di, dj), has a forced neighbour."""
    if di != 0 and dj != 0:
        if not corner_cutting:
            return False
        return (not _free(grid, i - di, j) and _free(grid, i - di, j + dj)) or (
            not _free(grid, i, j - dj) and _free(grid, i + di, j - dj)
        )
    # Straight run: the two side directions are (a, b) and (-a, -b).
    a, b = (1, 0) if di == 0 else (0, 1)
    for sign in (1, -1):
        si, sj = sign * a, sign * b
        if corner_cutting:
            if not _free(grid, i + si, j + sj) and _free(grid, i + si + di, j + sj + dj):
                return True
        elif _free(grid, i + si, j + sj) and not _free(grid, i + si - di, j + sj - dj):
            return True
    return False


@njit(cache=True)
def _jump_straight(
    grid: np.ndarray, i: int, j: int, di: int, dj: int, gi: int, gj: int, corner_cutting: bool
) -> int:
    """Row-major index of the jump point reached by a straight run from (i, j), or -1."""
    while True:
        if not _can_step(grid, i, j, di, dj, corner_cutting):
            return -1
        i += di
        j += dj
        if (i == gi and j == gj) or _forced(grid, i, j, di, dj, corner_cutting):
            return i * grid.shape[1] + j


@njit(cache=True)
def _jump(
    grid: np.ndarray, i: int, j: int, di: int, dj: int, gi: int, gj: int, corner_cutting: bool
) -> int:
    """Row-major index of the jump point reached from (i, j) in direction (di, dj), or -1."""
    if di == 0 or dj == 0:
        return _jump_straight(grid, i, j, di, dj, gi, gj, corner_cutting)
    while True:
        if not _can_step(grid, i, j, di, dj, corner_cutting):
            return -1
        i += di
        j += dj
        if (i == gi and j == gj) or _forced(grid, i, j, di, dj, corner_cutting):
            return i * grid.shape[1] + j
        # A diagonal run stops where either straight run from it finds a jump point.
        if _jump_straight(grid, i, j, di, 0, gi, gj, corner_cutting) >= 0:
            return i * grid.shape[1] + j
        if _jump_straight(grid, i, j, 0, dj, gi, gj, corner_cutting) >= 0:
            return i * grid.shape[1] + j


@njit(cache=True)
def _directions(
    grid: np.ndarray, i: int, j: int, di: int, dj: int, corner_cutting: bool
) -> np.ndarray:
    """Pruned successor directions of a jump point entered in direction (di, dj)."""
    out = np.zeros((8, 2), dtype=np.int64)
    n = 0
    if di == 0 and dj == 0:
        for a in (-1, 0, 1):
            for b in (-1, 0, 1):
                if a != 0 or b != 0:
                    out[n, 0], out[n, 1] = a, b
                    n += 1
        return out[:n]
    if di != 0 and dj != 0:
        out[0, 0], out[0, 1] = di, 0
        out[1, 0], out[1, 1] = 0, dj
        out[2, 0], out[2, 1] = di, dj
        n = 3
        if corner_cutting:
            if not _free(grid, i - di, j):
                out[n, 0], out[n, 1] = -di, dj
                n += 1
            if not _free(grid, i, j - dj):
                out[n, 0], out[n, 1] = di, -dj
                n += 1
        return out[:n]
    out[0, 0], out[0, 1] = di, dj
    n = 1
    a, b = (1, 0) if di == 0 else (0, 1)
    for sign in (1, -1):
        si, sj = sign * a, sign * b
        if corner_cutting:
            if not _free(grid, i + si, j + sj) and _free(grid, i + si + di, j + sj + dj):
                out[n, 0], out[n, 1] = si + di, sj + dj
                n += 1
        elif _free(grid, i + si, j + sj) and not _free(grid, i + si - di, j + sj - dj):
            out[n, 0], out[n, 1] = si, sj
            out[n + 1, 0], out[n + 1, 1] = si + di, sj + dj
            n += 2
    return out[:n]


@njit(cache=True)
def _sign(x: int) -> int:
    return (x > 0) - (x < 0)


@njit(cache=True, nogil=True)
def jump_point_search(
    grid: np.ndarray, start: int, goal: int, corner_cutting: bool, record: bool
) -> tuple[np.ndarray, float, int, np.ndarray, np.ndarray]:
    """JPS between flat cells on ``grid`` (uint8 classes; only FREE is traversable).

    Returns ``(path, length, expanded, expansion_order, open_cells)`` with the path filled in
    cell by cell between jump points. Lengths are kept as counts of straight and diagonal steps
    (converted to floats the same way each time), so equal lengths tie exactly.
    """
    height, width = grid.shape
    n_cells = height * width
    # One layer, no zone: jumps run on free cells only.
    g, _, parent, closed, order, heap = new_search(n_cells, False, record, start)
    ga = np.zeros(n_cells, dtype=np.int32)  # straight steps of g
    gb = np.zeros(n_cells, dtype=np.int32)  # diagonal steps of g
    n_order = 0
    size = 0
    gi = goal // width
    gj = goal % width
    h0 = octile_distance(gi - start // width, gj - start % width)
    heap, size = heap_push(heap, size, 0.0, h0, 0.0, start)
    expanded = 0
    found = -1
    while size > 0:
        s, size = heap_pop(heap, size)
        if closed[s]:
            continue
        if s == goal:
            found = s
            break
        closed[s] = True
        expanded += 1
        if record:
            order, n_order = record_cell(order, n_order, s)
        ci = s // width
        cj = s % width
        di = 0
        dj = 0
        if parent[s] >= 0:
            di = _sign(ci - parent[s] // width)
            dj = _sign(cj - parent[s] % width)
        dirs = _directions(grid, ci, cj, di, dj, corner_cutting)
        for k in range(dirs.shape[0]):
            t = _jump(grid, ci, cj, dirs[k, 0], dirs[k, 1], gi, gj, corner_cutting)
            if t < 0:
                continue
            ji = t // width
            jj = t % width
            if closed[t]:
                continue
            steps = max(abs(ji - ci), abs(jj - cj))
            diagonal = ji != ci and jj != cj
            na = ga[s] + (0 if diagonal else steps)
            nb = gb[s] + (steps if diagonal else 0)
            ng = float(na) + float(nb) * SQRT2
            if ng < g[t]:
                g[t] = ng
                ga[t] = na
                gb[t] = nb
                parent[t] = s
                ai = abs(gi - ji)
                aj = abs(gj - jj)
                ha = max(ai, aj) - min(ai, aj)
                hb = min(ai, aj)
                h = float(ha) + float(hb) * SQRT2
                key = float(na + ha) + float(nb + hb) * SQRT2
                heap, size = heap_push(heap, size, 0.0, key, h, t)

    if found < 0:
        path = np.empty(0, dtype=np.int64)
        length = np.inf
    else:
        # Fill in the straight or diagonal runs between consecutive jump points.
        count = 1
        s = found
        while parent[s] >= 0:
            p = parent[s]
            count += max(abs(s // width - p // width), abs(s % width - p % width))
            s = p
        path = np.empty(count, dtype=np.int64)
        k = count - 1
        s = found
        path[k] = s
        while parent[s] >= 0:
            p = parent[s]
            si, sj = s // width, s % width
            di = _sign(p // width - si)
            dj = _sign(p % width - sj)
            for _ in range(max(abs(p // width - si), abs(p % width - sj))):
                si += di
                sj += dj
                k -= 1
                path[k] = si * width + sj
            s = p
        length = g[found]
    if record:
        return path, length, expanded, order[:n_order], open_states(heap, size, closed, n_cells)
    empty = np.empty(0, dtype=np.int64)
    return path, length, expanded, empty, empty


@register_planner
class JumpPointSearch(Planner):
    """Jump point search: optimal like A*, expanding only jump points."""

    name: ClassVar[str] = "jps"
    optimal: ClassVar[bool] = True
    summary: ClassVar[str] = "Jump point search: optimal, expands only jump points."

    def create_plan(self, problem: SearchProblem) -> SearchOutcome:
        """Jump on free cells; fall back to A*'s layered search when an end is in the zone.

        Without zones and without recording, the search is
        :func:`~dronenav.planning.grid_path.grid_search`
        (jump point search over bit-packed rows, the fastest core); recording the search needs
        the kernel below, which keeps its expansion order.
        """
        if not problem.needs_zones and not problem.record:
            found = grid_search(
                problem.classes != FREE,
                problem.start,
                problem.goal,
                corner_cutting=problem.corner_cutting,
            )
            cells = found.path if found.path is not None else []
            path = np.asarray(cells, dtype=np.int64).reshape(-1, 2)
            return SearchOutcome(cells=path, expanded=found.expanded)
        if problem.needs_zones:
            return AStar.settings.outcome(problem)
        path, _, expanded, order, open_cells = jump_point_search(
            problem.classes,
            problem.start_index,
            problem.goal_index,
            problem.corner_cutting,
            problem.record,
        )
        return outcome_from_kernel(problem, path, expanded, order, open_cells)
