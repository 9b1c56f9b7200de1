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
        free: added to a cell a beam crossed (negative).
        occupied: added to the cell a beam ended in (positive).
        clamp: the log-odds are kept within [-clamp, clamp], so a cell can change its mind.
    """

    free: float = -0.4
    occupied: float = 0.85
    clamp: float = 4.0

    def __post_init__(self) -> None:
        if not (math.isfinite(self.free) and self.free < 0):
            raise ValueError(f"free must be a negative log-odds, got {self.free}")
        if not (math.isfinite(self.occupied) and self.occupied > 0):
            raise ValueError(f"occupied must be a positive log-odds, got {self.occupied}")
        if not (math.isfinite(self.clamp) and self.clamp > 0):
            raise ValueError(f"clamp must be a positive log-odds, got {self.clamp}")


class LogOddsGrid:
    """The log-odds of ``rows x cols`` cells, all unknown (0) to begin with.

    Cells are indexed like an OccupancyGrid's: row is the y index, col the x index; positions
    are map coordinates in cells (:func:`dronenav.maps.world_to_map`).
    """

    def __init__(self, rows: int, cols: int, model: InverseSensorModel | None = None) -> None:
        if rows <= 0 or cols <= 0:
            raise ValueError(f"a grid needs at least one cell, got {rows} x {cols}")
        self.shape = (int(rows), int(cols))
        self.model = model if model is not None else InverseSensorModel()
        # One spare cell at the end takes the updates of slots that are not cells of the grid.
        self._cells = np.zeros(rows * cols + 1, dtype=np.float32)
        self._known = np.zeros(rows * cols + 1, dtype=np.bool_)

    @property
    def log_odds(self) -> npt.NDArray[np.float32]:
        """The ``(rows, cols)`` log-odds (a view)."""
        return self._cells[:-1].reshape(self.shape)

    @property
    def known(self) -> npt.NDArray[np.bool_]:
        """``(rows, cols)``: whether any beam has crossed or ended in the cell (a view)."""
        return self._known[:-1].reshape(self.shape)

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
            u, v: the sensor's position in map coordinates, cells.
            angles: each beam's direction in the map frame, radians.
            ranges: each beam's reading, cells; ``inf`` or at least ``range_max``: the beam
                met nothing (its cells up to ``range_max`` are free).
            range_max: the sensor's reach, cells.
        """
        r = np.asarray(ranges, dtype=np.float64)
        hit = np.isfinite(r) & (r < range_max)
        length = np.where(hit, r + _PAST_END, range_max)
        spare = self._cells.size - 1
        crossed, ends = beam_flat_cells(u, v, angles, length, self.shape, spare)
        # A beam cut where it leaves the grid ended in no obstacle.
        reach = grid_reach(u, v, angles, self.shape)
        ends = np.where(hit & (length <= reach), ends, spare)
        touched = crossed.ravel()
        m = self.model
        # Gathered, changed and scattered back: a cell listed twice gets the same value twice,
        # so each cell is updated once per scan.
        self._cells[touched] = np.clip(self._cells[touched] + m.free, -m.clamp, m.clamp)
        self._cells[ends] = np.clip(self._cells[ends] + (m.occupied - m.free), -m.clamp, m.clamp)
        self._known[touched] = True
        self._cells[spare] = 0.0
        self._known[spare] = False

    def occupancy(self) -> npt.NDArray[np.int8]:
        """The ``(rows, cols)`` OccupancyGrid values: 0..100 (probability of occupied, percent)
        where known, -1 where no beam has been."""
        p = 100.0 / (1.0 + np.exp(-self.log_odds.astype(np.float64)))
        out = np.rint(p).astype(np.int8)
        out[~self.known] = -1
        return out
