"""Planner plugins. Each algorithm is one module; importing it registers it by name.

To add a planner: write ``planners/<name>.py`` with a :class:`~.base.Planner` subclass
decorated with :func:`~.registry.register_planner`, and import it below.
"""

from dronenav.planning.planners import astar, dijkstra, greedy, jps, theta_star
from dronenav.planning.planners.base import Planner, SearchProblem
from dronenav.planning.planners.registry import (
    get_planner,
    planner_class,
    planner_names,
    register_planner,
)

__all__ = [
    "Planner",
    "SearchProblem",
    "astar",
    "dijkstra",
    "get_planner",
    "greedy",
    "jps",
    "planner_class",
    "planner_names",
    "register_planner",
    "theta_star",
]
