"""The whole stack from fly.launch: a map change at run time replans the flight in progress."""

from __future__ import annotations

import json

from dronenav.graph import LocalGraph
from dronenav.launch import launch
from dronenav.msgs import (
    Bool,
    LoadMap,
    LoadMapRequest,
    LoadMapResponse,
    OccupancyGrid,
    String,
    Vector3,
)
from dronenav.nodes import get_node_type
from tests.nodes.helpers import Probe


def test_change_map_in_flight_replans_without_restarting_anything() -> None:
    graph = LocalGraph()
    launched = launch("fly.launch", {"map_file": "medium0"}, graph, node_types=get_node_type)
    probe = Probe(graph)
    statuses = probe.record("/uav/planner/status", String)
    maps = probe.record("/map", OccupancyGrid)
    hits = probe.record("/uav/sensors/collision", Bool)
    graph.spin(1.0)
    names = graph.node_names()
    probe.send("/uav/input/goal", Vector3(x=0.0, y=7.0, z=5.0))
    graph.spin(1.0)
    first = json.loads(statuses[-1].data)
    assert first["state"] == "following" and first["plans"] == 1
    response = graph.call_service("/change_map", LoadMap, LoadMapRequest(map_url="gap"))
    assert isinstance(response, LoadMapResponse) and response.result == 0
    graph.spin(60.0, until=lambda: json.loads(statuses[-1].data)["state"] == "reached")
    last = json.loads(statuses[-1].data)
    assert last["state"] == "reached"
    assert last["plans"] == 2  # replanned once, on the new map
    assert [m.info.width for m in maps] == [20, 20]
    assert graph.node_names() == names  # nothing restarted
    assert hits == []
    launched.close()
