"""Jump point search over bit-packed occupancy rows and columns (numba kernels).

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

Compile time matters (the first call in a fresh environment compiles everything, and numba
spends milliseconds per source operation), so the kernel is small: which directions to search
from a node comes from a table indexed by the arrival direction and the 3 x 3 neighbourhood
(:func:`successor_table`, built once in Python), the two corner rules share one scan through bit
masks, and the grid is packed with numpy.

Search state lives in a workspace reused across calls (``state[cell] = (g bits, meta)`` with
``meta = stamp << 32 | parent << 1 | closed``); a per-call stamp marks which entries are
current, so nothing is cleared between calls and untouched memory is never paged in.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from llvmlite import ir  # type: ignore[import-untyped]
from numba import njit, types
from numba.core import cgutils
from numba.extending import intrinsic

SQRT2 = float(np.sqrt(2.0))
OCT = SQRT2 - 1.0
#: Blocked words each side of a packed line.
PAD = 2
LOW63 = 0x7FFFFFFFFFFFFFFF


def _ctz_typing(typingctx, x):  # type: ignore[no-untyped-def]
    """Count trailing zeros of a non-zero int64 (LLVM cttz)."""
    sig = types.int64(types.int64)

    def codegen(context, builder, signature, args):  # type: ignore[no-untyped-def]
        return builder.cttz(args[0], ir.Constant(ir.IntType(1), 1))

    return sig, codegen


def _clz_typing(typingctx, x):  # type: ignore[no-untyped-def]
    """Count leading zeros of a non-zero int64 (LLVM ctlz)."""
    sig = types.int64(types.int64)

    def codegen(context, builder, signature, args):  # type: ignore[no-untyped-def]
        return builder.ctlz(args[0], ir.Constant(ir.IntType(1), 1))

    return sig, codegen


def _prefetch_typing(typingctx, arr, i, j):  # type: ignore[no-untyped-def]
    """Hint that ``arr[i, j]`` will be read soon (LLVM prefetch into all cache levels)."""
    sig = types.void(arr, i, j)

    def codegen(context, builder, signature, args):  # type: ignore[no-untyped-def]
        aryty = signature.args[0]
        ary = context.make_array(aryty)(context, builder, args[0])
        ptr = cgutils.get_item_pointer(
            context, builder, aryty, ary, [args[1], args[2]], wraparound=False
        )
        i8p = ir.IntType(8).as_pointer()
        i32 = ir.IntType(32)
        fnty = ir.FunctionType(ir.VoidType(), [i8p, i32, i32, i32])
        fn = cgutils.get_or_insert_function(builder.module, fnty, "llvm.prefetch.p0")
        rw, locality, data = ir.Constant(i32, 0), ir.Constant(i32, 3), ir.Constant(i32, 1)
        builder.call(fn, [builder.bitcast(ptr, i8p), rw, locality, data])
        return context.get_dummy_value()

    return sig, codegen


_ctz: Any = intrinsic(_ctz_typing)
_clz: Any = intrinsic(_clz_typing)
_prefetch: Any = intrinsic(_prefetch_typing)

# ----------------------------------------------------------------------------- tables

#: (dr, dc) of direction k; k = 3 * (dr + 1) + (dc + 1), minus one past the centre.
DIRS = np.array(
    [(-1, -1), (-1, 0), (-1, 1), (0, -1), (0, 1), (1, -1), (1, 0), (1, 1)], dtype=np.int64
)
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
    table = np.zeros((9, 512), np.int64)
    for nb in range(512):

        def blocked(dr: int, dc: int, nb: int = nb) -> bool:
            return bool(nb >> (3 * (dr + 1) + dc + 1) & 1)

        def legal(k: int) -> bool:
            dr, dc = (int(v) for v in DIRS[k])
            if blocked(dr, dc):
                return False
            return cut or dr == 0 or dc == 0 or not (blocked(dr, 0) or blocked(0, dc))

        for a in range(9):
            forced: set[int] = set()
            if a == START:
                natural = set(range(8))
            else:
                dr, dc = (int(v) for v in DIRS[a])
                if dr == 0 or dc == 0:
                    natural = {a}
                    for sr, sc in ((dc, dr), (-dc, -dr)):  # the two side directions
                        if not cut and blocked(sr - dr, sc - dc) and not blocked(sr, sc):
                            forced |= {index[(sr, sc)], index[(sr + dr, sc + dc)]}
                        if cut and blocked(sr, sc) and not blocked(sr + dr, sc + dc):
                            forced.add(index[(sr + dr, sc + dc)])
                else:
                    natural = {a, index[(dr, 0)], index[(0, dc)]}
                    if cut and blocked(0, -dc) and not blocked(dr, -dc):
                        forced.add(index[(dr, -dc)])
                    if cut and blocked(-dr, 0) and not blocked(-dr, dc):
                        forced.add(index[(-dr, dc)])
            succ = sum(1 << k for k in natural | forced if legal(k))
            table[a, nb] = succ | sum(1 << (8 + k) for k in forced if legal(k))
    return table


# ----------------------------------------------------------------------------- packing


def packed_layout(rows: int, cols: int) -> tuple[int, int, int, int]:
    """(W0, W1, base1, total words) of the packed grid of a rows x cols map."""
    w0 = ((cols + 63) >> 6) + 2 * PAD
    w1 = ((rows + 63) >> 6) + 2 * PAD
    base1 = (rows + 2) * w0
    return w0, w1, base1, base1 + (cols + 2) * w1


def pack(blocked: np.ndarray, flat: np.ndarray) -> None:
    """Writes the row and column bits of ``blocked`` (C-contiguous bool) into ``flat``."""
    rows, cols = blocked.shape
    r8, c8 = (rows + 7) & ~7, (cols + 7) & ~7
    if (r8, c8) != (rows, cols):
        # whole bytes of cells; the extra cells are blocked, as past the edge
        padded = np.ones((r8, c8), np.bool_)
        padded[:rows, :cols] = blocked
    else:
        padded = blocked
    w0, w1, base1, total = packed_layout(rows, cols)
    row_bytes = flat[:base1].view(np.uint8).reshape(rows + 2, w0 * 8)
    row_bytes.fill(0xFF)
    row_bytes[1 : rows + 1, PAD * 8 : PAD * 8 + c8 // 8] = np.packbits(
        padded[:rows], axis=1, bitorder="little"
    )
    # Columns: a uint64 holds one row's cells of 8 columns, a byte each; OR-ing 8 rows, each
    # shifted by its row offset, leaves in byte i the 8 bits of column i of those rows.
    eight = padded.view(np.uint64).reshape(r8 // 8, 8, c8 // 8)
    acc = eight[:, 0, :].copy()
    for k in range(1, 8):
        acc |= eight[:, k, :] << np.uint64(k)
    col_bytes = flat[base1:total].view(np.uint8).reshape(cols + 2, w1 * 8)
    col_bytes.fill(0xFF)
    col_bytes[1 : cols + 1, PAD * 8 : PAD * 8 + r8 // 8] = acc.view(np.uint8)[:, :cols].T


# ----------------------------------------------------------------------------- search


@njit(inline="always")  # type: ignore[call-overload]
def _scan(bits: np.ndarray, L: int, W: int, p: int, d: int, gp: int, m: int) -> int:
    """Jump from cell ``p`` of the line whose words start at ``L`` in direction ``d`` (+1 / -1).

    Returns the jump point's index on the line, or -1 at a dead end. ``gp`` is the goal's index
    on this line (-1 when the goal is not on it); ``m`` is -1 with corner cutting, else 0. A side
    cell makes x a jump point: without corner cutting when it is free at x and blocked one step
    behind, with corner cutting when it is blocked at x and free one step ahead.
    """
    x = p + d
    w = L + (x >> 6) + PAD
    nm = ~m
    mask = -1 << (x & 63) if d > 0 else (2 << (x & 63)) - 1  # cells from x on, that way
    while True:
        cur = bits[w]
        up = bits[w - W]
        dn = bits[w + W]
        # the side cells of x - 1 (lo) and x + 1 (hi), moved to bit x
        up_lo = (up << 1) | ((bits[w - W - 1] >> 63) & 1)
        dn_lo = (dn << 1) | ((bits[w + W - 1] >> 63) & 1)
        up_hi = ((up >> 1) & LOW63) | (bits[w - W + 1] << 63)
        dn_hi = ((dn >> 1) & LOW63) | (bits[w + W + 1] << 63)
        if d > 0:
            jp = ((up ^ nm) & ((~up_hi & m) | (up_lo & nm))) | (
                (dn ^ nm) & ((~dn_hi & m) | (dn_lo & nm))
            )
        else:
            jp = ((up ^ nm) & ((~up_lo & m) | (up_hi & nm))) | (
                (dn ^ nm) & ((~dn_lo & m) | (dn_hi & nm))
            )
        hit = (jp | cur) & mask
        if hit != 0:
            break
        w += d
        mask = -1
    if d > 0:
        x = ((w - L - PAD) << 6) + _ctz(hit)
        if p < gp <= x:
            return gp
    else:
        x = ((w - L - PAD) << 6) + 63 - _clz(hit)
        if x < gp < p:
            return gp
    if (cur >> (x & 63)) & 1:
        return -1
    return x


@njit(cache=True, nogil=True)
def jps(
    bits: np.ndarray,
    lay: np.ndarray,
    ends: np.ndarray,
    table: np.ndarray,
    state: np.ndarray,
    gview: np.ndarray,
    stamp: int,
    heap: np.ndarray,
    buf: np.ndarray,
    gbuf: np.ndarray,
) -> tuple[int, int, int, int]:
    """Jump point search; returns (jump points on the path, cells on the path, nodes expanded
    off the heap, diagonal jump points expanded on the spot).

    The path's jump points are left in ``heap[:count]``, goal first, as node indices (see
    :func:`path_cells`). The count is 0 when the goal is unreachable and -1 when ``heap`` ran
    out of room: the caller retries with a larger one. Nothing is allocated or reassigned in
    here: a growable array would cost two atomic reference count updates around every push.

    ``lay`` = (R, C, W0, W1, base1, shift, m) (m = -1 with corner cutting, else 0), ``ends`` =
    (start row, col, goal row, col); ``bits`` from :func:`pack`; ``table`` from
    :func:`successor_table` for the same rule. Node index = row << shift | col. ``state`` (int64,
    R << shift rows, 2 columns: g bits, meta) and ``gview`` (the same memory as float64) are the
    workspace; ``stamp`` (1 .. 2**31 - 1) must differ from every stamp used on this workspace
    since it was last zeroed. ``buf`` (4 x n int64) and ``gbuf`` (2 x n float64), with
    n >= 4 (R + C) + 16, hold the successors of one expansion and the jump points of one walk.
    ``heap`` holds the open list from its start and, from its end, the stack of nodes as cheap
    as the current minimum.

    A diagonal jump point (one whose straight scans found jump points) is expanded as soon as the
    diagonal walk reaches it: its straight jump points become successors with it as parent, and
    the walk goes on. It never enters the heap, which saves a push, a pop and a second pair of
    scans (Harabor & Grastien 2014 prune such intermediate nodes the same way).
    """
    R = lay[0]
    C = lay[1]
    W0 = lay[2]
    W1 = lay[3]
    base1 = lay[4]
    sh = lay[5]
    m = lay[6]
    sr = ends[0]
    sc = ends[1]
    gr = ends[2]
    gc = ends[3]
    cmask = (1 << sh) - 1
    cellbits = 1
    while (1 << cellbits) < (R << sh):
        cellbits += 1
    ib = 1
    while float(1 << ib) < 1.5 * (R * C + R + C) + 2.0:
        ib += 1
    scale = float(1 << (62 - cellbits - ib))  # fixed-point f in the key's high bits
    kmask = (1 << cellbits) - 1
    st = stamp << 32
    s = (sr << sh) | sc
    t = (gr << sh) | gc
    gview[s, 0] = 0.0
    state[s, 1] = st | (s << 1)
    heap[0] = s
    n = 1
    cap = heap.shape[0]
    popped = 0
    inter = 0
    goal_q = -1  # quantised f of the goal once it was taken off the heap
    g_goal = np.inf
    top = 0  # entries on the stack of nodes as cheap as the current minimum
    while True:
        if top > 0:
            key = heap[cap - top]
            top -= 1
        elif n > 0:
            key = heap[0]
            # ---- pop the minimum of the 4-ary heap
            n -= 1
            last = heap[n]
            i = 0
            while True:
                ch = 4 * i + 1
                if ch >= n:
                    break
                mi = ch
                mk = heap[ch]
                for j in range(ch + 1, min(ch + 4, n)):
                    if heap[j] < mk:
                        mk = heap[j]
                        mi = j
                if mk >= last:
                    break
                heap[i] = mk
                i = mi
            heap[i] = last
            _prefetch(state, heap[0] & kmask, 0)  # the next node's state, likely a cache miss
        else:
            break
        # ----
        u = key & kmask
        meta = state[u, 1]
        if meta & 1:
            continue
        gu = gview[u, 0]
        r = u >> sh
        c = u & cmask
        ar = abs(gr - r)
        ac = abs(gc - c)
        fu = gu + max(ar, ac) + OCT * min(ar, ac)
        fq = int(fu * scale)
        if u != s and fq != key >> cellbits:
            continue  # superseded by a cheaper entry, or expanded on a diagonal walk
        if goal_q >= 0:
            # The goal is closed; only a node whose exact f beats it can still help (its
            # quantised key may equal the goal's), and none can once keys exceed the goal's.
            if fq > goal_q:
                break
            if fu >= g_goal - 1e-9:
                continue
        state[u, 1] = meta | 1
        if u == t:
            goal_q = fq
            g_goal = gu
            continue
        popped += 1
        p = (meta >> 1) & 0x7FFFFFFF
        if p == u:
            a = START
        else:
            pr = p >> sh
            pc = p & cmask
            a = 3 * (int(r > pr) - int(r < pr) + 1) + int(c > pc) - int(c < pc) + 1
            if a > 4:
                a -= 1
        nb = 0  # the 3 x 3 block around (r, c), see successor_table
        off = (c - 1) & 63
        wi = r * W0 + ((c - 1) >> 6) + PAD
        for q in range(3):
            lo = (bits[wi] >> off) & ~(-2 << (63 - off))  # logical shift right
            nb |= ((lo | ((bits[wi + 1] << 1) << (63 - off))) & 7) << (3 * q)
            wi += W0
        todo = table[a, nb] & 255
        ns = 0
        while todo:
            k = _ctz(todo)
            todo &= todo - 1
            dr = DIRS[k, 0]
            dc = DIRS[k, 1]
            yr = r
            xc = c
            gx = gu
            v = u
            nrec = 0
            while True:  # one pass for a straight direction, one per step of a diagonal
                if dr != 0 and dc != 0:
                    yr += dr
                    xc += dc
                    gx += SQRT2
                    v = (yr << sh) | xc
                    _prefetch(state, v, 0)  # read after the scans if they find jump points
                    nb = 0
                    off = (xc - 1) & 63
                    wi = yr * W0 + ((xc - 1) >> 6) + PAD
                    for q in range(3):
                        lo = (bits[wi] >> off) & ~(-2 << (63 - off))
                        nb |= ((lo | ((bits[wi + 1] << 1) << (63 - off))) & 7) << (3 * q)
                        wi += W0
                    if v == t or table[k, nb] >> 8:
                        buf[0, ns] = v  # the goal, or a jump point with forced neighbours
                        buf[1, ns] = u
                        gbuf[0, ns] = gx
                        ns += 1
                        break
                found = ns
                for q in range(2):
                    if q == 0 and dc != 0:
                        x = _scan(bits, (yr + 1) * W0, W0, xc, dc, gc if gr == yr else -1, m)
                        w = (yr << sh) | x
                        dist = abs(x - xc)
                    elif q == 1 and dr != 0:
                        x = _scan(
                            bits, base1 + (xc + 1) * W1, W1, yr, dr, gr if gc == xc else -1, m
                        )
                        w = (x << sh) | xc
                        dist = abs(x - yr)
                    else:
                        continue
                    if x >= 0:
                        _prefetch(state, w, 0)  # read when the successors are relaxed
                        buf[0, ns] = w
                        buf[1, ns] = v
                        gbuf[0, ns] = gx + dist
                        ns += 1
                if v == u:
                    break
                if ns > found:  # a diagonal jump point: check it once the walk is over
                    buf[2, nrec] = v
                    buf[3, nrec] = found
                    gbuf[1, nrec] = gx
                    nrec += 1
                if not (table[k, nb] >> k) & 1:
                    break  # the next diagonal step is illegal
            # The walk's jump points in order; the first one reached as cheaply before ends
            # it (its successors, and those of the cells past it, exist already). Checking
            # after the walk gives the prefetches of their state time to arrive.
            for q in range(nrec):
                v = buf[2, q]
                gx = gbuf[1, q]
                mv = state[v, 1]
                if (mv >> 32) == stamp and gview[v, 0] <= gx + 1e-9:
                    ns = buf[3, q]
                    break
                state[v, 1] = st | (u << 1)
                gview[v, 0] = gx
                inter += 1
        for j in range(ns):
            v = buf[0, j]
            ng = gbuf[0, j]
            mv = state[v, 1]
            if (mv >> 32) == stamp:
                gv = gview[v, 0]
                # A closed node is reopened only for a real improvement (never with a
                # consistent heuristic and exact keys, but keys are quantised).
                if ng >= gv or (mv & 1 and ng >= gv - 1e-9):
                    continue
            gview[v, 0] = ng
            if v == t and goal_q >= 0:
                state[v, 1] = st | (buf[1, j] << 1) | 1
                g_goal = ng
                continue
            state[v, 1] = st | (buf[1, j] << 1)
            ar = abs(gr - (v >> sh))
            ac = abs(gc - (v & cmask))
            key = (int((ng + max(ar, ac) + OCT * min(ar, ac)) * scale) << cellbits) | v
            if n + top == cap:
                return -1, 0, popped, inter
            if key >> cellbits <= fq:
                # f as low as the node being expanded, the minimum: this successor would be
                # popped next anyway, so it skips the heap (last in, first out)
                top += 1
                heap[cap - top] = key
                continue
            # ---- push onto the 4-ary heap
            i = n
            while i > 0:
                pi = (i - 1) >> 2
                if heap[pi] <= key:
                    break
                heap[i] = heap[pi]
                i = pi
            heap[i] = key
            n += 1
    if goal_q < 0:
        return 0, 0, popped, inter
    # One walk up the parents (each step a likely cache miss), into the heap's memory.
    length = 0
    cells = 1
    v = t
    while True:
        if length == cap:
            return -1, 0, popped, inter
        heap[length] = v
        length += 1
        if v == s:
            break
        p = (state[v, 1] >> 1) & 0x7FFFFFFF
        cells += max(abs((v >> sh) - (p >> sh)), abs((v & cmask) - (p & cmask)))
        v = p
    return length, cells, popped, inter


@njit(cache=True, nogil=True)
def path_cells(chain: np.ndarray, shift: int, out: np.ndarray) -> None:
    """Writes into ``out`` (2 x cells int64: rows, then columns) the cells of the path through
    the jump points ``chain`` (node indices ``row << shift | col``, goal first); consecutive
    jump points share a row, a column or a diagonal."""
    cmask = (1 << shift) - 1
    v = chain[chain.shape[0] - 1]
    r = v >> shift
    c = v & cmask
    out[0, 0] = r
    out[1, 0] = c
    k = 0
    for j in range(chain.shape[0] - 2, -1, -1):
        w = chain[j]
        wr = w >> shift
        wc = w & cmask
        dr = int(wr > r) - int(wr < r)
        dc = int(wc > c) - int(wc < c)
        while r != wr or c != wc:
            r += dr
            c += dc
            k += 1
            out[0, k] = r
            out[1, k] = c
