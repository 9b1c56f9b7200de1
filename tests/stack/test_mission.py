"""The lab's checkpoints, flown headless in simulated time through fly.launch."""

from __future__ import annotations

import hashlib
import json
import math
from pathlib import Path

import pytest

from dronenav.errors import DronenavError
from dronenav.nodes.position_controller import TURN_TRACKING_ERROR
from dronenav.stack import GoalReport, MissionConfig, MissionError, MissionReport, run_mission


def fly(map_file: str, *goals: tuple[float, float, float], **kwargs: object) -> MissionReport:
    return run_mission(MissionConfig(map_file, list(goals), **kwargs))  # type: ignore[arg-type]


def assert_clean(report: MissionReport) -> None:
    for goal in report.goals:
        assert goal.reached, goal
        # reached, a goal may only be stopped short of (within the safe distance), and said so
        assert goal.reason == "" or goal.reason.startswith("stopped at ("), goal
        assert goal.path, goal
        assert goal.flown_m > 0
        # Never nearer an obstacle than the drone's own radius (0.2 m) plus a margin.
        assert goal.min_clearance_m > 0.3, goal
        assert goal.final_position is not None
        assert math.dist(goal.final_position, goal.goal) < 1.25  # within reach of the goal
    assert report.collisions == 0
    assert report.cage_violations == 0
    assert report.refused_requests == 0
    assert report.success


def crosses(goal: GoalReport, y: float) -> list[float]:
    """The x of every point where the planned path crosses the line at ``y``."""
    xs = []
    for (x0, y0), (x1, y1) in zip(goal.path, goal.path[1:], strict=False):
        if (y0 - y) * (y1 - y) <= 0 and y0 != y1:
            xs.append(x0 + (x1 - x0) * (y - y0) / (y1 - y0))
    return xs


def test_medium0_goal() -> None:
    report = fly("medium0", (-2.0, -1.0, 5.0))
    assert_clean(report)
    (goal,) = report.goals
    # drawn from where the drone sits, (0, 0), not from its cell's centre (0.5, 0.5)
    assert goal.path[0] == [0.0, 0.0] and goal.path[-1] == [-2.0, -1.0]
    assert 3.0 < goal.sim_time_s < 15.0
    # The drone climbs to 5 m while it flies: it covers at least the straight-line distance.
    assert goal.flown_m >= math.dist((0, 0, 0), (-2, -1, 5)) - 0.6


def test_small0_three_goals_in_turn() -> None:
    report = fly("small0", (-4.0, 0.0, 5.0), (-2.0, 2.0, 5.0), (4.0, -2.0, 5.0))
    assert_clean(report)
    assert [g.goal for g in report.goals] == [(-4, 0, 5), (-2, 2, 5), (4, -2, 5)]
    # Each leg starts where the previous one ended.
    for before, after in zip(report.goals, report.goals[1:], strict=False):
        assert before.final_position is not None
        assert math.dist(after.path[0], before.final_position[:2]) < 1.0


def test_gap_safe_distance_1_flies_through_the_gap() -> None:
    report = fly("gap", (0.0, 7.0, 5.0), safe_distance=1)
    assert_clean(report)
    (x,) = crosses(report.goals[0], 4.5)  # the walls are on y = 4..5 m; the gap is -2 < x < 2
    assert -2.0 < x < 2.0
    assert report.goals[0].min_clearance_m >= 1.0


def test_gap_safe_distance_2_goes_around() -> None:
    report = fly("gap", (0.0, 7.0, 5.0), safe_distance=2)
    assert_clean(report)
    (x,) = crosses(report.goals[0], 4.5)
    assert x >= 7.0  # around the free end of the short wall
    assert report.goals[0].min_clearance_m >= 2.0 - TURN_TRACKING_ERROR
    assert report.goals[0].flown_m > fly("gap", (0.0, 7.0, 5.0)).goals[0].flown_m


@pytest.mark.parametrize("planner", ["astar", "theta_star", "jps"])
def test_safe_distance_0_keeps_clear_of_corners(planner: str) -> None:
    # No inflation: the straight segments between turns are kept clear of obstacle corners by
    # the planner (min_clearance), and the controller stays on them.
    report = fly("medium0", (-7.5, 6.5, 3.0), (7.5, 3.5, 3.0), safe_distance=0, planner=planner)
    assert_clean(report)


def test_a_goal_outside_the_cage_is_refused_and_the_drone_holds() -> None:
    cage = {"/state_safety/virtual_cage/x": 3.0, "/state_safety/virtual_cage/y": 3.0}
    report = fly("medium0", (2.0, 2.0, 5.0), (-6.0, 0.0, 5.0), (0.0, 0.0, 14.0), params=cage)
    inside, outside, too_high = report.goals
    assert inside.reached
    for goal in (outside, too_high):
        assert not goal.reached
        assert "virtual cage" in goal.reason
        assert goal.final_position is not None
    assert report.refused_requests >= 2
    assert report.cage_violations == 0 and report.collisions == 0
    assert not report.success
    # Holding: the drone stayed in the cage, near where the refusal found it.
    assert outside.final_position is not None and too_high.final_position is not None
    assert all(abs(v) <= 3.0 for v in outside.final_position[:2])
    assert math.dist(too_high.final_position, outside.final_position) < 0.5


def test_unreachable_and_off_map_goals_fail_with_the_reason() -> None:
    report = fly("gap", (30.0, 0.0, 5.0), (-5.0, 4.5, 5.0), (0.0, 7.0, 5.0))
    off_map, on_wall, fine = report.goals
    assert not off_map.reached and "off the map" in off_map.reason
    assert not on_wall.reached and "goal" in on_wall.reason
    assert fine.reached
    assert report.collisions == 0


@pytest.mark.slow
def test_a_slow_minute_long_flight_runs_on_the_sim_clock() -> None:
    # At 0.25 m/s the 16 m flight takes over a minute of simulated time; the test does not
    # wait for it (the clock jumps from timer to timer).
    report = fly(
        "gap",
        (0.0, 7.0, 5.0),
        safe_distance=2,
        params={"/position_controller/max_speed": 0.25},
        timeout_s=300.0,
    )
    assert_clean(report)
    assert report.goals[0].sim_time_s > 60.0


def test_the_same_mission_gives_the_same_report() -> None:
    one = fly("small0", (-4.0, 0.0, 5.0), (4.0, -2.0, 3.0))
    two = fly("small0", (-4.0, 0.0, 5.0), (4.0, -2.0, 3.0))
    assert one.goals == two.goals


def test_a_report_is_pinned_to_its_numbers() -> None:
    # The whole report of one mission, to the last bit: a change to the simulation, the
    # controller, the planner or the clearance measure shows here first.
    report = fly("medium2", (7.0, -7.0, 5.0), (-7.0, 7.0, 5.0), safe_distance=2, planner="astar")
    first, second = report.goals
    assert first.path == [
        [0.0, 0.0], [-5.5, 1.5], [-8.5, 1.5], [-8.5, -8.5], [8.5, -8.5], [8.5, -6.5], [7.5, -6.5]
    ]  # fmt: skip
    assert (first.sim_time_s, first.flown_m, first.min_clearance_m) == (
        25.25999999999953,
        38.94904365201504,
        2.0656205902403415,
    )
    assert first.final_position == (7.994841843107113, -6.536091824050572, 4.999198391325802)
    assert second.path[1:] == [
        [8.5, -6.5], [8.5, -8.5], [-8.5, -8.5], [-8.5, 1.5], [-3.5, 2.5], [-3.5, 5.5],
        [-5.5, 7.5], [-6.5, 7.5]
    ]  # fmt: skip
    assert (second.sim_time_s, second.flown_m, second.min_clearance_m) == (
        28.780000000003476,
        40.050981471912365,
        0.4819578161622675,
    )
    assert second.final_position == (-6.3517898539857365, 7.498757702325172, 4.9999011984216715)
    assert (report.sim_time_s, report.collisions, report.cage_violations) == (
        55.040000000003005,
        0,
        0,
    )
    doc = report.to_dict()
    assert len(doc["track"]) == 551
    digest = hashlib.sha256(json.dumps(doc["track"]).encode()).hexdigest()
    assert digest == "fb93e09c5e92f68923ae15c9b70b065a789220b6593cf4be821710ff8321f09d"


def test_timeout_is_reported() -> None:
    report = fly("medium0", (-2.0, -1.0, 5.0), timeout_s=1.0)
    assert not report.goals[0].reached
    assert "not reached within 1 s" in report.goals[0].reason


def test_json_form() -> None:
    doc = fly("small0", (-4.0, 0.0, 5.0)).to_dict()
    assert set(doc) >= {"goals", "collisions", "cage_violations"}
    (goal,) = doc["goals"]
    assert set(goal) >= {"goal", "reached", "reason", "sim_time_s", "path", "flown_m"}
    assert goal["goal"] == [-4.0, 0.0, 5.0]
    assert isinstance(goal["min_clearance_m"], float)
    assert all(len(p) == 2 for p in goal["path"])


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"goals": []}, "at least one goal"),
        ({"goals": [(1.0, 2.0)]}, r"\(x, y, z\)"),
        ({"goals": [(1.0, 2.0, 3.0)], "timeout_s": 0.0}, "timeout"),
        ({"goals": [(1.0, 2.0, 3.0)], "safe_distance": -1}, "safe distance"),
    ],
)
def test_bad_mission_configs(kwargs: dict[str, object], match: str) -> None:
    with pytest.raises(MissionError, match=match):
        MissionConfig("medium0", **kwargs)  # type: ignore[arg-type]


def test_a_bad_map_is_a_user_error() -> None:
    with pytest.raises(DronenavError, match="nosuch"):
        fly("nosuch", (0.0, 0.0, 5.0))


# --- the original lab's maps (skipped when ../shared is absent) ---------------------------


def test_lab_medium0(lab_maps: Path) -> None:
    assert_clean(fly(str(lab_maps / "map_medium0.yaml"), (-2.0, -1.0, 5.0)))


def test_lab_small0_three_goals(lab_maps: Path) -> None:
    report = fly(
        str(lab_maps / "map_small0.yaml"), (-4.0, 0.0, 5.0), (-2.0, 2.0, 5.0), (4.0, -2.0, 5.0)
    )
    assert_clean(report)


@pytest.mark.parametrize(
    ("name", "goals"),
    [
        ("map_medium1", [(-8.0, -8.0, 5.0), (8.0, 5.0, 3.0)]),
        ("map_medium2", [(0.0, -3.0, 5.0), (-8.0, 8.0, 4.0)]),
        ("map_large0", [(-20.0, 20.0, 5.0), (20.0, -20.0, 5.0)]),
        ("custom_map", [(-8.0, -7.0, 5.0), (8.0, -1.5, 2.0), (-9.0, -1.0, 4.0)]),
    ],
)
@pytest.mark.slow
def test_lab_maps_across_rooms(
    lab_maps: Path, name: str, goals: list[tuple[float, float, float]]
) -> None:
    report = fly(str(lab_maps / f"{name}.yaml"), *goals, timeout_s=300.0)
    assert_clean(report)
