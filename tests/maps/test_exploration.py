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


def _frontiers_over_the_whole_grid(occ: np.ndarray, start: tuple[int, int], clearance: int) -> set:
    """The frontier rule applied to every cell of the grid, for comparison."""
    from scipy import ndimage

    reach = reachable_free(occ, start, clearance)
    touching = ndimage.binary_dilation(occ < 0, ndimage.generate_binary_structure(2, 1))
    return {tuple(map(int, c)) for c in np.argwhere(reach & touching)}


def test_frontiers_searched_in_the_known_box_are_those_of_the_whole_grid() -> None:
    rng = np.random.default_rng(7)
    checked = 0
    for trial in range(300):
        rows, cols = (int(v) for v in rng.integers(3, 40, size=2))
        occ = np.full((rows, cols), -1, dtype=np.int8)
        # a known patch (free with some obstacles) somewhere in the unknown
        r0, c0 = int(rng.integers(0, rows)), int(rng.integers(0, cols))
        r1, c1 = r0 + int(rng.integers(1, rows + 1)), c0 + int(rng.integers(1, cols + 1))
        patch = occ[r0:r1, c0:c1]
        patch[...] = np.where(rng.random(patch.shape) < 0.15, 100, 0)
        clearance = int(rng.integers(0, 3))
        if rng.random() < 0.8:  # mostly in the known patch, as a drone is
            start = (int(rng.integers(r0, min(r1, rows))), int(rng.integers(c0, min(c1, cols))))
        else:
            start = (int(rng.integers(-2, rows + 2)), int(rng.integers(-2, cols + 2)))
        got = {tuple(map(int, c)) for c in frontier_cells(occ, start, clearance)}
        assert got == _frontiers_over_the_whole_grid(occ, start, clearance), (trial, start)
        checked += bool(got)
    assert checked > 100  # the comparison saw real frontiers, not only empty answers
    assert len(frontier_cells(np.full((5, 5), -1, dtype=np.int8), (2, 2))) == 0
