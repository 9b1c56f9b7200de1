"""The ``astar`` planner: A*, optimal, guided by the distance left to the goal."""

from __future__ import annotations

from typing import ClassVar

from dronenav.planning.planners._best_first import BestFirstPlanner, BestFirstSettings
from dronenav.planning.planners.registry import register_planner


@register_planner
class AStar(BestFirstPlanner):
    """A*: best-first on ``g + h``, ``h`` the octile distance to the goal; optimal.

    The octile distance is the exact path length on an empty 8-connected grid, so it is the
    tightest consistent estimate there. Lengths are kept as exact counts of straight and
    diagonal steps, so equal ``g + h`` are real ties, and ties go to the state nearer the goal:
    on open ground the search then walks straight to the goal (about 2 000 expansions for a
    2 000-cell path on an empty 2000 x 2000 map, instead of half a million).
    (The lab's :class:`~dronenav.planning.AStarPlanner` keeps the Euclidean heuristic and its
    queue's tie-breaking, for exact compatibility.)
    """

    name: ClassVar[str] = "astar"
    optimal: ClassVar[bool] = True
    summary: ClassVar[str] = "A*: g + h with the octile distance to the goal; optimal."

    settings: ClassVar[BestFirstSettings] = BestFirstSettings(
        w_g=1.0, w_h=1.0, reopen=True, octile=True, deep_ties=True
    )
