"""The lab's planner shape, adapted to dronenav: every conversion between the two, in one place.

The lab's planner is a class built as ``Cls(safe_distance=N)`` whose
``plan(map_data, drone_position, goal_position)`` returns a list of ``[x, y]`` cells (start and
goal included) or ``None``. Its node handed it the map as ``map_data[x][y]`` (the map message's
rows transposed, so that the first index is the map's x index), the drone and the goal as the
``[x, y]`` map cells holding their world positions, and flew each returned ``[x, y]`` cell at
its place in the world. dronenav's grids are ``grid[i, j]`` with ``i`` the map's y index (row,
from the bottom) and ``j`` its x index, and its cells are ``(i, j)`` pairs; this module is the
only place where one turns into the other (the transposition, and the world offset through the
map's origin and resolution).

API (pure functions; numpy and :mod:`dronenav.maps` only):

* :func:`lab_map` -- a dronenav grid ``[i, j]`` (occupancy or cost classes) -> the lab's
  ``map_data[x][y]`` (a new int64 array: ``map_data[x][y] == grid[y, x]``).
* :func:`lab_position` -- a dronenav cell ``(i, j)`` -> the lab's ``[x, y]`` list.
* :func:`world_to_lab` -- a world point (metres) on a map -> the lab's ``[x, y]`` cell.
* :func:`lab_path_array` -- what a lab planner returned -> an ``(N, 2)`` int64 array of
  ``[x, y]`` rows, ``None`` for ``None``; anything else is an :class:`InvalidPathError`
  naming what it is.
* :func:`cells_from_lab` -- ``[x, y]`` rows -> dronenav ``(i, j)`` rows.
* :func:`cells_to_lab` -- dronenav ``(i, j)`` rows -> the lab's ``[[x, y], ...]`` lists.
* :func:`lab_to_world` -- ``[x, y]`` cells on a map -> ``(N, 2)`` world metres (cell centres).
* :func:`check_lab_path` -- :func:`dronenav.planning.path_check.check_path` in the lab's
  terms (messages name ``[x, y]`` cells).
* :func:`lab_shape_problem` -- what is missing for a class to have the lab's shape, or None.
* :func:`lab_inputs` -- a :class:`~dronenav.planning.planners.SearchProblem` as the lab's
  ``(map_data, drone_position, goal_position)``.
* :func:`run_lab_planner` -- build the class with ``safe_distance`` and run its ``plan`` on a
  :class:`~dronenav.planning.planners.SearchProblem`; returns the raw value it returned.
* :func:`lab_shape_planner` -- a :class:`~dronenav.planning.planners.Planner` subclass that
  runs a lab-shape class, so that every part of dronenav that takes a planner takes it;
  :func:`lab_instance_planner` does the same for an instance.
"""

from __future__ import annotations

import inspect
from collections.abc import Mapping, Sequence
from numbers import Integral
from typing import Any, ClassVar

import numpy as np
import numpy.typing as npt

from dronenav.maps import cells_to_world, world_to_cell
from dronenav.maps.grid import GridLike
from dronenav.planning.costmap import BLOCKED
from dronenav.planning.errors import InvalidOptionError, InvalidPathError
from dronenav.planning.path_check import check_path, xy_format
from dronenav.planning.planners.base import Planner, SearchProblem
from dronenav.planning.result import SearchOutcome

#: The value an obstacle has in a map made from cost classes (the lab's maps use 100).
LAB_OBSTACLE = 100


def lab_map(grid: npt.ArrayLike) -> npt.NDArray[np.int64]:
    """The lab's ``map_data[x][y]`` of a dronenav grid ``grid[i, j]`` (row = y, column = x).

    The values are kept (occupancy: -1 unknown, 0 free, up to 100 occupied); the result is a new,
    writable, C-ordered int64 array, so a planner that writes into its map changes nothing here.
    """
    return np.ascontiguousarray(np.asarray(grid, dtype=np.int64).T)


def lab_position(cell: Sequence[int]) -> list[int]:
    """The lab's ``[x, y]`` of dronenav cell ``(i, j)``: ``[j, i]``, as Python ints."""
    return [int(cell[1]), int(cell[0])]


def world_to_lab(grid: GridLike, x: float, y: float) -> list[int]:
    """The lab's ``[x, y]`` cell of world point ``(x, y)`` metres on ``grid``: the map cell that
    contains it (``MapError`` when it is off the map or not finite)."""
    x_index, y_index = world_to_cell(grid, x, y)
    return [int(x_index), int(y_index)]


def cells_from_lab(path: npt.NDArray[np.int64]) -> npt.NDArray[np.int64]:
    """``[x, y]`` rows -> dronenav ``(i, j)`` rows (a new C-ordered array)."""
    return np.ascontiguousarray(np.asarray(path, dtype=np.int64).reshape(-1, 2)[:, ::-1])


def cells_to_lab(cells: npt.ArrayLike) -> list[list[int]]:
    """dronenav ``(i, j)`` rows -> the lab's ``[[x, y], ...]`` lists of Python ints."""
    swapped: list[list[int]] = np.asarray(cells, dtype=np.int64).reshape(-1, 2)[:, ::-1].tolist()
    return swapped


def lab_to_world(grid: GridLike, path: npt.ArrayLike) -> npt.NDArray[np.float64]:
    """``[x, y]`` cells of ``grid`` -> ``(N, 2)`` world points in metres, at the cell centres."""
    return cells_to_world(grid, np.asarray(path, dtype=np.int64).reshape(-1, 2))


def _is_int(value: object) -> bool:
    return isinstance(value, Integral) and not isinstance(value, bool | np.bool_)


def lab_path_array(path: object) -> npt.NDArray[np.int64] | None:
    """What a lab planner's ``plan`` returned, as an ``(N, 2)`` int64 array of ``[x, y]`` rows.

    ``None`` (no path) stays ``None``. Anything that is not a list of ``[x, y]`` pairs of ints
    raises :class:`InvalidPathError` naming what it is and where (``cell 3 is [1.5, 2]``).
    """
    if path is None:
        return None
    if isinstance(path, np.ndarray):
        if path.ndim == 2 and path.shape[1] == 2 and np.issubdtype(path.dtype, np.integer):
            return path.astype(np.int64)
        raise InvalidPathError(
            f"plan returned an array of shape {path.shape} and dtype {path.dtype}, "
            "not a list of [x, y] cells of ints (or None)"
        )
    if isinstance(path, str | bytes) or not isinstance(path, Sequence):
        raise InvalidPathError(
            f"plan returned {type(path).__name__} {_short(path)}, not a list of [x, y] cells "
            "(or None when there is no path)"
        )
    try:
        fast = np.asarray(path)
    except (ValueError, TypeError):
        fast = None
    if (
        fast is not None
        and fast.ndim == 2
        and fast.shape[1] == 2
        and np.issubdtype(fast.dtype, np.integer)
        # numpy reads True as 1: a bool in a cell is caught by the cell-by-cell check below
        and not any(isinstance(v, bool | np.bool_) for cell in path for v in cell)
    ):
        return fast.astype(np.int64)
    for k, cell in enumerate(path):
        if isinstance(cell, str | bytes) or not isinstance(cell, Sequence | np.ndarray):
            raise InvalidPathError(f"cell {k} of the path is {_short(cell)}, not an [x, y] list")
        values = list(cell)
        if len(values) != 2:
            raise InvalidPathError(
                f"cell {k} of the path is {_short(cell)}: an [x, y] cell has 2 values, "
                f"not {len(values)}"
            )
        if not all(_is_int(v) for v in values):
            raise InvalidPathError(f"cell {k} of the path is {_short(cell)}: x and y must be ints")
    if len(path) == 0:
        raise InvalidPathError("plan returned an empty list; it returns None when there is no path")
    raise InvalidPathError(f"plan returned {_short(path)}, not a list of [x, y] cells")


def _short(value: object, limit: int = 60) -> str:
    text = repr(value)
    return text if len(text) <= limit else text[: limit - 3] + "..."


def check_lab_path(
    classes: npt.NDArray[np.uint8],
    path: npt.NDArray[np.int64],
    drone_position: Sequence[int],
    goal_position: Sequence[int],
) -> None:
    """Check a lab path (``[x, y]`` rows) against dronenav cost classes ``[i, j]``; messages
    name ``[x, y]`` cells as the lab prints them."""
    check_path(
        np.asarray(classes).T,
        path,
        drone_position,
        goal_position,
        fmt=xy_format,
        axes=("x", "y"),
    )


def _accepts(function: Any, *args: object, **kwargs: object) -> str | None:
    """None when ``function`` can be called so, else why not (unknown signatures pass)."""
    try:
        signature = inspect.signature(function)
    except (TypeError, ValueError):
        return None
    try:
        signature.bind(*args, **kwargs)
    except TypeError as exc:
        return str(exc)
    return None


def lab_shape_problem(cls: object) -> str | None:
    """What ``cls`` lacks to be a lab-shape planner class, in words; None when it has it all:
    a class, built with ``safe_distance=``, whose ``plan`` takes ``(map_data, drone_position,
    goal_position)``."""
    if not inspect.isclass(cls):
        return f"{_short(cls)} is not a class"
    plan = getattr(cls, "plan", None)
    if not callable(plan):
        return "it has no plan(map_data, drone_position, goal_position) method"
    why = _accepts(plan, None, None, None, None)  # self, map_data, drone, goal
    if why is not None:
        return f"its plan cannot be called as plan(map_data, drone_position, goal_position): {why}"
    why = _accepts(cls, safe_distance=1)
    if why is not None:
        return f"it cannot be built as {cls.__name__}(safe_distance=...): {why}"
    return None


def run_lab_planner(cls: type, parameters: Mapping[str, object], problem: SearchProblem) -> object:
    """Build ``cls(safe_distance=problem.safe_distance, **parameters)`` and return what its
    ``plan`` returns for ``problem``, handed over as the lab's node did: the occupancy grid (or,
    when the problem has none, its obstacles as 100) as ``map_data[x][y]``, and the start and
    goal as ``[x, y]`` lists."""
    planner = cls(safe_distance=problem.safe_distance, **parameters)
    return planner.plan(*lab_inputs(problem))


def lab_inputs(problem: SearchProblem) -> tuple[npt.NDArray[np.int64], list[int], list[int]]:
    """``(map_data, drone_position, goal_position)`` of ``problem`` as the lab's node handed
    them to its planner: the occupancy grid (or, when the problem has none, its obstacles as
    100 and every other cell 0) as ``map_data[x][y]``, and the end points as ``[x, y]``."""
    source = problem.occupancy
    if source is None:
        source = np.where(problem.classes == BLOCKED, LAB_OBSTACLE, 0)
    return lab_map(source), lab_position(problem.start), lab_position(problem.goal)


def outcome_from_lab(problem: SearchProblem, returned: object) -> SearchOutcome:
    """A lab planner's return value, checked (:func:`lab_path_array`, :func:`check_lab_path`),
    as a :class:`SearchOutcome` of ``(i, j)`` cells; ``None`` is the outcome with no cells.
    A lab planner counts no expansions: ``expanded`` is 0."""
    path = lab_path_array(returned)
    if path is None:
        return SearchOutcome(cells=np.empty((0, 2), dtype=np.int64), expanded=0)
    check_lab_path(problem.classes, path, lab_position(problem.start), lab_position(problem.goal))
    return SearchOutcome(cells=cells_from_lab(path), expanded=0)


class LabShapePlanner(Planner):
    """Runs a lab-shape class as a :class:`Planner`. Made per class by :func:`lab_shape_planner`.

    :meth:`configure` takes the class's own constructor keywords (besides ``safe_distance``);
    a start equal to the goal is the one-cell path without asking the class (the lab's planners
    refuse it).
    """

    lab_class: ClassVar[type]
    optimal: ClassVar[bool] = False
    lab_shape: ClassVar[bool] = True

    def __init__(self) -> None:
        self.parameters: dict[str, object] = {}

    def configure(self, **parameters: object) -> None:
        """Keep ``parameters`` for the class's constructor; refused when it does not take them."""
        if "safe_distance" in parameters:
            raise InvalidOptionError(
                f"planner {self.name!r}: safe_distance is the stack's own setting, not a "
                "planner parameter"
            )
        why = _accepts(self.lab_class, safe_distance=1, **parameters)
        if why is not None:
            raise InvalidOptionError(f"planner {self.name!r} does not take {parameters}: {why}")
        self.parameters = dict(parameters)

    def create_plan(self, problem: SearchProblem) -> SearchOutcome:
        if problem.start == problem.goal:
            return SearchOutcome(cells=np.array([problem.start], dtype=np.int64), expanded=0)
        return outcome_from_lab(problem, run_lab_planner(self.lab_class, self.parameters, problem))


class LabInstancePlanner(Planner):
    """Runs the ``plan`` of a lab-shape instance as it was built (its own safe distance)."""

    name: ClassVar[str] = "lab-instance"
    optimal: ClassVar[bool] = False
    lab_shape: ClassVar[bool] = True

    def __init__(self, instance: object) -> None:
        self.instance = instance
        self.name = f"{type(instance).__name__.lower()}-instance"  # type: ignore[misc]

    def create_plan(self, problem: SearchProblem) -> SearchOutcome:
        if problem.start == problem.goal:
            return SearchOutcome(cells=np.array([problem.start], dtype=np.int64), expanded=0)
        map_data, start, goal = lab_inputs(problem)
        return outcome_from_lab(problem, self.instance.plan(map_data, start, goal))  # type: ignore[attr-defined]


def lab_instance_planner(instance: object) -> LabInstancePlanner:
    """A :class:`Planner` that calls ``instance.plan`` (an instance of a lab-shape class)."""
    why = _accepts(getattr(instance, "plan", None), None, None, None)
    if why is not None:
        raise InvalidOptionError(
            f"{type(instance).__name__}.plan cannot be called as plan(map_data, "
            f"drone_position, goal_position): {why}"
        )
    return LabInstancePlanner(instance)


def lab_shape_planner(cls: type, name: str, summary: str = "") -> type[LabShapePlanner]:
    """A :class:`LabShapePlanner` subclass named ``name`` that runs ``cls``.

    Raises:
        InvalidOptionError: ``cls`` has not the lab's shape (:func:`lab_shape_problem` says why).
    """
    why = lab_shape_problem(cls)
    if why is not None:
        raise InvalidOptionError(f"{getattr(cls, '__name__', cls)!s} is not a lab planner: {why}")
    doc = (inspect.getdoc(cls) or "").strip().splitlines()
    attributes = {
        "name": name,
        "lab_class": cls,
        "summary": summary or (doc[0] if doc else f"{cls.__name__} (the lab's shape)"),
        "__module__": LabShapePlanner.__module__,
        "__qualname__": f"LabShapePlanner[{cls.__qualname__}]",
    }
    return type(f"LabShapePlanner_{cls.__name__}", (LabShapePlanner,), attributes)
