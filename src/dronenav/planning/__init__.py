"""Path planning on occupancy grids.

* :func:`plan` plans on an occupancy grid indexed ``grid[i, j]`` with any registered planner
  (:func:`planner_names`; :data:`DEFAULT_PLANNER` unless one is named), keeping a safe
  distance from obstacles, and returns a :class:`PlanResult`.
* :func:`grid_search` is the fast exact core on a boolean grid (no inflation, no zones); its
  :class:`GridSearch` carries the path and the search counts. :func:`grid_path` is the path
  alone.
* :class:`AStarPlanner` is the lab's interface (``map_data[x][y]``, ``[x, y]`` lists).
* A planner is named by a registered name, ``FILE.py:CLASS`` or ``MODULE:CLASS``
  (:mod:`~dronenav.planning.planners.spec`); a class of the lab's shape is adapted by
  :mod:`~dronenav.planning.lab_shape`, a returned path checked by
  :mod:`~dronenav.planning.path_check`, and a planner that is the user's code can run in a
  process of its own (:mod:`~dronenav.planning.sandbox`).
* :mod:`~dronenav.planning.costmap` turns occupancy into obstacles, inflation and distances;
  :mod:`~dronenav.planning.simplify` thins paths for flight.
"""

from dronenav.maps import DEFAULT_OCCUPIED_THRESHOLD
from dronenav.planning.api import CellLike, as_cell, plan, plan_on_cost_grid, warm_up
from dronenav.planning.ascii import render_ascii
from dronenav.planning.costmap import (
    BLOCKED,
    FREE,
    ZONE,
    CostGrid,
    build_cost_grid,
    cost_grid_from_blocked,
    inflate_obstacles,
    obstacle_distance,
    occupancy_blocked,
)
from dronenav.planning.defaults import DEFAULT_PLANNER
from dronenav.planning.errors import (
    GoalOccupiedError,
    InvalidMapError,
    InvalidOptionError,
    InvalidPathError,
    InvalidPositionError,
    NoPathError,
    OutOfMapError,
    PlannerSpecError,
    PlanningError,
    SameStartGoalError,
    StartOccupiedError,
    UnknownPlannerError,
)
from dronenav.planning.grid_path import GridSearch, grid_path, grid_search
from dronenav.planning.lab import AStarPlanner
from dronenav.planning.options import (
    SAFE_DISTANCE_RANGE,
    Inflation,
    PlanOptions,
    Unknown,
)
from dronenav.planning.planners import (
    Planner,
    SearchProblem,
    get_planner,
    planner_class,
    planner_names,
    register_planner,
)
from dronenav.planning.result import PlanResult, SearchOutcome, path_length
from dronenav.planning.simplify import drop_collinear, line_of_sight, shortcut_path, simplify_path

__all__ = [
    "BLOCKED",
    "DEFAULT_OCCUPIED_THRESHOLD",
    "DEFAULT_PLANNER",
    "FREE",
    "SAFE_DISTANCE_RANGE",
    "ZONE",
    "AStarPlanner",
    "CellLike",
    "CostGrid",
    "GoalOccupiedError",
    "GridSearch",
    "Inflation",
    "InvalidMapError",
    "InvalidOptionError",
    "InvalidPathError",
    "InvalidPositionError",
    "NoPathError",
    "OutOfMapError",
    "PlanOptions",
    "PlanResult",
    "Planner",
    "PlannerSpecError",
    "PlanningError",
    "SameStartGoalError",
    "SearchOutcome",
    "SearchProblem",
    "StartOccupiedError",
    "Unknown",
    "UnknownPlannerError",
    "as_cell",
    "build_cost_grid",
    "cost_grid_from_blocked",
    "drop_collinear",
    "get_planner",
    "grid_path",
    "grid_search",
    "inflate_obstacles",
    "line_of_sight",
    "obstacle_distance",
    "occupancy_blocked",
    "path_length",
    "plan",
    "plan_on_cost_grid",
    "planner_class",
    "planner_names",
    "register_planner",
    "render_ascii",
    "shortcut_path",
    "simplify_path",
    "warm_up",
]
