"""Frontiers, coverage and accuracy of a map being discovered."""

from __future__ import annotations

import numpy as np

from dronenav.maps.exploration import frontier_cells, map_accuracy, map_coverage, reachable_free


def grid(rows: list[str]) -> np.ndarray:
    values = {"#": 100, "?": -1, ".": 0}
    return np.array([[values[c] for c in row] for row in rows], dtype=np.int8)


def test_frontiers_are_reachable_known_free_cells_beside_unknown_ones() -> None:
    occ = grid(
        [
            "....#??",
            "....#??",
            "......?",
            "....#??",
        ]
    )
    cells = {tuple(map(int, c)) for c in frontier_cells(occ, (0, 0))}
    assert cells == {(2, 5)}
    # Kept one cell from obstacles, the gap in the wall is closed: no reachable frontier.
    assert len(frontier_cells(occ, (0, 0), clearance=1)) == 0


def test_a_start_beside_a_wall_reaches_what_the_clear_cells_near_it_reach() -> None:
    occ = grid(["#.....?", "#......", "#......"])
    assert len(frontier_cells(occ, (1, 1), clearance=1)) > 0
    assert not reachable_free(occ, (9, 9)).any()  # off the grid


def test_coverage_and_accuracy() -> None:
    truth = grid(["....", "..#.", "...."])
    reach = reachable_free(truth, (0, 0))
    assert reach.sum() == 11
    sensed = grid(["..??", "..#?", "????"])
    assert map_coverage(sensed, reach) == 4 / 11
    assert map_accuracy(sensed, truth) == 1.0
    wrong = grid(["#.??", "..??", "????"])
    assert map_accuracy(wrong, truth) == 3 / 4
