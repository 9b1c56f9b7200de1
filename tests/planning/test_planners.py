"""One suite over every registered planner: scenarios, validity, optimality, corner rules,
the safe distance, and the error family."""

from __future__ import annotations

import math

import numpy as np
import pytest

from dronenav.planning import (
    ZONE,
    GoalOccupiedError,
    InvalidOptionError,
    InvalidPositionError,
    NoPathError,
    OutOfMapError,
    PlanningError,
    StartOccupiedError,
    UnknownPlannerError,
    build_cost_grid,
    plan,
    planner_class,
    planner_names,
)
from dronenav.planning.ascii import render_ascii
from dronenav.planning.options import PlanOptions
from tests.planning.reference import check_valid, layered_reference, objective, parse_map

PLANNERS = planner_names()
OPTIMAL = [name for name in PLANNERS if planner_class(name).optimal]
SQ2 = math.sqrt(2)


def test_the_required_planners_are_registered() -> None:
    assert {"astar", "dijkstra", "greedy", "theta_star", "jps"} <= set(PLANNERS)
    assert {"astar", "dijkstra", "jps"} <= set(OPTIMAL)


# name, map, safe distance, corner cutting, expected cost for optimal planners (None: no path)
SCENARIOS = [
    ("straight", "S....G", 0, False, 5.0),
    ("diagonal", "S...\n....\n....\n...G", 0, False, 3 * SQ2),
    ("squeeze_refused", "S#\n#G", 0, False, None),
    ("squeeze_cut", "S#\n#G", 0, True, SQ2),
    ("corner_refused", "S#.\n..G", 0, False, 3.0),
    ("corner_cut", "S#.\n..G", 0, True, 1 + SQ2),
    ("wall_gap", "S..#...\n...#...\n.......\n...#..G", 0, False, 3 + 3 * SQ2),
    ("enclosed_goal", "S....\n..###\n..#G#\n..###", 0, False, None),
    (
        "pocket_backtrack",
        ".........\n.#.....#.\n.#..S..#.\n.#.....#.\n.#######.\n.........\n....G....",
        0,
        False,
        10 + 3 * SQ2,
    ),
    ("unknown_is_obstacle", "S?G", 0, False, None),
    ("start_beside_wall", ".......\n.S#....\n..#....\n..#....\n......G", 1, False, None),
    ("goal_beside_wall", "S......\n.......\n.......\n....#G.\n.......", 1, False, None),
    ("narrow_gap_kept_safe", "S.....\n......\n###.##\n......\n.....G", 1, False, None),
]


@pytest.mark.parametrize("planner", PLANNERS)
@pytest.mark.parametrize(
    ("name", "text", "safe", "cut", "expected"), SCENARIOS, ids=[s[0] for s in SCENARIOS]
)
def test_scenario(
    planner: str, name: str, text: str, safe: int, cut: bool, expected: float | None
) -> None:
    occupancy, start, goal = parse_map(text)
    assert start is not None and goal is not None
    classes = build_cost_grid(occupancy, PlanOptions(safe_distance=safe)).classes
    reference = layered_reference(classes, start, goal, cut)
    if expected is not None:
        assert expected == pytest.approx(reference), "scenario table is wrong"
    if math.isinf(reference):
        with pytest.raises(NoPathError):
            plan(occupancy, start, goal, planner=planner, safe_distance=safe, corner_cutting=cut)
        return
    result = plan(occupancy, start, goal, planner=planner, safe_distance=safe, corner_cutting=cut)
    check_valid(result, classes, start, goal, cut)
    picture = "\n" + render_ascii(classes, result.cells)
    if planner_class(planner).optimal:
        assert objective(result) == pytest.approx(reference, rel=1e-9), picture
    if expected is not None and planner_class(planner).optimal:
        assert result.cost == pytest.approx(expected, rel=1e-9), picture


def random_problem(
    rng: np.random.Generator, safe: int
) -> tuple[np.ndarray, tuple[int, int], tuple[int, int]]:
    """A random map with a free start and goal (possibly inside the inflated zone)."""
    while True:
        height, width = (int(v) for v in rng.integers(4, 16, size=2))
        density = rng.uniform(0.05, 0.35)
        occupancy = np.where(rng.random((height, width)) < density, 100, 0).astype(np.int8)
        free = np.argwhere(occupancy == 0)
        if len(free) >= 2:
            a, b = rng.choice(len(free), size=2, replace=False)
            return occupancy, tuple(int(v) for v in free[a]), tuple(int(v) for v in free[b])  # type: ignore[return-value]


@pytest.mark.parametrize("planner", PLANNERS)
@pytest.mark.parametrize("corner_cutting", [False, True], ids=["no-corner-cut", "corner-cut"])
@pytest.mark.parametrize("safe", [0, 1, 2])
@pytest.mark.slow
def test_random_maps_valid_and_optimal(planner: str, corner_cutting: bool, safe: int) -> None:
    rng = np.random.default_rng(1000 * safe + corner_cutting)
    optimal = planner_class(planner).optimal
    for _ in range(40):
        occupancy, start, goal = random_problem(rng, safe)
        classes = build_cost_grid(occupancy, PlanOptions(safe_distance=safe)).classes
        reference = layered_reference(classes, start, goal, corner_cutting)
        options = {"planner": planner, "safe_distance": safe, "corner_cutting": corner_cutting}
        if math.isinf(reference):
            with pytest.raises(NoPathError):
                plan(occupancy, start, goal, **options)  # type: ignore[arg-type]
            continue
        result = plan(occupancy, start, goal, **options)  # type: ignore[arg-type]
        check_valid(result, classes, start, goal, corner_cutting)
        if optimal:
            assert objective(result) == pytest.approx(reference, rel=1e-9), (
                f"{planner} not optimal\n{render_ascii(classes, result.cells)}"
            )
        else:
            # In-zone walking is minimal for every planner: it is a lexicographic first key.
            least_zone = layered_reference(classes, start, goal, corner_cutting, 0.0, 1.0)
            assert result.zone_cost == pytest.approx(least_zone, abs=1e-9), render_ascii(
                classes, result.cells
            )


@pytest.mark.parametrize("planner", PLANNERS)
def test_start_in_zone_leaves_it_by_the_shortest_way(planner: str) -> None:
    occupancy, start, goal = parse_map(
        """
        ..........
        ..........
        .S#.......
        ..#.......
        ..#......G
        """
    )
    assert start is not None and goal is not None
    cost_grid = build_cost_grid(occupancy, PlanOptions(safe_distance=1))
    assert cost_grid.classes[start] == ZONE
    result = plan(occupancy, start, goal, planner=planner, safe_distance=1)
    check_valid(result, cost_grid.classes, start, goal, False)
    # One step to the free column 0 leaves the zone; nothing shorter exists.
    assert result.zone_cost == pytest.approx(1.0)
    assert cost_grid.classes[tuple(result.cells[1])] != ZONE or len(result.cells) == 2


@pytest.mark.parametrize("planner", PLANNERS)
def test_goal_in_zone_is_reached_with_the_least_zone_walking(planner: str) -> None:
    occupancy, start, goal = parse_map(
        """
        S.........
        ..........
        ..........
        .......#G.
        ..........
        """
    )
    assert start is not None and goal is not None
    cost_grid = build_cost_grid(occupancy, PlanOptions(safe_distance=1))
    result = plan(occupancy, start, goal, planner=planner, safe_distance=1)
    check_valid(result, cost_grid.classes, start, goal, False)
    # The wall's zone covers rows 2..4, columns 6..8: one step from column 9 reaches the goal.
    least = layered_reference(cost_grid.classes, start, goal, False, 0.0, 1.0)
    assert result.zone_cost == pytest.approx(least)
    assert least == pytest.approx(1.0)


def test_lab_planner_stays_strict_where_plan_reaches_a_goal_beside_a_wall() -> None:
    from dronenav.planning import AStarPlanner

    grid = np.zeros((10, 10))
    grid[5, 5] = 100
    assert AStarPlanner(safe_distance=1).plan(grid, [1, 1], [5, 6]) is None
    assert plan(grid.astype(np.int8), (1, 1), (5, 6), safe_distance=1).cells[-1].tolist() == [5, 6]


@pytest.mark.parametrize("planner", PLANNERS)
def test_start_equal_to_goal_is_a_one_cell_path(planner: str) -> None:
    result = plan(np.zeros((3, 3), dtype=np.int8), (1, 1), (1, 1), planner=planner)
    assert result.cells.tolist() == [[1, 1]]
    assert result.cost == 0.0


@pytest.mark.parametrize("planner", PLANNERS)
def test_end_points_on_obstacles_are_refused_with_the_reason(planner: str) -> None:
    occupancy, _, _ = parse_map("....\n.#?.\n....")
    with pytest.raises(StartOccupiedError, match=r"start \(i=1, j=1\).*occupied \(100\)"):
        plan(occupancy, (1, 1), (0, 0), planner=planner, safe_distance=0)
    with pytest.raises(GoalOccupiedError, match=r"goal \(i=1, j=1\).*occupied \(100\)"):
        plan(occupancy, (0, 0), (1, 1), planner=planner, safe_distance=0)
    with pytest.raises(GoalOccupiedError, match=r"unknown \(-1\)"):
        plan(occupancy, (0, 0), (1, 2), planner=planner, safe_distance=0)
    # Unknown cells count as free on request.
    result = plan(occupancy, (0, 0), (1, 2), planner=planner, safe_distance=0, unknown="free")
    assert result.cells[-1].tolist() == [1, 2]


@pytest.mark.parametrize(
    ("start", "error", "words"),
    [
        ((3, 0), OutOfMapError, "outside the map of 3 rows x 4 columns"),
        ((0, -1), OutOfMapError, "outside"),
        ((0.0, 1), InvalidPositionError, "integers"),
        ((True, 1), InvalidPositionError, "integers"),
        ((0, 1, 2), InvalidPositionError, "exactly 2"),
        ("01", InvalidPositionError, "pair"),
        (None, InvalidPositionError, "pair"),
    ],
)
def test_bad_positions_are_named(start: object, error: type[Exception], words: str) -> None:
    with pytest.raises(error, match=words):
        plan(np.zeros((3, 4), dtype=np.int8), start, (0, 0))


@pytest.mark.parametrize(
    ("options", "words"),
    [
        ({"safe_distance": -1}, r"safe_distance must lie in \[0, 1000\] cells, got -1"),
        ({"safe_distance": 1.5}, "integer number of cells"),
        ({"inflation": "hexagon"}, "inflation must be one of 'square', 'circle'"),
        ({"unknown": "maybe"}, "unknown must be one of 'obstacle', 'free'"),
        ({"occupied_threshold": 0}, "occupied_threshold must be an integer in 1..100"),
        ({"corner_cutting": "yes"}, "corner_cutting must be True or False"),
    ],
)
def test_bad_options_are_named(options: dict[str, object], words: str) -> None:
    with pytest.raises(InvalidOptionError, match=words):
        plan(np.zeros((3, 3), dtype=np.int8), (0, 0), (2, 2), **options)  # type: ignore[arg-type]


def test_unknown_planner_lists_the_registered_ones() -> None:
    with pytest.raises(UnknownPlannerError) as caught:
        plan(np.zeros((3, 3), dtype=np.int8), (0, 0), (2, 2), planner="rrt")
    for name in PLANNERS:
        assert name in str(caught.value)


@pytest.mark.parametrize(
    ("grid", "words"),
    [
        (np.zeros(5, dtype=np.int8), "must be 2-D"),
        (np.zeros((0, 3), dtype=np.int8), "empty"),
        (np.array([[0, 101]]), r"got 101 at cell \(i=0, j=1\)"),
        (np.array([[0, -2]]), "got -2"),
        (np.array([[0.5, 0]]), "fractional"),
        (np.array([["a", "b"]]), "integers"),
    ],
)
def test_bad_maps_are_named(grid: np.ndarray, words: str) -> None:
    with pytest.raises(PlanningError, match=words):
        plan(grid, (0, 0), (0, 0))


def test_errors_are_value_errors_and_dronenav_errors() -> None:
    from dronenav.errors import DronenavError

    for error in (StartOccupiedError, GoalOccupiedError, NoPathError, OutOfMapError):
        assert issubclass(error, PlanningError)
        assert issubclass(error, ValueError)
        assert issubclass(error, DronenavError)


def test_occupied_threshold_decides_obstacles() -> None:
    grid = np.zeros((3, 3), dtype=np.int8)
    grid[:, 1] = 50
    with pytest.raises(NoPathError):
        plan(grid, (0, 0), (0, 2), safe_distance=0, occupied_threshold=50)
    assert plan(grid, (0, 0), (0, 2), safe_distance=0).cost == pytest.approx(2.0)


@pytest.mark.parametrize("planner", PLANNERS)
def test_recorded_search_is_consistent(planner: str) -> None:
    occupancy, start, goal = parse_map(
        """
        S.......
        .####...
        ....#...
        ....#..G
        """
    )
    assert start is not None and goal is not None
    result = plan(occupancy, start, goal, planner=planner, safe_distance=0, record_search=True)
    assert result.expansion_order is not None and result.open_cells is not None
    assert len(result.expansion_order) == result.expanded > 0
    assert result.expansion_order[0].tolist() == list(start)
    expanded = {tuple(c) for c in result.expansion_order.tolist()}
    assert len(expanded) == len(result.expansion_order), "a cell was expanded twice"
    assert not expanded & {tuple(c) for c in result.open_cells.tolist()}
    plain = plan(occupancy, start, goal, planner=planner, safe_distance=0)
    assert plain.expansion_order is None and plain.open_cells is None
    assert plain.cells.tolist() == result.cells.tolist()


def test_failed_search_keeps_its_record() -> None:
    occupancy, start, goal = parse_map("S.#..\n..#.G\n..#..")
    assert start is not None and goal is not None
    with pytest.raises(NoPathError, match="no path from start") as caught:
        plan(occupancy, start, goal, planner="astar", safe_distance=0, record_search=True)
    failed = caught.value.result
    assert failed is not None and not failed.found
    assert failed.expanded == 6
    assert failed.expansion_order is not None and len(failed.expansion_order) == 6


def test_result_is_frozen_and_read_only() -> None:
    result = plan(np.zeros((4, 4), dtype=np.int8), (0, 0), (3, 3), safe_distance=0)
    with pytest.raises(AttributeError):
        result.cost = 1.0  # type: ignore[misc]
    with pytest.raises(ValueError):
        result.cells[0, 0] = 5
    assert result.as_list() == [[0, 0], [1, 1], [2, 2], [3, 3]]
    assert result.elapsed_s >= 0.0


def test_circle_inflation_keeps_diagonal_corners_open() -> None:
    # Square inflation of radius 2 closes the gap below; a circle (radius 2) leaves it.
    occupancy, start, goal = parse_map(
        """
        S..........
        ...........
        ...........
        ...........
        #####......
        ...........
        ...........
        ..........G
        """
    )
    assert start is not None and goal is not None
    square = plan(occupancy, start, goal, safe_distance=2, inflation="square")
    circle = plan(occupancy, start, goal, safe_distance=2, inflation="circle")
    assert circle.cost < square.cost


@pytest.mark.parametrize("corner_cutting", [False, True], ids=["no-corner-cut", "corner-cut"])
def test_recording_jps_kernel_is_optimal_too(corner_cutting: bool) -> None:
    # With record_search the jps planner runs its own kernel instead of grid_path.
    rng = np.random.default_rng(77 + corner_cutting)
    for _ in range(60):
        occupancy, start, goal = random_problem(rng, 0)
        classes = build_cost_grid(occupancy, PlanOptions(safe_distance=0)).classes
        reference = layered_reference(classes, start, goal, corner_cutting)
        options = {"safe_distance": 0, "corner_cutting": corner_cutting, "record_search": True}
        if math.isinf(reference):
            with pytest.raises(NoPathError):
                plan(occupancy, start, goal, planner="jps", **options)  # type: ignore[arg-type]
            continue
        result = plan(occupancy, start, goal, planner="jps", **options)  # type: ignore[arg-type]
        check_valid(result, classes, start, goal, corner_cutting)
        assert result.cost == pytest.approx(reference, rel=1e-9)
        assert result.expansion_order is not None


def test_concurrent_queries_do_not_share_state() -> None:
    # Every query owns its search arrays (and the kernels release the GIL): plans made at the
    # same time in threads equal the same plans made one after the other.
    from concurrent.futures import ThreadPoolExecutor

    rng = np.random.default_rng(5)
    problems = [random_problem(rng, 1) for _ in range(24)]

    def solve(k: int) -> list[list[int]] | None:
        occupancy, start, goal = problems[k]
        name = PLANNERS[k % len(PLANNERS)]
        try:
            return plan(occupancy, start, goal, planner=name, safe_distance=1).as_list()
        except NoPathError:
            return None

    alone = [solve(k) for k in range(len(problems))]
    with ThreadPoolExecutor(max_workers=4) as pool:
        together = list(pool.map(solve, range(len(problems))))
    assert together == alone


@pytest.mark.parametrize("planner", PLANNERS)
def test_very_long_corridor(planner: str) -> None:
    from tests.planning.test_lab import serpentine

    occupancy = serpentine(400)
    cost_grid = build_cost_grid(occupancy, PlanOptions(safe_distance=1))
    start, goal = (1, 1), (397, 1)
    result = plan(occupancy, start, goal, planner=planner, safe_distance=1)
    check_valid(result, cost_grid.classes, start, goal, False)
    # 99 lanes of 396 cells (398 wide, minus the two turning columns) and the turns.
    assert result.cost > 99 * 390


def test_astar_walks_straight_on_open_ground() -> None:
    # Exact lengths make the plateau of equal f real ties, broken toward the goal: the search
    # expands about one cell per path cell instead of a wedge of the map.
    result = plan(np.zeros((300, 300), dtype=np.int8), (0, 0), (250, 299), planner="astar")
    assert result.cost == pytest.approx(49 + 250 * SQ2)
    assert result.expanded <= 2 * len(result.cells)
    dijkstra = plan(np.zeros((300, 300), dtype=np.int8), (0, 0), (250, 299), planner="dijkstra")
    assert dijkstra.cost == pytest.approx(result.cost)
    assert dijkstra.expanded > 50 * result.expanded


def test_ragged_grids_are_named_errors() -> None:
    from dronenav.planning import AStarPlanner, InvalidMapError, inflate_obstacles

    with pytest.raises(InvalidMapError, match="not a rectangular array"):
        plan([[0, 0], [0]], (0, 0), (0, 1))
    with pytest.raises(InvalidMapError, match="not a rectangular"):
        inflate_obstacles([[True], [False, True]], 1)  # type: ignore[list-item]
    with pytest.raises(AssertionError, match="map_data is not a rectangular 2-D array"):
        AStarPlanner().plan([[0, 0], [0]], [0, 0], [0, 1])  # type: ignore[arg-type]
