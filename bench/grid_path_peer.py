"""``grid_path`` under the peerbench harness's call contract (used by ``peerbench_run.py``).

The harness (``../shared/tools/peerbench/peerbench.py``) calls ``plan(grid, start, goal)``,
reads the declared rule from ``plan.corner_cutting`` and, after each call, the search counts
from ``plan.last_stats``. dronenav's :func:`~dronenav.planning.grid_search` returns its counts
with its result instead; this adapter keeps the latest ones for the harness, which calls its
peers one at a time from one thread.
"""

from __future__ import annotations

from typing import Any

from dronenav.planning import grid_search


class PeerbenchPlanner:
    """:func:`~dronenav.planning.grid_path` that also keeps the last call's counts."""

    corner_cutting = False

    def __init__(self) -> None:
        self.last_stats: dict[str, int] | None = None

    def __call__(
        self, grid: Any, start: Any, goal: Any, *, corner_cutting: bool = False
    ) -> list[tuple[int, int]] | None:
        found = grid_search(grid, start, goal, corner_cutting=corner_cutting)
        self.last_stats = found.stats
        return found.path


#: The peer named by ``peerbench_run.py`` (``grid_path_peer.py:grid_path``).
grid_path = PeerbenchPlanner()
