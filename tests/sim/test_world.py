"""Obstacle columns: contact and clearance in metres."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from dronenav.sim.world import ObstacleField, box_distance


def field() -> ObstacleField:
    # 5 x 4 cells of 0.5 m, origin (-1, -1); one obstacle at row 2 (y index), col 3 (x index):
    # the square x in [0.5, 1.0], y in [0.0, 0.5].
    blocked = np.zeros((4, 5), dtype=bool)
    blocked[2, 3] = True
    return ObstacleField(blocked, 0.5, -1.0, -1.0)


def test_box_distance() -> None:
    assert box_distance(0.5, 0.5, 0.0, 0.0, 1.0) == 0.0
    assert box_distance(2.0, 0.5, 0.0, 0.0, 1.0) == pytest.approx(1.0)
    assert box_distance(2.0, 2.0, 0.0, 0.0, 1.0) == pytest.approx(math.sqrt(2))


def test_collides_with_the_column_and_its_radius() -> None:
    f = field()
    assert f.collides(0.75, 0.25)
    assert not f.collides(0.4, 0.25)
    assert f.collides(0.4, 0.25, radius=0.11)
    assert not f.collides(0.3, 0.25, radius=0.1)
    assert not f.collides(10.0, 10.0, radius=1.0)  # off the map: nothing to hit
    assert not f.collides(math.nan, 0.0)


def test_clearance_is_the_distance_to_the_nearest_cell_boundary() -> None:
    f = field()
    assert f.clearance(0.75, 0.25) == 0.0
    assert f.clearance(-0.5, 0.25) == pytest.approx(1.0)
    assert f.clearance(0.0, -1.0) == pytest.approx(math.hypot(0.5, 1.0))
    assert f.clearance(5.0, 0.25) == pytest.approx(4.0)  # off the map, beside it


def test_from_occupancy_uses_ros_order_and_threshold() -> None:
    data = np.array([0, 0, 0, 100, 64, -1], dtype=np.int8)  # 3 wide, 2 high
    f = ObstacleField.from_occupancy(data, 3, 2, 1.0, 0.0, 0.0)
    assert f.blocked.tolist() == [[False, False, False], [True, False, False]]
    assert f.collides(0.5, 1.5) and not f.collides(1.5, 1.5) and not f.collides(2.5, 1.5)


def test_no_obstacles_means_infinite_clearance() -> None:
    f = ObstacleField(np.zeros((3, 3), dtype=bool), 1.0)
    assert f.clearance(1.0, 1.0) == math.inf
    with pytest.raises(ValueError, match="resolution"):
        ObstacleField(np.zeros((3, 3), dtype=bool), 0.0)


def test_a_rotated_grid_turns_about_its_origin_corner() -> None:
    blocked = np.zeros((1, 3), dtype=bool)
    blocked[0, 2] = True  # local x in [2, 3], y in [0, 1]
    f = ObstacleField(blocked, 1.0, 1.0, 1.0, math.pi / 2)  # turned a quarter: along +y
    assert f.collides(0.5, 3.5)  # local (2.5, 0.5)
    assert not f.collides(3.5, 1.5)  # where it would be unturned
    assert f.clearance(0.5, 5.0) == pytest.approx(1.0)


def test_rotated_field_golden_values() -> None:
    # Computed by the field's own rotation before it used the map's world_to_map: 9 x 7 cells
    # of 0.25 m, origin (1.5, -2.0) m, obstacles at (row 2, col 3) and (row 5, col 6).
    data = np.zeros((7, 9), np.int8)
    data[2, 3] = data[5, 6] = 100
    points = [(1.5, -2.0), (2.0, -1.0), (2.05, -1.3), (3.1, -0.4), (0.0, 0.0)]
    f = ObstacleField.from_occupancy(data.ravel(), 9, 7, 0.25, 1.5, -2.0, 0.3)
    assert [f.cell_of(x, y) for x, y in points] == [(0, 0), (3, 3), (2, 2), (4, 8), (9, -4)]
    assert [f.clearance(x, y) for x, y in points] == pytest.approx(
        [
            0.9013878188659973,
            0.05757638579493618,
            0.017700786317979222,
            0.31770642696684454,
            2.259870914053226,
        ],
        rel=1e-12,
    )
    assert [f.collides(x, y, 0.3) for x, y in points] == [False, True, True, False, False]
    assert [f.collides(x, y, 0.05) for x, y in points] == [False, False, True, False, False]
    f0 = ObstacleField.from_occupancy(data.ravel(), 9, 7, 0.25, 1.5, -2.0, 0.0)
    points = [(1.5, -2.0), (2.3, -1.3), (2.05, -1.3), (3.1, -0.4)]
    assert [f0.cell_of(x, y) for x, y in points] == [(0, 0), (2, 3), (2, 2), (6, 6)]
    assert [f0.clearance(x, y) for x, y in points] == pytest.approx(
        [0.9013878188659973, 0.0, 0.20000000000000018, 0.10000000000000009], rel=1e-12
    )
    assert [f0.collides(x, y, 0.2) for x, y in points] == [False, True, False, True]


def test_the_world_and_the_planner_share_one_obstacle_threshold() -> None:
    from dronenav import maps, planning
    from dronenav.sim import world

    # map_server's occupied_thresh 0.65 on the 0..100 scale, defined once (in maps).
    assert maps.DEFAULT_OCCUPIED_THRESHOLD == round(maps.DEFAULT_OCCUPIED_THRESH * 100) == 65
    assert world.OCCUPIED_THRESHOLD == planning.DEFAULT_OCCUPIED_THRESHOLD == 65
    data = np.array([[64, 65, -1]], dtype=np.int8)
    field = ObstacleField.from_occupancy(data.ravel(), 3, 1, 1.0)
    assert field.blocked.tolist() == [[False, True, False]]


def scipy_nearest(blocked: np.ndarray) -> np.ndarray:
    """scipy's feature transform: for every cell, (row, col) of its nearest obstacle cell."""
    from scipy import ndimage

    _, nearest = ndimage.distance_transform_edt(~blocked, return_indices=True)
    return np.asarray(nearest)


def every_nearest(f: ObstacleField) -> np.ndarray:
    rows, cols = f.shape
    found = np.zeros((2, rows, cols), dtype=np.intp)
    for r in range(rows):
        for c in range(cols):
            cell = f.nearest_obstacle(r, c)
            assert cell is not None
            found[:, r, c] = cell
    return found


def random_grids() -> list[np.ndarray]:
    """Grids where ties are frequent (sparse obstacles, small and odd shapes) and rare."""
    rng = np.random.default_rng(20261218)
    grids = []
    for density in (0.002, 0.01, 0.05, 0.2, 0.5, 0.9):
        for shape in ((1, 1), (1, 17), (23, 1), (9, 9), (31, 47), (64, 40)):
            grid = rng.random(shape) < density
            if not grid.any():
                grid[rng.integers(shape[0]), rng.integers(shape[1])] = True
            grids.append(grid)
    # Symmetric layouts: many cells equally far from two, three or four obstacles.
    for size in (7, 8, 21):
        grid = np.zeros((size, size), dtype=bool)
        grid[0, 0] = grid[0, -1] = grid[-1, 0] = grid[-1, -1] = True
        grids.append(grid)
        lattice = np.zeros((size, size + 3), dtype=bool)
        lattice[::4, ::4] = True
        grids.append(lattice)
        lattice = np.zeros((size + 2, size), dtype=bool)
        lattice[1::5, 2::3] = True
        grids.append(lattice)
    return grids


@pytest.mark.parametrize("index", range(len(random_grids())))
def test_the_nearest_obstacle_is_scipys_ties_included(index: int) -> None:
    blocked = random_grids()[index]
    f = ObstacleField(blocked, 0.1)
    expected = scipy_nearest(blocked)
    assert np.array_equal(every_nearest(f), expected)


def test_the_nearest_obstacle_off_the_grid_or_on_an_empty_one() -> None:
    assert ObstacleField(np.zeros((3, 4), dtype=bool), 1.0).nearest_obstacle(2, 3) is None
    f = field()
    assert f.nearest_obstacle(0, 0) == (2, 3)
    for row, col in ((-1, 0), (0, 5), (4, 0)):
        with pytest.raises(IndexError, match=f"row={row}, col={col}"):
            f.nearest_obstacle(row, col)


def scipy_clearance(f: ObstacleField, nearest: np.ndarray, x: float, y: float) -> float:
    """The clearance as the field computed it from scipy's transform of the whole grid."""
    from dronenav.maps import world_to_map

    rows, cols = f.shape
    u, v = world_to_map(x, y, f.resolution, (f.origin_x, f.origin_y, f.yaw))
    row = min(max(math.floor(v + 0.5), 0), rows - 1)
    col = min(max(math.floor(u + 0.5), 0), cols - 1)
    best = math.inf
    for r in range(max(row - 1, 0), min(row + 1, rows - 1) + 1):
        for c in range(max(col - 1, 0), min(col + 1, cols - 1) + 1):
            orow, ocol = int(nearest[0, r, c]), int(nearest[1, r, c])
            best = min(best, box_distance(u, v, ocol - 0.5, orow - 0.5, 1.0))
    return best * f.resolution


def test_clearance_is_the_same_as_from_scipys_transform() -> None:
    rng = np.random.default_rng(7)
    for blocked in random_grids()[::3]:
        f = ObstacleField(blocked, 0.25, -1.0, 2.0, 0.4)
        nearest = scipy_nearest(blocked)
        height, width = blocked.shape
        for _ in range(200):
            # points over the grid (turned by the yaw) and a little beyond it
            lx, ly = rng.uniform(-1.0, width * 0.25 + 1.0), rng.uniform(-1.0, height * 0.25 + 1.0)
            x = -1.0 + lx * math.cos(0.4) - ly * math.sin(0.4)
            y = 2.0 + lx * math.sin(0.4) + ly * math.cos(0.4)
            assert f.clearance(x, y) == scipy_clearance(f, nearest, x, y)  # bit for bit


@given(
    st.integers(1, 12).flatmap(
        lambda h: st.integers(1, 12).flatmap(
            lambda w: st.lists(st.booleans(), min_size=h * w, max_size=h * w).map(
                lambda cells: np.array(cells, dtype=bool).reshape(h, w)
            )
        )
    )
)
def test_any_small_grid_has_scipys_nearest_obstacles(blocked: np.ndarray) -> None:
    f = ObstacleField(blocked, 1.0)
    if not blocked.any():
        assert f.nearest_obstacle(0, 0) is None
        return
    assert np.array_equal(every_nearest(f), scipy_nearest(blocked))
