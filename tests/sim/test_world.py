"""Obstacle columns: contact and clearance in metres."""

from __future__ import annotations

import math

import numpy as np
import pytest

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
