"""The best-first search kernel behind ``astar``, ``dijkstra`` and ``greedy``.

One loop, three orderings of the open list, by key ``w_g * g + w_h * h`` (``g`` the length so
far, ``h`` the Euclidean distance to the goal, in cells): A* is (1, 1), Dijkstra (1, 0),
greedy best-first (0, 1). The state graph, the heap and the zone rules are those of
:mod:`dronenav.planning.planners._common`. A planner states its choices as a
:class:`BestFirstSettings`; :class:`BestFirstPlanner` runs the kernel with them.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import numpy as np
import numpy.typing as npt
from numba import njit

from dronenav.planning.planners._common import (
    OFFSETS,
    SQRT2,
    ZONE,
    corner_class_limit,
    heap_pop,
    heap_push,
    layered_states,
    new_search,
    octile_distance,
    phase_of,
    record_cell,
    search_result,
    step_target,
)
from dronenav.planning.planners.base import Planner, SearchProblem, outcome_from_kernel
from dronenav.planning.result import SearchOutcome


@njit(cache=True)
def _heuristic(di: int, dj: int, octile: bool) -> float:
    """Distance estimate, in cells, for a cell (di, dj) away from the goal."""
    if octile:
        return octile_distance(di, dj)
    return np.sqrt(float(di * di + dj * dj))


@njit(cache=True, nogil=True)
def best_first_search(
    grid: np.ndarray,
    start: int,
    goal: int,
    start_zone: bool,
    goal_zone: bool,
    corner_cutting: bool,
    w_g: float,
    w_h: float,
    reopen: bool,
    record: bool,
    octile: bool,
    deep_ties: bool,
    exact: bool,
) -> tuple[np.ndarray, float, float, int, np.ndarray, np.ndarray]:
    """Search ``grid`` (uint8 classes, C order) from flat cell ``start`` to flat cell ``goal``.

    The heuristic ``h`` is the Euclidean distance to the goal, or with ``octile`` the octile
    distance (the exact length on an empty 8-connected grid: tighter, still consistent).
    ``deep_ties`` breaks ties on the key by the smaller ``h`` (the state nearer the goal, which
    saves expanding whole plateaus of equal keys); otherwise ties go to the smaller cell.
    ``exact`` keeps every length as integer counts of straight and diagonal steps (``a + b
    sqrt(2)``, converted to a float the same way each time), so that equal lengths reached in
    different orders compare equal: ties on ``f`` and on the zone cost are then real ties, not
    rounding noise. With ``octile`` too, ``f`` is converted from the summed counts of ``g`` and
    ``h``. Without ``exact``, lengths are float sums (the lab's arithmetic).
    ``start_zone``/``goal_zone`` allow leaving the start's / reaching the goal's inflated zone
    (phases 0 and 2); ``reopen`` lets a closed state be expanded again when a strictly cheaper
    way to it turns up (kept for A* and Dijkstra so that rounding never loses a better path;
    greedy search closes a state for good).

    Returns ``(path, length, zone_length, expanded, expansion_order, open_cells)``: the flat
    cells of the path from start to goal (empty when unreachable), its length and in-zone
    length in cells, the number of expansions, and, when ``record``, the expanded cells in
    order and the cells left open (else empty arrays).
    """
    height, width = grid.shape
    n_cells = height * width
    classes = grid.ravel()
    layers, n_states, zone_mode = layered_states(n_cells, start_zone, goal_zone)
    g, gz, parent, closed, order, heap = new_search(n_states, zone_mode, record, start)
    # Step counts (straight, diagonal) of g and of the zone cost, for ``exact`` lengths.
    counted = n_states if exact else 1
    ga = np.zeros(counted, dtype=np.int32)
    gb = np.zeros(counted, dtype=np.int32)
    za = np.zeros(counted if zone_mode else 1, dtype=np.int32)
    zb = np.zeros(counted if zone_mode else 1, dtype=np.int32)
    n_order = 0
    size = 0

    gi = goal // width
    gj = goal % width
    si = start // width
    sj = start % width
    h0 = _heuristic(gi - si, gj - sj, octile)
    heap, size = heap_push(heap, size, 0.0, w_h * h0, 0.0, start)

    expanded = 0
    found = -1
    while size > 0:
        s, size = heap_pop(heap, size)
        if closed[s]:
            continue  # an outdated entry: the state was expanded at its best cost already
        cell = s % n_cells
        if cell == goal:
            found = s
            break
        closed[s] = True
        expanded += 1
        if record:
            order, n_order = record_cell(order, n_order, cell)
        phase = phase_of(s, classes, n_cells, start_zone)
        ci = cell // width
        cj = cell % width
        for k in range(8):
            ni = ci + OFFSETS[k, 0]
            nj = cj + OFFSETS[k, 1]
            if ni < 0 or nj < 0 or ni >= height or nj >= width:
                continue
            n = ni * width + nj
            cn = classes[n]
            t = step_target(phase, n, cn, goal_zone, layers, n_cells)
            if t < 0:
                continue
            diagonal = k >= 4
            if diagonal and not corner_cutting:
                limit = corner_class_limit(phase, cn)
                if classes[ci * width + nj] > limit or classes[ni * width + cj] > limit:
                    continue
            penalised = zone_mode and (phase != 1 or cn == ZONE)
            da = 0 if diagonal else 1
            db = 1 - da
            if exact:
                ng = float(ga[s] + da) + float(gb[s] + db) * SQRT2
                if penalised:
                    nz = float(za[s] + da) + float(zb[s] + db) * SQRT2
                else:
                    nz = gz[s] if zone_mode else 0.0
            else:
                step = SQRT2 if diagonal else 1.0
                ng = g[s] + step
                nz = gz[s] + step if penalised else (gz[s] if zone_mode else 0.0)
            better = (nz < gz[t] or (nz == gz[t] and ng < g[t])) if zone_mode else ng < g[t]
            if not better:
                continue
            if closed[t]:
                if not reopen:
                    continue
                closed[t] = False
            g[t] = ng
            if zone_mode:
                gz[t] = nz
            if exact:
                ga[t] = ga[s] + da
                gb[t] = gb[s] + db
                if zone_mode:
                    za[t] = za[s] + (da if penalised else 0)
                    zb[t] = zb[s] + (db if penalised else 0)
            parent[t] = s
            ai = abs(gi - ni)
            aj = abs(gj - nj)
            if exact and octile:
                # h = (max - min) + min * sqrt(2) in counts; f from the summed counts.
                ha = max(ai, aj) - min(ai, aj)
                hb = min(ai, aj)
                h = float(ha) + float(hb) * SQRT2
                key = float(ga[t] + ha) + float(gb[t] + hb) * SQRT2
            else:
                h = _heuristic(ai, aj, octile)
                key = w_g * ng + w_h * h
            heap, size = heap_push(heap, size, nz, key, h if deep_ties else 0.0, t)

    return search_result(
        found,
        parent,
        g,
        gz,
        zone_mode,
        n_cells,
        expanded,
        record,
        order[:n_order],
        heap,
        size,
        closed,
    )


@dataclass(frozen=True, slots=True)
class BestFirstSettings:
    """How a best-first planner orders its open list (see :func:`best_first_search`).

    Attributes:
        w_g: weight of the length so far in the key.
        w_h: weight of the distance estimate to the goal in the key.
        reopen: expand a closed state again when a strictly cheaper way to it turns up.
        octile: the estimate is the octile distance instead of the Euclidean one.
        deep_ties: ties on the key go to the state nearer the goal, not the smaller cell.
        exact: lengths are exact counts of straight and diagonal steps, not float sums.
    """

    w_g: float
    w_h: float
    reopen: bool
    octile: bool = False
    deep_ties: bool = False
    exact: bool = True

    def search(
        self,
        classes: npt.NDArray[np.uint8],
        start: int,
        goal: int,
        *,
        start_zone: bool = False,
        goal_zone: bool = False,
        corner_cutting: bool = False,
        record: bool = False,
    ) -> tuple[np.ndarray, float, float, int, np.ndarray, np.ndarray]:
        """Run :func:`best_first_search` with these settings between flat cells."""
        return best_first_search(
            classes,
            start,
            goal,
            start_zone,
            goal_zone,
            corner_cutting,
            self.w_g,
            self.w_h,
            self.reopen,
            record,
            self.octile,
            self.deep_ties,
            self.exact,
        )

    def outcome(self, problem: SearchProblem) -> SearchOutcome:
        """Search ``problem`` with these settings."""
        path, _, _, expanded, order, open_cells = self.search(
            problem.classes,
            problem.start_index,
            problem.goal_index,
            start_zone=problem.start_in_zone,
            goal_zone=problem.goal_in_zone,
            corner_cutting=problem.corner_cutting,
            record=problem.record,
        )
        return outcome_from_kernel(problem, path, expanded, order, open_cells)


class BestFirstPlanner(Planner):
    """A planner that is :func:`best_first_search` with its own :attr:`settings`."""

    settings: ClassVar[BestFirstSettings]

    def create_plan(self, problem: SearchProblem) -> SearchOutcome:
        """Run the best-first kernel with this planner's settings."""
        return self.settings.outcome(problem)
