"""The lab's cases, the judge of an answer and the picture of a failure (no child process)."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest

from dronenav.labkit import Group, Kind, LabCase, PlannerError, Run, judge, lab_cases, select
from dronenav.labkit.cases import (
    LONG_PATH_CELLS,
    cul_de_sac,
    long_path,
    published_cases,
    random_case,
    validation_cases,
)
from dronenav.labkit.judge import grown_map, path_shape, shortest_path
from dronenav.labkit.picture import draw_lab_map
from dronenav.labkit.starter import starter_text
from dronenav.planning import AStarPlanner, grid_search, path_length
from tests.labkit import planners
from tests.planning.reference import priority_queue_astar


def _case(name: str) -> LabCase:
    return next(c for c in lab_cases(random_count=0) if c.name == name)


def test_the_published_paths_are_the_lab_planners() -> None:
    # The paths the lab's tests expect are those of dronenav's lab planner and of a plain
    # priority-queue A* on the grown map, so a textbook A* can match them.
    for case in published_cases():
        assert case.kind is Kind.EXACT and case.lab_path is not None
        expected = [list(c) for c in case.lab_path]
        assert AStarPlanner(safe_distance=1).plan(*case.inputs()) == expected, case.name
        grown = AStarPlanner().expand_obstacles(case.map_data, 1)
        assert priority_queue_astar(grown, case.drone, case.goal) == expected, case.name
    assert [c.name for c in published_cases()] == [
        "straight_x",
        "straight_y",
        "diagonal",
        "obstacle",
    ]


def test_the_cul_de_sac_needs_backing_out() -> None:
    case = cul_de_sac()
    path = shortest_path(case)
    assert path is not None
    # The greedy direction (+y, towards the goal) runs into the cup's closed side at y = 11:
    # the shortest path first goes the other way, out of the cup's mouth below y = 3.
    assert min(y for _, y in path) <= 2
    assert math.isclose(sum(math.dist(a, b) for a, b in itertools.pairwise(path)), 19 + 6 * 2**0.5)


def test_the_long_path_is_over_ten_thousand_cells() -> None:
    case = long_path()
    path = shortest_path(case)
    assert path is not None and len(path) >= LONG_PATH_CELLS
    assert case.measure and case.long


def test_dronenav_and_the_starter_refuse_every_validation_case() -> None:
    # The starter's validate_data, run as the file dronenav lab init writes.
    namespace: dict[str, object] = {}
    exec(compile(starter_text("my_astar.py"), "my_astar.py", "exec"), namespace)
    starter = namespace["AStarPlanner"](safe_distance=1)  # type: ignore[operator]
    cases = validation_cases()
    assert len(cases) == 12
    for case in cases:
        with pytest.raises(AssertionError):
            AStarPlanner(safe_distance=1).plan(*case.inputs())
        with pytest.raises(AssertionError):
            starter.plan(*case.inputs())  # type: ignore[attr-defined]


def test_random_cases_are_seeded_reachable_and_mostly_not_square() -> None:
    first = [random_case(7, k) for k in range(12)]
    again = [random_case(7, k) for k in range(12)]
    for a, b in zip(first, again, strict=True):
        np.testing.assert_array_equal(a.map_data, b.map_data)
        assert (a.drone, a.goal, a.safe_distance) == (b.drone, b.goal, b.safe_distance)
        assert shortest_path(a) is not None
        assert a.map_data[tuple(a.drone)] == 0 and a.map_data[tuple(a.goal)] == 0
    assert sum(c.map_data.shape[0] != c.map_data.shape[1] for c in first) >= 9
    assert {c.safe_distance for c in first} >= {0, 1}
    other = random_case(8, 0)
    assert other.map_data.shape != first[0].map_data.shape or other.drone != first[0].drone


def test_cases_come_in_the_report_order_and_select_by_name_or_group() -> None:
    cases = lab_cases(seed=0, random_count=3)
    assert [c.group for c in cases][:6] == [Group.PUBLISHED] * 4 + [Group.BACKTRACKING, Group.LONG]
    assert [c.name for c in cases][-3:] == ["random_01", "random_02", "random_03"]
    assert len({c.name for c in cases}) == len(cases)
    assert [c.name for c in select(cases, ["straight"])] == ["straight_x", "straight_y"]
    assert len(list(select(cases, ["input validation"]))) == 12
    assert list(select(cases, [])) == cases


def test_inputs_are_fresh_copies() -> None:
    case = _case("obstacle")
    grid, drone, _ = case.inputs()
    grid[5, 5] = 100
    drone.append(1)
    again = case.inputs()
    assert again[0][5, 5] == 0 and again[1] == [5, 5] and again[0].dtype == np.float64


# The judge, on answers a planner might give to the obstacle case (drone [5, 5], goal [5, 1],
# obstacles at [5, 3] and [4, 3], grown to x 3..6, y 2..4).
LAB = [[5, 5], [6, 5], [7, 4], [7, 3], [7, 2], [6, 1], [5, 1]]


@pytest.mark.parametrize(
    ("cells", "words", "focus"),
    [
        (LAB, None, None),
        (
            [[5, 5], [6, 5], [7, 4], [7, 2], [6, 1], [5, 1]],
            "step 2 -> 3 jumps from [7, 4] to [7, 2]",
            3,
        ),
        (
            [[5, 5], [5, 4], [5, 3], [5, 2], [5, 1]],
            "cell 1 [5, 4] is within the safe distance (1 cell)",
            1,
        ),
        ([[5, 5], [6, 4], [5, 3], [5, 2], [5, 1]], "cell 1 [6, 4] is within the safe distance", 1),
        (
            [[5, 5], [6, 5], [7, 4], [7, 3], [7, 2], [6, 1], [5, 1], [5, 0]],
            "ends at [5, 0], not at the goal [5, 1]",
            7,
        ),
        ([[4, 5], [5, 5]], "starts at [4, 5], not at the drone's position [5, 5]", 0),
        ([[5, 5], [6, 5], [6, 5], *LAB[2:]], "step 1 -> 2 stays on [6, 5]", 2),
        ([[5, 5], [10, 5], [5, 1]], "cell 1 [10, 5] is off the map (x 0..9, y 0..9)", 1),
        (
            [[5, 5], [6, 5], [7, 5], [8, 4], [8, 3], [8, 2], [7, 1], [6, 1], [5, 1]],
            "length 8.828, the lab's path is 6.828 (2.000 longer)",
            None,
        ),
    ],
)
def test_the_judge_names_the_first_broken_rule(
    cells: list[list[int]], words: str | None, focus: int | None
) -> None:
    verdict = judge(_case("obstacle"), Run(returned=True, cells=cells, seconds=0.001))
    if words is None:
        assert verdict.passed, verdict.detail
        return
    assert not verdict.passed
    assert words in verdict.detail
    assert verdict.focus == focus
    assert verdict.expected == LAB


def test_an_obstacle_cell_is_named_as_one() -> None:
    case = _case("obstacle")
    cells = [[5, 5], [5, 4], [5, 3], [5, 2], [5, 1]]
    verdict = judge(
        LabCase(
            "bare", case.group, Kind.SHORTEST, "", case.map_data, [5, 5], [5, 1], safe_distance=0
        ),
        Run(returned=True, cells=cells),
    )
    assert verdict.detail == "cell 2 [5, 3] is an obstacle" and verdict.focus == 2


def test_another_shortest_path_fails_an_exact_case_but_passes_a_shortest_one() -> None:
    # Two ways of equal length round a single obstacle: the lab's test compares whole paths.
    grid = np.zeros((7, 7))
    grid[3, 3] = 100
    lab = AStarPlanner(safe_distance=0).plan(grid, [3, 1], [3, 5])
    assert lab is not None
    mirrored = [[6 - x, y] for x, y in lab]
    assert mirrored != lab
    exact = LabCase(
        "x",
        Group.PUBLISHED,
        Kind.EXACT,
        "",
        grid,
        [3, 1],
        [3, 5],
        0,
        tuple(map(tuple, lab)),  # type: ignore[arg-type]
    )
    verdict = judge(exact, Run(returned=True, cells=mirrored))
    assert not verdict.passed
    assert verdict.detail.startswith("a shortest path, but not the lab's")
    shortest = LabCase("y", Group.RANDOM, Kind.SHORTEST, "", grid, [3, 1], [3, 5], 0)
    assert judge(shortest, Run(returned=True, cells=mirrored)).passed


@pytest.mark.parametrize(
    ("value", "words"),
    [
        ([[5, 5], [4, 5]], ""),
        ([[np.int64(5), 5]], ""),
        ([(5, 5), (4, 5)], "path[0] is (5, 5) (tuple): each cell must be a list [x, y]"),
        ([[5.0, 5]], "path[0] is [5.0, 5] (list)"),
        ([[5, 5, 0]], "path[0] is [5, 5, 0]"),
        ([[True, 5]], "path[0] is [True, 5]"),
        (np.array([[5, 5]]), "a NumPy array of shape (1, 2): the lab's plan returns a list"),
        ("path", "plan returned a str"),
        ({(5, 5)}, "plan returned a set"),
    ],
)
def test_path_shape_is_what_the_labs_assert_equal_accepts(value: object, words: str) -> None:
    cells, problem = path_shape(value)
    if not words:
        assert problem == "" and cells is not None
        assert all(type(v) is int for cell in cells for v in cell)
    else:
        assert cells is None and words in problem
    assert path_shape(None) == (None, "")


def test_the_judge_of_runs_that_did_not_return() -> None:
    case = _case("straight_x")
    error = PlannerError(
        type="KeyError",
        message="(5, 5)",
        summary="KeyError: (5, 5) (my_astar.py, line 42, in plan)",
        traceback="Traceback...",
        where="my_astar.py:42",
        assertion=False,
    )
    assert judge(case, Run(error=error)).detail == (
        "raised KeyError: (5, 5) (my_astar.py, line 42, in plan)"
    )
    assert judge(case, Run(timed_out_s=2.5)).detail == "timed out after 2.5 s"
    assert "ended during the case (exit status 3)" in judge(case, Run(ended="exit status 3")).detail
    assert judge(case, Run(returned=True, cells=None)).detail == (
        "returned None, but there is a path (length 4.000)"
    )
    assert "a str" in judge(case, Run(returned=True, shape_problem="plan returned a str")).detail


def test_the_judge_of_refusals() -> None:
    case = _case("goal_is_drone")
    assertion = PlannerError("AssertionError", "same cell", "", "", "my_astar.py:9", True)
    other = PlannerError("IndexError", "out of range", "", "", "my_astar.py:12", False)
    assert judge(case, Run(error=assertion)).passed
    refused = judge(case, Run(error=other))
    assert not refused.passed
    assert refused.detail == "raised IndexError: out of range, not an AssertionError"
    returned = judge(case, Run(returned=True, cells=[[5, 5]]))
    assert (
        returned.detail == "returned a path of 1 cells instead of refusing with an AssertionError"
    )
    assert judge(case, Run(returned=True)).detail.startswith("returned None instead")
    assert judge(case, Run(timed_out_s=1.0)).detail == "timed out after 1 s"


def test_the_picture_has_x_to_the_right_and_y_up() -> None:
    case = _case("obstacle")
    grown = AStarPlanner().expand_obstacles(case.map_data, 1)
    returned = [[5, 5], [5, 4], [5, 3], [5, 2], [5, 1]]
    text = draw_lab_map(case.map_data, grown, [5, 5], [5, 1], LAB, returned, 1)
    rows = text.splitlines()
    # First row is y = 9, the corner obstacle [9, 9] at its far right.
    assert rows[0] == "9 ........+#"
    grid_rows = {int(r.split()[0]): r.split()[1] for r in rows[:10]}
    assert grid_rows[5][5] == "S" and grid_rows[1][5] == "G"
    assert grid_rows[4][5] == "!"  # the first wrong cell, [5, 4]
    assert grid_rows[3][4] == "#"  # the obstacle [4, 3]; [5, 3] has the returned path on it
    assert grid_rows[3][5] == "r"
    assert grid_rows[5][6] == "e" and grid_rows[4][7] == "e"  # the lab's path only
    assert grid_rows[2][5] == "r"
    assert "map 10 x 10" in rows[-1]


def test_the_picture_of_a_big_map_is_a_window_round_the_first_wrong_cell() -> None:
    case = long_path()
    grown = AStarPlanner().expand_obstacles(case.map_data, 1)
    returned = [[1, 1], [1, 2], [150, 100]]
    text = draw_lab_map(case.map_data, grown, case.drone, case.goal, None, returned, 2)
    rows = text.splitlines()
    assert len(rows) == 32 + 2
    assert all(len(r) == len("115 ") + 64 for r in rows[:32])
    assert "!" in text
    assert "showing x 118..181, y 84..115" in rows[-1]


def _in_process(source: str) -> type:
    namespace: dict[str, object] = {}
    exec(compile(source, "my_astar.py", "exec"), namespace)
    planner_class = namespace["AStarPlanner"]
    assert isinstance(planner_class, type)
    return planner_class


def _answer(planner_class: type, case: LabCase) -> Run:
    value = planner_class(safe_distance=case.safe_distance).plan(*case.inputs())
    cells, problem = path_shape(value)
    return Run(returned=True, cells=cells, shape_problem=problem)


def test_the_random_comparison_catches_an_overestimating_heuristic() -> None:
    # A* with the Manhattan distance as its heuristic overestimates diagonal moves: it finds a
    # path, legal but not always the shortest. The seeded maps are big enough to show it.
    manhattan = planners.source(
        planners.TEXTBOOK.replace(
            "new_cost + math.dist(neighbor, goal)",
            "new_cost + abs(neighbor[0] - goal[0]) + abs(neighbor[1] - goal[1])",
        )
    )
    textbook, greedy = _in_process(planners.source()), _in_process(manhattan)
    cases = [random_case(0, k) for k in range(20)]
    assert all(judge(c, _answer(textbook, c)).passed for c in cases)
    verdicts = [judge(c, _answer(greedy, c)) for c in cases]
    longer = [v for v in verdicts if not v.passed]
    assert len(longer) >= 3, [v.detail for v in verdicts]
    assert all(" longer)" in v.detail and "the shortest is" in v.detail for v in longer)


def test_the_reference_is_the_exact_optimum_under_the_labs_rules() -> None:
    # dronenav's exact core on the grown map (the drone's own cell left free, as the lab's
    # search starts from it; diagonal steps need only their target cell): the same lengths.
    for case in [random_case(3, k) for k in range(15)] + [cul_de_sac(), long_path()]:
        grown = grown_map(case) != 0
        grown[tuple(case.drone)] = False
        exact = grid_search(grown, tuple(case.drone), tuple(case.goal), corner_cutting=True)
        reference = shortest_path(case)
        assert exact.path is not None and reference is not None
        assert math.isclose(path_length(reference), path_length(exact.path), abs_tol=1e-9)
