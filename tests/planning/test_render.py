"""Search pictures: zone shading, expansion colours, frontier, path, frames."""

from __future__ import annotations

import numpy as np

from dronenav.planning import PlanOptions, build_cost_grid, plan
from dronenav.planning.render import (
    GOAL_RGB,
    OBSTACLE_RGB,
    OPEN_RGB,
    PATH_RGB,
    START_RGB,
    map_image,
    search_frames,
    search_image,
)


def test_zone_is_darker_near_obstacles() -> None:
    occupancy = np.zeros((9, 9), dtype=np.int8)
    occupancy[4, 4] = 100
    image = map_image(build_cost_grid(occupancy, PlanOptions(safe_distance=3)))
    assert tuple(image[4, 4]) == OBSTACLE_RGB
    near, middle, edge = int(image[4, 5, 0]), int(image[4, 6, 0]), int(image[4, 7, 0])
    assert near < middle < edge < 255
    assert tuple(image[0, 0]) == (255, 255, 255)


def test_search_picture_and_frames() -> None:
    occupancy = np.zeros((12, 16), dtype=np.int8)
    occupancy[2:10, 8] = 100
    start, goal = (6, 2), (6, 14)
    # the lab's A* flood: every expanded cell, from the start's side to the goal's
    result = plan(occupancy, start, goal, planner="astar", safe_distance=1, record_search=True)
    cost_grid = build_cost_grid(occupancy, PlanOptions(safe_distance=1))
    image = search_image(cost_grid, result, start, goal)
    assert tuple(image[start]) == START_RGB and tuple(image[goal]) == GOAL_RGB
    assert tuple(image[tuple(result.cells[len(result.cells) // 2])]) == PATH_RGB
    assert np.all(image == OPEN_RGB, axis=2).any()
    # Expanded cells: the first (the start's neighbourhood, far from the goal) redder than the
    # last ones (near the goal).
    order = result.expansion_order
    assert order is not None
    first, last = image[tuple(order[1])], image[tuple(order[-1])]
    if tuple(last) != PATH_RGB and tuple(first) != PATH_RGB:
        assert first[0] > last[0] and first[1] < last[1]
    frames = search_frames(cost_grid, result, start, goal, frames=5)
    assert len(frames) == 6
    painted = [int((~np.all(f == f[0, 0], axis=2)).sum()) for f in frames[:-1]]
    assert painted == sorted(painted), "the search should grow frame by frame"
    assert not np.all(frames[0] == PATH_RGB, axis=2).any()
    assert np.all(frames[-1] == PATH_RGB, axis=2).any()
