"""The ``dijkstra`` planner. Dijkstra: uniform-cost search on g alone; optimal, explores the most."""

from __future__ import annotations

from typing import ClassVar

from dronenav.planning.planners._best_first import BestFirstPlanner, BestFirstSettings
from dronenav.planning.planners.registry import register_planner


@register_planner
class Dijkstra(BestFirstPlanner):
    """Dijkstra: uniform-cost search on g alone; optimal, explores the most."""

    name: ClassVar[str] = "dijkstra"
    optimal: ClassVar[bool] = True
    summary: ClassVar[str] = "Dijkstra: uniform-cost search on g alone; optimal, explores the most."

    # No heuristic; exact step counts, so equal lengths tie exactly.
    settings: ClassVar[BestFirstSettings] = BestFirstSettings(w_g=1.0, w_h=0.0, reopen=True)
