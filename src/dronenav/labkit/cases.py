"""The cases ``dronenav lab test`` puts to a planner written in the lab's shape.

A case is an input to ``AStarPlanner(safe_distance=...).plan(map_data, drone_position,
goal_position)`` on the lab's ``map_data[x][y]`` grid (0 free, any other value an obstacle) and
what it must answer. There are three kinds of answer:

* ``EXACT``: the lab's four published cases (straight x, straight y, diagonal, obstacle), each
  with the one path the lab's unit tests compared against;
* ``SHORTEST``: any path that is legal under the lab's rules (see
  :mod:`dronenav.labkit.judge`) and as long as the shortest one, within 1e-9 cells;
* ``REFUSES``: bad input, which the lab's ``validate_data`` rejects with an ``AssertionError``.

Cases are plain data built by pure functions: the same seed gives the same cases.
"""

from __future__ import annotations

import enum
from collections.abc import Iterator
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import numpy.typing as npt

from dronenav.planning.lab import AStarPlanner as Reference

#: The lab's published cases all start here, on a 10 x 10 map.
LAB_DRONE = (5, 5)
#: The lab's test maps carry one obstacle in the far corner, of value 255.
LAB_CORNER_VALUE = 255
#: The value of the obstacles a case puts on its map (the lab's occupied value).
OBSTACLE = 100
#: The long case's path has at least this many cells.
LONG_PATH_CELLS = 10_000
#: Side of the long case's square map, in cells: the smallest serpentine whose one corridor
#: holds a path of LONG_PATH_CELLS cells (10 152 cells).
LONG_MAP_SIDE = 204
#: How many seeded maps the randomized comparison uses unless told otherwise.
DEFAULT_RANDOM_CASES = 20


class Kind(enum.Enum):
    """What a case accepts as the planner's answer."""

    EXACT = "the lab's path"
    SHORTEST = "a shortest path"
    REFUSES = "an AssertionError"


class Group(enum.Enum):
    """The parts of the lab's testing a case belongs to (the order of the report)."""

    PUBLISHED = "the lab's published cases"
    BACKTRACKING = "backtracking"
    LONG = "long path"
    VALIDATION = "input validation"
    RANDOM = "randomized comparison"


@dataclass(frozen=True)
class LabCase:
    """One call of the planner and what it must answer.

    Attributes:
        name: short unique name, used on the command line (``-k``) and in the report.
        group: the part of the lab's testing the case belongs to.
        kind: what counts as a right answer.
        about: one sentence on what the case checks.
        map_data: the map, indexed ``[x][y]``; the planner gets a fresh float copy, as the
            lab's tests built theirs with ``np.zeros``.
        drone: the drone's position as passed (a list ``[x, y]`` of ints, or bad input).
        goal: the goal's position as passed.
        safe_distance: the ``safe_distance`` the class is constructed with (cells).
        lab_path: for ``EXACT`` cases, the path the lab's test expects.
        measure: whether the call's peak memory is measured too (by a second call, traced
            with tracemalloc).
        long: whether the case gets the long time budget instead of the per-case one.
    """

    name: str
    group: Group
    kind: Kind
    about: str
    map_data: npt.NDArray[np.float64] = field(repr=False, compare=False)
    drone: Any
    goal: Any
    safe_distance: int = 1
    lab_path: tuple[tuple[int, int], ...] | None = None
    measure: bool = False
    long: bool = False

    def inputs(self) -> tuple[npt.NDArray[np.float64], Any, Any]:
        """Fresh arguments for ``plan``: a copy of the map and of each position (a planner that
        changes its input cannot change the next case's)."""
        return np.array(self.map_data, dtype=np.float64), _copy(self.drone), _copy(self.goal)


def _copy(value: Any) -> Any:
    return [_copy(v) for v in value] if isinstance(value, list) else value


def lab_map() -> npt.NDArray[np.float64]:
    """The lab's test map: 10 x 10, free but for one obstacle in the far corner."""
    grid = np.zeros((10, 10))
    grid[9, 9] = LAB_CORNER_VALUE
    return grid


def _path(*cells: tuple[int, int]) -> tuple[tuple[int, int], ...]:
    return cells


def published_cases() -> list[LabCase]:
    """The lab's four unit tests, with the paths they expect (safe distance 1)."""
    obstacle_map = lab_map()
    obstacle_map[5][3] = OBSTACLE
    obstacle_map[4][3] = OBSTACLE
    drone = list(LAB_DRONE)
    return [
        LabCase(
            "straight_x",
            Group.PUBLISHED,
            Kind.EXACT,
            "a goal straight along x, nothing in the way: straight there",
            lab_map(),
            drone,
            [1, 5],
            lab_path=_path((5, 5), (4, 5), (3, 5), (2, 5), (1, 5)),
        ),
        LabCase(
            "straight_y",
            Group.PUBLISHED,
            Kind.EXACT,
            "a goal straight along y, nothing in the way: straight there",
            lab_map(),
            drone,
            [5, 1],
            lab_path=_path((5, 5), (5, 4), (5, 3), (5, 2), (5, 1)),
        ),
        LabCase(
            "diagonal",
            Group.PUBLISHED,
            Kind.EXACT,
            "a goal on the diagonal, nothing in the way: along the diagonal",
            lab_map(),
            drone,
            [1, 1],
            lab_path=_path((5, 5), (4, 4), (3, 3), (2, 2), (1, 1)),
        ),
        LabCase(
            "obstacle",
            Group.PUBLISHED,
            Kind.EXACT,
            "a goal along y behind two obstacle cells: the shortest way round them",
            obstacle_map,
            drone,
            [5, 1],
            lab_path=_path((5, 5), (6, 5), (7, 4), (7, 3), (7, 2), (6, 1), (5, 1)),
        ),
    ]


def cul_de_sac() -> LabCase:
    """A cup around the drone whose closed side faces the goal: the search has to give up
    heading for the goal, back out through the cup's mouth and go round a rim."""
    grid = np.zeros((15, 15))
    grid[3, 3:12] = OBSTACLE  # one rim, a wall along y at x = 3
    grid[11, 3:12] = OBSTACLE  # the other rim, at x = 11
    grid[3:12, 11] = OBSTACLE  # the closed side, at y = 11, between the drone and the goal
    return LabCase(
        "cul_de_sac",
        Group.BACKTRACKING,
        Kind.SHORTEST,
        "the goal lies behind the closed side of a cup the drone sits in: back out, go round",
        grid,
        [7, 7],
        [7, 14],
    )


def serpentine(side: int) -> npt.NDArray[np.float64]:
    """A square map of walls at every 4th x with a 3-cell gap at alternating ends of y: one
    corridor snaking through the whole map, one cell wide once the walls grow by 1."""
    grid = np.zeros((side, side))
    for k, x in enumerate(range(3, side - 1, 4)):
        grid[x, :] = OBSTACLE
        if k % 2 == 0:
            grid[x, side - 3 :] = 0
        else:
            grid[x, :3] = 0
    return grid


def long_path() -> LabCase:
    """A path of more than LONG_PATH_CELLS cells through the serpentine, timed and measured."""
    side = LONG_MAP_SIDE
    return LabCase(
        "long_path",
        Group.LONG,
        Kind.SHORTEST,
        f"one corridor snaking through a {side} x {side} map: a path of over "
        f"{LONG_PATH_CELLS:,} cells, with its time and peak memory",
        serpentine(side),
        [1, 1],
        [side - 3, 1],
        measure=True,
        long=True,
    )


def validation_cases() -> list[LabCase]:
    """Bad input that the lab's ``validate_data`` refuses with an assertion, one rule each."""
    free = np.zeros((10, 10))
    walls = lab_map()
    walls[2][2] = OBSTACLE
    walls[7][7] = OBSTACLE

    def case(
        name: str, about: str, grid: npt.NDArray[np.float64], drone: Any, goal: Any
    ) -> LabCase:
        return LabCase(name, Group.VALIDATION, Kind.REFUSES, about, grid, drone, goal)

    return [
        case("map_3d", "a map of three dimensions", np.zeros((4, 4, 4)), [1, 1], [2, 2]),
        case("map_1d", "a map of one dimension", np.zeros(10), [1, 1], [2, 2]),
        case("drone_3_values", "a drone position of three values", free, [5, 5, 5], [1, 1]),
        case("goal_1_value", "a goal position of one value", free, [5, 5], [1]),
        case("float_position", "a drone position holding a float", free, [5.0, 5], [1, 1]),
        case("string_position", "a goal position holding a string", free, [5, 5], [1, "1"]),
        case("drone_off_map_x", "a drone position past the map's x size", free, [10, 5], [1, 1]),
        case("goal_off_map_y", "a goal position past the map's y size", free, [5, 5], [1, 10]),
        case("negative_position", "a goal position below 0", free, [5, 5], [-1, 3]),
        case("goal_is_drone", "a goal equal to the drone's position", free, [5, 5], [5, 5]),
        case("drone_on_obstacle", "a drone position on an obstacle", walls, [2, 2], [5, 5]),
        case("goal_on_obstacle", "a goal position on an obstacle", walls, [5, 5], [7, 7]),
    ]


def _random_map(rng: np.random.Generator) -> npt.NDArray[np.float64]:
    """A map of 10..60 by 10..60 cells (rarely square, so that x and y cannot be swapped
    unnoticed) with scattered obstacles and a few walls."""
    nx, ny = (int(v) for v in rng.integers(10, 61, size=2))
    grid = np.where(rng.random((nx, ny)) < rng.uniform(0.05, 0.2), float(OBSTACLE), 0.0)
    for _ in range(int(rng.integers(0, 6))):
        x, y = int(rng.integers(0, nx)), int(rng.integers(0, ny))
        length = int(rng.integers(3, max(nx, ny)))
        if rng.random() < 0.5:
            grid[x, y : y + length] = OBSTACLE
        else:
            grid[x : x + length, y] = OBSTACLE
    return grid


#: Tries at drawing a drone and a goal apart by RANDOM_SPREAD of the map's diagonal.
_PAIR_TRIES = 50
#: How far apart a random case's drone and goal are (at least), as a share of the diagonal.
RANDOM_SPREAD = 0.4


def random_case(seed: int, index: int) -> LabCase:
    """The ``index``-th seeded map of run ``seed``: a drone and a goal on free cells (of the
    map as given), mostly far apart, between which a path exists at the case's safe distance
    (0, 1 or 2)."""
    rng = np.random.default_rng([seed, index])
    while True:
        grid = _random_map(rng)
        safe = int(rng.choice([0, 1, 1, 2]))
        free = np.argwhere(grid == 0)
        if len(free) < 2:
            continue
        far = RANDOM_SPREAD * float(np.hypot(*grid.shape))
        for _ in range(_PAIR_TRIES):
            a, b = rng.choice(len(free), size=2, replace=False)
            if float(np.hypot(*(free[a] - free[b]))) >= far:
                break
        drone = [int(v) for v in free[a]]
        goal = [int(v) for v in free[b]]
        if Reference(safe_distance=safe).plan(grid, drone, goal) is None:
            continue
        return LabCase(
            f"random_{index + 1:02d}",
            Group.RANDOM,
            Kind.SHORTEST,
            f"seeded map ({seed}, {index}): {grid.shape[0]} x {grid.shape[1]} cells, "
            f"safe distance {safe}",
            grid,
            drone,
            goal,
            safe_distance=safe,
        )


def lab_cases(seed: int = 0, random_count: int = DEFAULT_RANDOM_CASES) -> list[LabCase]:
    """Every case, in the report's order: published, backtracking, long path, validation,
    then ``random_count`` seeded maps of run ``seed``."""
    return [
        *published_cases(),
        cul_de_sac(),
        long_path(),
        *validation_cases(),
        *(random_case(seed, k) for k in range(random_count)),
    ]


def select(cases: list[LabCase], words: list[str]) -> Iterator[LabCase]:
    """The cases whose name or group contains any of ``words`` (all of them without words)."""
    for case in cases:
        if not words or any(w in case.name or w in case.group.value for w in words):
            yield case
