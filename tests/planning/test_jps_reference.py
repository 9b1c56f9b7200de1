"""The pure-Python jump point search (``_kernels/jps.py``) against the C core: the same paths and
the same expansion counts, on the scenario table, on hypothesis grids and on a seeded grid; and
the fallback onto it where the C core is missing."""

from __future__ import annotations

import importlib
import subprocess
import sys
from types import ModuleType

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from dronenav.planning import PlanOptions, build_cost_grid
from dronenav.planning._kernels import SLOW_WARNING
from dronenav.planning._kernels.jps import ReferenceWorkspace, successor_table
from tests.planning.reference import parse_map
from tests.planning.test_planners import SCENARIOS
from tests.support import require

TABLES = (successor_table(False), successor_table(True))


def compiled_core() -> ModuleType:
    """The C core ``_jps`` (built when the package is installed with a compiler)."""
    try:
        return importlib.import_module("dronenav.planning._kernels._jps")
    except ImportError as e:
        require(False, f"the compiled jps core is not built: {e}")
        raise


def both(blocked: np.ndarray, start: tuple[int, int], goal: tuple[int, int], cut: bool) -> tuple:
    """(C result, reference result) of one search: ``(path, heap_expanded, diagonal)`` each."""
    core = compiled_core().Workspace(*TABLES)
    args = (np.ascontiguousarray(blocked, bool), *start, *goal, cut)
    return core.search(*args), ReferenceWorkspace(*TABLES).search(*args)


@pytest.mark.parametrize(
    ("name", "text", "safe", "cut"), [s[:4] for s in SCENARIOS], ids=[s[0] for s in SCENARIOS]
)
def test_the_reference_matches_the_core_on_the_scenarios(
    name: str, text: str, safe: int, cut: bool
) -> None:
    occupancy, start, goal = parse_map(text)
    assert start is not None and goal is not None
    classes = build_cost_grid(occupancy, PlanOptions(safe_distance=safe)).classes
    for blocked in (occupancy != 0, classes != 0):  # the map as is, and its inflated cells
        blocked = blocked.copy()
        blocked[start] = blocked[goal] = False
        for rule in (cut, not cut):
            c, ref = both(blocked, start, goal, rule)
            assert ref == c, (name, rule)


@st.composite
def problems(draw: st.DrawFn) -> tuple[np.ndarray, tuple[int, int], tuple[int, int], bool]:
    """A small random grid (some cells blocked), a free start and goal, and a corner rule."""
    rows = draw(st.integers(1, 24))
    cols = draw(st.integers(1, 24))
    density = draw(st.sampled_from([0.0, 0.1, 0.25, 0.4]))
    seed = draw(st.integers(0, 2**32 - 1))
    blocked = np.random.default_rng(seed).random((rows, cols)) < density
    start = (draw(st.integers(0, rows - 1)), draw(st.integers(0, cols - 1)))
    goal = (draw(st.integers(0, rows - 1)), draw(st.integers(0, cols - 1)))
    blocked[start] = blocked[goal] = False
    return blocked, start, goal, draw(st.booleans())


@settings(max_examples=300, deadline=None)
@given(problems())
def test_the_reference_matches_the_core_on_random_grids(
    problem: tuple[np.ndarray, tuple[int, int], tuple[int, int], bool],
) -> None:
    blocked, start, goal, cut = problem
    c, ref = both(blocked, start, goal, cut)
    assert ref == c


@pytest.mark.parametrize("cut", [False, True])
def test_the_reference_matches_the_core_on_a_larger_maze(cut: bool) -> None:
    # Long straight jumps across words of 64 cells, both ways, and many reopened nodes.
    rng = np.random.default_rng(1)  # a seed whose maze is connected
    blocked = rng.random((150, 170)) < 0.1
    for k, r in enumerate(range(7, 143, 7)):  # walls with a gap at alternate ends: a serpentine
        blocked[r, :] = True
        gap = slice(160, 170) if k % 2 else slice(0, 10)
        blocked[r - 1 : r + 2, gap] = False
    blocked[0, 0] = blocked[-1, -1] = False
    c, ref = both(blocked, (0, 0), (149, 169), cut)
    assert c[0] is not None and ref == c


@pytest.mark.parametrize(
    ("cut", "expanded"),
    [(False, 10178), (True, 556)],
)
def test_the_reference_alone_finds_the_golden_counts(cut: bool, expanded: int) -> None:
    # The seeded grid of test_grid_path: the counts the C core is pinned to, with no C at all.
    rng = np.random.default_rng(2026)
    blocked = rng.random((200, 300)) < 0.2
    blocked[0, 0] = blocked[-1, -1] = False
    path, heap_expanded, diagonal = ReferenceWorkspace(*TABLES).search(blocked, 0, 0, 199, 299, cut)
    assert path is not None and (path[0], path[-1]) == ((0, 0), (199, 299))
    assert heap_expanded + diagonal == expanded


def test_the_reference_refuses_what_the_core_refuses() -> None:
    ref = ReferenceWorkspace(*TABLES)
    with pytest.raises(ValueError, match="too large to search"):
        ref.search(np.zeros((1, 2**25), bool), 0, 0, 0, 1, False)
    with pytest.raises(ValueError, match="non-empty grid"):
        ref.search(np.zeros((3, 3), bool), 0, 0, 3, 0, False)
    assert ref.search(np.array([[0, 1], [1, 0]], bool), 0, 0, 1, 1, False) == (None, 1, 0)


FALLBACK = """
import sys
sys.modules["dronenav.planning._kernels._jps"] = None  # as if it had never been built
import numpy as np
from dronenav.planning import grid_search, plan
from dronenav.planning._kernels import jps
assert jps.Workspace is jps.ReferenceWorkspace, jps.Workspace
rng = np.random.default_rng(2026)
blocked = rng.random((200, 300)) < 0.2
blocked[0, 0] = blocked[-1, -1] = False
found = grid_search(blocked, (0, 0), (199, 299))
again = grid_search(blocked, (0, 0), (199, 299), corner_cutting=True)
print(found.expanded, again.expanded, len(found.path))
print(len(plan(np.zeros((20, 30), np.int8), (1, 1), (18, 27), planner="jps").cells))
"""


def test_without_the_core_grid_path_runs_on_the_reference_with_one_warning() -> None:
    run = subprocess.run(
        [sys.executable, "-c", FALLBACK], capture_output=True, text=True, timeout=60
    )
    assert run.returncode == 0, run.stderr
    assert run.stderr.splitlines() == [SLOW_WARNING]
    expanded, expanded_cut, _cells = (int(v) for v in run.stdout.split()[:3])
    assert (expanded, expanded_cut) == (10178, 556)


def test_with_the_core_nothing_is_said() -> None:
    compiled_core()
    run = subprocess.run(
        [
            sys.executable,
            "-c",
            FALLBACK.replace("sys.modules[", "dict()[").replace(
                "assert jps.Workspace is", "assert jps.Workspace is not"
            ),
        ],
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert run.returncode == 0, run.stderr
    assert run.stderr == ""
