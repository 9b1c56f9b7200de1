"""Bug navigators flown through the whole stack: the scan, state_safety, the controller, the
simulated quadrotor; the report's hit and leave points; 0 collisions on every packaged map."""

from __future__ import annotations

import importlib.util
import json
import subprocess
import sys
from types import ModuleType

import pytest

from dronenav.errors import DronenavError
from dronenav.stack import FlyOptions, MissionConfig, MissionError, fly_stack, run_mission
from tests.support import ROOT


def bench_bugs() -> ModuleType:
    """bench/bugs.py, whose goals the table in bench/RESULTS.md flies."""
    spec = importlib.util.spec_from_file_location("bench_bugs", ROOT / "bench" / "bugs.py")
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    sys.modules.setdefault(spec.name, module)  # its dataclasses look their module up
    spec.loader.exec_module(sys.modules[spec.name])
    return sys.modules[spec.name]


def test_bug1_flies_round_the_trap_and_reports_its_hit_and_leave_points() -> None:
    report = run_mission(
        MissionConfig("bug_trap", [(0.0, 10.0, 5.0)], navigator="bug1", timeout_s=600.0)
    )
    (goal,) = report.goals
    assert goal.reached and report.collisions == 0 and report.cage_violations == 0
    assert goal.navigator is not None and goal.navigator["outcome"] == "reached"
    ((hx, hy),) = goal.navigator["hit_points"]
    ((_, ly),) = goal.navigator["leave_points"]
    assert abs(hx) < 0.5 and 4.5 < hy < 5.5  # inside the cup, below its bottom (y = 6 m)
    assert 7.5 < ly < 8.5  # outside the bottom (y = 7 m), one follow distance off
    # the whole boundary and back to the closest point: far more than A*'s ~35 m
    assert 110 < goal.flown_m < 160
    assert goal.min_clearance_m > 0.3
    doc = report.to_dict()
    assert doc["goals"][0]["navigator"]["hit_points"] == [[hx, hy]]
    planner = run_mission(MissionConfig("bug_trap", [(0.0, 10.0, 5.0)]))
    assert "navigator" not in planner.to_dict()["goals"][0]  # the planner's report unchanged


def test_bug0_looping_in_the_trap_is_no_progress_in_finite_time() -> None:
    report = run_mission(
        MissionConfig("bug_trap", [(0.0, 10.0, 5.0)], navigator="bug0", timeout_s=600.0)
    )
    (goal,) = report.goals
    assert not goal.reached and goal.reason.startswith("no progress: ")
    assert goal.navigator is not None and goal.navigator["outcome"] == "no progress"
    assert goal.sim_time_s < 120 and report.collisions == 0


@pytest.mark.parametrize(("map_file", "goal"), [("small0", (4.0, 2.0)), ("medium1", (-4.0, 6.0))])
def test_tangent_bug_flies_round_the_bend_it_used_to_loop_at(
    map_file: str, goal: tuple[float, float]
) -> None:
    report = run_mission(
        MissionConfig(map_file, [(*goal, 5.0)], navigator="tangent", timeout_s=300.0)
    )
    (flown,) = report.goals
    assert flown.reached, flown.reason
    assert report.collisions == 0 and report.cage_violations == 0
    assert flown.navigator is not None and flown.navigator["outcome"] == "reached"
    assert flown.flown_m < 30  # the climb to 5 m and the way round, no loop


def test_a_bad_navigator_is_named() -> None:
    with pytest.raises(MissionError, match="navigator must be one of planner, bug0"):
        MissionConfig("bug_trap", [(0.0, 10.0, 5.0)], navigator="bug3")


@pytest.mark.slow
@pytest.mark.parametrize("map_file", sorted(bench_bugs().GOALS))
def test_every_navigator_on_every_packaged_map_collides_never(map_file: str) -> None:
    # one map a test: 5 flights each, well inside the per-test timeout on a loaded machine
    bench = bench_bugs()
    for navigator in bench.NAVIGATORS:
        flight = bench.fly(map_file, navigator)
        assert flight.collisions == 0, flight
        assert flight.outcome in ("reached", "unreachable", "no progress"), flight


@pytest.mark.slow
def test_the_cli_prints_the_navigators_points_as_json() -> None:
    out = subprocess.run(
        [
            sys.executable,
            "-m",
            "dronenav",
            "mission",
            "--map",
            "bug_trap",
            "--navigator",
            "bug1",
            "--goal",
            "0",
            "10",
            "5",
            "--json",
        ],
        capture_output=True,
        text=True,
        timeout=300,
        check=False,
    )
    assert out.returncode == 0, out.stderr
    doc = json.loads(out.stdout)
    assert doc["success"] and doc["collisions"] == 0
    assert doc["goals"][0]["navigator"]["algorithm"] == "bug1"
    assert len(doc["goals"][0]["navigator"]["leave_points"]) == 1


def test_dronenav_fly_navigator_starts_bug_navigator_in_place_of_the_planner() -> None:
    stack = fly_stack(FlyOptions(map_file="bug_trap", navigator="bug1"))
    names = [n.full_name for n in stack.plan.nodes]
    assert "/bug_navigator" in names and "/range_sensor" in names
    assert "/path_planner" not in names
    assert stack.plan.params["/range_sensor/beams"] == 72
    with pytest.raises(DronenavError, match="--navigator must be planner, bug0"):
        FlyOptions(navigator="bug7")
