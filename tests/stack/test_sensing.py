"""Flying on a map built in flight: goals from an empty map, exploration, the saved map."""

from __future__ import annotations

import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from dronenav.maps import cells_to_world, grid_to_array, load_map, packaged_maps, world_to_cell
from dronenav.maps.exploration import reachable_free
from dronenav.stack import MissionConfig, MissionError, MissionReport, run_mission
from dronenav.stack.mission import drone_reachable


def reachable_goals(map_file: str, count: int, seed: int) -> list[tuple[float, float, float]]:
    """``count`` goals the drone starting at (0, 0) can reach on the true map, keeping one
    cell from obstacles (the planner's safe distance), at least 3 m apart."""
    grid = load_map(map_file)
    truth = np.asarray(grid_to_array(grid))
    col, row = world_to_cell(grid, 0.0, 0.0)
    cells = np.argwhere(reachable_free(truth, (row, col), clearance=1))
    rng = np.random.default_rng(seed)
    xy = cells_to_world(grid, cells[rng.permutation(len(cells))][:, ::-1])
    goals: list[tuple[float, float, float]] = []
    for x, y in xy:
        if all(math.dist((x, y), g[:2]) >= 3.0 for g in goals) and math.hypot(x, y) >= 3.0:
            goals.append((float(x), float(y), 5.0))
        if len(goals) == count:
            break
    return goals


def assert_reached_clean(report: MissionReport) -> None:
    for goal in report.goals:
        assert goal.reached, goal
        assert goal.min_clearance_m > 0.2, goal  # the drone's radius, against the true world
    assert report.collisions == 0
    assert report.cage_violations == 0


def test_goals_on_a_sensed_map_are_reached_from_an_empty_map() -> None:
    # Behind the trap's wall, which the straight line to the goal runs into.
    goals = [(0.0, 10.0, 5.0), *reachable_goals("bug_trap", 1, seed=1)]
    report = run_mission(MissionConfig("bug_trap", goals, map_source="sensed"))
    assert_reached_clean(report)
    assert report.mapping is not None and not report.mapping.explored
    assert 0 < report.mapping.coverage < 1 and report.mapping.accuracy > 0.95
    # The map was discovered on the way: the planner planned again when it found the wall.
    assert report.goals[0].plans > 1
    assert report.goals[0].flown_m > 20  # around the trap, not through it


@pytest.mark.slow
@pytest.mark.parametrize("map_file", sorted(packaged_maps()))
def test_every_packaged_map_reachable_goals_from_an_empty_map(map_file: str) -> None:
    goals = reachable_goals(map_file, 4, seed=7)
    report = run_mission(MissionConfig(map_file, goals, map_source="sensed", timeout_s=240))
    assert_reached_clean(report)


def test_exploration_covers_the_map_and_saves_it(tmp_path: Path) -> None:
    out = tmp_path / "sensed.yaml"
    report = run_mission(MissionConfig("small0", [], explore=True, save_map=str(out)))
    m = report.mapping
    assert m is not None and m.explored
    assert m.frontiers_left == 0 and m.frontier_goals >= 1
    assert m.coverage > 0.95 and m.accuracy > 0.98
    times = [t for t, _ in m.coverage_over_time]
    values = [c for _, c in m.coverage_over_time]
    assert times == sorted(times) and values == sorted(values)  # coverage only grows here
    assert report.collisions == 0
    saved = load_map(out)
    truth = load_map("small0")
    assert (saved.info.width, saved.info.height) == (truth.info.width, truth.info.height)
    known = grid_to_array(saved) >= 0
    assert known.mean() > 0.5
    doc = report.to_dict()
    assert doc["coverage"] == m.coverage and doc["saved_map"] == str(out)


def test_a_map_file_report_is_unchanged() -> None:
    report = run_mission(MissionConfig("small0", [(4.0, -2.0, 5.0)]))
    assert report.mapping is None
    assert "coverage" not in report.to_dict() and "mapping" not in report.to_dict()


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"map_source": "imagined"}, "file or sensed"),
        ({"unknown": "maybe"}, "free or blocked"),
        ({"save_map": "x.yaml"}, "--save-map"),
        ({"beams": 0}, "beams"),
        ({"map_source": "sensed", "range_max": -1.0}, "range_max"),
    ],
)
def test_bad_sensing_configs(kwargs: dict[str, object], match: str) -> None:
    with pytest.raises(MissionError, match=match):
        MissionConfig("small0", [(1.0, 1.0, 5.0)], **kwargs)  # type: ignore[arg-type]


def test_explore_needs_no_goal_and_the_cli_prints_coverage(tmp_path: Path) -> None:
    out = subprocess.run(
        [sys.executable, "-m", "dronenav", "mission", "--map", "small0", "--explore", "--json"],
        capture_output=True,
        text=True,
        timeout=300,
        check=False,
        cwd=tmp_path,
    )
    assert out.returncode == 0, out.stderr
    doc = json.loads(out.stdout)
    assert doc["explored"] is True and doc["coverage"] > 0.95 and doc["collisions"] == 0


def test_drone_reachable_counts_the_cells_beside_the_walls() -> None:
    truth = np.zeros((5, 7), dtype=np.int8)
    truth[:, 3] = 100
    truth[2, 3] = 0  # a one-cell gap: closed at safe distance 1
    left = drone_reachable(truth, (2, 0), 1)
    assert left[:, :3].all() and not left[:, 4:].any()
    assert drone_reachable(truth, (2, 0), 0)[:, 4:].all()
