"""An occupancy grid built from range scans: log-odds with an inverse sensor model.

Each beam of a scan says its cells are free up to where it ended and, when it met something,
that the cell at its end is occupied; cells no beam has crossed stay unknown. The beams are
walked with :func:`dronenav.maps.raytrace.beam_cells` (no loop over cells), and a cell crossed
by several beams of one scan is updated once for that scan.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from dronenav.maps.raytrace import beam_flat_cells, grid_reach

__all__ = ["InverseSensorModel", "LogOddsGrid"]

#: A beam is traced this far (cells) past its reading, so that a reading on a cell's boundary
#: ends inside the cell it met.
_PAST_END = 1e-3


@dataclass(frozen=True)
class InverseSensorModel:
    """What one reading adds to a cell's log-odds of being occupied, ``log(p / (1 - p))``.

    Attributes:
        free: added to a cell a beam crossed (-2.5 .. 0).
        occupied: added to the cell a beam ended in (0 .. 2.5).
        clamp: the log-odds are kept within [-clamp, clamp] (at most 30), so a cell can
            change its mind.
    """

    free: float = -0.4
    occupied: float = 0.85
    clamp: float = 4.0

    def __post_init__(self) -> None:
        if not (math.isfinite(self.free) and -2.5 <= self.free < 0):
            raise ValueError(f"free must be a log-odds in [-2.5, 0), got {self.free}")
        if not (math.isfinite(self.occupied) and 0 < self.occupied <= 2.5):
            raise ValueError(f"occupied must be a log-odds in (0, 2.5], got {self.occupied}")
        if not (math.isfinite(self.clamp) and 0 < self.clamp <= 30):
            raise ValueError(f"clamp must be a log-odds in (0, 30], got {self.clamp}")


#: Log-odds are kept as whole thousandths in int16 (half the memory of float32, which a
#: scan's scattered updates feel), with this value for a cell no beam has been to.
_UNIT = 1000.0
_UNKNOWN = np.iinfo(np.int16).min


class LogOddsGrid:
    """The log-odds of ``rows x cols`` cells, all unknown to begin with.

    Cells are indexed like an OccupancyGrid's: row is the y index, col the x index; positions
    are map coordinates in cells (:func:`dronenav.maps.world_to_map`). Log-odds are stored in
    thousandths.
    """

    def __init__(self, rows: int, cols: int, model: InverseSensorModel | None = None) -> None:
        if rows <= 0 or cols <= 0:
            raise ValueError(f"a grid needs at least one cell, got {rows} x {cols}")
        self.shape = (int(rows), int(cols))
        self.model = model if model is not None else InverseSensorModel()
        m = self.model
        self._free = np.int16(round(m.free * _UNIT))
        self._hit = np.int16(round((m.occupied - m.free) * _UNIT))
        self._clamp = round(m.clamp * _UNIT)
        # One spare cell at the end takes the end updates of beams that met nothing.
        self._cells = np.full(rows * cols + 1, _UNKNOWN, dtype=np.int16)

    @property
    def known(self) -> npt.NDArray[np.bool_]:
        """``(rows, cols)``: whether any beam has crossed or ended in the cell."""
        return self._cells[:-1].reshape(self.shape) != _UNKNOWN

    @property
    def log_odds(self) -> npt.NDArray[np.float64]:
        """The ``(rows, cols)`` log-odds (0 where unknown)."""
        cells = self._cells[:-1].reshape(self.shape)
        return np.where(cells == _UNKNOWN, 0.0, cells / _UNIT)

    def integrate(
        self,
        u: float,
        v: float,
        angles: npt.ArrayLike,
        ranges: npt.ArrayLike,
        range_max: float,
    ) -> None:
        """Add one scan taken at map point (u, v).

        Args:
            u, v: the sensor's position in map coordinates, cells; inside the grid.
            angles: each beam's direction in the map frame, radians.
            ranges: each beam's reading, cells; ``inf`` or at least ``range_max``: the beam
                met nothing (its cells up to ``range_max`` are free).
            range_max: the sensor's reach, cells.
        """
        r = np.asarray(ranges, dtype=np.float64)
        hit = np.isfinite(r) & (r < range_max)
        length = np.where(hit, r + _PAST_END, range_max)
        spare = self._cells.size - 1
        crossed, ends = beam_flat_cells(u, v, angles, length, self.shape)
        # A beam cut where it leaves the grid ended in no obstacle.
        ends = np.where(hit & (length <= grid_reach(u, v, angles, self.shape)), ends, spare)
        touched = crossed.ravel()  # every beam's end cell included
        # Gathered, changed and scattered back: a cell listed twice gets the same value twice,
        # so each cell is updated once per scan.
        values = self._cells[touched]
        values[values == _UNKNOWN] = 0
        values += self._free
        np.maximum(values, -self._clamp, out=values)
        self._cells[touched] = values
        # In int32: a cell at the clamp plus a hit may pass int16's range.
        values32 = self._cells[ends].astype(np.int32) + int(self._hit)
        self._cells[ends] = np.minimum(values32, self._clamp)
        self._cells[spare] = _UNKNOWN

    def occupancy(self) -> npt.NDArray[np.int8]:
        """The ``(rows, cols)`` OccupancyGrid values: 0..100 (probability of occupied, percent)
        where known, -1 where no beam has been."""
        cells = self._cells[:-1].reshape(self.shape)
        p = 100.0 / (1.0 + np.exp(-cells / _UNIT))
        out = np.rint(p).astype(np.int8)
        out[cells == _UNKNOWN] = -1
        return out
