"""grid_path: exact optimality against scipy's Dijkstra, move validity, edge cases, errors."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import dijkstra

from dronenav.planning._kernels.jps import PAD, packed_layout, successor_table
from dronenav.planning.errors import (
    GoalOccupiedError,
    InvalidMapError,
    InvalidPositionError,
    OutOfMapError,
    PlanningError,
    StartOccupiedError,
)
from dronenav.planning.grid_path import GridSearch, grid_path, grid_search
from tests.planning.test_jps_reference import compiled_core

SQRT2 = math.sqrt(2.0)


def grid_graph(blocked: np.ndarray, cut: bool) -> csr_matrix:
    """The 8-connected grid graph (octile weights) under a corner rule, as a CSR matrix."""
    rows, cols = blocked.shape
    free = ~blocked
    src, dst, wts = [], [], []
    for r in range(rows):
        for c in range(cols):
            if not free[r, c]:
                continue
            for dr in (-1, 0, 1):
                for dc in (-1, 0, 1):
                    nr, nc = r + dr, c + dc
                    if (dr, dc) == (0, 0) or not (0 <= nr < rows and 0 <= nc < cols):
                        continue
                    if not free[nr, nc]:
                        continue
                    if dr and dc and not cut and not (free[r, nc] and free[nr, c]):
                        continue
                    src.append(r * cols + c)
                    dst.append(nr * cols + nc)
                    wts.append(SQRT2 if dr and dc else 1.0)
    n = rows * cols
    return csr_matrix((wts, (src, dst)), shape=(n, n))


def check_path(path: list[tuple[int, int]], blocked: np.ndarray, start, goal, cut: bool) -> float:
    """Asserts that ``path`` is a legal move sequence from start to goal; returns its length."""
    assert path[0] == tuple(start) and path[-1] == tuple(goal)
    rows, cols = blocked.shape
    cost = 0.0
    for (r0, c0), (r1, c1) in itertools.pairwise(path):
        assert 0 <= r1 < rows and 0 <= c1 < cols
        assert not blocked[r1, c1], f"path enters blocked cell {(r1, c1)}"
        dr, dc = r1 - r0, c1 - c0
        assert max(abs(dr), abs(dc)) == 1, f"non-adjacent step {(r0, c0)} -> {(r1, c1)}"
        if dr and dc:
            if not cut:
                assert not blocked[r0, c1] and not blocked[r1, c0], f"corner cut at {(r0, c0)}"
            cost += SQRT2
        else:
            cost += 1.0
    assert all(isinstance(v, int) for cell in path for v in cell)
    return cost


def dijkstra_length(blocked: np.ndarray, start, goal, cut: bool) -> float:
    """The shortest path length from start to goal (cells; inf when unreachable)."""
    cols = blocked.shape[1]
    dist = dijkstra(grid_graph(blocked, cut), indices=start[0] * cols + start[1])
    return float(dist[goal[0] * cols + goal[1]])


def compare_with_dijkstra(blocked: np.ndarray, start, goal, cut: bool) -> None:
    best = dijkstra_length(blocked, start, goal, cut)
    path = grid_path(blocked, start, goal, corner_cutting=cut)
    if math.isinf(best):
        assert path is None
        return
    assert path is not None, "a path exists but none was returned"
    assert check_path(path, blocked, start, goal, cut) == pytest.approx(best, abs=1e-9)


@st.composite
def problems(draw: st.DrawFn) -> tuple[np.ndarray, tuple[int, int], tuple[int, int]]:
    rows = draw(st.integers(1, 14))
    cols = draw(st.integers(1, 14))
    density = draw(st.sampled_from([0.0, 0.1, 0.25, 0.4, 0.55]))
    seed = draw(st.integers(0, 2**32 - 1))
    rng = np.random.default_rng(seed)
    blocked = rng.random((rows, cols)) < density
    start = (draw(st.integers(0, rows - 1)), draw(st.integers(0, cols - 1)))
    goal = (draw(st.integers(0, rows - 1)), draw(st.integers(0, cols - 1)))
    blocked[start] = blocked[goal] = False
    return blocked, start, goal


@pytest.mark.slow
@settings(max_examples=400, deadline=None)
@given(problems(), st.booleans())
def test_optimal_against_dijkstra(problem, cut: bool) -> None:
    blocked, start, goal = problem
    compare_with_dijkstra(blocked, start, goal, cut)


@pytest.mark.parametrize("cut", [False, True])
@pytest.mark.parametrize("density", [0.05, 0.2, 0.3, 0.4])
def test_optimal_on_seeded_mid_size_grids(cut: bool, density: float) -> None:
    rng = np.random.default_rng(int(density * 100) + cut)
    for _ in range(25):
        rows, cols = rng.integers(20, 70, size=2)
        blocked = rng.random((rows, cols)) < density
        free = np.argwhere(~blocked)
        start, goal = (tuple(int(v) for v in free[i]) for i in rng.integers(len(free), size=2))
        compare_with_dijkstra(blocked, start, goal, cut)


@pytest.mark.parametrize("cut", [False, True])
@pytest.mark.slow
def test_optimal_in_rooms_and_mazes(cut: bool) -> None:
    """Long walls with doors: many forced neighbours and long straight jumps."""
    rng = np.random.default_rng(7)
    for _ in range(10):
        blocked = np.zeros((90, 130), bool)
        for r in range(10, 90, 17):
            blocked[r, :] = True
            for door in rng.integers(0, 130, size=3):
                blocked[r, door : door + rng.integers(1, 4)] = False
        for c in range(15, 130, 23):
            blocked[:, c] = True
            for door in rng.integers(0, 90, size=3):
                blocked[door : door + rng.integers(1, 4), c] = False
        free = np.argwhere(~blocked)
        for i, j in rng.integers(len(free), size=(5, 2)):
            compare_with_dijkstra(blocked, tuple(free[i]), tuple(free[j]), cut)


def test_straight_and_diagonal_lengths() -> None:
    open_grid = np.zeros((50, 80), bool)
    path = grid_path(open_grid, (0, 0), (49, 79))
    assert path is not None
    assert check_path(path, open_grid, (0, 0), (49, 79), False) == pytest.approx(30 + 49 * SQRT2)
    assert len(path) == 80


def test_corner_rule_changes_the_path() -> None:
    # Two blocked cells touching at a corner: only the cutting rule may squeeze between them.
    blocked = np.array([[0, 1, 1], [1, 0, 1], [1, 1, 0]], dtype=bool)
    assert grid_path(blocked, (0, 0), (2, 2), corner_cutting=True) == [(0, 0), (1, 1), (2, 2)]
    assert grid_path(blocked, (0, 0), (2, 2)) is None


def test_start_equals_goal() -> None:
    blocked = np.zeros((3, 3), bool)
    assert grid_path(blocked, (1, 2), (1, 2)) == [(1, 2)]
    found = grid_search(blocked, (1, 2), (1, 2))
    assert found == GridSearch(path=[(1, 2)], heap_expanded=0, diagonal_expanded=0)
    assert found.stats == {"expanded": 0, "heap_expanded": 0, "diagonal_expanded": 0}


@pytest.mark.parametrize("cut", [False, True])
def test_one_row_and_one_column_grids(cut: bool) -> None:
    row = np.zeros((1, 200), bool)
    assert grid_path(row, (0, 3), (0, 150), corner_cutting=cut) == [(0, c) for c in range(3, 151)]
    assert grid_path(row, (0, 150), (0, 3), corner_cutting=cut) == [
        (0, c) for c in range(150, 2, -1)
    ]
    col = np.zeros((130, 1), bool)
    assert grid_path(col, (129, 0), (0, 0), corner_cutting=cut) == [
        (r, 0) for r in range(129, -1, -1)
    ]
    row[0, 77] = True
    assert grid_path(row, (0, 3), (0, 150), corner_cutting=cut) is None
    assert grid_path(np.zeros((1, 1), bool), (0, 0), (0, 0), corner_cutting=cut) == [(0, 0)]


@pytest.mark.parametrize("cut", [False, True])
def test_unreachable_goal_returns_none_and_counts_the_search(cut: bool) -> None:
    blocked = np.zeros((40, 40), bool)
    blocked[10, :] = True
    assert grid_path(blocked, (0, 0), (39, 39), corner_cutting=cut) is None
    found = grid_search(blocked, (0, 0), (39, 39), corner_cutting=cut)
    assert found.path is None
    # Everything reachable (the 10 rows above the wall) was searched, but no more than that.
    assert 0 < found.expanded <= 400


def test_non_bool_grids() -> None:
    occupancy = np.zeros((6, 6), np.int8)
    occupancy[1:5, 3] = 100
    occupancy[0, 3] = -1  # ROS "unknown" is non-zero, so blocked here
    as_uint8 = occupancy.astype(np.uint8)  # 255 for unknown
    as_uint8[5, 3] = 255
    expected = grid_path(occupancy != 0, (2, 0), (2, 5))
    assert expected is not None
    assert grid_path(occupancy, (2, 0), (2, 5)) == expected
    assert grid_path(as_uint8, (2, 0), (2, 5)) is None
    assert grid_path(occupancy.astype(float).tolist(), (2, 0), (2, 5)) == expected
    assert grid_path(np.asfortranarray(occupancy), (2, 0), (2, 5)) == expected
    # A strided view is read as the cells it shows.
    wide = np.zeros((6, 12), bool)
    wide[:, ::2] = occupancy != 0
    assert grid_path(wide[:, ::2], (2, 0), (2, 5)) == expected


def test_each_search_carries_its_own_counts() -> None:
    blocked = np.zeros((30, 30), bool)
    blocked[5:25, 15] = True
    around = grid_search(blocked, (15, 0), (15, 29))
    assert around.expanded > 0
    assert around.expanded == around.heap_expanded + around.diagonal_expanded
    assert around.path == grid_path(blocked, (15, 0), (15, 29))
    beside = grid_search(blocked, (0, 0), (0, 1))
    assert beside.expanded < around.expanded
    # A result is a value: a later search does not change an earlier one's counts.
    assert around == grid_search(blocked, (15, 0), (15, 29))
    with pytest.raises(AttributeError):
        around.heap_expanded = 0  # type: ignore[misc]
    assert not hasattr(grid_path, "last_stats")


@pytest.mark.parametrize(
    ("grid", "start", "goal", "error", "words"),
    [
        (np.zeros(5, bool), (0, 0), (0, 1), InvalidMapError, "2-D"),
        (np.zeros((2, 2, 2), bool), (0, 0), (0, 1), InvalidMapError, "2-D"),
        (np.zeros((0, 4), bool), (0, 0), (0, 1), InvalidMapError, "at least one cell"),
        (np.array([["a", "b"]]), (0, 0), (0, 1), InvalidMapError, "dtype"),
        (np.array([[0.0, np.nan]]), (0, 0), (0, 1), InvalidMapError, "NaN"),
        ([[0, 0], [0]], (0, 0), (0, 1), InvalidMapError, "rectangular"),
        (np.zeros((3, 3), bool), (0, 3), (0, 1), OutOfMapError, "start (0, 3) is outside"),
        (np.zeros((3, 3), bool), (0, 0), (-1, 1), OutOfMapError, "goal (-1, 1) is outside"),
        (np.eye(3, dtype=bool), (0, 0), (0, 1), StartOccupiedError, "start (0, 0)"),
        (np.eye(3, dtype=bool), (0, 1), (2, 2), GoalOccupiedError, "goal (2, 2)"),
        (np.zeros((3, 3), bool), (0.5, 0), (0, 1), InvalidPositionError, "integers"),
        (np.zeros((3, 3), bool), (0, 0, 0), (0, 1), InvalidPositionError, "pair"),
        (np.zeros((3, 3), bool), 7, (0, 1), InvalidPositionError, "pair"),
        (np.zeros((3, 3), bool), (True, 0), (0, 1), InvalidPositionError, "integers"),
    ],
)
def test_invalid_input_raises_a_planning_error(grid, start, goal, error, words) -> None:
    with pytest.raises(error, match=words.replace("(", r"\(").replace(")", r"\)")):
        grid_path(grid, start, goal)
    assert issubclass(error, PlanningError) and issubclass(error, ValueError)


def test_numpy_integer_positions_are_accepted() -> None:
    blocked = np.zeros((4, 4), bool)
    path = grid_path(blocked, np.array([0, 0]), (np.int64(3), np.int32(3)))
    assert path == [(0, 0), (1, 1), (2, 2), (3, 3)]
    assert all(type(v) is int for cell in path for v in cell)


def test_declares_its_default_rule() -> None:
    # without a corner_cutting argument a diagonal step needs both orthogonal cells free
    pinched = np.array([[0, 1], [1, 0]], dtype=bool)
    assert grid_path(pinched, (0, 0), (1, 1)) is None
    assert grid_path(pinched, (0, 0), (1, 1), corner_cutting=True) == [(0, 0), (1, 1)]
    one_side = np.array([[0, 1], [0, 0]], dtype=bool)
    assert grid_path(one_side, (0, 0), (1, 1)) == [(0, 0), (1, 0), (1, 1)]
    assert grid_path(one_side, (0, 0), (1, 1), corner_cutting=True) == [(0, 0), (1, 1)]


def test_workspace_is_reused_across_grid_sizes_and_stamp_wraps() -> None:
    import importlib

    compiled_core()  # the stamps are the C core's

    module = importlib.import_module("dronenav.planning.grid_path")
    rng = np.random.default_rng(3)
    big = rng.random((120, 90)) < 0.2
    small = rng.random((9, 13)) < 0.2
    big[0, 0] = big[-1, -1] = small[0, 0] = small[-1, -1] = False
    for blocked in (big, small, big):
        compare_with_dijkstra(blocked, (0, 0), (blocked.shape[0] - 1, blocked.shape[1] - 1), False)
    core = module._WORKSPACE.core
    core.stamp = 2**31 - 2  # the next search would overflow the stamp field: it starts afresh
    compare_with_dijkstra(big, (0, 0), (119, 89), True)
    assert core.stamp == 1


@pytest.mark.parametrize("cut", [False, True])
def test_a_search_that_outgrows_its_open_list_is_run_again_with_more_room(cut: bool) -> None:
    # A three-column zigzag: every turn is a jump point, so the path alone has more jump points
    # than a fresh workspace's first room (one entry per 8 cells, and 256).
    rows = 4001
    blocked = np.zeros((rows, 3), bool)
    for k, r in enumerate(range(1, rows, 2)):
        blocked[r, :] = True
        blocked[r, 0 if k % 2 else 2] = False
    core = compiled_core().Workspace(successor_table(False), successor_table(True))
    path, _, _ = core.search(blocked, 0, 0, rows - 1, 0, cut)
    assert path is not None
    expected = dijkstra_length(blocked, (0, 0), (rows - 1, 0), cut)
    assert check_path(path, blocked, (0, 0), (rows - 1, 0), cut) == pytest.approx(expected)
    assert core.heap_len > rows * 3 // 8 + 256


def test_the_packed_grid_matches_numpy_bit_packing() -> None:
    rng = np.random.default_rng(11)
    for rows, cols in [(1, 1), (3, 70), (64, 64), (65, 129), (200, 7), (8, 8), (5, 24), (9, 200)]:
        blocked = rng.random((rows, cols)) < 0.3
        assert compiled_core().pack(blocked) == reference_pack(blocked), (rows, cols)


def reference_pack(blocked: np.ndarray) -> bytes:
    """The packed layout of _kernels/jps.py, made with numpy, cell by cell."""
    rows, cols = blocked.shape
    w0, w1, base1, total = packed_layout(rows, cols)
    bits = np.ones(total * 64, np.uint8)
    for r in range(rows):
        for c in range(cols):
            bits[((r + 1) * w0 + PAD) * 64 + c] = blocked[r, c]
            bits[(base1 + (c + 1) * w1 + PAD) * 64 + r] = blocked[r, c]
    return np.packbits(bits, bitorder="little").tobytes()


@pytest.mark.slow
def test_threads_search_at_once_each_with_its_own_workspace() -> None:
    # The search runs without the GIL; every thread has its own search memory.
    from concurrent.futures import ThreadPoolExecutor

    rng = np.random.default_rng(21)
    grids = []
    for k in range(8):
        blocked = rng.random((150 + 10 * k, 170)) < 0.25
        blocked[0, 0] = blocked[-1, -1] = False
        grids.append(blocked)
    expected = [grid_path(b, (0, 0), (b.shape[0] - 1, b.shape[1] - 1)) for b in grids]
    with ThreadPoolExecutor(max_workers=4) as pool:
        got = list(
            pool.map(lambda b: grid_path(b, (0, 0), (b.shape[0] - 1, b.shape[1] - 1)), grids * 3)
        )
    assert got == expected * 3


@pytest.mark.parametrize("cut", [False, True])
def test_threads_searching_at_once_each_get_their_own_counts(cut: bool) -> None:
    # Two threads search different grids at the same moment (a barrier lines up every round);
    # each must see its own search's counts, equal to those of the same search run alone.
    import threading

    rng = np.random.default_rng(5)
    grids = []
    for shape, density in (((300, 260), 0.22), ((180, 420), 0.3)):
        blocked = rng.random(shape) < density
        blocked[0, 0] = blocked[-1, -1] = False
        grids.append(blocked)

    def search(b: np.ndarray) -> GridSearch:
        return grid_search(b, (0, 0), (b.shape[0] - 1, b.shape[1] - 1), corner_cutting=cut)

    alone = [search(b) for b in grids]
    assert alone[0].expanded != alone[1].expanded  # so that a mix-up would show
    rounds = 30
    barrier = threading.Barrier(len(grids), timeout=30)
    got: list[list[GridSearch]] = [[] for _ in grids]
    errors: list[BaseException] = []

    def worker(k: int) -> None:
        try:
            for _ in range(rounds):
                barrier.wait()
                got[k].append(search(grids[k]))
        except BaseException as e:  # reported below: a thread's failure must fail the test
            errors.append(e)
            barrier.abort()

    threads = [threading.Thread(target=worker, args=(k,)) for k in range(len(grids))]
    for t in threads:
        t.start()
    for t in threads:
        t.join(timeout=60)
    assert not errors and not any(t.is_alive() for t in threads)
    for k, results in enumerate(got):
        assert len(results) == rounds
        assert all(r == alone[k] for r in results), f"grid {k}: counts from another search"


@pytest.mark.parametrize(
    ("cut", "straight", "diagonal", "expanded"),
    [(False, 188, 155, 10178), (True, 100, 199, 556)],
)
def test_golden_path_and_expansions_on_a_seeded_grid(
    cut: bool, straight: int, diagonal: int, expanded: int
) -> None:
    # The search is deterministic: the same grid gives the same path and the same work. A change
    # here is a change of the algorithm (and should be measured with bench/peerbench_run.py).
    rng = np.random.default_rng(2026)
    blocked = rng.random((200, 300)) < 0.2
    blocked[0, 0] = blocked[-1, -1] = False
    found = grid_search(blocked, (0, 0), (199, 299), corner_cutting=cut)
    path = found.path
    assert path is not None
    steps = list(itertools.pairwise(path))
    diagonals = sum(1 for (r0, c0), (r1, c1) in steps if r0 != r1 and c0 != c1)
    assert (len(steps) - diagonals, diagonals) == (straight, diagonal)
    assert check_path(path, blocked, (0, 0), (199, 299), cut) == pytest.approx(
        straight + diagonal * SQRT2
    )
    assert found.expanded == expanded
    assert path == grid_path(blocked, (0, 0), (199, 299), corner_cutting=cut)


def test_the_core_refuses_a_grid_too_large_for_its_keys() -> None:
    # grid_path says so first (InvalidMapError); the core checks again on its own.
    core = compiled_core().Workspace(successor_table(False), successor_table(True))
    with pytest.raises(ValueError, match="too large to search"):
        core.search(np.zeros((1, 2**25), bool), 0, 0, 0, 1, False)
    huge = np.zeros((2**14, 2**14), bool)  # never touched: its pages stay unmapped
    with pytest.raises(ValueError, match="too large to search"):
        core.search(huge, 0, 0, 1, 1, False)
    with pytest.raises(InvalidMapError, match="too large to search"):
        grid_path(huge, (0, 0), (1, 1))
