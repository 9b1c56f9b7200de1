"""Every registered planner on MovingAI benchmark scenarios (skipped without the benchmarks; in CI, failed).

The scenario files give each problem's optimal octile length without corner cutting; optimal
planners must match it (the files keep 6 significant digits), the others must be legal and no
shorter (any-angle paths are exempt from the bound: they are not 8-connected).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from dronenav.maps import read_movingai_map, read_movingai_scenarios
from dronenav.planning import build_cost_grid, plan, planner_class, planner_names
from dronenav.planning.options import PlanOptions
from tests.planning.reference import check_valid

MAPS = ["arena", "den312d", "maze512-32-0", "random512-30-0", "8room_000"]
EVERY = 80


def read_movingai(
    folder: Path, name: str
) -> tuple[np.ndarray, list[tuple[tuple[int, int], tuple[int, int], float]]]:
    """(occupancy with 100 for blocked cells, [(start, goal, optimal length)]) in (row, col)."""
    blocked = read_movingai_map(folder / "maps" / f"{name}.map")
    scenarios = read_movingai_scenarios(folder / "scen" / f"{name}.map.scen")
    occupancy = np.where(blocked, 100, 0).astype(np.int8)
    return occupancy, [(s.start, s.goal, s.optimal) for s in scenarios]


@pytest.mark.parametrize("name", MAPS)
@pytest.mark.parametrize("planner", planner_names())
@pytest.mark.slow
def test_planner_on_movingai(movingai: Path, name: str, planner: str) -> None:
    occupancy, problems = read_movingai(movingai, name)
    classes = build_cost_grid(occupancy, PlanOptions(safe_distance=0)).classes
    optimal = planner_class(planner).optimal
    for start, goal, best in problems[::EVERY]:
        result = plan(occupancy, start, goal, planner=planner, safe_distance=0)
        check_valid(result, classes, start, goal, False)
        if optimal:
            assert result.cost == pytest.approx(best, rel=1e-5), (name, start, goal)
        elif not result.any_angle:
            assert result.cost >= best * (1 - 1e-5), (name, start, goal)
        assert math.isfinite(result.cost)


def test_recorded_jps_on_movingai(movingai: Path) -> None:
    # With record_search the jps planner runs its own kernel rather than grid_path.
    occupancy, problems = read_movingai(movingai, "den312d")
    for start, goal, best in problems[::25]:
        result = plan(occupancy, start, goal, planner="jps", safe_distance=0, record_search=True)
        assert result.cost == pytest.approx(best, rel=1e-5), (start, goal)
