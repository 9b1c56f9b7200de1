"""state_safety: the virtual cage, its defaults, the state machine and toggle_cage."""

from __future__ import annotations

import math

import pytest

from dronenav.graph import LocalGraph
from dronenav.maps import make_grid
from dronenav.msgs import SetBool, SetBoolRequest, String, Vector3
from dronenav.nodes.state_safety import REQUEST_MARGIN, StateSafety, StateSafetyParams, cage_for
from tests.nodes.helpers import Probe, pose


def setup(params: dict[str, object] | None = None) -> tuple[LocalGraph, Probe, StateSafety]:
    graph = LocalGraph()
    if params:
        graph.set_param("/state_safety", params)
    probe = Probe(graph)
    probe.record("/uav/input/position", Vector3)
    probe.record("/uav/safety/refused", Vector3)
    probe.record("/uav/state", String)
    node = StateSafety(graph)
    graph.spin(0.01)
    return graph, probe, node


def states(probe: Probe) -> list[str]:
    return [s.data for s in probe.seen["/uav/state"]]


def test_cage_defaults_to_the_map_and_ten_metres() -> None:
    params = StateSafetyParams()
    cage = cage_for(params, (-10.0, 10.0, -5.0, 15.0))
    assert (cage.x_min, cage.x_max, cage.y_min, cage.y_max) == (-10, 10, -5, 15)
    assert (cage.z_min, cage.z_max) == (0.0, 10.0)
    cage = cage_for(StateSafetyParams(cage_x=3.0, cage_z=4.0), (-10.0, 10.0, -5.0, 15.0))
    assert (cage.x_min, cage.x_max, cage.y_min, cage.y_max, cage.z_max) == (-3, 3, -5, 15, 4)


def test_accepts_a_request_in_the_cage_then_hovers_when_reached() -> None:
    graph, probe, _ = setup({"virtual_cage": {"x": 5.0, "y": 5.0, "z": 6.0}})
    probe.send("/uav/sensors/gps", pose(0.0, 0.0, 0.0))
    probe.send("/uav/input/position_request", Vector3(x=4.0, y=-4.0, z=5.0))
    graph.spin(0.1)
    assert probe.seen["/uav/input/position"] == [Vector3(x=4.0, y=-4.0, z=5.0)]
    assert states(probe) == ["HOVERING", "VERIFYING", "MOVING"]
    probe.send("/uav/sensors/gps", pose(3.8, -4.1, 4.9))
    graph.spin(0.1)
    assert states(probe)[-1] == "HOVERING"
    assert graph.topic_info("/uav/state").latched


def test_refuses_a_request_outside_the_cage_and_holds() -> None:
    graph, probe, _ = setup({"virtual_cage": {"x": 5.0, "y": 5.0, "z": 6.0}})
    probe.send("/uav/sensors/gps", pose(1.0, 2.0, 3.0))
    for request in (Vector3(x=6.0, y=0.0, z=5.0), Vector3(x=0, y=0, z=7), Vector3(x=0, y=0, z=-1)):
        probe.send("/uav/input/position_request", request)
    graph.spin(0.1)
    assert probe.seen["/uav/safety/refused"] == [
        Vector3(x=6.0, y=0.0, z=5.0),
        Vector3(x=0.0, y=0.0, z=7.0),
        Vector3(x=0.0, y=0.0, z=-1.0),
    ]
    # Each time: hold where the drone is.
    assert probe.seen["/uav/input/position"] == [Vector3(x=1.0, y=2.0, z=3.0)] * 3
    assert states(probe)[-1] == "HOVERING" and "MOVING" not in states(probe)
    assert "outside the virtual cage" in probe.log_text("/state_safety")


def test_cage_from_the_map_when_not_set() -> None:
    graph, probe, _ = setup()
    probe.send("/map_metadata", make_grid([[0] * 4] * 2, 2.0, (-1.0, -2.0, 0.0)).info)
    probe.send("/uav/input/position_request", Vector3(x=6.9, y=1.9, z=9.9))  # in [-1, 7] x [-2, 2]
    probe.send("/uav/input/position_request", Vector3(x=7.1, y=0.0, z=5.0))
    probe.send("/uav/input/position_request", Vector3(x=0.0, y=0.0, z=10.1))
    graph.spin(0.1)
    assert probe.seen["/uav/input/position"][0] == Vector3(x=6.9, y=1.9, z=9.9)
    assert len(probe.seen["/uav/safety/refused"]) == 2


def test_toggle_cage() -> None:
    graph, probe, node = setup({"virtual_cage": {"x": 1.0, "y": 1.0, "z": 1.0}})
    response = graph.call_service("/state_safety/toggle_cage", SetBool, SetBoolRequest(data=False))
    assert response.success  # type: ignore[attr-defined]
    assert not node.cage_enabled
    probe.send("/uav/input/position_request", Vector3(x=50.0, y=0.0, z=5.0))
    graph.spin(0.1)
    assert probe.seen["/uav/input/position"] == [Vector3(x=50.0, y=0.0, z=5.0)]
    graph.call_service("/state_safety/toggle_cage", SetBool, SetBoolRequest(data=True))
    probe.send("/uav/input/position_request", Vector3(x=50.0, y=0.0, z=5.0))
    graph.spin(0.1)
    assert len(probe.seen["/uav/safety/refused"]) == 1


def test_a_request_that_is_not_finite_is_refused() -> None:
    graph, probe, _ = setup()
    probe.send("/uav/input/position_request", Vector3(x=math.nan, y=0.0, z=1.0))
    graph.spin(0.1)
    assert len(probe.seen["/uav/safety/refused"]) == 1
    assert "not a finite number" in probe.log_text("/state_safety")


@pytest.mark.parametrize("name", ["x", "y", "z"])
def test_a_cage_extent_must_be_positive(name: str) -> None:
    graph = LocalGraph()
    graph.set_param(f"/state_safety/virtual_cage/{name}", -1.0)
    with pytest.raises(ValueError, match=f"/state_safety: virtual_cage/{name}"):
        StateSafety(graph)


def test_a_request_on_the_cage_boundary_is_refused_the_drone_on_it_is_inside() -> None:
    # The drone settling on a setpoint overshoots it by up to a centimetre: a request must lie
    # REQUEST_MARGIN inside the sides and top; the drone itself is out only beyond them.
    cage = cage_for(StateSafetyParams(cage_x=2.0, cage_y=2.0), None)
    assert cage.contains(0.0, 0.0, 10.0) and not cage.accepts(0.0, 0.0, 10.0)
    assert cage.accepts(0.0, 0.0, 10.0 - REQUEST_MARGIN)
    assert not cage.accepts(2.0, 0.0, 5.0) and cage.accepts(1.9, -1.9, 5.0)
    assert cage.accepts(0.0, 0.0, 0.0)  # the floor: the ground holds the drone


def test_a_request_at_the_cage_height_is_refused_with_the_reason() -> None:
    graph, probe, _ = setup({"virtual_cage": {"x": 5.0, "y": 5.0, "z": 6.0}})
    probe.send("/uav/sensors/gps", pose(1.0, 1.0, 3.0))
    probe.send("/uav/input/position_request", Vector3(x=1.0, y=1.0, z=6.0))
    graph.spin(0.1)
    assert probe.seen["/uav/safety/refused"] == [Vector3(x=1.0, y=1.0, z=6.0)]
    assert "within 0.05 m of the boundary of the virtual cage" in probe.log_text("/state_safety")
