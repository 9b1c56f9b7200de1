"""Planner plugins. Each algorithm is one module; :data:`~.registry.PLANNERS` names them all.

To add a planner: write ``planners/<name>.py`` with a :class:`~.base.Planner` subclass, and add
the class to :data:`~.registry.PLANNERS`.
"""

from dronenav.planning.planners import astar, dijkstra, greedy, jps, theta_star
from dronenav.planning.planners.base import Planner, SearchProblem
from dronenav.planning.planners.registry import (
    PLANNERS,
    get_planner,
    planner_class,
    planner_names,
    planner_table,
)

__all__ = [
    "PLANNERS",
    "Planner",
    "SearchProblem",
    "astar",
    "dijkstra",
    "get_planner",
    "greedy",
    "jps",
    "planner_class",
    "planner_names",
    "planner_table",
    "theta_star",
]
