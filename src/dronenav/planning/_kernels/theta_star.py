"""Theta* on the layered state graph: the kernel behind ``theta_star``.

Theta* (Nash, Daniel, Koenig and Felner, 2007) is A* in which a cell may take its parent's
parent as its own parent when the straight segment between them has line of sight, so paths
are chains of straight segments at any angle rather than 8-connected steps. This is the lazy
variant (Nash, Koenig and Tovey, 2010): the shortcut is assumed when a cell is reached and its
line of sight checked once, when the cell is expanded (falling back to the best expanded
neighbour), instead of up to eight checks per expansion. Line of sight means the segment's
supercover touches free cells only (never the inflated zone, never an obstacle), checked by
:func:`~dronenav.planning._kernels.layered.line_clear`. Inside the zone (leaving the start's
zone, entering the goal's) the steps stay 8-connected, so the in-zone part is the same minimal
walk as for A*.

:func:`reference_theta_star_search` is the algorithm in plain Python, the one to read;
:func:`theta_star_search` is the same search compiled (``_search.c``), or the reference itself
when the compiled core was not built (:data:`COMPILED`).
"""

from __future__ import annotations

import heapq

import numpy as np
import numpy.typing as npt

from dronenav.planning._kernels import warn_reference
from dronenav.planning._kernels.best_first import SearchReturn
from dronenav.planning._kernels.layered import (
    FREE,
    OFFSETS,
    SQRT2,
    ZONE,
    corner_class_limit,
    counted_length,
    euclid,
    layered_states,
    line_clear,
    phase_of,
    read_path,
    step_target,
)


def reference_theta_star_search(
    grid: npt.NDArray[np.uint8],
    start: int,
    goal: int,
    start_zone: bool,
    goal_zone: bool,
    corner_cutting: bool,
    record: bool,
) -> SearchReturn:
    """Theta* on ``grid`` (uint8 classes, C order) between flat cells; returns like
    :func:`~dronenav.planning._kernels.best_first.reference_best_first_search`, the path being
    the turning points."""
    height, width = grid.shape
    n_cells = height * width
    classes = grid.ravel().tolist()
    layers, _, zone_mode = layered_states(n_cells, start_zone, goal_zone)
    g = {start: 0.0}
    gz = {start: 0.0}
    # Zone cost as (straight, diagonal) step counts, so equal zone costs tie exactly.
    zone_counts = {start: (0, 0)}
    parent = {start: -1}
    closed: set[int] = set()
    # Lazy Theta*: a shortcut to the grandparent is assumed and checked only on expansion.
    unverified: set[int] = set()
    order: list[int] = []
    gi, gj = divmod(goal, width)
    si, sj = divmod(start, width)
    heap = [(0.0, euclid(gi - si, gj - sj), 0.0, start)]

    def settle(s: int) -> None:
        """Check the assumed shortcut of free state ``s`` to its parent; without line of sight,
        take instead the best expanded 8-neighbour that may step into ``s``."""
        ci, cj = divmod(s, width)
        p = parent[s]
        if line_clear(classes, width, p // width, p % width, ci, cj, FREE):
            return
        best = (np.inf, np.inf, -1)  # (zone cost, length, parent)
        for k, (di, dj) in enumerate(OFFSETS):
            ni = ci + di
            nj = cj + dj
            if ni < 0 or nj < 0 or ni >= height or nj >= width:
                continue
            n = ni * width + nj
            cn = classes[n]
            # Into a free cell one steps from a free cell (phase 1) or from the start's zone.
            if not (cn == FREE or (cn == ZONE and start_zone)) or n not in closed:
                continue
            phase = phase_of(n, classes, n_cells, start_zone)
            diagonal = k >= 4
            if diagonal and not corner_cutting:
                limit = corner_class_limit(phase, FREE)
                if classes[ni * width + cj] > limit or classes[ci * width + nj] > limit:
                    continue
            cand_g = g[n] + (SQRT2 if diagonal else 1.0)
            cand_z = 0.0
            if zone_mode:
                cand_z = gz[n]
                if phase != 1:
                    za, zb = zone_counts[n]
                    cand_z = counted_length(za + (0 if diagonal else 1), zb + diagonal)
            if cand_z < best[0] or (cand_z == best[0] and cand_g < best[1]):
                best = (cand_z, cand_g, n)
        best_z, best_g, best_p = best
        parent[s] = best_p
        g[s] = best_g
        if zone_mode:
            gz[s] = best_z
            phase = phase_of(best_p, classes, n_cells, start_zone)
            diagonal = best_p // width != ci and best_p % width != cj
            za, zb = zone_counts[best_p]
            zone_counts[s] = (
                za + (0 if diagonal or phase == 1 else 1),
                zb + (1 if diagonal and phase != 1 else 0),
            )

    expanded = 0
    found = -1
    while heap:
        s = heapq.heappop(heap)[3]
        if s in closed:
            continue
        cell = s % n_cells
        if s in unverified:
            settle(s)
            unverified.discard(s)
        if cell == goal:
            found = s
            break
        closed.add(s)
        expanded += 1
        if record:
            order.append(cell)
        phase = phase_of(s, classes, n_cells, start_zone)
        ci, cj = divmod(cell, width)
        p = parent[s]
        # The grandparent shortcut applies only between free cells (phase 1 on both ends).
        p_free = 0 <= p < n_cells and classes[p] == FREE and phase == 1
        pi, pj = divmod(p, width) if p >= 0 else (0, 0)
        for k, (di, dj) in enumerate(OFFSETS):
            ni = ci + di
            nj = cj + dj
            if ni < 0 or nj < 0 or ni >= height or nj >= width:
                continue
            n = ni * width + nj
            cn = classes[n]
            t = step_target(phase, n, cn, goal_zone, layers, n_cells)
            if t < 0 or t in closed:
                continue
            diagonal = k >= 4
            if diagonal and not corner_cutting:
                limit = corner_class_limit(phase, cn)
                if classes[ci * width + nj] > limit or classes[ni * width + cj] > limit:
                    continue
            lazy = p_free and cn == FREE
            za, zb = zone_counts.get(s, (0, 0))
            if lazy:
                new_parent = p
                ng = g[p] + euclid(ni - pi, nj - pj)
                nz = gz[p] if zone_mode else 0.0
                za, zb = zone_counts.get(p, (0, 0))
            else:
                new_parent = s
                ng = g[s] + (SQRT2 if diagonal else 1.0)
                if zone_mode and (phase != 1 or cn == ZONE):  # a step in the zone
                    za, zb = (za, zb + 1) if diagonal else (za + 1, zb)
                    nz = counted_length(za, zb)
                else:
                    nz = gz[s] if zone_mode else 0.0
            if zone_mode:
                old_z = gz.get(t, np.inf)
                better = nz < old_z or (nz == old_z and ng < g.get(t, np.inf))
            else:
                better = ng < g.get(t, np.inf)
            if not better:
                continue
            g[t] = ng
            gz[t] = nz
            zone_counts[t] = (za, zb)
            parent[t] = new_parent
            if lazy:
                unverified.add(t)
            else:
                unverified.discard(t)
            h = euclid(gi - ni, gj - nj)
            heapq.heappush(heap, (nz, ng + h, h, t))

    if found < 0:
        path: list[int] = []
        length = zone_length = float("inf")
    else:
        path = read_path(parent, found, n_cells)
        length = g[found]
        zone_length = gz[found] if zone_mode else 0.0
    left_open = [row[3] % n_cells for row in heap if row[3] not in closed] if record else []
    return (
        np.array(path, dtype=np.int64),
        length,
        zone_length,
        expanded,
        np.array(order, dtype=np.int64),
        np.array(left_open, dtype=np.int64),
    )


def compiled_theta_star_search(
    grid: npt.NDArray[np.uint8],
    start: int,
    goal: int,
    start_zone: bool,
    goal_zone: bool,
    corner_cutting: bool,
    record: bool,
) -> SearchReturn:
    """:func:`reference_theta_star_search` in C, on this thread's workspace."""
    path, length, zone_length, expanded, order, left_open = thread_workspace().theta_star(
        grid, start, goal, start_zone, goal_zone, corner_cutting, record
    )
    cells = np.frombuffer
    return (
        cells(path, dtype=np.int64),
        length,
        zone_length,
        expanded,
        cells(order, dtype=np.int64),
        cells(left_open, dtype=np.int64),
    )


try:
    from dronenav.planning._kernels.workspace import thread_workspace
except ImportError:  # the compiled core was not built: the reference is the kernel
    warn_reference()
    COMPILED = False
    theta_star_search = reference_theta_star_search
else:
    COMPILED = True
    theta_star_search = compiled_theta_star_search
