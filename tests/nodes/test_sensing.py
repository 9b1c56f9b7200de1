"""range_sensor and slam_mapping: scans from the world, a map from the scans, bad scans."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from dronenav.graph import LocalGraph, ParameterError
from dronenav.maps import grid_to_array, world_to_cell
from dronenav.maps.exploration import frontier_cells
from dronenav.msgs import GridCells, LaserScan, MapMetaData, OccupancyGrid
from dronenav.nodes.range_sensor import RangeSensor
from dronenav.nodes.slam_mapping import SlamMapping, scan_problem
from tests.nodes.helpers import Probe, grid_from_rows, pose

WORLD = [
    "##########",
    "#........#",
    "#........#",
    "#...##...#",
    "#........#",
    "##########",
]


def test_range_sensor_scans_the_world_at_its_rate() -> None:
    graph = LocalGraph()
    graph.set_param("/range_sensor", {"beams": 4, "rate": 5.0, "range_max": 20.0})
    probe = Probe(graph)
    scans = probe.record("/uav/sensors/scan", LaserScan)
    RangeSensor(graph)
    probe.send("/map", grid_from_rows(WORLD))
    probe.send("/uav/sensors/gps", pose(2.5, 2.5, 5.0))
    graph.spin(1.0)
    assert 4 <= len(scans) <= 5
    scan = scans[-1]
    assert scan.header.frame_id == "base_link" and scan.range_max == 20.0
    assert (scan.angle_min, scan.angle_increment) == (
        pytest.approx(-math.pi),
        pytest.approx(math.pi / 2),
    )
    # Beams at -180, -90, 0, 90 degrees from (2.5, 2.5) in a box whose walls end at x = 1
    # and 9, y = 1 and 5; the block at x 4..6, y 2..3 is in the way at 0 degrees.
    assert scan.ranges.tolist() == pytest.approx([1.5, 1.5, 1.5, 2.5])


def test_range_sensor_noise_is_the_same_for_the_same_seed() -> None:
    def ranges(seed: int) -> list[float]:
        graph = LocalGraph()
        graph.set_param("/range_sensor", {"beams": 16, "noise": 0.05, "seed": seed})
        probe = Probe(graph)
        scans = probe.record("/uav/sensors/scan", LaserScan)
        RangeSensor(graph)
        probe.send("/map", grid_from_rows(WORLD))
        probe.send("/uav/sensors/gps", pose(2.5, 2.5, 5.0))
        graph.spin(0.5)
        return [float(v) for s in scans for v in s.ranges]

    assert ranges(1) == ranges(1) != ranges(2)


def test_range_sensor_refuses_bad_parameters() -> None:
    graph = LocalGraph()
    graph.set_param("/range_sensor/beams", 0)
    with pytest.raises(ParameterError, match="beams"):
        RangeSensor(graph)


def _scan(ranges: list[float], increment: float = math.pi / 2) -> LaserScan:
    n = len(ranges)
    return LaserScan(
        angle_min=-math.pi,
        angle_max=-math.pi + (n - 1) * increment,
        angle_increment=increment,
        range_min=0.05,
        range_max=10.0,
        ranges=np.array(ranges, dtype=np.float32),
    )


def _mapper(graph: LocalGraph, probe: Probe) -> SlamMapping:
    mapper = SlamMapping(graph)
    probe.send("/map_metadata", grid_from_rows(WORLD).info)
    probe.send("/uav/sensors/gps", pose(2.5, 2.5, 5.0))
    graph.spin(0.1)
    return mapper


def test_slam_mapping_builds_the_map_from_scans_and_publishes_it() -> None:
    graph = LocalGraph()
    probe = Probe(graph)
    maps = probe.record("/map", OccupancyGrid)
    mapper = _mapper(graph, probe)
    assert maps and (maps[0].data == -1).all()  # the empty map first, the world's size
    assert (maps[0].info.width, maps[0].info.height) == (10, 6)
    for _ in range(3):
        probe.send("/uav/sensors/scan", _scan([1.5, 1.5, 1.5, 2.5]))
        graph.spin(0.1)
    graph.spin(1.0)
    cells = grid_to_array(maps[-1])
    assert mapper.scans == 3
    assert cells[2, 2] < 50 and cells[2, 0] > 50  # the drone's cell free; the wall west
    assert cells[2, 4] > 50 and cells[5, 2] > 50 and cells[0, 2] > 50  # east, north, south
    assert cells[4, 2] < 50  # on the way north
    assert cells[2, 1] < 50 and cells[2, 3] < 50
    assert cells[3, 8] == -1  # no beam went there


def test_slam_mapping_publishes_the_frontiers_the_explorer_would_fly_to() -> None:
    graph = LocalGraph()
    graph.set_param("/slam_mapping/frontier_clearance", 1)
    probe = Probe(graph)
    maps = probe.record("/map", OccupancyGrid)
    frontiers = probe.record("/slam_mapping/frontiers", GridCells)
    _mapper(graph, probe)
    for _ in range(3):
        probe.send("/uav/sensors/scan", _scan([1.5, 1.5, 1.5, 2.5]))
        graph.spin(0.1)
    graph.spin(1.0)
    assert frontiers, "no frontiers while a subscriber listens"
    last, grid = frontiers[-1], maps[-1]
    assert last.header.frame_id == "map" and last.cell_width == grid.info.resolution
    col, row = world_to_cell(grid, 2.5, 2.5)
    expected = frontier_cells(grid_to_array(grid), (row, col), 1)
    assert len(expected) > 0
    got = sorted(world_to_cell(grid, p.x, p.y)[::-1] for p in last.cells)
    assert got == sorted(tuple(map(int, c)) for c in expected)


@pytest.mark.parametrize(
    ("scan", "said"),
    [
        (dataclasses.replace(_scan([1.0, 1.0, 1.0]), angle_max=3.0), "make"),
        (_scan([1.0, math.nan, 1.0, 1.0]), "NaN"),
        (_scan([1.0, -2.0, 1.0, 1.0]), "below 0"),
    ],
)
def test_slam_mapping_skips_a_bad_scan_and_keeps_its_map(scan: LaserScan, said: str) -> None:
    assert said in (scan_problem(scan) or "")
    graph = LocalGraph()
    probe = Probe(graph)
    maps = probe.record("/map", OccupancyGrid)
    mapper = _mapper(graph, probe)
    probe.send("/uav/sensors/scan", _scan([1.5, 1.5, 1.5, 2.5]))
    graph.spin(1.1)
    before = maps[-1].data.copy()
    probe.send("/uav/sensors/scan", scan)
    graph.spin(1.1)
    assert mapper.skipped == 1 and mapper.scans == 1
    assert (maps[-1].data == before).all()
    assert "skipping a scan on /uav/sensors/scan" in probe.log_text("/slam_mapping")
    assert said in probe.log_text("/slam_mapping")


def test_slam_mapping_skips_a_scan_from_outside_the_map() -> None:
    graph = LocalGraph()
    probe = Probe(graph)
    mapper = _mapper(graph, probe)
    probe.send("/uav/sensors/gps", pose(50.0, 2.5, 5.0))
    probe.send("/uav/sensors/scan", _scan([1.5, 1.5, 1.5, 2.5]))
    graph.spin(0.1)
    assert mapper.skipped == 1 and mapper.scans == 0
    assert "outside the map" in probe.log_text("/slam_mapping")
    assert mapper.grid is not None and not mapper.grid.known.any()


def test_slam_mapping_takes_its_geometry_from_parameters() -> None:
    graph = LocalGraph()
    graph.set_param("/slam_mapping", {"resolution": 0.5, "width": 8, "height": 4, "origin_x": -2.0})
    probe = Probe(graph)
    maps = probe.record("/map", OccupancyGrid)
    SlamMapping(graph)
    graph.spin(0.1)
    assert (maps[0].info.width, maps[0].info.resolution) == (8, 0.5)
    assert maps[0].info.origin.position.x == -2.0
    probe.send("/map_metadata", MapMetaData(width=3, height=3, resolution=1.0))
    graph.spin(0.1)
    assert maps[-1].info.width == 8  # the metadata is not even listened to


def test_slam_mapping_refuses_a_size_without_cells() -> None:
    graph = LocalGraph()
    graph.set_param("/slam_mapping", {"resolution": 0.5})
    with pytest.raises(ParameterError, match="width and height"):
        SlamMapping(graph)


def test_slam_mapping_refuses_a_grid_too_big_to_hold() -> None:
    graph = LocalGraph()
    graph.set_param("/slam_mapping", {"resolution": 0.01, "width": 20000, "height": 20000})
    with pytest.raises(ParameterError, match="more than the 100,000,000"):
        SlamMapping(graph)
    graph = LocalGraph()
    probe = Probe(graph)
    mapper = SlamMapping(graph)
    probe.send("/map_metadata", MapMetaData(width=1520, height=4294967295, resolution=0.05))
    graph.spin(0.1)
    assert mapper.grid is None
    assert "ignoring /map_metadata" in probe.log_text("/slam_mapping")
