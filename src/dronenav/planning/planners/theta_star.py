"""The ``theta_star`` planner: Theta*, any-angle paths on the inflated grid.

Theta* (Nash, Daniel, Koenig and Felner, 2007) is A* in which a cell may take its parent's
parent as its own parent when the straight segment between them has line of sight, so paths
are chains of straight segments at any angle rather than 8-connected steps. This is the lazy
variant (Nash, Koenig and Tovey, 2010): the shortcut is assumed when a cell is reached and its
line of sight checked once, when the cell is expanded (falling back to the best expanded
neighbour), instead of up to eight checks per expansion. Line of sight here
means the segment's supercover touches free cells only (never the inflated zone, never an
obstacle), checked by :func:`~dronenav.planning.planners._common.line_clear`.

Inside the zone (leaving the start's zone, entering the goal's) the steps stay 8-connected, so
the in-zone part is the same minimal walk as for A*.
"""

from __future__ import annotations

from typing import ClassVar

import numpy as np
from numba import njit

from dronenav.planning.planners._common import (
    FREE,
    OFFSETS,
    SQRT2,
    ZONE,
    corner_class_limit,
    heap_pop,
    heap_push,
    layered_states,
    line_clear,
    new_search,
    phase_of,
    record_cell,
    search_result,
    step_target,
)
from dronenav.planning.planners.base import Planner, SearchProblem, outcome_from_kernel
from dronenav.planning.planners.registry import register_planner
from dronenav.planning.result import SearchOutcome


@njit(cache=True)
def _zone_length(straight: int, diagonal: int) -> float:
    """A zone cost from its step counts, converted the same way every time (exact ties)."""
    return float(straight) + float(diagonal) * SQRT2


@njit(cache=True)
def _settle(
    grid: np.ndarray,
    s: int,
    parent: np.ndarray,
    g: np.ndarray,
    gz: np.ndarray,
    zab: np.ndarray,
    closed: np.ndarray,
    start_zone: bool,
    corner_cutting: bool,
    zone_mode: bool,
) -> None:
    """Check the assumed shortcut of free state ``s`` to its parent; without line of sight,
    take instead the best expanded 8-neighbour that may step into ``s``."""
    height, width = grid.shape
    n_cells = height * width
    ci = s // width
    cj = s % width
    p = parent[s]
    if line_clear(grid, p // width, p % width, ci, cj, FREE):
        return
    classes = grid.ravel()
    best_g = np.inf
    best_z = np.inf
    best_p = -1
    for k in range(8):
        ni = ci + OFFSETS[k, 0]
        nj = cj + OFFSETS[k, 1]
        if ni < 0 or nj < 0 or ni >= height or nj >= width:
            continue
        n = ni * width + nj
        cn = classes[n]
        # Into a free cell one steps from a free cell (phase 1) or from the start's zone.
        if not (cn == FREE or (cn == ZONE and start_zone)) or not closed[n]:
            continue
        phase = phase_of(n, classes, n_cells, start_zone)
        diagonal = k >= 4
        if diagonal and not corner_cutting:
            limit = corner_class_limit(phase, FREE)
            if classes[ni * width + cj] > limit or classes[ci * width + nj] > limit:
                continue
        step = SQRT2 if diagonal else 1.0
        cand_g = g[n] + step
        cand_z = 0.0
        if zone_mode:
            cand_z = gz[n]
            if phase != 1:
                cand_z = _zone_length(zab[n, 0] + (0 if diagonal else 1), zab[n, 1] + diagonal)
        if cand_z < best_z or (cand_z == best_z and cand_g < best_g):
            best_g, best_z, best_p = cand_g, cand_z, n
    parent[s] = best_p
    g[s] = best_g
    if zone_mode:
        gz[s] = best_z
        phase = phase_of(best_p, classes, n_cells, start_zone)
        diagonal = best_p // width != ci and best_p % width != cj
        zab[s, 0] = zab[best_p, 0] + (0 if diagonal or phase == 1 else 1)
        zab[s, 1] = zab[best_p, 1] + (1 if diagonal and phase != 1 else 0)


@njit(cache=True, nogil=True)
def theta_star_search(
    grid: np.ndarray,
    start: int,
    goal: int,
    start_zone: bool,
    goal_zone: bool,
    corner_cutting: bool,
    record: bool,
) -> tuple[np.ndarray, float, float, int, np.ndarray, np.ndarray]:
    """Theta* on ``grid`` (uint8 classes, C order) between flat cells; returns like
    :func:`~dronenav.planning.planners._best_first.best_first_search`, the path being the
    turning points."""
    height, width = grid.shape
    n_cells = height * width
    classes = grid.ravel()
    layers, n_states, zone_mode = layered_states(n_cells, start_zone, goal_zone)
    g, gz, parent, closed, order, heap = new_search(n_states, zone_mode, record, start)
    # Zone cost as (straight, diagonal) step counts, so equal zone costs tie exactly.
    zab = np.zeros((n_states if zone_mode else 1, 2), dtype=np.int32)
    # Lazy Theta*: a shortcut to the grandparent is assumed and checked only on expansion.
    unverified = np.zeros(n_states, dtype=np.bool_)
    n_order = 0
    size = 0

    gi = goal // width
    gj = goal % width
    si = start // width
    sj = start % width
    heap, size = heap_push(heap, size, 0.0, np.hypot(gi - si, gj - sj), 0.0, start)

    expanded = 0
    found = -1
    while size > 0:
        s, size = heap_pop(heap, size)
        if closed[s]:
            continue
        cell = s % n_cells
        if unverified[s]:
            _settle(grid, s, parent, g, gz, zab, closed, start_zone, corner_cutting, zone_mode)
            unverified[s] = False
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
        p = parent[s]
        # The grandparent shortcut applies only between free cells (phase 1 on both ends).
        p_free = p >= 0 and p < n_cells and classes[p] == FREE and phase == 1
        pi = p // width if p >= 0 else 0
        pj = p % width if p >= 0 else 0
        for k in range(8):
            ni = ci + OFFSETS[k, 0]
            nj = cj + OFFSETS[k, 1]
            if ni < 0 or nj < 0 or ni >= height or nj >= width:
                continue
            n = ni * width + nj
            cn = classes[n]
            t = step_target(phase, n, cn, goal_zone, layers, n_cells)
            if t < 0 or closed[t]:
                continue
            diagonal = k >= 4
            if diagonal and not corner_cutting:
                limit = corner_class_limit(phase, cn)
                if classes[ci * width + nj] > limit or classes[ni * width + cj] > limit:
                    continue
            lazy = p_free and cn == FREE
            penalised = False
            if lazy:
                new_parent = p
                ng = g[p] + np.hypot(ni - pi, nj - pj)
                nz = gz[p] if zone_mode else 0.0
            else:
                new_parent = s
                step = SQRT2 if diagonal else 1.0
                ng = g[s] + step
                penalised = zone_mode and (phase != 1 or cn == ZONE)
                if penalised:
                    nz = _zone_length(zab[s, 0] + (0 if diagonal else 1), zab[s, 1] + diagonal)
                else:
                    nz = gz[s] if zone_mode else 0.0
            better = (nz < gz[t] or (nz == gz[t] and ng < g[t])) if zone_mode else ng < g[t]
            if not better:
                continue
            g[t] = ng
            if zone_mode:
                gz[t] = nz
                if lazy:
                    zab[t, 0], zab[t, 1] = zab[p, 0], zab[p, 1]
                else:
                    zab[t, 0] = zab[s, 0] + (1 if penalised and not diagonal else 0)
                    zab[t, 1] = zab[s, 1] + (1 if penalised and diagonal else 0)
            parent[t] = new_parent
            unverified[t] = lazy
            h = np.hypot(gi - ni, gj - nj)
            heap, size = heap_push(heap, size, nz, ng + h, h, t)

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


@register_planner
class ThetaStar(Planner):
    """Theta*: any-angle A* with line-of-sight shortcuts through free cells."""

    name: ClassVar[str] = "theta_star"
    optimal: ClassVar[bool] = False
    any_angle: ClassVar[bool] = True
    summary: ClassVar[str] = "Theta*: any-angle paths, straight segments with line of sight."

    def create_plan(self, problem: SearchProblem) -> SearchOutcome:
        """Run the Theta* kernel."""
        path, _, _, expanded, order, open_cells = theta_star_search(
            problem.classes,
            problem.start_index,
            problem.goal_index,
            problem.start_in_zone,
            problem.goal_in_zone,
            problem.corner_cutting,
            problem.record,
        )
        return outcome_from_kernel(problem, path, expanded, order, open_cells)
