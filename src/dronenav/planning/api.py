"""``plan``: the planning entry point used by the nodes and the command line.

Everything is on array indices: a grid is indexed ``grid[i, j]`` (row ``i``, column ``j``) and
cells are ``(i, j)`` pairs, so there is no x/y ambiguity here; converting world coordinates
(metres) or ROS map cells to indices is the caller's business (see :mod:`dronenav.maps`).
"""

from __future__ import annotations

import time
from collections.abc import Mapping, Sequence
from numbers import Integral

import numpy as np
import numpy.typing as npt

from dronenav.maps import DEFAULT_OCCUPIED_THRESHOLD
from dronenav.planning.costmap import (
    BLOCKED,
    ZONE,
    CostGrid,
    as_occupancy,
    build_cost_grid,
    inflate_obstacles,
)
from dronenav.planning.defaults import DEFAULT_PLANNER
from dronenav.planning.errors import (
    GoalOccupiedError,
    InvalidPathError,
    InvalidPositionError,
    NoPathError,
    OutOfMapError,
    StartOccupiedError,
)
from dronenav.planning.options import (
    Inflation,
    PlanOptions,
    Unknown,
    parse_inflation,
    parse_unknown,
)
from dronenav.planning.path_check import as_path_array, check_path
from dronenav.planning.planners import Planner, SearchProblem, get_planner
from dronenav.planning.planners.registry import registered_names
from dronenav.planning.result import PlanResult, SearchOutcome, path_length

#: A cell given by a caller: a pair of integer indices ``(i, j)`` (any sequence or array).
CellLike = Sequence[int] | npt.NDArray[np.integer]


def as_cell(position: object, shape: tuple[int, int], name: str) -> tuple[int, int]:
    """Check that ``position`` is a pair of integer indices inside ``shape``; return it.

    Raises:
        InvalidPositionError: not a pair of integers (bools and floats are refused).
        OutOfMapError: outside ``0 <= i < rows``, ``0 <= j < cols``.
    """
    if isinstance(position, str | bytes) or not isinstance(position, Sequence | np.ndarray):
        raise InvalidPositionError(
            f"{name} must be a pair of cell indices (i, j), got {position!r}"
        )
    values = list(position)
    if len(values) != 2:
        raise InvalidPositionError(
            f"{name} must have exactly 2 indices (i, j), got {len(values)}: {position!r}"
        )
    if not all(isinstance(v, Integral) and not isinstance(v, bool | np.bool_) for v in values):
        raise InvalidPositionError(f"{name} indices must be integers, got {position!r}")
    i, j = int(values[0]), int(values[1])
    rows, cols = shape
    if not (0 <= i < rows and 0 <= j < cols):
        raise OutOfMapError(
            f"{name} (i={i}, j={j}) is outside the map of {rows} rows x {cols} columns"
        )
    return i, j


def _occupancy_note(occupancy: npt.ArrayLike | None, cell: tuple[int, int]) -> str:
    if occupancy is None:
        return "an obstacle"
    value = int(np.asarray(occupancy)[cell])
    return "unknown (-1)" if value < 0 else f"occupied ({value})"


def plan_on_cost_grid(
    cost_grid: CostGrid,
    start: CellLike,
    goal: CellLike,
    *,
    planner: str | Planner | object = DEFAULT_PLANNER,
    planner_parameters: Mapping[str, object] | None = None,
    corner_cutting: bool = False,
    record_search: bool = False,
    occupancy: npt.ArrayLike | None = None,
) -> PlanResult:
    """Plan on a prepared :class:`CostGrid` (build it once, plan many times).

    See :func:`plan` for the rules; ``occupancy`` improves the error messages and is what a
    lab-shape planner gets as its map.
    """
    plugin = get_planner(planner, **(planner_parameters or {}))
    problem = prepare_problem(
        cost_grid,
        start,
        goal,
        corner_cutting=corner_cutting,
        record_search=record_search,
        occupancy=occupancy,
    )
    began = time.perf_counter()
    outcome = plugin.create_plan(problem)
    elapsed = time.perf_counter() - began
    if not is_own_planner(plugin):
        outcome = checked_outcome(problem, outcome, plugin)
    return plan_result(problem, outcome, plugin.name, any_angle=plugin.any_angle, elapsed_s=elapsed)


def prepare_problem(
    cost_grid: CostGrid,
    start: CellLike,
    goal: CellLike,
    *,
    corner_cutting: bool = False,
    record_search: bool = False,
    occupancy: npt.ArrayLike | None = None,
) -> SearchProblem:
    """The checked :class:`SearchProblem` of a query on ``cost_grid`` (see :func:`plan` for the
    rules on the end points), as every planner is handed it."""
    options = PlanOptions(corner_cutting=corner_cutting, record_search=record_search)
    classes = cost_grid.classes
    start_cell = as_cell(start, cost_grid.shape, "start")
    goal_cell = as_cell(goal, cost_grid.shape, "goal")
    if classes[start_cell] == BLOCKED:
        raise StartOccupiedError(
            f"start (i={start_cell[0]}, j={start_cell[1]}) is on a cell that is "
            f"{_occupancy_note(occupancy, start_cell)}"
        )
    if classes[goal_cell] == BLOCKED:
        raise GoalOccupiedError(
            f"goal (i={goal_cell[0]}, j={goal_cell[1]}) is on a cell that is "
            f"{_occupancy_note(occupancy, goal_cell)}: no safe plan ends there"
        )
    return SearchProblem(
        classes=np.ascontiguousarray(classes),
        start=start_cell,
        goal=goal_cell,
        corner_cutting=options.corner_cutting,
        start_in_zone=bool(classes[start_cell] == ZONE),
        goal_in_zone=bool(classes[goal_cell] == ZONE),
        record=options.record_search,
        safe_distance=cost_grid.safe_distance,
        occupancy=None if occupancy is None else np.asarray(occupancy),
    )


def plan_result(
    problem: SearchProblem,
    outcome: SearchOutcome,
    planner: str,
    *,
    any_angle: bool = False,
    elapsed_s: float = 0.0,
) -> PlanResult:
    """The :class:`PlanResult` of ``outcome`` (costs computed here, once); an outcome with no
    cells raises :class:`NoPathError` carrying it."""
    classes, cells = problem.classes, outcome.cells
    result = PlanResult(
        cells=cells,
        cost=path_length(cells) if outcome.found else float("inf"),
        zone_cost=_zone_length(classes, cells) if outcome.found else float("inf"),
        expanded=outcome.expanded,
        elapsed_s=elapsed_s,
        planner=planner,
        any_angle=any_angle,
        expansion_order=outcome.expansion_order,
        open_cells=outcome.open_cells,
    )
    if not outcome.found:
        (si, sj), (gi, gj) = problem.start, problem.goal
        raise NoPathError(
            f"no path from start (i={si}, j={sj}) to goal (i={gi}, j={gj}) that keeps "
            f"{problem.safe_distance} cell(s) from obstacles ({planner}, {outcome.expanded} "
            "cells expanded)",
            result,
        )
    return result


def is_own_planner(plugin: Planner) -> bool:
    """Whether ``plugin`` is one of dronenav's own planners (their paths are not re-checked)."""
    return type(plugin).__module__.startswith("dronenav.planning.planners.")


def checked_outcome(problem: SearchProblem, outcome: object, plugin: Planner) -> SearchOutcome:
    """``outcome`` of a planner that is not dronenav's own, when it is a flyable path for
    ``problem`` (:func:`~dronenav.planning.path_check.check_path`); else
    :class:`~dronenav.planning.errors.InvalidPathError` naming the first broken rule."""
    if not isinstance(outcome, SearchOutcome):
        raise InvalidPathError(
            f"planner {plugin.name!r}: create_plan returned {type(outcome).__name__}, "
            "not a SearchOutcome"
        )
    if len(outcome.cells) == 0:
        return outcome
    cells = as_path_array(outcome.cells)
    try:
        check_path(problem.classes, cells, problem.start, problem.goal, any_angle=plugin.any_angle)
    except InvalidPathError as exc:
        raise InvalidPathError(f"planner {plugin.name!r} returned a bad path: {exc}") from None
    return outcome


def _zone_length(classes: npt.NDArray[np.uint8], cells: npt.NDArray[np.int64]) -> float:
    """Length of the steps of a path that start or end in the inflated zone, in cells."""
    if len(cells) < 2:
        return 0.0
    in_zone = classes[cells[:, 0], cells[:, 1]] == ZONE
    touches = in_zone[:-1] | in_zone[1:]
    steps = np.hypot(*np.diff(cells, axis=0).T.astype(np.float64))
    return float(steps[touches].sum())


def plan(
    grid: npt.ArrayLike,
    start: CellLike,
    goal: CellLike,
    *,
    planner: str | Planner | object = DEFAULT_PLANNER,
    planner_parameters: Mapping[str, object] | None = None,
    safe_distance: int = 1,
    inflation: Inflation | str = Inflation.SQUARE,
    corner_cutting: bool = False,
    unknown: Unknown | str = Unknown.OBSTACLE,
    occupied_threshold: int = DEFAULT_OCCUPIED_THRESHOLD,
    record_search: bool = False,
) -> PlanResult:
    """Plan a path on an occupancy grid, keeping a safe distance from obstacles.

    Args:
        grid: 2-D occupancy grid ``grid[i, j]``: ``-1`` unknown, ``0..100`` occupancy. A known
            cell with occupancy ``>= occupied_threshold`` (default 65, map_server's 0.65) is an
            obstacle; unknown cells are obstacles unless ``unknown="free"``.
        start: start cell ``(i, j)`` (row, column), integers.
        goal: goal cell ``(i, j)``.
        planner: a registered planner name (``planner_names()``), ``FILE.py:CLASS``,
            ``MODULE:CLASS`` (a :class:`Planner` subclass or a class of the lab's shape), or
            an instance of either; default :data:`~dronenav.planning.DEFAULT_PLANNER`
            (``jps``: A*'s optimal lengths with jump-point pruning).
        planner_parameters: keyword arguments for the planner's :meth:`Planner.configure`
            (for a lab-shape class: its constructor, besides ``safe_distance``).
        safe_distance: inflation radius around obstacles, in cells.
        inflation: ``"square"`` (Chebyshev) or ``"circle"`` (Euclidean) inflation.
        corner_cutting: ``False``: a diagonal step needs both orthogonal cells traversable;
            ``True``: only the target cell.
        unknown: ``"obstacle"`` or ``"free"`` for unknown (-1) cells.
        occupied_threshold: occupancy from which a known cell is an obstacle (1..100).
        record_search: also return the expansion order and the final open set.

    A start or goal that is free but lies inside the inflated zone is accepted: the plan then
    walks in the zone only to leave the start and to reach the goal, by the shortest way, and
    never through an obstacle. A start or goal on an obstacle is refused.

    Returns:
        The :class:`PlanResult`; ``start == goal`` gives a one-cell path of cost 0.

    Raises:
        InvalidMapError, InvalidPositionError, OutOfMapError, StartOccupiedError,
        GoalOccupiedError, InvalidOptionError, UnknownPlannerError: bad input, named.
        NoPathError: the goal is unreachable; its ``result`` holds the failed search.
    """
    # An unknown name, a class that is no planner or a bad parameter fails before any work.
    plugin = get_planner(planner, **(planner_parameters or {}))
    options = PlanOptions(
        planner=plugin.name,
        safe_distance=safe_distance,
        inflation=parse_inflation(inflation),
        corner_cutting=corner_cutting,
        unknown=parse_unknown(unknown),
        occupied_threshold=occupied_threshold,
        record_search=record_search,
    )
    occupancy = as_occupancy(grid)
    cost_grid = build_cost_grid(occupancy, options)
    return plan_on_cost_grid(
        cost_grid,
        start,
        goal,
        planner=plugin,
        corner_cutting=options.corner_cutting,
        record_search=options.record_search,
        occupancy=occupancy,
    )


def warm_up(planners: Sequence[str] | None = None) -> float:
    """Run the kernels of ``planners`` (default: every planner registered in this process;
    installed packages' planners are not run) once on a tiny map, so that a node's first real
    query finds every module imported and its workspace made. Returns the seconds spent
    (milliseconds: the kernels are compiled when the package is installed).
    """
    began = time.perf_counter()
    grid = np.zeros((6, 6), dtype=np.int8)
    grid[2, 2] = 100
    names = list(planners) if planners is not None else list(registered_names())
    for name in names:
        for record in (False, True):
            # (1, 1) lies in the obstacle's zone: this also compiles the layered search.
            plan(grid, (1, 1), (5, 5), planner=name, safe_distance=1, record_search=record)
            plan(grid, (0, 0), (5, 5), planner=name, safe_distance=1, record_search=record)
    inflate_obstacles(grid >= DEFAULT_OCCUPIED_THRESHOLD, 1, Inflation.CIRCLE)
    return time.perf_counter() - began
