"""The ``greedy`` planner. Greedy best-first: ordered by h alone; fast, not optimal."""

from __future__ import annotations

from typing import ClassVar

from dronenav.planning.planners._best_first import BestFirstPlanner, BestFirstSettings
from dronenav.planning.planners.registry import register_planner


@register_planner
class GreedyBestFirst(BestFirstPlanner):
    """Greedy best-first: ordered by h alone; fast, not optimal."""

    name: ClassVar[str] = "greedy"
    optimal: ClassVar[bool] = False
    summary: ClassVar[str] = "Greedy best-first: ordered by h alone; fast, not optimal."

    # Euclidean distance to the goal; a state, once closed, stays closed.
    settings: ClassVar[BestFirstSettings] = BestFirstSettings(w_g=0.0, w_h=1.0, reopen=False)
