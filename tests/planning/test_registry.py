"""The planner registry: names, new plugins, errors."""

from __future__ import annotations

import time
from typing import ClassVar

import numpy as np
import pytest

from dronenav.planning import (
    InvalidOptionError,
    Planner,
    SearchOutcome,
    SearchProblem,
    UnknownPlannerError,
    get_planner,
    plan,
    planner_class,
    planner_names,
    register_planner,
)
from dronenav.planning.planners import registry


class StraightLine(Planner):
    """A toy plugin: walks straight along row 0 (valid only on an empty single-row map)."""

    name: ClassVar[str] = "straight_line"
    optimal: ClassVar[bool] = False
    summary: ClassVar[str] = "toy"

    def create_plan(self, problem: SearchProblem) -> SearchOutcome:
        (i, j0), (_, j1) = problem.start, problem.goal
        step = 1 if j1 >= j0 else -1
        cells = np.array([[i, j] for j in range(j0, j1 + step, step)], dtype=np.int64)
        return SearchOutcome(cells=cells, expanded=len(cells))


def test_a_plugin_is_one_class_and_one_registration(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(registry, "_REGISTRY", dict(registry._REGISTRY))
    register_planner(StraightLine)
    assert "straight_line" in planner_names()
    result = plan(np.zeros((1, 5), dtype=np.int8), (0, 0), (0, 4), planner="straight_line")
    assert result.cells.tolist() == [[0, 0], [0, 1], [0, 2], [0, 3], [0, 4]]
    assert result.planner == "straight_line" and result.cost == 4.0


def test_names_must_be_unique_and_lower_case(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(registry, "_REGISTRY", dict(registry._REGISTRY))

    class Clash(StraightLine):
        name: ClassVar[str] = "astar"

    class Upper(StraightLine):
        name: ClassVar[str] = "Upper"

    with pytest.raises(InvalidOptionError, match="'astar' is taken"):
        register_planner(Clash)
    with pytest.raises(InvalidOptionError, match="lower-case"):
        register_planner(Upper)
    assert planner_class("astar").__name__ == "AStar"


def test_built_in_planners_take_no_parameters() -> None:
    with pytest.raises(InvalidOptionError, match="takes no parameters, got weight"):
        get_planner("astar", weight=2)
    with pytest.raises(UnknownPlannerError, match="registered: astar, dijkstra"):
        get_planner("nope")
    for name in planner_names():
        assert planner_class(name).summary


def test_warm_up_runs_every_kernel(monkeypatch: pytest.MonkeyPatch) -> None:
    from dronenav.planning import warm_up

    ran: set[tuple[str, bool, bool]] = set()

    def recording(cls: type[Planner]) -> type[Planner]:
        class Recording(cls):
            def create_plan(self, problem: SearchProblem) -> SearchOutcome:
                ran.add((self.name, problem.start_in_zone, problem.record))
                return super().create_plan(problem)

        return Recording

    # every registered planner, each watched doing its real search
    monkeypatch.setattr(
        registry, "_REGISTRY", {name: recording(cls) for name, cls in registry._REGISTRY.items()}
    )
    # both searches (from a free start and from one inside the zone), with and without a record
    variants = {(zoned, record) for zoned in (False, True) for record in (False, True)}
    began = time.perf_counter()
    spent = warm_up()
    assert 0.0 < spent <= time.perf_counter() - began
    assert ran == {(name, *variant) for name in planner_names() for variant in variants}
    ran.clear()
    warm_up(["astar"])
    assert ran == {("astar", *variant) for variant in variants}
    with pytest.raises(UnknownPlannerError):
        warm_up(["nope"])
