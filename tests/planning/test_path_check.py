"""Every rule a returned path must keep, each named precisely when broken."""

from __future__ import annotations

import numpy as np
import pytest

from dronenav.planning import PlanOptions, build_cost_grid
from dronenav.planning.errors import InvalidPathError
from dronenav.planning.lab_shape import check_lab_path, lab_path_array
from dronenav.planning.path_check import as_path_array, check_path

# 6 rows (y) x 8 columns (x): a wall at x = 4 for y = 0..3; safe distance 1.
OCCUPANCY = np.zeros((6, 8), dtype=np.int8)
OCCUPANCY[0:4, 4] = 100
CLASSES = build_cost_grid(OCCUPANCY, PlanOptions(safe_distance=1)).classes
OVER = [[0, 0], [1, 1], [2, 2], [2, 3], [2, 4], [3, 5], [4, 5], [5, 5], [6, 4], [7, 3]]
OVER += [[7, 2], [7, 1], [7, 0]]


def lab(path: object, start: list[int] | None = None, goal: list[int] | None = None) -> None:
    cells = lab_path_array(path)
    assert cells is not None
    check_lab_path(CLASSES, cells, start or [0, 0], goal or [7, 0])


def test_a_good_path_passes_and_zone_cells_at_the_ends_are_allowed() -> None:
    lab(OVER)
    # Start and goal beside the wall (in the zone): the ends may be in it, nothing between.
    lab(
        [[3, 0], [2, 1], [2, 2], [2, 3], [2, 4], [3, 5], [4, 5], [5, 5], [6, 4], [5, 3]],
        start=[3, 0],
        goal=[5, 3],
    )
    lab([[0, 0]], goal=[0, 0])


@pytest.mark.parametrize(
    ("path", "message"),
    [
        ([[0, 0], [2, 0]], "the path ends at [2, 0], not at the goal [7, 0]"),
        ([[1, 0], *OVER[1:]], "the path starts at [1, 0], not at the drone's cell [0, 0]"),
        (
            [OVER[0], [9, 0], *OVER[1:]],
            "cell [9, 0] is off the map (path index 1; x must be in 0..7 and y in 0..5)",
        ),
        (
            [*OVER[:6], [4, 4], *OVER[7:]],
            "cell [4, 4] is inside the safe distance of an obstacle (path index 6); a path may "
            "be there only while leaving the start or reaching the goal",
        ),
        ([*OVER[:7], [4, 3], *OVER[8:]], "cell [4, 3] is an obstacle (path index 7)"),
        ([*OVER[:8], *OVER[9:]], "step 7 -> 8 jumps from [5, 5] to [7, 3]"),
        ([*OVER[:3], OVER[2], *OVER[3:]], "step 2 -> 3 stays on [2, 2] (a repeated cell)"),
    ],
)
def test_each_broken_rule_is_named(path: list[list[int]], message: str) -> None:
    with pytest.raises(InvalidPathError) as caught:
        lab(path)
    assert str(caught.value) == message


@pytest.mark.parametrize(
    ("value", "message"),
    [
        (
            {"a": 1},
            "plan returned dict {'a': 1}, not a list of [x, y] cells (or None when there is no path)",
        ),
        (
            "path",
            "plan returned str 'path', not a list of [x, y] cells (or None when there is no path)",
        ),
        ([[0, 0], [1.5, 0]], "cell 1 of the path is [1.5, 0]: x and y must be ints"),
        (
            [[0, 0], [1, 1, 1]],
            "cell 1 of the path is [1, 1, 1]: an [x, y] cell has 2 values, not 3",
        ),
        ([[0, 0], 7], "cell 1 of the path is 7, not an [x, y] list"),
        ([[0, 0], [True, 0]], "cell 1 of the path is [True, 0]: x and y must be ints"),
        ([], "plan returned an empty list; it returns None when there is no path"),
        (
            np.zeros((3, 2)),
            "plan returned an array of shape (3, 2) and dtype float64, not a list of [x, y] cells of ints (or None)",
        ),
    ],
)
def test_what_is_not_a_list_of_cells_is_named(value: object, message: str) -> None:
    with pytest.raises(InvalidPathError) as caught:
        lab_path_array(value)
    assert str(caught.value) == message


def test_lab_path_array_takes_lists_tuples_and_int_arrays() -> None:
    assert lab_path_array(None) is None
    expected = [[0, 0], [1, 1]]
    for value in (
        [[0, 0], [1, 1]],
        ((0, 0), (1, 1)),
        np.array(expected),
        [np.int32(0), 0] and [[np.int64(0), 0], [1, 1]],
    ):
        cells = lab_path_array(value)
        assert cells is not None and cells.tolist() == expected and cells.dtype == np.int64


def test_dronenav_cells_are_named_by_i_and_j_and_any_angle_segments_by_sight() -> None:
    # (i, j) = (row = y, column = x)
    with pytest.raises(InvalidPathError, match=r"cell \(i=3, j=4\) is an obstacle"):
        check_path(CLASSES, np.array([[0, 0], [1, 1], [2, 2], [3, 3], [3, 4]]), (0, 0), (3, 4))
    straight = np.array([[0, 0], [5, 2], [5, 6], [0, 7]])
    check_path(CLASSES, straight, (0, 0), (0, 7), any_angle=True)
    through = np.array([[0, 0], [0, 7]])
    with pytest.raises(
        InvalidPathError,
        match=r"segment 0 -> 1 from \(i=0, j=0\) to \(i=0, j=7\) crosses an obstacle",
    ):
        check_path(CLASSES, through, (0, 0), (0, 7), any_angle=True)
    with pytest.raises(InvalidPathError, match="the path is empty"):
        check_path(CLASSES, np.empty((0, 2), np.int64), (0, 0), (0, 7))
    with pytest.raises(InvalidPathError, match=r"shape \(3,\) and dtype int64"):
        as_path_array(np.array([1, 2, 3]))
