"""A planar range sensor in the obstacle world: how far each beam travels before it meets an
obstacle cell, metres.

:func:`cast_ranges` is the ray-cast, a pure function of the obstacle grid and the sensor's pose;
every beam is walked over the grid at once (:func:`dronenav.maps.raytrace.beam_cells`), with no
loop over cells. :func:`beam_angles` gives the beams' directions for a sensor with ``beams``
beams over a field of view, as ``sensor_msgs/LaserScan`` describes them (``angle_min`` plus a
multiple of ``angle_increment``); :func:`noisy_ranges` adds the sensor's Gaussian noise.
"""

from __future__ import annotations

import math

import numpy as np
import numpy.typing as npt

from dronenav.maps import world_to_map
from dronenav.maps.raytrace import beam_cells
from dronenav.sim.world import ObstacleField

__all__ = ["beam_angles", "cast_ranges", "noisy_ranges"]

FloatArray = npt.NDArray[np.float64]


def beam_angles(beams: int, field_of_view: float) -> tuple[float, float, float]:
    """(angle_min, angle_max, angle_increment) in radians, relative to the sensor's heading,
    for ``beams`` beams spread evenly over ``field_of_view`` radians centred on the heading.

    A full circle (``2 pi``) puts the beams ``2 pi / beams`` apart, so the first and the last
    are not the same direction; a narrower field puts its two outer beams on its edges.
    """
    if beams < 1:
        raise ValueError(f"beams must be at least 1, got {beams}")
    if not (0 < field_of_view <= 2 * math.pi):
        raise ValueError(f"field_of_view must be in (0, 2 pi] radians, got {field_of_view}")
    if beams == 1:
        return (0.0, 0.0, 0.0)
    full = math.isclose(field_of_view, 2 * math.pi)
    increment = field_of_view / (beams if full else beams - 1)
    start = -math.pi if full else -field_of_view / 2
    return (start, start + (beams - 1) * increment, increment)


def cast_ranges(
    world: ObstacleField,
    x: float,
    y: float,
    angles: npt.ArrayLike,
    range_max: float,
) -> FloatArray:
    """The distance each beam from world point (x, y) travels before it enters an obstacle
    cell, metres; ``inf`` where it meets none within ``range_max`` metres.

    Args:
        world: the obstacle columns (every occupied cell of the map, from the ground up).
        x, y: the sensor's position in the world, metres.
        angles: the beams' directions in the world frame, radians (0 along +x,
            counter-clockwise): the sensor's heading plus :func:`beam_angles`'s angles.
        range_max: how far the sensor sees, metres.

    Returns:
        One range per angle, metres (0 for every beam when (x, y) is inside an obstacle cell).
        Outside the grid there are no obstacles.
    """
    theta = np.atleast_1d(np.asarray(angles, dtype=np.float64))
    if not (math.isfinite(x) and math.isfinite(y)):
        raise ValueError(f"sensor position ({x}, {y}) is not finite")
    if not (math.isfinite(range_max) and range_max > 0):
        raise ValueError(f"range_max must be a positive number of metres, got {range_max}")
    u, v = world_to_map(x, y, world.resolution, (world.origin_x, world.origin_y, world.yaw))
    cells = beam_cells(u, v, theta - world.yaw, range_max / world.resolution, world.shape)
    rows = np.where(cells.valid, cells.rows, 0)
    cols = np.where(cells.valid, cells.cols, 0)
    hit = cells.valid & world.blocked[rows, cols]
    first = np.argmax(hit, axis=1)
    met = hit[np.arange(theta.size), first]
    distance = cells.entry[np.arange(theta.size), first] * world.resolution
    return np.where(met, np.minimum(distance, range_max), np.inf)


def noisy_ranges(
    ranges: FloatArray,
    noise: float,
    rng: np.random.Generator,
    range_min: float,
    range_max: float,
) -> FloatArray:
    """``ranges`` (metres) with Gaussian noise of standard deviation ``noise`` metres drawn
    from ``rng``, kept within [range_min, range_max]; a beam that met nothing (``inf``) stays
    ``inf`` (no return, as REP 117 has it)."""
    out = np.asarray(ranges, dtype=np.float64).copy()
    if noise > 0:
        out = out + rng.normal(0.0, noise, size=out.shape)
    finite = np.isfinite(out)
    out[finite] = np.clip(out[finite], range_min, range_max)
    return out
