"""The errors the planning library raises on purpose.

Every one is a :class:`PlanningError`, which is both a :class:`dronenav.errors.DronenavError`
(the command line prints it as one line) and a :class:`ValueError` (the planner was given a
problem it cannot accept). Each message names the rule that failed and the values involved.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from dronenav.errors import DronenavError

if TYPE_CHECKING:
    from dronenav.planning.result import PlanResult


class PlanningError(DronenavError, ValueError):
    """The base of every planning error: bad input, or a problem without a solution."""


class InvalidMapError(PlanningError):
    """The map is not a 2-D grid of valid cell values."""


class InvalidPositionError(PlanningError):
    """A start or goal is not a pair of integer cell indices."""


class OutOfMapError(PlanningError):
    """A start or goal lies outside the map."""


class StartOccupiedError(PlanningError):
    """The start cell is an obstacle (or unknown, when unknown cells count as obstacles)."""


class GoalOccupiedError(PlanningError):
    """The goal cell is an obstacle (or unknown, when unknown cells count as obstacles)."""


class SameStartGoalError(PlanningError):
    """The lab's planner refuses a goal equal to the start (the new API returns a 1-cell path)."""


class UnknownPlannerError(PlanningError):
    """No planner is registered under the requested name."""


class InvalidOptionError(PlanningError):
    """A planning option (safe distance, inflation shape, threshold, ...) is out of range."""


class NoPathError(PlanningError):
    """The goal cannot be reached from the start.

    ``result`` holds the search that failed (expanded cells, and the expansion order when the
    search was recorded), so that a visualiser can still show how far the search got.
    """

    def __init__(self, message: str, result: PlanResult | None = None) -> None:
        super().__init__(message)
        self.result = result


class InvalidPathError(PlanningError):
    """A planner returned something that is not a flyable path (named precisely); never flown."""


class PlannerSpecError(UnknownPlannerError):
    """A planner named by a file or a module (``my_astar.py:AStarPlanner``) cannot be loaded,
    or its class has neither planner shape."""
