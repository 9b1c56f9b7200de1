"""Planning on the original lab's maps (skipped without the reference folder; failed in CI)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from dronenav.maps import grid_to_array, load_map
from dronenav.planning import (
    AStarPlanner,
    NoPathError,
    build_cost_grid,
    plan,
    planner_class,
    planner_names,
)
from dronenav.planning.options import PlanOptions
from tests.planning.reference import check_valid, layered_reference, priority_queue_astar


def _maps(folder: Path) -> list[Path]:
    found = sorted(folder.glob("*.yaml"))
    assert found, f"no map YAML files in {folder}"
    return found


def test_lab_planner_on_lab_maps(lab_maps: Path) -> None:
    for yaml_path in _maps(lab_maps):
        # The lab indexes its map [x][y]: the transpose of the ROS-ordered array[y, x].
        map_data = np.array(grid_to_array(load_map(yaml_path)).T)
        width, height = map_data.shape
        planner = AStarPlanner(safe_distance=1)
        grown = planner.expand_obstacles(map_data, 1)
        free = np.argwhere(grown == 0)
        rng = np.random.default_rng(len(free))
        for _ in range(10):
            a, b = rng.choice(len(free), size=2, replace=False)
            drone, goal = [int(v) for v in free[a]], [int(v) for v in free[b]]
            path = planner.plan(map_data, drone, goal)
            assert path == priority_queue_astar(grown, drone, goal), yaml_path.name
            assert width > 0 and height > 0


@pytest.mark.parametrize("planner", planner_names())
def test_every_planner_on_lab_maps(lab_maps: Path, planner: str) -> None:
    for yaml_path in _maps(lab_maps):
        occupancy = grid_to_array(load_map(yaml_path))
        classes = build_cost_grid(occupancy, PlanOptions(safe_distance=1)).classes
        free = np.argwhere(classes == 0)
        rng = np.random.default_rng(7)
        for _ in range(5):
            a, b = rng.choice(len(free), size=2, replace=False)
            start = (int(free[a][0]), int(free[a][1]))
            goal = (int(free[b][0]), int(free[b][1]))
            reference = layered_reference(classes, start, goal, False)
            try:
                result = plan(occupancy, start, goal, planner=planner)
            except NoPathError:
                assert reference == float("inf"), yaml_path.name
                continue
            check_valid(result, classes, start, goal, False)
            if planner_class(planner).optimal:
                assert result.cost == pytest.approx(reference, rel=1e-9), yaml_path.name
