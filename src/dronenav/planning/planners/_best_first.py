"""The best-first planners' common part: ``astar``, ``dijkstra`` and ``greedy`` are one search,
:func:`~dronenav.planning._kernels.best_first.best_first_search`, with their own
:class:`BestFirstSettings`; :class:`BestFirstPlanner` runs it with them. The search itself, in
plain Python and in C, is in :mod:`dronenav.planning._kernels.best_first`.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import numpy as np
import numpy.typing as npt

from dronenav.planning._kernels.best_first import SearchReturn, best_first_search
from dronenav.planning.planners.base import Planner, SearchProblem, outcome_from_kernel
from dronenav.planning.result import SearchOutcome


@dataclass(frozen=True, slots=True)
class BestFirstSettings:
    """How a best-first planner orders its open list (see :func:`~dronenav.planning._kernels.best_first.best_first_search`).

    Attributes:
        w_g: weight of the length so far in the key.
        w_h: weight of the distance estimate to the goal in the key.
        reopen: expand a closed state again when a strictly cheaper way to it turns up.
        octile: the estimate is the octile distance instead of the Euclidean one.
        deep_ties: ties on the key go to the state nearer the goal, not the smaller cell.
        exact: lengths are exact counts of straight and diagonal steps, not float sums.
    """

    w_g: float
    w_h: float
    reopen: bool
    octile: bool = False
    deep_ties: bool = False
    exact: bool = True

    def search(
        self,
        classes: npt.NDArray[np.uint8],
        start: int,
        goal: int,
        *,
        start_zone: bool = False,
        goal_zone: bool = False,
        corner_cutting: bool = False,
        record: bool = False,
    ) -> SearchReturn:
        """Run :func:`best_first_search` with these settings between flat cells."""
        return best_first_search(
            classes,
            start,
            goal,
            start_zone,
            goal_zone,
            corner_cutting,
            self.w_g,
            self.w_h,
            self.reopen,
            record,
            self.octile,
            self.deep_ties,
            self.exact,
        )

    def outcome(self, problem: SearchProblem) -> SearchOutcome:
        """Search ``problem`` with these settings."""
        path, _, _, expanded, order, open_cells = self.search(
            problem.classes,
            problem.start_index,
            problem.goal_index,
            start_zone=problem.start_in_zone,
            goal_zone=problem.goal_in_zone,
            corner_cutting=problem.corner_cutting,
            record=problem.record,
        )
        return outcome_from_kernel(problem, path, expanded, order, open_cells)


class BestFirstPlanner(Planner):
    """A planner that is :func:`best_first_search` with its own :attr:`settings`."""

    settings: ClassVar[BestFirstSettings]

    def create_plan(self, problem: SearchProblem) -> SearchOutcome:
        """Run the best-first kernel with this planner's settings."""
        return self.settings.outcome(problem)
