"""The ``theta_star`` planner: Theta*, any-angle paths on the inflated grid.

Theta* (Nash, Daniel, Koenig and Felner, 2007) is A* in which a cell may take its parent's
parent as its own parent when the straight segment between them has line of sight, so paths
are chains of straight segments at any angle rather than 8-connected steps; lazy, and
8-connected inside the zone. The search, in plain Python and in C, is
:mod:`dronenav.planning._kernels.theta_star`.
"""

from __future__ import annotations

from typing import ClassVar

from dronenav.planning._kernels.theta_star import theta_star_search
from dronenav.planning.planners.base import Planner, SearchProblem, outcome_from_kernel
from dronenav.planning.planners.registry import register_planner
from dronenav.planning.result import SearchOutcome


@register_planner
class ThetaStar(Planner):
    """Theta*: any-angle A* with line-of-sight shortcuts through free cells."""

    name: ClassVar[str] = "theta_star"
    optimal: ClassVar[bool] = False
    any_angle: ClassVar[bool] = True
    summary: ClassVar[str] = "Theta*: any-angle paths, straight segments with line of sight."

    def create_plan(self, problem: SearchProblem) -> SearchOutcome:
        """Run the Theta* kernel."""
        path, _, _, expanded, order, open_cells = theta_star_search(
            problem.classes,
            problem.start_index,
            problem.goal_index,
            problem.start_in_zone,
            problem.goal_in_zone,
            problem.corner_cutting,
            problem.record,
        )
        return outcome_from_kernel(problem, path, expanded, order, open_cells)
