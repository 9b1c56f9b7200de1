"""The cells a straight beam crosses on a grid, for many beams at once (a vectorised DDA walk).

Coordinates are the map's own, in cells (:func:`dronenav.maps.world_to_map`): cell (row, col)
is the square col - 0.5 .. col + 0.5 by row - 0.5 .. row + 0.5, so its centre is (col, row).
Every beam is walked along its major axis (the one it moves along faster): within each column
(or row) of that axis it crosses at most one boundary of the other axis, so the beam's cells are
two per step, which numpy computes for all beams and all steps in one pass. The walk is exact:
every cell the beam passes through is listed, in the order the beam enters it, with the
distance at which it enters.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

__all__ = ["BeamCells", "beam_cells", "beam_flat_cells", "grid_reach"]

FloatArray = npt.NDArray[np.float64]
IntArray = npt.NDArray[np.intp]


@dataclass(frozen=True)
class BeamCells:
    """The cells of ``B`` beams, ``N`` slots each, in the order each beam enters them.

    Attributes:
        rows, cols: ``(B, N)`` cell indices (row: the map's y index, col: its x index).
        entry: ``(B, N)`` distance from the beam's start at which it enters the cell, cells
            (0 for the start cell).
        valid: ``(B, N)`` whether the slot is a cell of the beam inside the grid; the others
            (past the beam's end, outside the grid) hold meaningless indices. A cell may be
            listed twice in a row (a step that crosses no boundary of the minor axis).
    """

    rows: IntArray
    cols: IntArray
    entry: FloatArray
    valid: npt.NDArray[np.bool_]


def beam_cells(
    u: float,
    v: float,
    angles: npt.ArrayLike,
    lengths: npt.ArrayLike,
    shape: tuple[int, int],
) -> BeamCells:
    """The cells crossed by beams from map point (u, v) (cells), one per angle.

    Args:
        u, v: the start in map coordinates, cells (x and y; see the module docstring).
        angles: each beam's direction in the map frame, radians (0 along +x, counter-clockwise).
        lengths: each beam's length, cells (a scalar for all); a beam ends at its length.
        shape: the grid's (rows, cols): cells outside it are not valid.

    Returns:
        A :class:`BeamCells` whose slots follow each beam from its start to its end.
    """
    theta = np.atleast_1d(np.asarray(angles, dtype=np.float64))
    length = np.broadcast_to(np.asarray(lengths, dtype=np.float64), theta.shape)
    length = np.maximum(np.where(np.isfinite(length), length, 0.0), 0.0)
    # Past the grid's farthest corner a beam crosses no cell of it.
    rows_n, cols_n = shape
    farthest = max(
        math.hypot(cu - u, cv - v) for cu in (-0.5, cols_n - 0.5) for cv in (-0.5, rows_n - 0.5)
    )
    length = np.minimum(length, farthest + 1.0)
    c, s = np.cos(theta), np.sin(theta)
    x_major = np.abs(c) >= np.abs(s)
    # Shifted by half a cell, cell k spans [k, k + 1) on either axis: floor gives the index.
    x0, y0 = u + 0.5, v + 0.5
    a0 = np.where(x_major, x0, y0)[:, None]
    b0 = np.where(x_major, y0, x0)[:, None]
    da = np.where(x_major, c, s)[:, None]  # |da| >= 1/sqrt(2): never zero
    db = np.where(x_major, s, c)[:, None]
    a_end = a0 + length[:, None] * da
    m0 = np.floor(a0)
    steps = np.abs(np.floor(a_end) - m0)  # (B, 1) major steps after the first cell
    count = int(steps.max(initial=0.0)) + 1
    forward = da > 0
    m = m0 + np.where(forward, 1.0, -1.0) * np.arange(count, dtype=np.float64)[None, :]
    lo, hi = np.minimum(a0, a_end), np.maximum(a0, a_end)
    a_in = np.clip(np.where(forward, m, m + 1.0), lo, hi)
    a_out = np.clip(np.where(forward, m + 1.0, m), lo, hi)
    t_in = (a_in - a0) / da
    t_out = (a_out - a0) / da
    n_in = np.floor(b0 + t_in * db)
    n_out = np.floor(b0 + t_out * db)
    crossed = n_out != n_in
    with np.errstate(divide="ignore", invalid="ignore"):
        boundary = np.where(db > 0, n_out, n_out + 1.0)
        t_cross = np.where(crossed, (boundary - b0) / db, t_in)
    on_beam = np.arange(count)[None, :] <= steps
    major = np.repeat(m, 2, axis=1)
    minor = np.stack((n_in, n_out), axis=2).reshape(theta.size, 2 * count)
    entry = np.stack((t_in, t_cross), axis=2).reshape(theta.size, 2 * count)
    xm = x_major[:, None]
    cols = np.where(xm, major, minor).astype(np.intp)
    rows = np.where(xm, minor, major).astype(np.intp)
    valid = (
        np.repeat(on_beam, 2, axis=1)
        & (rows >= 0)
        & (rows < rows_n)
        & (cols >= 0)
        & (cols < cols_n)
    )
    return BeamCells(rows, cols, entry, valid)


def grid_reach(u: float, v: float, angles: npt.ArrayLike, shape: tuple[int, int]) -> FloatArray:
    """How far (cells) each beam from map point (u, v), inside the grid, runs before it leaves
    a grid of ``shape`` (rows, cols), minus a hair, so the cells up to it are all in the grid."""
    theta = np.atleast_1d(np.asarray(angles, dtype=np.float64))
    c, s = np.cos(theta), np.sin(theta)
    x0, y0 = u + 0.5, v + 0.5
    rows, cols = shape
    with np.errstate(divide="ignore", invalid="ignore"):
        tx = np.where(c > 0, (cols - x0) / c, np.where(c < 0, -x0 / c, np.inf))
        ty = np.where(s > 0, (rows - y0) / s, np.where(s < 0, -y0 / s, np.inf))
    return np.maximum(np.minimum(tx, ty) - 1e-6, 0.0)


def beam_flat_cells(
    u: float,
    v: float,
    angles: npt.ArrayLike,
    lengths: npt.ArrayLike,
    shape: tuple[int, int],
) -> tuple[npt.NDArray[np.int64], npt.NDArray[np.int64]]:
    """The cells of beams from map point (u, v) as flat (row-major) indices, for updating many
    cells at once: a DDA line walk, one cell per step along each beam's major axis.

    Unlike :func:`beam_cells` this lists one cell per column (or row) the beam passes, not the
    corner cells it only clips: the cells a mapper marks free, at half the cost.

    Args:
        u, v: the start in map coordinates, cells; it must lie inside the grid.
        angles: the beams' directions in the map frame, radians.
        lengths: the beams' lengths, cells; each beam is cut where it leaves the grid.
        shape: the grid's (rows, cols).

    Returns:
        ``(crossed, ends)``: a ``(B, M)`` array of the cells each beam crosses, its end cell
        included (a shorter beam's slots past its end repeat its last sample), and a ``(B,)``
        array of the cell each beam ends in.
    """
    theta = np.atleast_1d(np.asarray(angles, dtype=np.float64))
    length = np.broadcast_to(np.asarray(lengths, dtype=np.float64), theta.shape)
    length = np.minimum(np.maximum(length, 0.0), grid_reach(u, v, theta, shape))
    cols = float(shape[1])
    c, s = np.cos(theta), np.sin(theta)
    major = np.maximum(np.abs(c), np.abs(s))
    x0, y0 = u + 0.5, v + 0.5
    # Sample k lies k cells further along the beam's major axis than its start: one sample
    # per column (or row), each 8-connected to the one before. float32 holds every index of
    # a grid up to 16 million cells exactly, at half the memory traffic of float64.
    samples = np.floor(length * major).astype(np.float32)
    count = int(samples.max(initial=0.0)) + 1
    f32 = np.float32
    k = np.minimum(np.arange(count, dtype=f32)[None, :], samples[:, None])
    x = np.multiply(k, (c / major).astype(f32)[:, None])
    np.add(x, f32(x0), out=x)
    np.floor(x, out=x)
    y = np.multiply(k, (s / major).astype(f32)[:, None], out=k)
    np.add(y, f32(y0), out=y)
    np.floor(y, out=y)
    np.multiply(y, f32(cols), out=y)
    crossed = np.empty((theta.size, count + 1), dtype=np.int64)
    np.add(y, x, out=crossed[:, :count], casting="unsafe")  # the flat index: row * cols + col
    ends = (np.floor(y0 + length * s) * cols + np.floor(x0 + length * c)).astype(np.int64)
    crossed[:, count] = ends
    return crossed, ends
