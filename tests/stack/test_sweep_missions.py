"""Missions bench/sweep.py (seeds 1 and 2) found failing, flown again: no contact, no cage
violation."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from PIL import Image

from dronenav.nodes.path_planner import MIN_CLEARANCE
from dronenav.sim.quadrotor import DRONE_RADIUS
from dronenav.stack import MissionConfig, MissionReport, run_mission

# The sweep's random maps 4, 24 and 34 (``#`` an obstacle, row 0 at the top).
RANDOM4 = """
................
................
.#..............
.#####..........
.#####..........
.#.........###..
...........###..
.......#######..
................
"""

RANDOM24 = """
.####...............
.####.....#####.....
.####.....#####.....
.####.....#####.....
.####.....#####.....
.####........##....#
.....###.....##....#
.....###.....##....#
.....###.....##....#
.....###...........#
.....########.......
.....########.......
.....########.......
....................
....................
....................
"""

RANDOM34 = """
...................
...................
...................
...................
...................
...................
...................
...................
.............##....
.............##....
.............##....
.......#####.##....
.......#####.##....
.......#####.##....
.......#####.##....
.......#####.##....
.......#####.......
...................
"""

# Seed 3's random map 5.
RANDOM5_SEED3 = """
.................
.................
.................
.................
.................
...........#####.
...........#####.
...........#####.
......##########.
......##########.
......##########.
.................
"""


def write_map(folder: Path, name: str, rows: str, resolution: float) -> str:
    """The map drawn in ``rows``, with (0, 0) at its centre cell as the sweep writes it."""
    cells = np.array([[c == "#" for c in row] for row in rows.split()], dtype=bool)
    height, width = cells.shape
    Image.fromarray(np.where(cells, 0, 254).astype(np.uint8)).save(folder / f"{name}.pgm")
    ox, oy = -(width // 2 + 0.5) * resolution, -(height // 2 + 0.5) * resolution
    (folder / f"{name}.yaml").write_text(
        f"image: {name}.pgm\nmode: trinary\nresolution: {resolution}\n"
        f"origin: [{ox}, {oy}, 0.0]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n"
    )
    return str(folder / f"{name}.yaml")


def fly(map_file: str, goals: list[tuple[float, float, float]], **kwargs: object) -> MissionReport:
    return run_mission(MissionConfig(map_file, goals, timeout_s=60.0, **kwargs))  # type: ignore[arg-type]


def test_a_goal_by_an_obstacle_on_half_metre_cells_is_not_flown_into_it(tmp_path: Path) -> None:
    # Mission 14: the goal's cell lies in the zone next to an obstacle; its centre is 0.25 m
    # from it, and the drone (radius 0.2 m) touched the obstacle settling there.
    report = fly(
        write_map(tmp_path, "random4", RANDOM4, 0.5),
        [(3.75, -1.09, 2.16), (0.37, -2.0, 6.39)],
        safe_distance=1,
        planner="theta_star",
    )
    assert report.collisions == 0, report
    goal = report.goals[1]
    assert goal.reached, goal
    assert f"nearer than min_clearance ({MIN_CLEARANCE:g} m)" in goal.reason, goal
    assert goal.min_clearance_m >= 0.3, goal


def test_safe_distance_0_on_half_metre_cells_keeps_the_drone_clear(tmp_path: Path) -> None:
    # Mission 1837: with safe distance 0 the path's cells touched obstacles (0.25 m off);
    # on a turn the drone's tracking error took it within its radius.
    report = fly(
        write_map(tmp_path, "random34", RANDOM34, 0.5),
        [(-0.52, 1.33, 0.77), (-1.69, -0.66, 3.23), (4.16, 1.14, 0.5)],
        safe_distance=0,
        planner="theta_star",
    )
    assert report.collisions == 0, report
    assert all(goal.reached for goal in report.goals), report
    assert min(goal.min_clearance_m for goal in report.goals) >= 0.3, report


def test_a_goal_at_the_cage_height_is_refused_not_overshot(tmp_path: Path) -> None:
    # Mission 991: z = 10.0 m is the default cage's height; accepted, the drone settled a
    # hair above it and left the cage.
    report = fly(
        write_map(tmp_path, "random24", RANDOM24, 1.0),
        [(6.63, -3.05, 10.0), (0.66, -1.42, 1.83)],
        safe_distance=2,
        planner="greedy",
    )
    assert report.cage_violations == 0, report
    assert report.collisions == 0, report
    first, second = report.goals
    assert not first.reached and "refused by state_safety" in first.reason, first
    assert second.reached, second


def test_theta_star_at_safe_distance_0_on_metre_cells_passes_no_corner_within_reach() -> None:
    # Seed 2, mission 8905: the shortcut past the wall at y = 15 m grazed its corner
    # (-5, 15); the path fell back to Theta*'s own segments there, one of which passed that
    # corner at 0.08 m, and the drone hit it at (-4.94, 14.80).
    report = fly("large0", [(-2.73, 22.87, 8.09)], safe_distance=0, planner="theta_star")
    assert report.collisions == 0, report.collision_points
    (goal,) = report.goals
    assert goal.reached, goal
    assert goal.min_clearance_m > DRONE_RADIUS + (MIN_CLEARANCE - DRONE_RADIUS) / 2, goal


def test_a_walk_in_the_zone_along_a_wall_on_half_metre_cells_ends_before_it(tmp_path: Path) -> None:
    # Seed 3, mission 62: the goal lies in the zone below the blocks; the path walked the zone
    # down the blocks' side along cell centres 0.25 m from them (the goal cut kept only its end
    # 0.35 m off), and on the turn into that walk the drone touched the wall at (3.93, 0.32).
    report = fly(
        write_map(tmp_path, "random5", RANDOM5_SEED3, 0.5),
        [(3.32, -3.04, 0.75)],
        safe_distance=1,
        planner="greedy",
    )
    assert report.collisions == 0, report.collision_points
    (goal,) = report.goals
    assert goal.reached, goal
    assert f"nearer than min_clearance ({MIN_CLEARANCE:g} m)" in goal.reason, goal
    assert goal.min_clearance_m > DRONE_RADIUS + (MIN_CLEARANCE - DRONE_RADIUS) / 2, goal
