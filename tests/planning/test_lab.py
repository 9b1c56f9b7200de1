"""The lab's interface: AStarPlanner(safe_distance).plan / get_neighbors / validate_data /
expand_obstacles, on ``map_data[x][y]`` arrays with ``[x, y]`` lists."""

from __future__ import annotations

import itertools
import math
import tracemalloc

import numpy as np
import pytest

from dronenav.planning import AStarPlanner, PlanningError
from dronenav.planning.ascii import render_ascii
from tests.planning.reference import priority_queue_astar


@pytest.fixture(params=[255, 100, 0], ids=["corner-255", "corner-100", "no-corner"])
def lab_map(request: pytest.FixtureRequest) -> np.ndarray:
    """The lab's 10 x 10 zero map, with one obstacle in the far corner (255 in one version of
    the lab's tests, 100 for the test's own obstacles in the other, which has none there)."""
    grid = np.zeros((10, 10))
    grid[9, 9] = request.param
    return grid


DRONE = [5, 5]


def test_straight_x(lab_map: np.ndarray) -> None:
    path = AStarPlanner(safe_distance=1).plan(lab_map, DRONE, [1, 5])
    assert path == [[5, 5], [4, 5], [3, 5], [2, 5], [1, 5]]


def test_straight_y(lab_map: np.ndarray) -> None:
    path = AStarPlanner(safe_distance=1).plan(lab_map, DRONE, [5, 1])
    assert path == [[5, 5], [5, 4], [5, 3], [5, 2], [5, 1]]


def test_diagonal(lab_map: np.ndarray) -> None:
    path = AStarPlanner(safe_distance=1).plan(lab_map, DRONE, [1, 1])
    assert path == [[5, 5], [4, 4], [3, 3], [2, 2], [1, 1]]


def test_around_obstacles(lab_map: np.ndarray) -> None:
    value = lab_map[9, 9] or 100
    lab_map[5][3] = value
    lab_map[4][3] = value
    path = AStarPlanner(safe_distance=1).plan(lab_map, DRONE, [5, 1])
    assert path == [[5, 5], [6, 5], [7, 4], [7, 3], [7, 2], [6, 1], [5, 1]]


def test_default_safe_distance_is_one() -> None:
    assert AStarPlanner().safe_distance == 1


def test_path_elements_are_python_int_lists(lab_map: np.ndarray) -> None:
    path = AStarPlanner().plan(lab_map, DRONE, [2, 7])
    assert path is not None
    assert all(type(p) is list and all(type(v) is int for v in p) for p in path)


def test_backtracking_out_of_a_pocket() -> None:
    # A cup open to the left around the drone; the goal lies to its right, so the search must
    # give up the greedy direction, back out of the cup and go round it.
    grid = np.zeros((15, 15))
    grid[3, 3:12] = 100  # top rim (x = 3 row in [x][y] terms: a wall along y)
    grid[11, 3:12] = 100  # bottom rim
    grid[3:12, 11] = 100  # the cup's closed side, between drone and goal
    drone, goal = [7, 7], [7, 14]
    path = AStarPlanner(safe_distance=1).plan(grid, drone, goal)
    assert path is not None, render_ascii(grid != 0)
    picture = "\n" + render_ascii(grid != 0, path)
    ys = [p[1] for p in path]
    assert min(ys) <= 2, f"path never left the cup through its open side{picture}"
    # It leaves the cup by the mouth, goes round a rim and comes back to the goal: the length
    # is the one the reference search finds.
    assert path == priority_queue_astar(AStarPlanner().expand_obstacles(grid, 1), drone, goal)
    assert _length(path) == pytest.approx(19 + 6 * math.sqrt(2))


def _length(path: list[list[int]]) -> float:
    return sum(math.dist(a, b) for a, b in itertools.pairwise(path))


def serpentine(size: int) -> np.ndarray:
    """Walls every 4th row with a 3-cell gap at alternating ends: one corridor, snaking."""
    grid = np.zeros((size, size), dtype=np.int8)
    for k, x in enumerate(range(3, size - 1, 4)):
        grid[x, :] = 100
        if k % 2 == 0:
            grid[x, size - 3 :] = 0
        else:
            grid[x, :3] = 0
    return grid


@pytest.mark.slow
def test_very_long_path_is_right_and_lean() -> None:
    grid = serpentine(1000)
    planner = AStarPlanner(safe_distance=1)
    tracemalloc.start()
    try:
        path = planner.plan(grid, [1, 1], [997, 1])
        _, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    assert path is not None
    assert path[0] == [1, 1] and path[-1] == [997, 1]
    steps = np.abs(np.diff(np.array(path), axis=0))
    assert steps.max() == 1 and np.all(steps.max(axis=1) == 1)
    grown = planner.expand_obstacles(grid, 1)
    assert all(grown[x, y] == 0 for x, y in path[1:])
    # 249 lanes of about 996 cells each, joined by short turns.
    assert len(path) > 240_000
    # The search state lives in compact arrays, not per-cell Python objects, and the returned
    # lists share their int objects: the peak is about 115 bytes per path cell here (the
    # list of lists itself is 80), with the grid copies (1 byte per map cell, int8 map).
    assert peak < 150 * len(path) + 10_000_000, f"peak {peak / 1e6:.0f} MB"


def test_no_path_gives_none() -> None:
    grid = np.zeros((6, 6))
    grid[3, :] = 100
    assert AStarPlanner(safe_distance=0).plan(grid, [0, 0], [5, 5]) is None


def test_safe_distance_zero_plans_on_the_map_as_is() -> None:
    grid = np.zeros((5, 5))
    grid[2, 1:] = 100
    path = AStarPlanner(safe_distance=0).plan(grid, [0, 4], [4, 4])
    assert path is not None and [2, 0] in path


@pytest.mark.parametrize("seed", range(60))
def test_tie_breaking_matches_a_priority_queue_of_f_and_cell(seed: int) -> None:
    rng = np.random.default_rng(seed)
    size = int(rng.integers(5, 14))
    grid = np.where(rng.random((size, size)) < 0.2, 100, 0).astype(float)
    free = np.argwhere(grid == 0)
    a, b = rng.choice(len(free), size=2, replace=False)
    drone, goal = [int(v) for v in free[a]], [int(v) for v in free[b]]
    safe = int(rng.integers(0, 2))
    planner = AStarPlanner(safe_distance=safe)
    expected = priority_queue_astar(planner.expand_obstacles(grid, safe), drone, goal)
    assert planner.plan(grid, drone, goal) == expected


def test_get_neighbors_order_and_bounds() -> None:
    planner = AStarPlanner()
    grid = np.zeros((4, 4))
    grid[1, 2] = 255
    assert planner.get_neighbors([1, 1], grid) == [
        [0, 0],
        [0, 1],
        [0, 2],
        [1, 0],
        [2, 0],
        [2, 1],
        [2, 2],
    ]
    assert planner.get_neighbors([0, 0], grid) == [[0, 1], [1, 0], [1, 1]]
    assert planner.get_neighbors([3, 3], np.zeros((4, 4))) == [[2, 2], [2, 3], [3, 2]]


def test_get_neighbors_allows_diagonals_between_obstacles() -> None:
    grid = np.array([[0, 100], [100, 0]])
    assert AStarPlanner().get_neighbors([0, 0], grid) == [[1, 1]]


def test_expand_obstacles_returns_a_new_map() -> None:
    grid = np.zeros((7, 7))
    grid[3, 3] = 100
    before = grid.copy()
    grown = AStarPlanner().expand_obstacles(grid, 1)
    assert grown is not grid
    np.testing.assert_array_equal(grid, before)
    expected = np.zeros((7, 7))
    expected[2:5, 2:5] = 100
    np.testing.assert_array_equal(grown, expected)
    assert grown.dtype == grid.dtype
    expected2 = np.zeros((7, 7))
    expected2[1:6, 1:6] = 100
    np.testing.assert_array_equal(AStarPlanner().expand_obstacles(grid, 2), expected2)
    np.testing.assert_array_equal(AStarPlanner().expand_obstacles(grid, 0), grid)


def test_expand_obstacles_keeps_values_and_clips_at_the_edges() -> None:
    grid = np.zeros((4, 5), dtype=np.int16)
    grid[0, 0] = 255
    grid[3, 4] = 100
    grown = AStarPlanner().expand_obstacles(grid, 1)
    assert grown[:2, :2].tolist() == [[255, 255], [255, 255]]
    assert grown[2:, 3:].tolist() == [[100, 100], [100, 100]]
    assert int((grown != 0).sum()) == 8
    # Where two grown obstacles meet, the later one in row-major order wins, as in a
    # cell-by-cell loop that writes each obstacle's value around it.
    both = np.zeros((1, 4), dtype=np.int16)
    both[0, 1] = 255
    both[0, 2] = 100
    assert AStarPlanner().expand_obstacles(both, 1).tolist() == [[255, 100, 100, 100]]


def test_expand_obstacles_rejects_bad_distance() -> None:
    with pytest.raises(PlanningError, match="safe distance must be an int >= 0"):
        AStarPlanner().expand_obstacles(np.zeros((3, 3)), -1)
    with pytest.raises(PlanningError, match="safe distance"):
        AStarPlanner(safe_distance=1.5)  # type: ignore[arg-type]


@pytest.mark.parametrize(
    ("grid", "drone", "goal", "words"),
    [
        (np.zeros((3, 3, 3)), [0, 0], [1, 1], "map_data must be a 2-D array"),
        (np.zeros(9), [0, 0], [1, 1], "2-D"),
        (np.zeros((3, 3)), [0, 0, 0], [1, 1], "drone_position must hold exactly two values"),
        (np.zeros((3, 3)), [0, 0], [1], "goal_position must hold exactly two values"),
        (np.zeros((3, 3)), [0.0, 0], [1, 1], "drone_position must hold ints"),
        (np.zeros((3, 3)), [0, 0], [1, "1"], "goal_position must hold ints"),
        (np.zeros((3, 3)), [0, 0], 5, "goal_position must be a list"),
        (np.zeros((3, 3)), [3, 0], [1, 1], r"drone_position \[3, 0\] is outside the map"),
        (np.zeros((3, 4)), [0, 0], [0, 4], r"goal_position \[0, 4\] is outside"),
        (np.zeros((3, 3)), [0, -1], [1, 1], "outside"),
        (np.zeros((3, 3)), [1, 1], [1, 1], "is the drone_position"),
        (np.eye(3) * 100, [1, 1], [0, 2], r"drone_position \[1, 1\] is not free"),
        (np.eye(3) * 255, [0, 2], [2, 2], r"goal_position \[2, 2\] is not free"),
    ],
)
def test_validate_data_names_the_rule(
    grid: np.ndarray, drone: object, goal: object, words: str
) -> None:
    planner = AStarPlanner()
    with pytest.raises(PlanningError, match=words):
        planner.validate_data(grid, drone, goal)  # type: ignore[arg-type]
    # plan validates first, and the lab's tests may expect the AssertionError of its asserts.
    with pytest.raises(AssertionError, match=words):
        planner.plan(grid, drone, goal)  # type: ignore[arg-type]
    with pytest.raises(ValueError):
        planner.validate_data(grid, drone, goal)  # type: ignore[arg-type]


def test_validate_data_accepts_good_input() -> None:
    grid = np.zeros((10, 10))
    grid[9, 9] = 255
    assert AStarPlanner().validate_data(grid, [5, 5], [1, 1]) is None
    assert AStarPlanner().validate_data(grid, [np.int64(5), 5], (1, 1)) is None


def test_start_inside_grown_obstacles_may_still_leave() -> None:
    # The drone beside an obstacle: its own cell is free in the map as given (validation
    # passes), grown over by the safe distance; the lab's search still starts from it.
    grid = np.zeros((6, 6))
    grid[2, 3] = 100
    path = AStarPlanner(safe_distance=1).plan(grid, [2, 2], [5, 0])
    assert path is not None and path[0] == [2, 2] and path[-1] == [5, 0]
