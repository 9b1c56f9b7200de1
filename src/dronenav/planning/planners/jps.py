"""The ``jps`` planner: jump point search, optimal 8-connected paths with few expansions.

Jump point search (Harabor and Grastien, 2011) is A* on a uniform-cost grid that, instead of
pushing every neighbour, runs straight or diagonally until it meets the goal or a cell with a
*forced* neighbour (one that no equally short path could reach without passing that cell);
only those jump points enter the open list. Both corner rules have their own forced-neighbour
tests:

* no corner cutting (a diagonal step needs both orthogonal cells free): a straight run stops
  where a side cell is free but the side cell behind it is not; diagonal runs have no forced
  neighbours of their own;
* corner cutting (only the target of a step must be free): a straight run stops beside a
  blocked side cell whose diagonal successor is free; a diagonal run stops where a cell behind
  it on one side is blocked.

Without zones and without a recorded search, the fast core :func:`dronenav.planning.grid_path`
(the same algorithm over bit-packed rows) does the search; the kernel of
:mod:`dronenav.planning._kernels.recorded_jps` (in plain Python and in C) runs when the
expansion order is wanted. Jumps run on the free cells only (the inflated zone counts as blocked). When the start or the
goal lies in the zone, the layered search that leaves/enters the zone is A*'s, since jumping
assumes every traversable cell has the same rules.
"""

from __future__ import annotations

from typing import ClassVar

import numpy as np

from dronenav.planning._kernels.layered import FREE
from dronenav.planning._kernels.recorded_jps import jump_point_search
from dronenav.planning.grid_path import grid_search
from dronenav.planning.planners.astar import AStar
from dronenav.planning.planners.base import Planner, SearchProblem, outcome_from_kernel
from dronenav.planning.planners.registry import register_planner
from dronenav.planning.result import SearchOutcome


@register_planner
class JumpPointSearch(Planner):
    """Jump point search: optimal like A*, expanding only jump points."""

    name: ClassVar[str] = "jps"
    optimal: ClassVar[bool] = True
    summary: ClassVar[str] = "Jump point search: optimal, expands only jump points."

    def create_plan(self, problem: SearchProblem) -> SearchOutcome:
        """Jump on free cells; fall back to A*'s layered search when an end is in the zone.

        Without zones and without recording, the search is
        :func:`~dronenav.planning.grid_path.grid_search`
        (jump point search over bit-packed rows, the fastest core); recording the search needs
        the recorded kernel, which keeps its expansion order.
        """
        if not problem.needs_zones and not problem.record:
            found = grid_search(
                problem.classes != FREE,
                problem.start,
                problem.goal,
                corner_cutting=problem.corner_cutting,
            )
            cells = found.path if found.path is not None else []
            path = np.asarray(cells, dtype=np.int64).reshape(-1, 2)
            return SearchOutcome(cells=path, expanded=found.expanded)
        if problem.needs_zones:
            return AStar.settings.outcome(problem)
        path, _, expanded, order, open_cells = jump_point_search(
            problem.classes,
            problem.start_index,
            problem.goal_index,
            problem.corner_cutting,
            problem.record,
        )
        return outcome_from_kernel(problem, path, expanded, order, open_cells)
