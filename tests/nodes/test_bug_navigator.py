"""bug_navigator: setpoints from scans, the status with hit and leave points, bad input."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from dronenav.graph import LocalGraph, ParameterError
from dronenav.msgs import LaserScan, String, Vector3
from dronenav.nodes.bug_navigator import BugNavigatorNode
from tests.nodes.helpers import Probe, pose


def scan(ranges: list[float], increment: float | None = None) -> LaserScan:
    n = len(ranges)
    step = 2 * math.pi / n if increment is None else increment
    return LaserScan(
        angle_min=-math.pi,
        angle_max=-math.pi + (n - 1) * step,
        angle_increment=step,
        range_min=0.05,
        range_max=10.0,
        ranges=np.asarray(ranges, dtype=np.float32),
    )


def started(params: dict[str, object] | None = None) -> tuple[LocalGraph, Probe]:
    graph = LocalGraph()
    graph.set_param("/bug_navigator", params or {"algorithm": "bug1"})
    probe = Probe(graph)
    BugNavigatorNode(graph)
    probe.send("/uav/sensors/gps", pose(0.0, 0.0, 5.0))
    graph.spin(0.1)
    return graph, probe


def statuses(probe: Probe) -> list[dict[str, object]]:
    return [json.loads(s.data) for s in probe.seen["/uav/planner/status"]]


def test_a_clear_scan_heads_for_the_goal_at_its_altitude() -> None:
    graph, probe = started()
    probe.record("/uav/planner/status", String)
    requests = probe.record("/uav/input/position_request", Vector3)
    probe.send("/uav/input/goal", Vector3(x=0.0, y=10.0, z=5.0))
    probe.send("/uav/sensors/scan", scan([math.inf] * 8))
    graph.spin(0.1)
    assert (requests[-1].x, requests[-1].y, requests[-1].z) == pytest.approx((0.0, 0.8, 5.0))
    last = statuses(probe)[-1]
    assert last["state"] == "following" and last["mode"] == "motion-to-goal"
    assert last["navigator"] == "bug1" and last["hit_points"] == []


def test_a_wall_ahead_is_a_hit_point_and_boundary_following() -> None:
    graph, probe = started()
    probe.record("/uav/planner/status", String)
    requests = probe.record("/uav/input/position_request", Vector3)
    probe.send("/uav/input/goal", Vector3(x=0.0, y=10.0, z=5.0))
    # 8 beams from -180 degrees: the one at +90 (toward the goal, +y) meets a wall 0.9 m away
    ranges = [math.inf] * 8
    ranges[6] = 0.9
    probe.send("/uav/sensors/scan", scan(ranges))
    graph.spin(0.1)
    last = statuses(probe)[-1]
    assert last["mode"] == "boundary-following" and last["hit_points"] == [[0.0, 0.0]]
    # the wall on the right: it turns left (-x), a little away from the wall
    assert requests[-1].x < -0.7 and requests[-1].y < 0.0


def test_a_scan_whose_ranges_disagree_with_its_angles_is_skipped_and_logged() -> None:
    graph, probe = started()
    requests = probe.record("/uav/input/position_request", Vector3)
    probe.send("/uav/input/goal", Vector3(x=0.0, y=10.0, z=5.0))
    bad = scan([1.0] * 8, increment=0.1)
    bad.angle_max = math.pi  # 63 beams' angles, 8 ranges
    probe.send("/uav/sensors/scan", bad)
    graph.spin(0.1)
    assert requests == []
    assert "ignoring a scan on /uav/sensors/scan: 8 ranges" in probe.log_text("/bug_navigator")
    # NaN and negative readings are no return, not obstacles
    probe.send("/uav/sensors/scan", scan([math.nan, -1.0] * 4))
    graph.spin(0.1)
    assert len(requests) == 1 and requests[0].y == pytest.approx(0.8)


def test_reaching_the_goal_says_reached() -> None:
    graph, probe = started()
    probe.record("/uav/planner/status", String)
    probe.send("/uav/input/goal", Vector3(x=0.2, y=0.2, z=5.0))
    probe.send("/uav/sensors/scan", scan([math.inf] * 8))
    graph.spin(0.1)
    assert statuses(probe)[-1]["state"] == "reached"


def test_a_goal_that_is_not_finite_is_refused() -> None:
    graph, probe = started()
    probe.send("/uav/input/goal", Vector3(x=math.nan, y=0.0, z=5.0))
    graph.spin(0.1)
    assert "ignoring goal on /uav/input/goal: x is nan" in probe.log_text("/bug_navigator")


def test_a_bad_algorithm_is_named() -> None:
    graph = LocalGraph()
    graph.set_param("/bug_navigator", {"algorithm": "bug9"})
    with pytest.raises(ParameterError, match="algorithm"):
        BugNavigatorNode(graph)
