"""Jump point search that keeps its expansion order: the kernel behind ``jps`` when the search
is recorded (the fast :func:`dronenav.planning.grid_path` runs otherwise).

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

Jumps run on the free cells only (the inflated zone counts as blocked).

:func:`reference_jump_point_search` is the algorithm in plain Python, the one to read;
:func:`jump_point_search` is the same search compiled (``_search.c``), or the reference itself
when the compiled core was not built (:data:`COMPILED`).
"""

from __future__ import annotations

import heapq

import numpy as np
import numpy.typing as npt

from dronenav.planning._kernels import warn_reference
from dronenav.planning._kernels.layered import FREE, counted_length, octile_distance

#: ``(path, length, expanded, expansion_order, open_cells)``, arrays of flat int64 cells.
JumpReturn = tuple[npt.NDArray[np.int64], float, int, npt.NDArray[np.int64], npt.NDArray[np.int64]]


def _sign(x: int) -> int:
    return (x > 0) - (x < 0)


def reference_jump_point_search(
    grid: npt.NDArray[np.uint8], start: int, goal: int, corner_cutting: bool, record: bool
) -> JumpReturn:
    """JPS between flat cells on ``grid`` (uint8 classes; only FREE is traversable).

    Returns ``(path, length, expanded, expansion_order, open_cells)`` with the path filled in
    cell by cell between jump points. Lengths are kept as counts of straight and diagonal steps
    (converted to floats the same way each time), so equal lengths tie exactly.
    """
    height, width = grid.shape
    cells = grid.ravel().tolist()

    def free(i: int, j: int) -> bool:
        return 0 <= i < height and 0 <= j < width and cells[i * width + j] == FREE

    def can_step(i: int, j: int, di: int, dj: int) -> bool:
        """Whether the single step (i, j) -> (i + di, j + dj) is allowed."""
        if not free(i + di, j + dj):
            return False
        if di != 0 and dj != 0 and not corner_cutting:
            return free(i + di, j) and free(i, j + dj)
        return True

    def forced(i: int, j: int, di: int, dj: int) -> bool:
        """Whether (i, j), entered in direction (di, dj), has a forced neighbour."""
        if di != 0 and dj != 0:
            if not corner_cutting:
                return False
            return (not free(i - di, j) and free(i - di, j + dj)) or (
                not free(i, j - dj) and free(i + di, j - dj)
            )
        # Straight run: the two side directions are (a, b) and (-a, -b).
        a, b = (1, 0) if di == 0 else (0, 1)
        for sign in (1, -1):
            si, sj = sign * a, sign * b
            if corner_cutting:
                if not free(i + si, j + sj) and free(i + si + di, j + sj + dj):
                    return True
            elif free(i + si, j + sj) and not free(i + si - di, j + sj - dj):
                return True
        return False

    def jump_straight(i: int, j: int, di: int, dj: int) -> int:
        """Row-major index of the jump point reached by a straight run from (i, j), or -1."""
        while True:
            if not can_step(i, j, di, dj):
                return -1
            i += di
            j += dj
            if (i == gi and j == gj) or forced(i, j, di, dj):
                return i * width + j

    def jump(i: int, j: int, di: int, dj: int) -> int:
        """Row-major index of the jump point reached from (i, j) in direction (di, dj), or -1."""
        if di == 0 or dj == 0:
            return jump_straight(i, j, di, dj)
        while True:
            if not can_step(i, j, di, dj):
                return -1
            i += di
            j += dj
            if (i == gi and j == gj) or forced(i, j, di, dj):
                return i * width + j
            # A diagonal run stops where either straight run from it finds a jump point.
            if jump_straight(i, j, di, 0) >= 0 or jump_straight(i, j, 0, dj) >= 0:
                return i * width + j

    def directions(i: int, j: int, di: int, dj: int) -> list[tuple[int, int]]:
        """Pruned successor directions of a jump point entered in direction (di, dj)."""
        if di == 0 and dj == 0:
            return [(a, b) for a in (-1, 0, 1) for b in (-1, 0, 1) if a != 0 or b != 0]
        if di != 0 and dj != 0:
            out = [(di, 0), (0, dj), (di, dj)]
            if corner_cutting:
                if not free(i - di, j):
                    out.append((-di, dj))
                if not free(i, j - dj):
                    out.append((di, -dj))
            return out
        out = [(di, dj)]
        a, b = (1, 0) if di == 0 else (0, 1)
        for sign in (1, -1):
            si, sj = sign * a, sign * b
            if corner_cutting:
                if not free(i + si, j + sj) and free(i + si + di, j + sj + dj):
                    out.append((si + di, sj + dj))
            elif free(i + si, j + sj) and not free(i + si - di, j + sj - dj):
                out += [(si, sj), (si + di, sj + dj)]
        return out

    gi, gj = divmod(goal, width)
    si, sj = divmod(start, width)
    g = {start: 0.0}
    counts = {start: (0, 0)}  # (straight, diagonal) steps of g
    parent = {start: -1}
    closed: set[int] = set()
    order: list[int] = []
    heap = [(0.0, octile_distance(gi - si, gj - sj), 0.0, start)]
    expanded = 0
    found = -1
    while heap:
        s = heapq.heappop(heap)[3]
        if s in closed:
            continue
        if s == goal:
            found = s
            break
        closed.add(s)
        expanded += 1
        if record:
            order.append(s)
        ci, cj = divmod(s, width)
        di = dj = 0
        if parent[s] >= 0:
            pi, pj = divmod(parent[s], width)
            di, dj = _sign(ci - pi), _sign(cj - pj)
        for ddi, ddj in directions(ci, cj, di, dj):
            t = jump(ci, cj, ddi, ddj)
            if t < 0 or t in closed:
                continue
            ji, jj = divmod(t, width)
            steps = max(abs(ji - ci), abs(jj - cj))
            diagonal = ji != ci and jj != cj
            a, b = counts[s]
            na = a + (0 if diagonal else steps)
            nb = b + (steps if diagonal else 0)
            ng = counted_length(na, nb)
            if ng < g.get(t, np.inf):
                g[t] = ng
                counts[t] = (na, nb)
                parent[t] = s
                ai = abs(gi - ji)
                aj = abs(gj - jj)
                ha = max(ai, aj) - min(ai, aj)
                hb = min(ai, aj)
                h = counted_length(ha, hb)
                heapq.heappush(heap, (0.0, counted_length(na + ha, nb + hb), h, t))

    path: list[int] = []
    if found >= 0:
        # Fill in the straight or diagonal runs between consecutive jump points.
        s = found
        path.append(s)
        while parent[s] >= 0:
            p = parent[s]
            ci, cj = divmod(s, width)
            pi, pj = divmod(p, width)
            di, dj = _sign(pi - ci), _sign(pj - cj)
            for _ in range(max(abs(pi - ci), abs(pj - cj))):
                ci += di
                cj += dj
                path.append(ci * width + cj)
            s = p
        path.reverse()
    length = g[found] if found >= 0 else float("inf")
    left_open = [row[3] for row in heap if row[3] not in closed] if record else []
    return (
        np.array(path, dtype=np.int64),
        length,
        expanded,
        np.array(order, dtype=np.int64),
        np.array(left_open, dtype=np.int64),
    )


def compiled_jump_point_search(
    grid: npt.NDArray[np.uint8], start: int, goal: int, corner_cutting: bool, record: bool
) -> JumpReturn:
    """:func:`reference_jump_point_search` in C, on this thread's workspace."""
    path, length, expanded, order, left_open = thread_workspace().jump_points(
        grid, start, goal, corner_cutting, record
    )
    cells = np.frombuffer
    return (
        cells(path, dtype=np.int64),
        length,
        expanded,
        cells(order, dtype=np.int64),
        cells(left_open, dtype=np.int64),
    )


try:
    from dronenav.planning._kernels.workspace import thread_workspace
except ImportError:  # the compiled core was not built: the reference is the kernel
    warn_reference()
    COMPILED = False
    jump_point_search = reference_jump_point_search
else:
    COMPILED = True
    jump_point_search = compiled_jump_point_search
