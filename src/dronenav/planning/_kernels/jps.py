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

The search itself is C (``_jps.c`` beside this file, compiled when the package is installed):
which directions to search from a node comes from a table indexed by the arrival direction and
the 3 x 3 neighbourhood (:func:`successor_table`, built here in Python, where its rules read as
the paper states them), and the two corner rules share one scan through bit masks.

Search state lives in a workspace reused across calls (``state[cell] = (g, meta)`` with
``meta = stamp << 32 | parent << 1 | closed``); a per-call stamp marks which entries are
current, so nothing is cleared between calls and untouched memory is never paged in.
"""

from __future__ import annotations

import numpy as np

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
