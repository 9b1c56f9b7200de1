"""path_planner's per-map and per-goal work: the same numbers as the whole-map rules, with work
that follows the zone, the path and the segments rather than the map's size."""

from __future__ import annotations

import math

import numpy as np
import pytest

from dronenav.graph import LocalGraph, Node
from dronenav.msgs import Int32MultiArray, Vector3
from dronenav.nodes.path_planner import (
    PathPlanner,
    _blocked_near,
    inflated_grid,
    point_clearances,
    segment_clearance,
    zone_distance,
)
from dronenav.planning import Inflation, PlanOptions, build_cost_grid, obstacle_distance
from tests.nodes.helpers import Probe, grid_from_rows, pose
from tests.nodes.test_path_planner import ROWS


def random_maps(count: int, seed: int) -> list[np.ndarray]:
    rng = np.random.default_rng(seed)
    maps = []
    for _ in range(count):
        shape = (int(rng.integers(1, 40)), int(rng.integers(1, 40)))
        occupancy = np.where(rng.random(shape) < rng.random() * 0.3, 100, 0)
        occupancy[rng.random(shape) < 0.05] = -1
        maps.append(occupancy.astype(np.int8))
    return maps


def whole_map_picture(cost, occupancy):  # type: ignore[no-untyped-def]
    """The picture from scipy's transform over the whole map (the rule the node's picture
    follows)."""
    out = np.zeros(cost.shape, dtype=np.int8)
    zone = cost.inflated & ~cost.blocked
    if zone.any():
        distance = obstacle_distance(cost.blocked, cost.inflation)
        radius = max(cost.safe_distance, 1)
        shade = np.clip(np.round(99.0 * (radius + 1 - distance) / radius), 1, 99)
        out[zone] = shade[zone].astype(np.int8)
    out[cost.blocked] = 100
    out[occupancy < 0] = -1
    return out


@pytest.mark.parametrize("inflation", ["square", "circle"])
@pytest.mark.parametrize("safe_distance", [0, 1, 2, 3, 5])
def test_the_inflated_picture_matches_the_whole_map_transform(
    inflation: str, safe_distance: int
) -> None:
    options = PlanOptions(safe_distance=safe_distance, inflation=Inflation(inflation))
    for occupancy in [*random_maps(25, safe_distance), np.zeros((4, 6), np.int8)]:
        cost = build_cost_grid(occupancy, options)
        assert (
            inflated_grid(cost, occupancy).tolist() == whole_map_picture(cost, occupancy).tolist()
        )
        zone, distance = zone_distance(cost)
        expected = obstacle_distance(cost.blocked, cost.inflation).ravel()[zone]
        if safe_distance:
            np.testing.assert_array_equal(distance, expected)  # bit for bit
        assert zone.tolist() == np.flatnonzero(cost.inflated & ~cost.blocked).tolist()


def sampled_near(blocked: np.ndarray, pa: np.ndarray, pb: np.ndarray, m: int) -> np.ndarray:
    """The rule spelled out: every blocked cell within ``m`` (Chebyshev) of a sample."""
    n = max(math.ceil(float(np.hypot(*(pb - pa))) * 2), 1) + 1
    samples = np.unique(np.rint(pa + np.linspace(0.0, 1.0, n)[:, None] * (pb - pa)), axis=0)
    span = np.arange(-m, m + 1)
    offsets = np.stack(np.meshgrid(span, span, indexing="ij"), axis=-1).reshape(-1, 2)
    cells = (samples.astype(np.int64)[:, None, :] + offsets[None, :, :]).reshape(-1, 2)
    rows, cols = blocked.shape
    inside = (cells[:, 0] >= 0) & (cells[:, 0] < rows) & (cells[:, 1] >= 0) & (cells[:, 1] < cols)
    cells = cells[inside]
    return np.unique(cells[blocked[cells[:, 0], cells[:, 1]]], axis=0).astype(np.float64)


def test_the_cells_near_a_segment_are_those_near_its_samples() -> None:
    rng = np.random.default_rng(7)
    for _ in range(1500):
        shape = (int(rng.integers(1, 40)), int(rng.integers(1, 40)))
        blocked = rng.random(shape) < rng.random() * 0.3
        pa = rng.uniform(-3, max(shape) + 3, 2)
        pb = pa + rng.normal(0, float(rng.choice([0.0, 1.0, 5.0, 20.0])), 2)
        if rng.random() < 0.3:
            pa, pb = np.rint(pa), np.rint(pb)
        m = int(rng.integers(1, 5))
        got = _blocked_near(blocked, pa, pb, m)
        assert got.tolist() == sampled_near(blocked, pa, pb, m).tolist()


def test_point_clearances_are_each_points_segment_clearance() -> None:
    rng = np.random.default_rng(11)
    for _ in range(400):
        shape = (int(rng.integers(1, 30)), int(rng.integers(1, 30)))
        blocked = rng.random(shape) < rng.random() * 0.3
        points = rng.uniform(-3, max(shape) + 3, (int(rng.integers(1, 12)), 2))
        points[::3] = np.rint(points[::3])  # on cell centres
        points[1::4] = np.rint(points[1::4] * 2) / 2  # on cell borders
        reach = float(rng.choice([0.0, 0.35, 0.85, 2.0]))
        got = point_clearances(blocked, points, reach)
        expected = [segment_clearance(blocked, p, p, reach) for p in points]
        assert got.tolist() == expected


def test_the_search_is_recorded_and_sent_only_while_someone_listens() -> None:
    graph = LocalGraph()
    graph.set_param("/path_planner", {"safe_distance": 0})
    probe = Probe(graph)
    requests = probe.record("/uav/input/position_request", Vector3)
    node = PathPlanner(graph)
    watcher = Node("watcher", graph)
    searches: list[Int32MultiArray] = []
    watching = watcher.create_subscription(
        "/uav/planner/search", Int32MultiArray, searches.append, queue_size=0
    )
    probe.send("/map", grid_from_rows(ROWS))
    probe.send("/uav/sensors/gps", pose(0.5, 0.5, 0.0))
    graph.spin(0.01)

    def goal(x: float, y: float) -> list[tuple[float, float, float]]:
        probe.send("/uav/input/goal", Vector3(x=x, y=y, z=2.0))
        graph.spin(0.01)
        return list(node.waypoints)

    watched = goal(0.5, 5.5)
    assert len(searches) == 1 and len(searches[0].data) > 0
    watching.close()  # nobody listens any more
    assert node.search.subscriber_count() == 0
    goal(7.5, 5.5)
    assert goal(0.5, 5.5) == watched  # the same path, watched or not
    assert len(searches) == 1  # nothing recorded, nothing sent
    assert requests[-1] == Vector3(x=watched[0][0], y=watched[0][1], z=2.0)
