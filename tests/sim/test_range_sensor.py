"""The range sensor's ray-cast: exact against a fine march, beams, noise."""

from __future__ import annotations

import math

import numpy as np
import pytest

from dronenav.maps.raytrace import beam_cells, beam_flat_cells
from dronenav.sim.range_sensor import beam_angles, cast_ranges, noisy_ranges
from dronenav.sim.world import ObstacleField


def marched_range(world: ObstacleField, x: float, y: float, angle: float, reach: float) -> float:
    """The range by marching 1/2000 of a cell at a time: slow, obviously right."""
    step = world.resolution / 2000
    d = np.arange(0.0, reach + step, step)
    px, py = x + d * math.cos(angle), y + d * math.sin(angle)
    rows, cols = world.shape
    for dist, qx, qy in zip(d, px, py, strict=True):
        r, c = world.cell_of(float(qx), float(qy))
        if 0 <= r < rows and 0 <= c < cols and world.blocked[r, c]:
            return float(dist)
    return math.inf


def test_a_wall_ahead_is_met_at_its_face() -> None:
    blocked = np.zeros((20, 20), dtype=np.bool_)
    blocked[:, 15] = True  # the column x = 15 .. 16 m
    world = ObstacleField(blocked, 1.0)
    ranges = cast_ranges(world, 5.0, 5.0, [0.0, math.pi / 4, math.pi / 2, math.pi], 30.0)
    assert ranges[0] == pytest.approx(10.0)
    assert ranges[1] == pytest.approx(10.0 * math.sqrt(2))
    assert math.isinf(ranges[2]) and math.isinf(ranges[3])  # nothing up or behind
    assert math.isinf(cast_ranges(world, 5.0, 5.0, [0.0], 9.9)[0])  # beyond its reach


@pytest.mark.parametrize("seed", range(4))
def test_matches_a_fine_march_on_random_worlds(seed: int) -> None:
    rng = np.random.default_rng(seed)
    world = ObstacleField(rng.random((30, 40)) < 0.15, 0.5, origin_x=-3.0, origin_y=2.0)
    for _ in range(5):
        x, y = rng.uniform(-2.5, 16.5), rng.uniform(2.5, 16.5)
        angles = rng.uniform(-math.pi, math.pi, 12)
        got = cast_ranges(world, x, y, angles, 8.0)
        want = [marched_range(world, x, y, a, 8.0) for a in angles]
        np.testing.assert_allclose(got, want, atol=world.resolution / 500)


def test_a_rotated_map_is_cast_in_its_own_frame() -> None:
    blocked = np.zeros((10, 10), dtype=np.bool_)
    blocked[:, 8] = True  # map x = 8 .. 9
    world = ObstacleField(blocked, 1.0, yaw=math.pi / 2)  # map +x is world +y
    assert cast_ranges(world, -5.0, 2.0, [math.pi / 2], 20.0)[0] == pytest.approx(6.0)
    assert math.isinf(cast_ranges(world, -5.0, 2.0, [0.0], 20.0)[0])


def test_inside_an_obstacle_every_beam_reads_zero() -> None:
    world = ObstacleField(np.ones((3, 3), dtype=np.bool_), 1.0)
    assert cast_ranges(world, 1.5, 1.5, [0.0, 2.0], 5.0).tolist() == [0.0, 0.0]


def test_bad_arguments_are_named() -> None:
    world = ObstacleField(np.zeros((3, 3), dtype=np.bool_), 1.0)
    with pytest.raises(ValueError, match="not finite"):
        cast_ranges(world, math.nan, 0.0, [0.0], 5.0)
    with pytest.raises(ValueError, match="range_max"):
        cast_ranges(world, 0.0, 0.0, [0.0], -1.0)
    with pytest.raises(ValueError, match="beams"):
        beam_angles(0, math.pi)


def test_beam_angles_spread_over_the_field_of_view() -> None:
    lo, hi, inc = beam_angles(8, 2 * math.pi)
    assert (lo, inc) == (pytest.approx(-math.pi), pytest.approx(math.pi / 4))
    assert hi == pytest.approx(3 * math.pi / 4)  # the last beam is not the first again
    lo, hi, inc = beam_angles(5, math.pi)
    assert (lo, hi, inc) == (
        pytest.approx(-math.pi / 2),
        pytest.approx(math.pi / 2),
        pytest.approx(math.pi / 4),
    )


def test_noise_is_seeded_and_kept_within_the_sensor_limits() -> None:
    ranges = np.array([1.0, 5.0, math.inf, 0.02])
    a = noisy_ranges(ranges, 0.1, np.random.default_rng(3), 0.05, 5.0)
    b = noisy_ranges(ranges, 0.1, np.random.default_rng(3), 0.05, 5.0)
    assert a.tolist() == b.tolist()
    assert a[0] != 1.0 and a.min() >= 0.05 and a[1] <= 5.0 and math.isinf(a[2])
    assert noisy_ranges(ranges, 0.0, np.random.default_rng(3), 0.05, 5.0)[0] == 1.0


def test_beam_cells_lists_every_cell_in_order() -> None:
    cells = beam_cells(0.0, 0.0, [math.atan2(1, 3)], 3 * math.sqrt(10) / 3 * 1.0, (10, 10))
    got = [
        (int(r), int(c))
        for r, c, ok in zip(cells.rows[0], cells.cols[0], cells.valid[0], strict=True)
        if ok
    ]
    unique = [cell for i, cell in enumerate(got) if i == 0 or cell != got[i - 1]]
    # From the centre of (0, 0) toward (x=3, y=1): the cells a supercover walk enters.
    assert unique == [(0, 0), (0, 1), (1, 1), (1, 2), (1, 3)]
    assert np.all(np.diff(cells.entry[0][cells.valid[0]]) >= -1e-12)


def test_the_dda_walk_is_eight_connected_and_ends_in_the_end_cell() -> None:
    rng = np.random.default_rng(7)
    angles = rng.uniform(-math.pi, math.pi, 50)
    crossed, ends = beam_flat_cells(20.3, 19.6, angles, 15.0, (50, 50))
    for beam, end in zip(crossed, ends, strict=True):
        cells = beam
        rows, cols = np.divmod(cells, 50)
        assert np.abs(np.diff(rows)).max() <= 1 and np.abs(np.diff(cols)).max() <= 1
        assert cells[-1] == end and cells[0] == 20 + 50 * 20
