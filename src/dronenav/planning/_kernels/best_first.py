"""Best-first search on the layered state graph: the kernel behind ``astar``, ``dijkstra``,
``greedy`` and the lab's ``AStarPlanner``.

One loop, several orderings of the open list, by key ``w_g * g + w_h * h`` (``g`` the length
so far, ``h`` the estimate of the distance left to the goal, in cells): A* is (1, 1), Dijkstra
(1, 0), greedy best-first (0, 1). The state graph, the open list's rows and the zone rules are
those of :mod:`dronenav.planning._kernels.layered`.

:func:`reference_best_first_search` is the algorithm in plain Python, the one to read;
:func:`best_first_search` is the same search compiled (``_search.c``), or the reference itself
when the compiled core was not built (:data:`COMPILED` says which). The tests hold the two to
the same paths and the same expansion counts.
"""

from __future__ import annotations

import heapq

import numpy as np
import numpy.typing as npt

from dronenav.planning._kernels import warn_reference
from dronenav.planning._kernels.layered import (
    OFFSETS,
    SQRT2,
    ZONE,
    corner_class_limit,
    counted_length,
    euclid,
    layered_states,
    octile_distance,
    phase_of,
    read_path,
    step_target,
)

#: What a search returns: ``(path, length, zone_length, expanded, expansion_order,
#: open_cells)``, the arrays of flat int64 cell indices.
SearchReturn = tuple[
    npt.NDArray[np.int64], float, float, int, npt.NDArray[np.int64], npt.NDArray[np.int64]
]


def heuristic(di: int, dj: int, octile: bool) -> float:
    """Distance estimate, in cells, for a cell (di, dj) away from the goal."""
    return octile_distance(di, dj) if octile else euclid(di, dj)


def reference_best_first_search(
    grid: npt.NDArray[np.uint8],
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
) -> SearchReturn:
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
    classes = grid.ravel().tolist()
    layers, _, zone_mode = layered_states(n_cells, start_zone, goal_zone)
    # Per state, only for the states the search meets: length so far, zone cost, parent, and
    # with ``exact`` the (straight, diagonal) step counts of both.
    g = {start: 0.0}
    gz = {start: 0.0}
    counts = {start: (0, 0)}
    zone_counts = {start: (0, 0)}
    parent = {start: -1}
    closed: set[int] = set()
    order: list[int] = []
    gi, gj = divmod(goal, width)
    si, sj = divmod(start, width)
    heap = [(0.0, w_h * heuristic(gi - si, gj - sj, octile), 0.0, start)]

    expanded = 0
    found = -1
    while heap:
        s = heapq.heappop(heap)[3]
        if s in closed:
            continue  # an outdated entry: the state was expanded at its best cost already
        cell = s % n_cells
        if cell == goal:
            found = s
            break
        closed.add(s)
        expanded += 1
        if record:
            order.append(cell)
        phase = phase_of(s, classes, n_cells, start_zone)
        ci, cj = divmod(cell, width)
        for k, (di, dj) in enumerate(OFFSETS):
            ni = ci + di
            nj = cj + dj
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
            # A step into or out of the zone adds its length to the zone cost.
            penalised = zone_mode and (phase != 1 or cn == ZONE)
            da, db = (0, 1) if diagonal else (1, 0)
            if exact:
                a, b = counts[s]
                ng = counted_length(a + da, b + db)
                za, zb = zone_counts[s]
                if penalised:
                    za, zb = za + da, zb + db
                    nz = counted_length(za, zb)
                else:
                    nz = gz[s] if zone_mode else 0.0
            else:
                step = SQRT2 if diagonal else 1.0
                ng = g[s] + step
                nz = gz[s] + step if penalised else (gz[s] if zone_mode else 0.0)
            old_g = g.get(t, np.inf)
            if zone_mode:
                old_z = gz.get(t, np.inf)
                better = nz < old_z or (nz == old_z and ng < old_g)
            else:
                better = ng < old_g
            if not better:
                continue
            if t in closed:
                if not reopen:
                    continue
                closed.discard(t)
            g[t] = ng
            gz[t] = nz
            parent[t] = s
            if exact:
                counts[t] = (a + da, b + db)
                zone_counts[t] = (za, zb)
            ai = abs(gi - ni)
            aj = abs(gj - nj)
            if exact and octile:
                # h = (max - min) + min * sqrt(2) in counts; f from the summed counts.
                ha = max(ai, aj) - min(ai, aj)
                hb = min(ai, aj)
                h = counted_length(ha, hb)
                key = counted_length(a + da + ha, b + db + hb)
            else:
                h = heuristic(ai, aj, octile)
                key = w_g * ng + w_h * h
            heapq.heappush(heap, (nz, key, h if deep_ties else 0.0, t))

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


def _as_cells(data: bytes) -> npt.NDArray[np.int64]:
    return np.frombuffer(data, dtype=np.int64)


def compiled_best_first_search(
    grid: npt.NDArray[np.uint8],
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
) -> SearchReturn:
    """:func:`reference_best_first_search` in C, on this thread's workspace."""
    path, length, zone_length, expanded, order, left_open = thread_workspace().best_first(
        grid,
        start,
        goal,
        start_zone,
        goal_zone,
        corner_cutting,
        w_g,
        w_h,
        reopen,
        record,
        octile,
        deep_ties,
        exact,
    )
    return _as_cells(path), length, zone_length, expanded, _as_cells(order), _as_cells(left_open)


try:
    from dronenav.planning._kernels.workspace import thread_workspace
except ImportError:  # the compiled core was not built: the reference is the kernel
    warn_reference()
    COMPILED = False
    best_first_search = reference_best_first_search
else:
    COMPILED = True
    best_first_search = compiled_best_first_search
