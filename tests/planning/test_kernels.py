"""The compiled kernels against their plain-Python references: same paths, same lengths (to the
bit), same expansion counts and orders, on the scenario table and on generated grids."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy import ndimage

from dronenav.planning._kernels import best_first, inflate, recorded_jps, shortcut, theta_star
from dronenav.planning._kernels.layered import BLOCKED, FREE, ZONE
from dronenav.planning.costmap import build_cost_grid
from dronenav.planning.options import PlanOptions
from tests.planning.reference import parse_map
from tests.planning.test_planners import SCENARIOS
from tests.support import require

COMPILED = all(m.COMPILED for m in (best_first, theta_star, recorded_jps, inflate, shortcut))

# The best-first settings of astar, dijkstra, greedy and the lab's A*:
# (w_g, w_h, reopen, octile, deep_ties, exact).
BEST_FIRST = {
    "astar": (1.0, 1.0, True, True, True, True),
    "dijkstra": (1.0, 0.0, True, False, False, True),
    "greedy": (0.0, 1.0, False, False, False, True),
    "lab": (1.0, 1.0, True, False, False, False),
}


@pytest.fixture(autouse=True)
def _compiled() -> None:
    require(COMPILED, "the compiled kernels (pip install -e . builds them)")


def same(compiled: tuple, reference: tuple) -> None:
    """Two kernel returns agree: arrays element by element (the open cells as a set, the
    heaps differ), floats exactly."""
    *head, left_open = compiled
    *ref_head, ref_open = reference
    for a, b in zip(head, ref_head, strict=True):
        if isinstance(b, np.ndarray):
            np.testing.assert_array_equal(np.asarray(a), b)
        else:
            assert a == b
    assert sorted(np.asarray(left_open).tolist()) == sorted(ref_open.tolist())


def every_kernel(classes: np.ndarray, start: int, goal: int, cut: bool, record: bool) -> None:
    zone = classes.ravel()[[start, goal]] == ZONE
    sz, gz = bool(zone[0]), bool(zone[1])
    for weights in BEST_FIRST.values():
        w_g, w_h, reopen, octile, deep, exact = weights
        args = (classes, start, goal, sz, gz, cut, w_g, w_h, reopen, record, octile, deep, exact)
        same(
            best_first.compiled_best_first_search(*args),
            best_first.reference_best_first_search(*args),
        )
    args_t = (classes, start, goal, sz, gz, cut, record)
    same(
        theta_star.compiled_theta_star_search(*args_t),
        theta_star.reference_theta_star_search(*args_t),
    )
    if not (sz or gz):
        args_j = (classes, start, goal, cut, record)
        same(
            recorded_jps.compiled_jump_point_search(*args_j),
            recorded_jps.reference_jump_point_search(*args_j),
        )


@pytest.mark.parametrize("cut", [False, True], ids=["no-corner-cut", "corner-cut"])
@pytest.mark.parametrize(
    ("text", "safe"), [(s[1], s[2]) for s in SCENARIOS], ids=[s[0] for s in SCENARIOS]
)
def test_scenarios(text: str, safe: int, cut: bool) -> None:
    occupancy, start, goal = parse_map(text)
    assert start is not None and goal is not None
    classes = build_cost_grid(occupancy, PlanOptions(safe_distance=safe)).classes
    if BLOCKED in (classes[start], classes[goal]):
        return  # refused before any search
    width = classes.shape[1]
    for record in (False, True):
        every_kernel(classes, start[0] * width + start[1], goal[0] * width + goal[1], cut, record)


@st.composite
def problems(draw: st.DrawFn) -> tuple[np.ndarray, int, int, bool]:
    """A grid of classes (free, zone, blocked) with a start and a goal that are not blocked."""
    height = draw(st.integers(1, 14))
    width = draw(st.integers(2, 14))
    weights = draw(st.sampled_from([(8, 1, 1), (4, 2, 2), (2, 1, 2), (1, 1, 1)]))
    cells = draw(
        st.lists(
            st.sampled_from([FREE] * weights[0] + [ZONE] * weights[1] + [BLOCKED] * weights[2]),
            min_size=height * width,
            max_size=height * width,
        )
    )
    classes = np.array(cells, dtype=np.uint8).reshape(height, width)
    open_cells = np.flatnonzero(classes.ravel() != BLOCKED)
    if len(open_cells) < 2:
        classes.ravel()[[0, 1]] = FREE
        open_cells = np.flatnonzero(classes.ravel() != BLOCKED)
    start = int(draw(st.sampled_from(open_cells.tolist())))
    goal = int(draw(st.sampled_from(open_cells.tolist())))
    return classes, start, goal, draw(st.booleans())


@settings(max_examples=300, deadline=None)
@given(problems(), st.booleans())
def test_generated_grids(problem: tuple[np.ndarray, int, int, bool], record: bool) -> None:
    classes, start, goal, cut = problem
    every_kernel(classes, start, goal, cut, record)


def test_the_workspace_is_reused_across_sizes_and_stamps() -> None:
    # State from earlier queries (other sizes, other kernels) never leaks into a later one,
    # and the marks are cleared when the stamp wraps.
    rng = np.random.default_rng(3)
    grids = []
    for size in (40, 12, 60, 12, 40):
        classes = np.where(rng.random((size, size)) < 0.2, BLOCKED, FREE).astype(np.uint8)
        classes.ravel()[[0, size * size - 1]] = FREE
        grids.append(classes)
    first = [
        best_first.compiled_best_first_search(
            g, 0, g.size - 1, False, False, False, 1.0, 1.0, True, True, True, True, True
        )
        for g in grids
    ]
    workspace = best_first.thread_workspace()
    workspace.stamp = 2**30 - 3  # the next queries wrap it
    for classes, before in zip(grids, first, strict=True):
        theta_star.compiled_theta_star_search(
            classes, 0, classes.size - 1, False, False, True, True
        )
        again = best_first.compiled_best_first_search(
            classes,
            0,
            classes.size - 1,
            False,
            False,
            False,
            1.0,
            1.0,
            True,
            True,
            True,
            True,
            True,
        )
        same(again, before)
    assert workspace.stamp < 100


def test_a_query_costs_the_work_not_the_map() -> None:
    # A short search on a big map: the compiled kernel reads only the states it reaches, so
    # a second query on a 2000 x 2000 map costs about what it costs on a 200 x 200 one.
    import time

    def best(size: int) -> float:
        classes = np.zeros((size, size), dtype=np.uint8)
        times = []
        for _ in range(5):
            began = time.process_time()  # CPU time: other work on the machine does not count
            best_first.compiled_best_first_search(
                classes,
                0,
                150 * size + 150,
                False,
                False,
                False,
                1.0,
                1.0,
                True,
                False,
                True,
                True,
                True,
            )
            times.append(time.process_time() - began)
        return min(times)

    # (Filling per-query arrays for the 4 million states of the big map takes tens of ms.)
    small, big = best(200), best(2000)
    assert big < 10 * small + 0.005, (small, big)


@settings(max_examples=150, deadline=None)
@given(
    st.integers(1, 30),
    st.integers(1, 30),
    st.integers(0, 2**31),
    st.floats(0.0, 0.4),
    st.integers(0, 6),
    st.booleans(),
)
def test_inflation_matches_its_reference_and_scipy(
    height: int, width: int, seed: int, density: float, radius: int, disc: bool
) -> None:
    blocked = np.random.default_rng(seed).random((height, width)) < density
    compiled = inflate.compiled_inflate_cutoff(blocked, radius, disc)
    reference = inflate.reference_inflate_cutoff(blocked, radius, disc)
    np.testing.assert_array_equal(compiled, reference)
    if blocked.any():
        metric = "euclidean" if disc else "chessboard"
        if disc:
            distance = ndimage.distance_transform_edt(~blocked)
        else:
            distance = ndimage.distance_transform_cdt(~blocked, metric=metric)
        np.testing.assert_array_equal(reference, distance <= radius)
    else:
        assert not reference.any()
    assert compiled.flags.writeable


@settings(max_examples=150, deadline=None)
@given(st.integers(2, 25), st.integers(0, 2**31), st.floats(0.0, 0.3))
def test_shortcut_matches_its_reference(size: int, seed: int, density: float) -> None:
    rng = np.random.default_rng(seed)
    mask = (rng.random((size, size)) < density).astype(np.uint8)
    steps = rng.integers(-1, 2, size=(3 * size, 2))
    path = np.clip(np.cumsum(steps, axis=0), 0, size - 1).astype(np.int64)
    keep = shortcut.compiled_shortcut_keep(mask, path)
    np.testing.assert_array_equal(keep, shortcut.reference_shortcut_keep(mask, path))
    for (i0, j0), (i1, j1) in zip(path[:-1].tolist(), path[1:].tolist(), strict=True):
        assert shortcut.compiled_line_of_sight(mask, i0, j0, i1, j1, 0) == (
            shortcut.reference_line_of_sight(mask, i0, j0, i1, j1, 0)
        )


def test_without_the_compiled_core_the_references_run() -> None:
    # A missing extension (a failed build) leaves every kernel on its reference.
    code = (
        "import sys\n"
        "sys.modules['dronenav.planning._kernels._search'] = None\n"
        "sys.modules['dronenav.planning._kernels._raster'] = None\n"
        "import numpy as np\n"
        "from dronenav.planning._kernels import best_first, inflate, recorded_jps, shortcut, "
        "theta_star\n"
        "from dronenav.planning import plan\n"
        "assert not any(m.COMPILED for m in (best_first, inflate, recorded_jps, shortcut, "
        "theta_star))\n"
        "assert best_first.best_first_search is best_first.reference_best_first_search\n"
        "grid = np.zeros((30, 30), dtype=np.int8); grid[10, 2:28] = 100\n"
        "for name in ('astar', 'dijkstra', 'greedy', 'theta_star', 'jps'):\n"
        "    r = plan(grid, (0, 0), (29, 29), planner=name, record_search=True)\n"
        "    print(name, len(r.cells), r.expanded)\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert out.returncode == 0, out.stderr
    assert len(out.stdout.splitlines()) == 5
