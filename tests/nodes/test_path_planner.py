"""path_planner: plans from the drone's cell, feeds waypoints, replans, fails loudly."""

from __future__ import annotations

import itertools
import json
import math
from typing import Any

import numpy as np
import pytest

from dronenav.graph import LocalGraph, ParameterError
from dronenav.maps import make_grid
from dronenav.msgs import (
    Bool,
    Int32MultiArray,
    OccupancyGrid,
    Path,
    String,
    Trigger,
    TriggerRequest,
    Vector3,
)
from dronenav.nodes.path_planner import (
    MIN_CLEARANCE,
    PathPlanner,
    PathPlannerParams,
    cut_to_clearance,
    inflated_grid,
    keep_clear,
    margin_cells,
    point_clearances,
    segment_clearance,
    world_to_cell_coordinates,
)
from dronenav.planning import DEFAULT_PLANNER, PlanOptions, build_cost_grid
from tests.nodes.helpers import Probe, grid_from_rows, pose

# 8 x 6 cells of 1 m, origin (0, 0): a wall at x = 4 from y = 0 to y = 3 (top row first).
ROWS = [
    "........",
    "........",
    "....#...",
    "....#...",
    "....#...",
    "....#...",
]


class Rig:
    """A planner with a probe standing in for the rest of the stack."""

    def __init__(
        self,
        params: dict[str, Any] | None = None,
        rows: list[str] = ROWS,
        graph: LocalGraph | None = None,
    ) -> None:
        self.graph = graph or LocalGraph()
        if params:
            self.graph.set_param("/path_planner", params)
        self.probe = Probe(self.graph)
        self.paths = self.probe.record("/uav/path", Path)
        self.requests = self.probe.record("/uav/input/position_request", Vector3)
        self.inflated = self.probe.record("/uav/planner/inflated", OccupancyGrid)
        self.searches = self.probe.record("/uav/planner/search", Int32MultiArray)
        self.statuses = self.probe.record("/uav/planner/status", String)
        self.node = PathPlanner(self.graph)
        self.grid = grid_from_rows(rows)
        self.probe.send("/map", self.grid)
        self.at(0.5, 0.5, 0.0)

    def at(self, x: float, y: float, z: float) -> None:
        self.probe.send("/uav/sensors/gps", pose(x, y, z))
        self.graph.spin(0.01)

    def goal(self, x: float, y: float, z: float) -> None:
        self.probe.send("/uav/input/goal", Vector3(x=x, y=y, z=z))
        self.graph.spin(0.01)

    def reach(self, request: Vector3) -> None:
        """The drone arrives at ``request`` and the controller says so."""
        self.at(request.x, request.y, request.z)
        self.probe.send("/uav/sensors/at_waypoint", Bool(data=True))
        self.graph.spin(0.01)

    def status(self) -> dict[str, Any]:
        doc: dict[str, Any] = json.loads(self.statuses[-1].data)
        return doc

    def path_xy(self) -> list[tuple[float, float]]:
        return [(p.pose.position.x, p.pose.position.y) for p in self.paths[-1].poses]


def test_plans_around_the_wall_and_feeds_waypoints_one_at_a_time() -> None:
    rig = Rig()
    rig.goal(7.5, 0.5, 5.0)
    # From the start cell over the wall's top (kept 1 cell away: y = 5), down to the goal.
    assert rig.path_xy() == [(0.5, 0.5), (2.5, 5.5), (6.5, 5.5), (7.5, 0.5)]
    assert rig.paths[-1].header.frame_id == "map"
    assert all(p.pose.position.z == 5.0 for p in rig.paths[-1].poses)
    assert rig.requests == [Vector3(x=2.5, y=5.5, z=5.0)]
    assert rig.status()["state"] == "following"
    # A report that comes while the drone is elsewhere (stale) does not advance.
    rig.probe.send("/uav/sensors/at_waypoint", Bool(data=True))
    rig.graph.spin(0.01)
    assert len(rig.requests) == 1
    planned = rig.path_xy()
    while rig.status()["state"] == "following":
        rig.reach(rig.requests[-1])
    assert [(r.x, r.y) for r in rig.requests] == planned[1:]
    assert rig.status()["state"] == "reached"
    assert "goal (7.5, 0.5, 5) reached" in rig.probe.log_text("/path_planner")
    # nothing is left to fly: the path drawn until now is withdrawn
    assert rig.paths[-1].poses == []


def test_the_exact_goal_is_flown_when_its_cell_is_clear_else_the_cell_centre() -> None:
    rig = Rig()
    rig.goal(7.2, 5.9, 3.0)  # cell (7, 5): clear of the inflated zone
    assert rig.path_xy()[-1] == (7.2, 5.9)
    rig.goal(5.1, 0.2, 3.0)  # cell (5, 0): next to the wall, in the zone
    assert rig.path_xy()[-1] == (5.5, 0.5)


def test_without_simplification_every_cell_is_a_waypoint() -> None:
    rig = Rig({"simplify": False})
    rig.goal(0.5, 5.5, 2.0)
    assert rig.path_xy() == [(0.5, y + 0.5) for y in range(6)]


def test_inflated_grid_and_search_record() -> None:
    rig = Rig({"safe_distance": 2})
    inflated = rig.inflated[-1]
    assert inflated.info.width == 8
    cells = inflated.data.reshape(6, 8)
    assert cells[0, 4] == 100  # the wall
    assert cells[0, 3] == 99 and cells[0, 2] == 50 and cells[0, 1] == 0
    assert rig.graph.topic_info("/uav/planner/inflated").latched
    rig.goal(0.5, 5.5, 2.0)
    search = rig.searches[-1]
    labels = [(d.label, d.size) for d in search.layout.dim]
    assert labels[0][0] == "expanded" and labels[1][0] == "frontier"
    n_expanded = labels[0][1]
    assert n_expanded > 0 and len(search.data) == n_expanded + labels[1][1]
    assert search.data[0] == 0  # the start cell (0, 0) is expanded first: x + width * y


def test_inflated_grid_values() -> None:
    occupancy = np.array([[0, 0, 0, 0, 100, 0]], dtype=np.int8)
    cost = build_cost_grid(occupancy, PlanOptions(safe_distance=2))
    assert inflated_grid(cost, occupancy).tolist() == [[0, 0, 50, 99, 100, 99]]
    # Unknown cells stay unknown (and, being obstacles to the planner, inflate too).
    occupancy = np.array([[-1, 0, 0, 0]], dtype=np.int8)
    cost = build_cost_grid(occupancy, PlanOptions(safe_distance=1))
    assert inflated_grid(cost, occupancy).tolist() == [[-1, 99, 0, 0]]


def test_an_unreachable_goal_is_logged_and_the_drone_holds() -> None:
    boxed = ["........", "..###...", "..#.#...", "..###...", "........", "........"]
    rig = Rig({"safe_distance": 0}, rows=boxed)
    rig.at(6.0, 1.0, 4.0)
    rig.goal(3.5, 3.5, 4.0)
    assert rig.status()["state"] == "failed"
    assert "no path" in rig.status()["reason"]
    assert rig.requests[-1] == Vector3(x=6.0, y=1.0, z=4.0)  # hold where it is
    assert "cannot reach goal (3.5, 3.5, 4)" in rig.probe.log_text("/path_planner")
    assert rig.searches  # the failed search is still shown
    assert rig.paths[-1].poses == []  # no old path is left on show


def test_a_goal_on_an_obstacle_is_said_once_in_metres_and_map_cells() -> None:
    rig = Rig()
    rig.probe.send("/uav/input/goal", Vector3(x=4.5, y=0.5, z=5.0))  # on the wall itself
    rig.graph.spin(0.01)
    reason = rig.status()["reason"]
    assert reason == (
        "the goal lies in map cell (x=4, y=0), which is occupied (100): no path can end there"
    )
    line = rig.probe.log_text("/path_planner").splitlines()[-1]
    assert line == f"cannot reach goal (4.5, 0.5, 5): {reason}; holding position"
    # the planner's own indices (i=..., j=...) and a second wording stay out of it
    assert "i=" not in line and line.count("occupied") == 1


@pytest.mark.parametrize(
    ("goal", "reason"),
    [
        (Vector3(x=30.0, y=1.0, z=5.0), "off the map"),
        (Vector3(x=math.nan, y=1.0, z=5.0), "not a finite number"),
        (Vector3(x=4.5, y=0.5, z=5.0), "goal"),  # on the wall itself
    ],
)
def test_bad_goals_fail_with_the_reason(goal: Vector3, reason: str) -> None:
    rig = Rig()
    rig.probe.send("/uav/input/goal", goal)
    rig.graph.spin(0.01)
    assert rig.status()["state"] == "failed"
    assert reason in rig.status()["reason"]
    assert rig.requests[-1] == Vector3(x=0.5, y=0.5, z=0.0)


def test_a_goal_waits_for_the_map_and_the_pose() -> None:
    graph = LocalGraph()
    probe = Probe(graph)
    requests = probe.record("/uav/input/position_request", Vector3)
    statuses = probe.record("/uav/planner/status", String)
    PathPlanner(graph)
    probe.send("/uav/input/goal", Vector3(x=0.5, y=5.5, z=2.0))
    graph.spin(0.01)
    assert json.loads(statuses[-1].data)["state"] == "waiting"
    probe.send("/map", grid_from_rows(ROWS))
    graph.spin(0.01)
    assert requests == []
    probe.send("/uav/sensors/gps", pose(0.5, 0.5, 0.0))
    graph.spin(0.01)
    assert requests == [Vector3(x=0.5, y=5.5, z=2.0)]


def test_a_new_goal_in_flight_replans_from_where_the_drone_is() -> None:
    rig = Rig()
    rig.goal(7.5, 0.5, 5.0)
    rig.at(2.2, 3.7, 5.0)  # on its way
    rig.goal(0.5, 5.5, 5.0)
    assert rig.path_xy()[0] == (2.2, 3.7)  # drawn from the drone, which stands in cell (2, 3)
    assert rig.requests[-1] == Vector3(x=0.5, y=5.5, z=5.0)
    assert rig.node.plans == 2


def test_a_new_map_in_flight_replans_and_a_blocked_one_fails() -> None:
    rig = Rig()
    rig.goal(7.5, 0.5, 5.0)
    first = rig.path_xy()
    opened = ["........"] * 6
    rig.probe.send("/map", grid_from_rows(opened))
    rig.graph.spin(0.01)
    assert rig.path_xy() != first and rig.path_xy()[-1] == (7.5, 0.5)
    walled = ["....#..."] * 6
    rig.probe.send("/map", grid_from_rows(walled))
    rig.graph.spin(0.01)
    assert rig.status()["state"] == "failed"


def test_reconfigure_rereads_the_parameters() -> None:
    rig = Rig()
    rig.graph.set_param("/path_planner/safe_distance", 2)
    response = rig.graph.call_service("/path_planner/reconfigure", Trigger, TriggerRequest())
    assert response.success  # type: ignore[attr-defined]
    assert rig.node.params.safe_distance == 2
    rig.graph.spin(0.01)
    assert rig.inflated[-1].data.reshape(6, 8)[0, 2] == 50
    rig.graph.set_param("/path_planner/planner", "teleport")
    response = rig.graph.call_service("/path_planner/reconfigure", Trigger, TriggerRequest())
    assert not response.success  # type: ignore[attr-defined]
    assert "teleport" in response.message  # type: ignore[attr-defined]
    assert rig.node.params.planner == DEFAULT_PLANNER and rig.node.params.safe_distance == 2


def test_a_waypoint_refused_by_the_cage_fails_the_goal() -> None:
    rig = Rig()
    rig.goal(0.5, 5.5, 50.0)
    rig.probe.send("/uav/safety/refused", rig.requests[-1])
    rig.graph.spin(0.01)
    assert rig.status()["state"] == "failed"
    assert "virtual cage" in rig.status()["reason"]


def test_segment_clearance_in_cells() -> None:
    blocked = np.zeros((5, 5), dtype=bool)
    blocked[2, 2] = True  # the square rows 1.5..2.5, cols 1.5..2.5
    assert segment_clearance(blocked, (0.0, 0.0), (0.0, 4.0), 3.0) == pytest.approx(1.5)
    assert segment_clearance(blocked, (0.0, 0.0), (4.0, 4.0), 3.0) == 0.0  # through it
    assert segment_clearance(blocked, (0.0, 3.0), (4.0, 3.0), 3.0) == pytest.approx(0.5)
    # Past the corner (1.5, 1.5): the line row + col = 2.5 is 0.5 / sqrt(2) cells from it.
    near = segment_clearance(blocked, (0.0, 2.5), (2.5, 0.0), 3.0)
    assert near == pytest.approx(0.5 / math.sqrt(2), abs=0.01)
    far = np.zeros((10, 10), dtype=bool)
    far[2, 2] = True
    assert segment_clearance(far, (9.0, 9.0), (9.0, 8.0), 0.5) == math.inf  # nothing near


def test_keep_clear_flies_the_grid_path_where_a_shortcut_grazes_a_corner() -> None:
    raw = np.array([[0, 0], [1, 1], [1, 2], [1, 3], [2, 4], [3, 5], [3, 6]])
    blocked = np.zeros((4, 7), dtype=bool)
    blocked[2, 2] = True
    straight = np.array([[0, 0], [3, 6]])  # passes the corner (1.5, 2.5) at 0.22 cells
    kept = keep_clear(raw, straight, blocked, 0.35)
    assert kept.tolist() == [[0, 0], [1, 1], [1, 3], [3, 5], [3, 6]]
    assert keep_clear(raw, straight, blocked, 0.1).tolist() == straight.tolist()


def test_keep_clear_checks_each_any_angle_segment_it_falls_back_to() -> None:
    # large0 at safe distance 0 (bench/sweep.py seed 2, mission 8905): the shortcut from
    # (4, 9) to (10, 4) grazed the wall's corner (9.5, 4.5); the fallback, Theta*'s own
    # segments between them, passed it at 0.08 cells, and the drone hit it.
    blocked = np.zeros((12, 14), dtype=bool)
    blocked[10, 5:] = True
    theta = np.array([[4, 9], [5, 8], [10, 4]])
    assert segment_clearance(blocked, theta[1], theta[2], 1.0) == pytest.approx(0.078, abs=0.001)
    kept = keep_clear(theta, theta[[0, 2]], blocked, 0.35)
    assert kept[0].tolist() == [4, 9] and kept[-1].tolist() == [10, 4]
    assert all(segment_clearance(blocked, a, b, 0.5) >= 0.35 for a, b in itertools.pairwise(kept))


def test_a_path_into_the_zone_ends_on_its_last_segment_not_at_the_turn_before() -> None:
    blocked = np.zeros((10, 12), dtype=bool)
    blocked[:, 10] = True  # a wall; the goal (5, 9) lies next to it
    reach = 0.7  # 0.35 m on 0.5 m cells
    cells, end = cut_to_clearance(blocked, np.array([[1, 1], [5, 9]]), reach)
    assert cells.tolist() == [[1, 1]]
    assert end is not None
    assert end.tolist() == [4.5, 8.0]  # one column short of the goal's, on the segment
    assert point_clearances(blocked, [end], reach)[0] >= reach
    assert segment_clearance(blocked, cells[-1], end, reach) >= reach
    # A walk along the wall ends before its first cell nearer than the clearance, even when
    # a later one (the goal's) keeps it again.
    blocked[:, 10] = False
    blocked[3:7, 7] = True
    walk = np.array([[0, 6], [1, 6], [2, 6], [3, 6], [4, 6], [5, 6], [6, 6], [7, 6], [8, 6]])
    cells, end = cut_to_clearance(blocked, walk, reach)
    assert cells.tolist() == [[0, 6], [1, 6], [2, 6]] and end is None
    blocked[:, 7] = False
    blocked[:, 10] = True
    # A grid path ends at its last cell that keeps the clearance, as before.
    grid_path = np.array([[5, 6], [5, 7], [5, 8], [5, 9]])
    cells, end = cut_to_clearance(blocked, grid_path, reach)
    assert cells.tolist() == [[5, 6], [5, 7], [5, 8]] and end is None


def test_min_clearance_is_the_drone_radius_and_its_tracking_error() -> None:
    from dronenav.nodes.position_controller import TURN_TRACKING_ERROR
    from dronenav.nodes.quadrotor_sim import QuadrotorSimParams

    radius = QuadrotorSimParams().radius
    assert PathPlannerParams().min_clearance == MIN_CLEARANCE
    assert round(radius + TURN_TRACKING_ERROR, 6) == MIN_CLEARANCE
    assert repr(MIN_CLEARANCE) == repr(round(MIN_CLEARANCE, 6))  # no float-sum tail


def test_keep_clear_steps_around_a_corner_an_any_angle_shortcut_grazes() -> None:
    # Theta*'s path is its turning points alone: no grid path lies between them to fall back
    # to, and its line of sight passed the corner (1.5, 2.5) at 0.22 cells (a drone of 0.2 m on
    # a 0.5 m map hit it).
    blocked = np.zeros((4, 7), dtype=bool)
    blocked[2, 2] = True
    any_angle = np.array([[0, 0], [3, 6]])
    kept = keep_clear(any_angle, any_angle, blocked, 0.35)
    assert kept[0].tolist() == [0, 0] and kept[-1].tolist() == [3, 6]
    assert len(kept) > 2
    assert all(segment_clearance(blocked, a, b, 0.5) >= 0.5 for a, b in itertools.pairwise(kept))
    assert not any(blocked[r, c] for r, c in kept)


def test_world_to_cell_coordinates() -> None:
    grid = grid_from_rows(["...."] * 3, resolution=0.5, origin=(-1.0, 2.0))
    assert world_to_cell_coordinates(grid, -0.75, 2.25).tolist() == [0.0, 0.0]  # (row, col)
    assert world_to_cell_coordinates(grid, 0.0, 3.0).tolist() == [1.5, 1.5]


def test_world_to_cell_coordinates_on_a_rotated_map_golden_values() -> None:
    # Computed by the planner's own conversion before it used the map's world_to_map.
    grid = make_grid(np.zeros((7, 9), np.int8), 0.25, (1.5, -2.0, 0.3))
    assert world_to_cell_coordinates(grid, 1.5, -2.0).tolist() == [-0.5, -0.5]  # (row, col)
    np.testing.assert_allclose(
        world_to_cell_coordinates(grid, 2.0, -1.0), [2.7303055431797447, 2.59275380489657]
    )
    np.testing.assert_allclose(
        world_to_cell_coordinates(grid, 3.1, -0.4), [3.722824207771306, 7.505482853036453]
    )


def test_a_drone_off_its_cell_centre_goes_via_the_centre_when_the_direct_line_grazes() -> None:
    rig = Rig({"safe_distance": 0})
    rig.at(3.9, 0.1, 2.0)  # in cell (3, 0), right beside the wall at x = 4
    rig.goal(3.5, 5.5, 2.0)
    # Straight up from (3.9, 0.1) would graze the wall; from the centre (3.5, 0.5) the path
    # keeps its half cell.
    assert rig.requests[-1] == Vector3(x=3.5, y=0.5, z=2.0)
    rig2 = Rig({"safe_distance": 0})
    rig2.at(3.5, 0.3, 2.0)
    rig2.goal(0.5, 0.5, 2.0)  # away from the wall: straight there
    assert rig2.requests[-1] == Vector3(x=0.5, y=0.5, z=2.0)


def test_a_waypoint_near_an_obstacle_must_be_approached_closer() -> None:
    rig = Rig({"safe_distance": 0, "simplify": False})
    rig.goal(3.5, 3.5, 2.0)  # up the column beside the wall at x = 4
    assert rig.node.radii[-1] == pytest.approx(0.5 - MIN_CLEARANCE)  # 0.5 m from the wall
    assert rig.node.radii[0] == pytest.approx(0.5)  # (0.5, 1.5): 3 m from the wall
    # At 0.3 m from a waypoint beside the wall, an at_waypoint report does not advance.
    while len(rig.requests) < len(rig.node.waypoints):
        rig.reach(rig.requests[-1])
    last = rig.requests[-1]
    rig.at(last.x, last.y - 0.3, last.z)
    rig.probe.send("/uav/sensors/at_waypoint", Bool(data=True))
    rig.graph.spin(0.01)
    assert rig.status()["state"] == "following"
    rig.reach(last)
    assert rig.status()["state"] == "reached"


def test_the_log_and_the_status_count_the_same_waypoints() -> None:
    rig = Rig()
    rig.goal(7.5, 0.5, 5.0)
    line = next(
        t for t in rig.probe.log_text("/path_planner").splitlines() if t.startswith("planned ")
    )
    assert line.startswith(f"planned {rig.status()['waypoints']} waypoints ")
    assert rig.status()["waypoints"] == len(rig.path_xy()) - 1 == 3


def test_the_path_is_drawn_from_where_the_drone_is() -> None:
    rig = Rig()
    rig.at(0.1, 0.2, 0.0)  # inside cell (0, 0), away from its centre (0.5, 0.5)
    rig.goal(0.5, 5.5, 3.0)
    assert rig.path_xy()[0] == (0.1, 0.2)
    assert rig.path_xy()[-1] == (0.5, 5.5)


def test_a_new_map_withdraws_the_path_of_the_old_one() -> None:
    rig = Rig()
    rig.goal(0.5, 5.5, 3.0)
    while rig.status()["state"] == "following":
        rig.reach(rig.requests[-1])
    rig.paths.clear()
    rig.probe.send("/map", grid_from_rows(["........"] * 6))
    rig.graph.spin(0.01)
    assert [p.poses for p in rig.paths] == [[]]


def test_the_planning_status_is_out_before_the_plan_is_made() -> None:
    # a first plan may take seconds (the planners compile): "planning" must reach the page
    # and `topic echo` before it starts, not with its result
    rig = Rig()
    seen: list[tuple[str, int]] = []
    rig.probe.node.create_subscription(
        "/uav/planner/status",
        String,
        lambda m: seen.append((json.loads(m.data)["state"], rig.node.plans)),
    )
    rig.graph.spin(0.01)
    seen.clear()
    rig.goal(7.5, 0.5, 5.0)
    assert seen[0] == ("planning", 0)  # delivered while no plan had been made yet
    assert [state for state, _ in seen[1:]] == ["following"]
    assert rig.node.plans == 1


def test_a_goal_within_the_safe_distance_says_where_the_drone_stopped_and_why() -> None:
    rig = Rig()
    rig.goal(5.1, 0.2, 3.0)  # cell (5, 0): next to the wall, inside the safe distance
    assert rig.status()["stop"] == [5.5, 0.5, 3.0]
    assert rig.status()["reason"].startswith("the path ends at (5.50, 0.50, 3), 0.50 m from")
    while rig.status()["state"] == "following":
        rig.reach(rig.requests[-1])
    status = rig.status()
    assert status["state"] == "reached"
    assert status["reason"] == (
        "stopped at (5.50, 0.50, 3), 0.50 m from the goal (5.1, 0.2, 3): the goal is within "
        "the safe distance (1 cell) of an obstacle, so the path ends at the centre of its cell"
    )
    assert f"goal (5.1, 0.2, 3) reached; {status['reason']}" in rig.probe.log_text()


def test_a_goal_reached_exactly_has_no_reason() -> None:
    rig = Rig()
    rig.goal(0.5, 5.5, 3.0)
    while rig.status()["state"] == "following":
        rig.reach(rig.requests[-1])
    assert rig.status()["state"] == "reached"
    assert rig.status()["reason"] == "" and rig.status()["stop"] == [0.5, 5.5, 3.0]


def test_a_refused_reconfigure_sets_the_parameters_back() -> None:
    rig = Rig()
    rig.graph.set_param("/path_planner/safe_distance", -1)
    response = rig.graph.call_service("/path_planner/reconfigure", Trigger, TriggerRequest())
    assert not response.success  # type: ignore[attr-defined]
    assert f"kept safe_distance=1 planner={DEFAULT_PLANNER}" in response.message  # type: ignore[attr-defined]
    # the parameter server says what the node uses, as fly.launch set it (not -1)
    assert rig.node.params.safe_distance == 1
    assert not rig.graph.has_param("/path_planner/safe_distance")
    rig.graph.set_param("/path_planner/safe_distance", 2)
    assert rig.graph.call_service("/path_planner/reconfigure", Trigger, TriggerRequest()).success  # type: ignore[attr-defined]
    rig.graph.set_param("/path_planner/safe_distance", -1)
    rig.graph.set_param("/path_planner/planner", "teleport")
    rig.graph.call_service("/path_planner/reconfigure", Trigger, TriggerRequest())
    assert rig.graph.get_param("/path_planner/safe_distance") == 2
    assert not rig.graph.has_param("/path_planner/planner")


def test_a_goal_given_up_before_its_plan_was_due_is_not_planned() -> None:
    rig = Rig()
    rig.probe.send("/uav/input/goal", Vector3(x=7.5, y=0.5, z=5.0))
    rig.probe.send("/uav/input/goal", Vector3(x=math.nan, y=1.0, z=5.0))
    rig.graph.spin(0.01)
    assert rig.status()["state"] == "failed"
    assert "not a finite number" in rig.status()["reason"]
    assert rig.node.plans == 0 and rig.paths[-1].poses == []


def test_replan_blocked_keeps_a_path_the_new_map_leaves_clear_and_replans_one_it_blocks() -> None:
    unknown = ["????????"] * 6
    rig = Rig({"unknown": "free", "replan": "blocked"}, rows=unknown)
    rig.goal(7.5, 0.5, 5.0)
    first = rig.path_xy()
    assert first[-1] == (7.5, 0.5) and rig.status()["plans"] == 1  # straight through unknown
    # Seen: a wall far above the path: the path stays as it is.
    rig.probe.send("/map", grid_from_rows(["..####..", *(["????????"] * 5)]))
    rig.graph.spin(0.01)
    assert rig.status()["plans"] == 1 and rig.path_xy() == first
    # Seen: a wall across the path: planned again, around it, through what is still unknown.
    rig.probe.send("/map", grid_from_rows([*(["????????"] * 3), *(["....#..."] * 3)]))
    rig.graph.spin(0.01)
    assert rig.status()["plans"] == 2
    path = rig.path_xy()
    assert path[-1] == (7.5, 0.5) and max(y for _, y in path) > 3.0


def test_unknown_blocked_plans_only_through_known_cells() -> None:
    rows = ["........", "????????", "????????", "????????", "????????", "........"]
    rig = Rig({"unknown": "blocked", "safe_distance": 0}, rows=rows)
    rig.goal(7.5, 5.5, 5.0)
    assert rig.status()["state"] == "failed"
    free = Rig({"unknown": "free", "safe_distance": 0}, rows=rows)
    free.goal(7.5, 5.5, 5.0)
    assert free.status()["state"] == "following"
    with pytest.raises(ParameterError, match="unknown must be free or blocked"):
        Rig({"unknown": "maybe"})
    with pytest.raises(ParameterError, match="replan must be always or blocked"):
        Rig({"replan": "sometimes"})


@pytest.mark.parametrize(
    ("min_clearance", "resolution", "cells"),
    [
        (0.35, 1.0, 0),
        (0.35, 0.5, 1),
        (0.35, 0.25, 1),
        (0.35, 0.1, 3),
        (0.0, 0.5, 0),
        (0.25, 0.5, 0),
    ],
)
def test_margin_cells_keep_the_cell_centres_min_clearance_away(
    min_clearance: float, resolution: float, cells: int
) -> None:
    # A cell centre k cells off an obstacle keeps (k + 1/2) cells from it.
    assert margin_cells(min_clearance, resolution) == cells
    assert (cells + 0.5) * resolution >= min_clearance - 1e-9
    assert cells == 0 or (cells - 0.5) * resolution < min_clearance


def test_fine_cells_raise_the_safe_distance_planned_with() -> None:
    params = PathPlannerParams(safe_distance=0)
    assert params.options(1.0).safe_distance == 0  # 1 m cells: centres 0.5 m off, enough
    assert params.options(0.5).safe_distance == 1
    assert PathPlannerParams(safe_distance=2).options(0.5).safe_distance == 2
    assert params.options().safe_distance == 0
