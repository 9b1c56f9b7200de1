"""The interface every planner plugin implements, and the problem it is handed.

Like a Nav2 global planner, a plugin is configured once (:meth:`Planner.configure`, with its own
parameters, if any) and then asked for plans (:meth:`Planner.create_plan`). It receives a
prepared :class:`SearchProblem`: the cost grid is built, inflated and validated, the end points
are checked. It returns a :class:`~dronenav.planning.result.SearchOutcome`; timing, costs and
error reporting are done once, by :func:`dronenav.planning.plan`.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass
from typing import ClassVar

import numpy as np
import numpy.typing as npt

from dronenav.planning.errors import InvalidOptionError
from dronenav.planning.result import SearchOutcome


@dataclass(frozen=True, slots=True)
class SearchProblem:
    """A validated query on a cost grid.

    Attributes:
        classes: C-contiguous uint8 grid ``[i, j]`` of FREE (0), ZONE (1), BLOCKED (2).
        start: start cell ``(i, j)``; never BLOCKED.
        goal: goal cell ``(i, j)``; never BLOCKED.
        corner_cutting: whether a diagonal step may pass a non-traversable orthogonal cell.
        start_in_zone: the start is a ZONE cell, so the plan may walk in the zone to leave it.
        goal_in_zone: the goal is a ZONE cell, so the plan may enter the zone to reach it.
        record: keep the expansion order and the final open set.
        safe_distance: the inflation radius the cost grid was built with, in cells (for
            planners that grow obstacles themselves, like the lab's).
        occupancy: the occupancy grid ``[i, j]`` (-1 unknown, 0..100) the cost grid was built
            from, when the caller has it (the lab's planners are handed it as their map).
    """

    classes: npt.NDArray[np.uint8]
    start: tuple[int, int]
    goal: tuple[int, int]
    corner_cutting: bool = False
    start_in_zone: bool = False
    goal_in_zone: bool = False
    record: bool = False
    safe_distance: int = 0
    occupancy: npt.NDArray[np.integer] | None = None

    @property
    def width(self) -> int:
        """Number of columns, in cells."""
        return int(self.classes.shape[1])

    @property
    def start_index(self) -> int:
        """The start as a row-major flat index."""
        return self.start[0] * self.width + self.start[1]

    @property
    def goal_index(self) -> int:
        """The goal as a row-major flat index."""
        return self.goal[0] * self.width + self.goal[1]

    @property
    def needs_zones(self) -> bool:
        """Whether the search must run on the layered graph that leaves/enters the zone."""
        return self.start_in_zone or self.goal_in_zone


class Planner(ABC):
    """A grid planner plugin. Subclasses set the class attributes and implement create_plan.

    Attributes:
        name: registry name (lower case, e.g. ``"astar"``).
        optimal: returns a shortest 8-connected path (the shared tests check it against
            Dijkstra).
        any_angle: returns turning points joined by straight segments instead of grid steps.
        summary: one line for listings and ``--help``.
    """

    name: ClassVar[str]
    optimal: ClassVar[bool]
    any_angle: ClassVar[bool] = False
    summary: ClassVar[str] = ""

    def configure(self, **parameters: object) -> None:
        """Set plugin-specific parameters; the built-in planners take none."""
        if parameters:
            names = ", ".join(sorted(parameters))
            raise InvalidOptionError(f"planner {self.name!r} takes no parameters, got {names}")

    @abstractmethod
    def create_plan(self, problem: SearchProblem) -> SearchOutcome:
        """Search ``problem``; an unreachable goal is an outcome with no cells, not an error."""


def outcome_from_kernel(
    problem: SearchProblem,
    path: npt.NDArray[np.int64],
    expanded: int,
    order: npt.NDArray[np.int64],
    open_cells: npt.NDArray[np.int64],
) -> SearchOutcome:
    """Turn a kernel's flat cell indices into a :class:`SearchOutcome` of ``(i, j)`` rows."""
    width = problem.width

    def rows(flat: npt.NDArray[np.int64]) -> npt.NDArray[np.int64]:
        return np.stack(np.divmod(flat.astype(np.int64), width), axis=1).reshape(-1, 2)

    return SearchOutcome(
        cells=rows(path),
        expanded=int(expanded),
        expansion_order=rows(order) if problem.record else None,
        open_cells=rows(np.unique(open_cells)) if problem.record else None,
    )
