"""Jump point search over bit-packed occupancy rows and columns: what the C core computes.

The grid is packed 64 cells to an int64 word, once by rows and once by columns (a transposed
copy), so that a straight jump tests 64 cells per step with a few bit operations and a
count-trailing/leading-zeros instruction (Harabor & Grastien 2014, "Improving Jump Point
Search"). Both diagonal rules are supported; their forced-neighbour rules differ:

* no corner cutting: moving straight, a side cell becomes reachable only through the current cell
  when the side cell *behind* it is blocked; diagonal moves never force anything;
* corner cutting: moving straight, the side cell *ahead* is forced when the side cell beside is
  blocked; moving diagonally, a blocked cell beside the move forces the cell past it.

Packed layout (one flat int64 array, 1 = blocked): the rows part starts at word 0 with ``W0``
words per line, the columns part at word ``base1`` with ``W1`` words per line. Line ``i + 1``
holds row (or column) ``i``; lines 0 and the last are all blocked; cell ``x`` of a line is bit
``x & 63`` of word ``(x >> 6) + PAD``. ``PAD`` words of blocked cells on each side, and the tail
bits past the edge, make every scan stop at the border without a bounds test.

The search is compiled C (``_jps.c`` beside this file, built when the package is installed):
which directions to search from a node comes from a table indexed by the arrival direction and
the 3 x 3 neighbourhood (:func:`successor_table`, built here in Python, where its rules read as
the paper states them), and the two corner rules share one scan through bit masks.
:class:`ReferenceWorkspace` is the same search in plain Python, cell by cell instead of 64 cells
a word: the oracle of the tests (the same paths, the same counts), and the search itself where
the C core could not be built (:data:`Workspace` is whichever of the two is in use).

Search state lives in a workspace reused across calls (``state[cell] = (g, meta)`` with
``meta = stamp << 32 | parent << 1 | closed``); a per-call stamp marks which entries are
current, so nothing is cleared between calls and untouched memory is never paged in.
"""

from __future__ import annotations

import heapq
import math
from collections.abc import Callable
from typing import Any, Protocol

import numpy as np

from dronenav.planning._kernels import warn_reference

#: Blocked words each side of a packed line.
PAD = 2

# ----------------------------------------------------------------------------- tables

#: (dr, dc) of direction k; k = 3 * (dr + 1) + (dc + 1), minus one past the centre.
DIRS = np.array(
    [(-1, -1), (-1, 0), (-1, 1), (0, -1), (0, 1), (1, -1), (1, 0), (1, 1)], dtype=np.int64
)
DIRS.flags.writeable = False  # a constant table
#: Arrival "direction" of the start node: search all eight.
START = 8


def successor_table(cut: bool) -> np.ndarray:
    """table[arrival, neighbourhood]: directions to search (bits 0-7) and forced ones (8-15).

    ``neighbourhood`` holds the 3 x 3 block around the node, row by row from the top, 3 bits a
    row from the left (bit ``3 * (dr + 1) + dc + 1`` for the cell at offset (dr, dc), set when
    blocked). The natural
    successors of a straight arrival are the same direction, of a diagonal one the diagonal and
    its two straight parts. Forced successors (pruning rules of jump point search):

    * no corner cutting, straight arrival: a side cell blocked one step *behind* and free
      beside forces the side direction and the diagonal towards it;
    * corner cutting, straight arrival: a side cell blocked beside and free one step *ahead*
      forces that forward diagonal;
    * corner cutting, diagonal arrival: a blocked cell beside the incoming move, with the cell
      past it free, forces the diagonal towards the latter.

    A direction whose first step is illegal (target blocked; without corner cutting, also
    either cell it passes between) is left out.
    """
    index = {(int(dr), int(dc)): k for k, (dr, dc) in enumerate(DIRS)}
    every = np.arange(512)  # every neighbourhood at once: each rule below is a bool array

    def blocked(dr: int, dc: int) -> np.ndarray:
        return (every >> (3 * (dr + 1) + dc + 1) & 1).astype(bool)

    def legal(k: int) -> np.ndarray:
        dr, dc = (int(v) for v in DIRS[k])
        if cut or dr == 0 or dc == 0:
            return ~blocked(dr, dc)
        return ~(blocked(dr, dc) | blocked(dr, 0) | blocked(0, dc))

    legal_first_step = [legal(k) for k in range(8)]
    table = np.zeros((9, 512), np.int64)
    for a in range(9):
        forced = [np.zeros(512, bool) for _ in range(8)]
        if a == START:
            natural = set(range(8))
        else:
            dr, dc = (int(v) for v in DIRS[a])
            if dr == 0 or dc == 0:
                natural = {a}
                for sr, sc in ((dc, dr), (-dc, -dr)):  # the two side directions
                    if not cut:
                        behind = blocked(sr - dr, sc - dc) & ~blocked(sr, sc)
                        forced[index[(sr, sc)]] |= behind
                        forced[index[(sr + dr, sc + dc)]] |= behind
                    else:
                        forced[index[(sr + dr, sc + dc)]] |= blocked(sr, sc) & ~blocked(
                            sr + dr, sc + dc
                        )
            else:
                natural = {a, index[(dr, 0)], index[(0, dc)]}
                if cut:
                    forced[index[(dr, -dc)]] |= blocked(0, -dc) & ~blocked(dr, -dc)
                    forced[index[(-dr, dc)]] |= blocked(-dr, 0) & ~blocked(-dr, dc)
        for k in range(8):
            ok = legal_first_step[k]
            table[a] |= ((forced[k] | (k in natural)) & ok).astype(np.int64) << k
            table[a] |= (forced[k] & ok).astype(np.int64) << (8 + k)
    return table


# ----------------------------------------------------------------------------- packing


def packed_layout(rows: int, cols: int) -> tuple[int, int, int, int]:
    """(W0, W1, base1, total words) of the packed grid of a rows x cols map."""
    w0 = ((cols + 63) >> 6) + 2 * PAD
    w1 = ((rows + 63) >> 6) + 2 * PAD
    base1 = (rows + 2) * w0
    return w0, w1, base1, base1 + (cols + 2) * w1


# ----------------------------------------------------------------------------- reference search

SQRT2 = 1.4142135623730951
#: sqrt(2) - 1: the octile heuristic is max(dr, dc) + OCT * min(dr, dc).
OCT = 0.41421356237309515
#: Costs within this many cells count as equal (they add up the same steps in another order).
EPS = 1e-9


def jump_stops(blocked: np.ndarray, cut: bool) -> tuple[np.ndarray, np.ndarray]:
    """Where a straight jump along a row stops: (towards higher columns, towards lower ones).

    ``blocked`` is the grid with a ring of blocked cells around it (so every jump stops at the
    border). A jump stops on a blocked cell (a dead end) or on a jump point: a cell with a forced
    neighbour above or below it, by the corner rule (see :func:`successor_table`). For jumps
    along columns, pass the transposed grid. Returns two bool arrays of ``blocked``'s shape.
    """
    up, cur, down = blocked[:-2], blocked[1:-1], blocked[2:]
    fwd = blocked.copy()
    bwd = blocked.copy()
    for side in (up, down):
        before = np.ones_like(side)  # side cells one column lower; past the edge: blocked
        before[:, 1:] = side[:, :-1]
        after = np.ones_like(side)
        after[:, :-1] = side[:, 1:]
        if cut:  # forced: the side cell beside is blocked and the one ahead is free
            fwd[1:-1] |= side & ~after
            bwd[1:-1] |= side & ~before
        else:  # forced: the side cell is free and the one behind is blocked
            fwd[1:-1] |= ~side & before
            bwd[1:-1] |= ~side & after
    fwd[1:-1] |= cur
    bwd[1:-1] |= cur
    return fwd, bwd


def scan(line: np.ndarray, fwd: np.ndarray, bwd: np.ndarray, p: int, d: int, gp: int) -> int:
    """Jump from position ``p`` of a padded line in direction ``d`` (+1 / -1): the jump point
    reached, or -1 at a dead end. ``line`` is the line's blocked cells, ``fwd`` and ``bwd`` its
    jump stops (:func:`jump_stops`); ``gp`` is the goal's position on this line (-1 when the
    goal is not on it), which ends the jump when passed."""
    if d > 0:
        x = p + 1 + int(np.argmax(fwd[p + 1 :]))
        if p < gp <= x:
            return gp
    else:
        x = p - 1 - int(np.argmax(bwd[p - 1 :: -1]))
        if x < gp < p:
            return gp
    return -1 if line[x] else x


def too_large(rows: int, cols: int) -> tuple[int, int] | None:
    """(bits of a node index, bits of a cost) of the search's heap keys on a rows x cols grid,
    or None when they leave fewer than 8 bits of the key's 62 for the fraction of a cost."""
    if rows > 1 << 24 or cols > 1 << 24:
        return None
    nodes = rows << max(cols - 1, 1).bit_length()
    cellbits = max(1, (nodes - 1).bit_length())
    ib = 1
    while float(1 << ib) < 1.5 * float(rows * cols + rows + cols) + 2.0:
        ib += 1
    return None if cellbits + ib > 54 else (cellbits, ib)


class ReferenceWorkspace:
    """The search of ``_jps.c`` in plain Python: same arguments, same result, same counts.

    Jump point search (Harabor & Grastien 2011) as A* over jump points with octile distances.
    Nodes are ``row << shift | col``; the open list holds keys ``f_q << cellbits | node``, with
    ``f_q`` the node's f fixed-point quantised, so that equal costs pop in the order of the node
    index. A successor whose key is as low as the expanded node's skips the heap: it goes on a
    stack, popped first (last in, first out). Diagonal moves are walked step by step, each step
    jumping straight both ways; a diagonal cell where a straight jump found a jump point is
    expanded on the walk itself (counted in ``diagonal_expanded``) and never queued.
    """

    def __init__(self, table_nocut: np.ndarray, table_cut: np.ndarray) -> None:
        self.tables = (np.asarray(table_nocut).tolist(), np.asarray(table_cut).tolist())

    def search(
        self,
        grid: np.ndarray,
        start_row: int,
        start_col: int,
        goal_row: int,
        goal_col: int,
        corner_cutting: bool,
        /,
    ) -> tuple[list[tuple[int, int]] | None, int, int]:
        """The shortest path from the start to the goal cell of ``grid`` (a 2-D array, non-zero
        = blocked) as ``(cells or None, heap_expanded, diagonal_expanded)``."""
        grid = np.asarray(grid)
        if grid.ndim != 2:
            raise ValueError("grid must be a C-contiguous 2-D array of bytes")
        rows, cols = grid.shape
        if not (rows >= 1 and cols >= 1 and 0 <= start_row < rows and 0 <= goal_row < rows):
            raise ValueError("start and goal must lie on a non-empty grid")
        if not (0 <= start_col < cols and 0 <= goal_col < cols):
            raise ValueError("start and goal must lie on a non-empty grid")
        bits = too_large(rows, cols)
        if bits is None:
            raise ValueError(f"a {rows}x{cols} grid is too large to search")
        cellbits, ib = bits
        cut = bool(corner_cutting)
        table = self.tables[cut]
        scale = float(1 << (62 - cellbits - ib))
        sh = max(cols - 1, 1).bit_length()
        cmask = (1 << sh) - 1
        kmask = (1 << cellbits) - 1

        # The grid padded with blocked cells, as Python lists for cell tests and as arrays for
        # the straight jumps (rows of `padded`, rows of its transpose for the columns).
        padded = np.ones((rows + 2, cols + 2), bool)
        padded[1:-1, 1:-1] = grid != 0
        by_row = padded
        by_col = np.ascontiguousarray(padded.T)
        row_fwd, row_bwd = jump_stops(by_row, cut)
        col_fwd, col_bwd = jump_stops(by_col, cut)
        cells = padded.tolist()

        def blocked(r: int, c: int) -> bool:
            return cells[r + 1][c + 1]

        def neighbourhood(r: int, c: int) -> int:
            nb = 0
            for q, line in enumerate(cells[r : r + 3]):  # rows r - 1 .. r + 1, padded
                nb |= (line[c] | line[c + 1] << 1 | line[c + 2] << 2) << (3 * q)
            return nb

        def f_of(v: int, g: float) -> float:
            ar, ac = abs(goal_row - (v >> sh)), abs(goal_col - (v & cmask))
            return g + float(max(ar, ac)) + OCT * float(min(ar, ac))

        s = start_row << sh | start_col
        t = goal_row << sh | goal_col
        cost = {s: 0.0}
        parent = {s: s}
        closed: set[int] = set()
        heap = [s]
        stack: list[int] = []
        goal_q = -1  # the goal's quantised f once it was taken off the open list
        g_goal = math.inf
        popped = inter = 0
        while stack or heap:
            key = stack.pop() if stack else heapq.heappop(heap)
            u = key & kmask
            if u in closed:
                continue
            gu = cost[u]
            fu = f_of(u, gu)
            fq = int(fu * scale)
            if u != s and fq != key >> cellbits:
                continue  # superseded by a cheaper key, or expanded on a diagonal walk
            if goal_q >= 0:
                # The goal is closed; only a node whose exact f beats it can still help.
                if fq > goal_q:
                    break
                if fu >= g_goal - EPS:
                    continue
            closed.add(u)
            if u == t:
                goal_q, g_goal = fq, gu
                continue
            popped += 1
            r, c = u >> sh, u & cmask
            p = parent[u]
            if p == u:
                a = START
            else:
                pr, pc = p >> sh, p & cmask
                a = 3 * ((r > pr) - (r < pr) + 1) + (c > pc) - (c < pc) + 1
                a -= a > 4
            todo = table[a][neighbourhood(r, c)] & 255
            succ: list[tuple[int, int, float]] = []  # (node, parent, cost)
            for k in range(8):
                if not todo >> k & 1:
                    continue
                dr, dc = int(DIRS[k, 0]), int(DIRS[k, 1])
                yr, xc, v, gx, nb = r, c, u, gu, 0
                walked: list[tuple[int, int, float]] = []  # (cell, successors before, cost)
                while True:  # one pass for a straight direction, one per step of a diagonal
                    if dr and dc:
                        yr, xc, gx = yr + dr, xc + dc, gx + SQRT2
                        v = yr << sh | xc
                        if cut:
                            nb = neighbourhood(yr, xc)
                        if v == t or (cut and table[k][nb] >> 8):
                            succ.append((v, u, gx))  # the goal, or forced neighbours
                            break
                    found = len(succ)
                    if dc:
                        goal_at = goal_col + 1 if goal_row == yr else -1
                        x = scan(
                            by_row[yr + 1], row_fwd[yr + 1], row_bwd[yr + 1], xc + 1, dc, goal_at
                        )
                        if x >= 0:
                            succ.append((yr << sh | x - 1, v, gx + abs(x - 1 - xc)))
                    if dr:
                        goal_at = goal_row + 1 if goal_col == xc else -1
                        x = scan(
                            by_col[xc + 1], col_fwd[xc + 1], col_bwd[xc + 1], yr + 1, dr, goal_at
                        )
                        if x >= 0:
                            succ.append(((x - 1) << sh | xc, v, gx + abs(x - 1 - yr)))
                    if v == u:
                        break
                    if len(succ) > found:  # a diagonal jump point: checked after the walk
                        walked.append((v, found, gx))
                    if not cut:
                        if (
                            blocked(yr + dr, xc + dc)
                            or blocked(yr + dr, xc)
                            or blocked(yr, xc + dc)
                        ):
                            break  # the next step would cut a corner or enter a blocked cell
                    elif not table[k][nb] >> k & 1:
                        break
                # The walk's jump points in order: the first one reached as cheaply before ends
                # the walk (its successors, and those past it, exist already).
                for w, found, gw in walked:
                    if w in cost and cost[w] <= gw + EPS:
                        del succ[found:]
                        break
                    cost[w], parent[w] = gw, u
                    closed.discard(w)
                    inter += 1
            for v, pv, ng in succ:
                # A closed node is reopened only for a real improvement (keys are quantised).
                if v in cost and (ng >= cost[v] or (v in closed and ng >= cost[v] - EPS)):
                    continue
                cost[v], parent[v] = ng, pv
                if v == t and goal_q >= 0:
                    closed.add(v)
                    g_goal = ng
                    continue
                closed.discard(v)
                vq = int(f_of(v, ng) * scale)
                if vq <= fq:  # as cheap as the minimum: popped next anyway
                    stack.append(vq << cellbits | v)
                else:
                    heapq.heappush(heap, vq << cellbits | v)
        if goal_q < 0:
            return None, popped, inter
        chain = [t]
        while chain[-1] != s:
            chain.append(parent[chain[-1]])
        path = [(start_row, start_col)]
        for v in reversed(chain[:-1]):
            wr, wc = v >> sh, v & cmask
            r, c = path[-1]
            dr, dc = (wr > r) - (wr < r), (wc > c) - (wc < c)
            while (r, c) != (wr, wc):
                r, c = r + dr, c + dc
                path.append((r, c))
        return path, popped, inter


class SearchCore(Protocol):
    """What a search workspace offers: the compiled core's and :class:`ReferenceWorkspace`."""

    def search(
        self,
        grid: Any,
        start_row: int,
        start_col: int,
        goal_row: int,
        goal_col: int,
        corner_cutting: bool,
        /,
    ) -> tuple[list[tuple[int, int]] | None, int, int]: ...


def _workspace_type() -> Callable[[np.ndarray, np.ndarray], SearchCore]:
    try:
        from dronenav.planning._kernels._jps import Workspace as compiled_core
    except ImportError:  # built without a compiler: the reference is the search
        warn_reference()
        return ReferenceWorkspace
    return compiled_core


#: Makes the search workspace in use (given both successor tables): the compiled core's, or
#: :class:`ReferenceWorkspace` where it was not built.
Workspace = _workspace_type()
