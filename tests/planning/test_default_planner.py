"""The default planner: one constant, named by every entry point, as short as A* everywhere.

``DEFAULT_PLANNER`` is what ``plan()``, the path_planner node, fly.launch, the stack, the page
and the commands use when no planner is named; it must be an optimal planner, so that changing
it changes no path length, only which of the equally short paths is flown.
"""

from __future__ import annotations

import inspect
from pathlib import Path

import numpy as np
import pytest

import dronenav.planning
from dronenav.launch import load_launch
from dronenav.maps import load_map, packaged_maps, resolve_map
from dronenav.planning import (
    DEFAULT_PLANNER,
    ZONE,
    NoPathError,
    PlanOptions,
    build_cost_grid,
    plan,
    plan_on_cost_grid,
    planner_class,
    planner_names,
)


def test_the_default_is_a_registered_optimal_planner_and_public() -> None:
    assert DEFAULT_PLANNER in planner_names()
    assert planner_class(DEFAULT_PLANNER).optimal
    assert "DEFAULT_PLANNER" in dronenav.planning.__all__
    assert DEFAULT_PLANNER == "jps"


def test_the_lab_s_astar_stays_registered() -> None:
    assert "astar" in planner_names() and planner_class("astar").optimal


def test_every_entry_point_defaults_to_it() -> None:
    from dronenav.cli.fly import _defaults
    from dronenav.nodes.path_planner import PathPlannerParams
    from dronenav.stack import FlyOptions, MissionConfig, PageOptions
    from dronenav.web.server import WebConfig

    assert PlanOptions().planner == DEFAULT_PLANNER
    for function in (plan, plan_on_cost_grid):
        assert inspect.signature(function).parameters["planner"].default == DEFAULT_PLANNER
    assert PathPlannerParams().planner == DEFAULT_PLANNER
    assert MissionConfig("medium0", [(1.0, 1.0, 5.0)]).planner == DEFAULT_PLANNER
    assert FlyOptions().planner == DEFAULT_PLANNER
    page = PageOptions(maps_dir=Path("."))
    assert (page.planner, page.planners) == (DEFAULT_PLANNER, (DEFAULT_PLANNER,))
    web = WebConfig(bridge_port=0, maps_dir=Path("."))
    assert (web.planner, web.planners) == (DEFAULT_PLANNER, (DEFAULT_PLANNER,))
    assert _defaults()["planner"] == DEFAULT_PLANNER


def test_fly_launch_keeps_the_default_as_its_literal() -> None:
    # a launch file is XML that roslaunch reads too: it holds the name itself
    launched = load_launch("fly.launch", {})
    assert launched.args["planner"] == DEFAULT_PLANNER
    assert launched.params["/path_planner/planner"] == DEFAULT_PLANNER


@pytest.mark.parametrize("command", ["mission", "plan"])
def test_the_commands_default_to_it(command: str) -> None:
    from dronenav.cli import build_parser

    words = {
        "mission": ["mission", "--map", "medium0", "--goal", "1", "1"],
        "plan": ["plan", "--map", "medium0", "--start", "0", "0", "--goal", "1", "1"],
    }[command]
    args = build_parser(command).parse_args(words)
    assert args.planner == DEFAULT_PLANNER


def _occupancy(name: str) -> np.ndarray:
    grid = load_map(resolve_map(name))
    return np.asarray(grid.data, dtype=np.int8).reshape(grid.info.height, grid.info.width)


@pytest.mark.parametrize("safe", [0, 1, 2])
@pytest.mark.parametrize("name", packaged_maps())
def test_on_the_packaged_maps_its_paths_are_astar_s_length(name: str, safe: int) -> None:
    """Random queries between free cells, start or goal in the zone included: the same length
    and the same in-zone length as the lab's A*, to 1e-9 (the cells may differ)."""
    occupancy = _occupancy(name)
    classes = build_cost_grid(occupancy, PlanOptions(safe_distance=safe)).classes
    free = np.argwhere(occupancy == 0)
    rng = np.random.default_rng(len(name) * 10 + safe)
    compared = in_zone = 0
    for _ in range(60):
        a, b = rng.choice(len(free), size=2, replace=False)
        start, goal = tuple(int(v) for v in free[a]), tuple(int(v) for v in free[b])
        try:
            lab = plan(occupancy, start, goal, planner="astar", safe_distance=safe)
        except NoPathError:
            with pytest.raises(NoPathError):
                plan(occupancy, start, goal, safe_distance=safe)
            continue
        ours = plan(occupancy, start, goal, safe_distance=safe)
        assert ours.planner == DEFAULT_PLANNER
        assert ours.cost == pytest.approx(lab.cost, abs=1e-9), (name, start, goal)
        assert ours.zone_cost == pytest.approx(lab.zone_cost, abs=1e-9), (name, start, goal)
        compared += 1
        in_zone += bool(classes[start] == ZONE or classes[goal] == ZONE)
    assert compared >= 20
    if safe:
        assert in_zone >= 1, "no query started or ended in the zone"
