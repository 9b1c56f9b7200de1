"""The packaged fly.launch started with the real node classes on a simulated-clock graph."""

from __future__ import annotations

from pathlib import Path

import pytest

import dronenav.launch
from dronenav.graph import LocalGraph
from dronenav.launch import LaunchError, launch
from dronenav.msgs import OccupancyGrid
from dronenav.nodes import get_node_type
from dronenav.planning import DEFAULT_PLANNER
from tests.launch.helpers import FLY_NODES, write


def test_fly_launch_starts_the_lab_system() -> None:
    graph = LocalGraph()
    with launch(
        "fly.launch",
        {"map_file": "gap.yaml", "safe_distance": "2"},
        graph,
        node_types=get_node_type,
    ) as launched:
        assert [node.name for node in launched.nodes] == FLY_NODES
        assert sorted(graph.node_names()) == sorted(FLY_NODES)
        assert graph.get_param("/path_planner/safe_distance") == 2
        assert graph.get_param("/path_planner/planner") == DEFAULT_PLANNER
        graph.spin(0.5)
        grid = graph.latched_message("/map")
        assert isinstance(grid, OccupancyGrid)
        assert (grid.info.width, grid.info.height, grid.info.resolution) == (20, 20, 1.0)
        assert graph.topic_info("/map").publishers == ("/map_server",)
        assert "/path_planner" in graph.topic_info("/map").subscribers
        assert graph.topic_info("/uav/path").publishers == ("/path_planner",)
        assert graph.topic_info("/uav/sensors/gps").publishers == ("/quadrotor_sim",)
    assert graph.node_names() == []


def test_fly_launch_in_a_namespace_with_a_remap(tmp_path: Path) -> None:
    file = write(
        tmp_path,
        "two.launch",
        """
        <launch>
          <remap from="/uav/path" to="/uav1/path"/>
          <include file="$(find dronenav)/fly.launch" ns="uav1">
            <arg name="map_file" value="gap.yaml"/>
            <arg name="planner" value="dijkstra"/>
          </include>
        </launch>
        """,
    )
    graph = LocalGraph()
    with launch(file, {}, graph, node_types=get_node_type) as launched:
        assert launched.node("/uav1/path_planner").name == "/uav1/path_planner"
        assert graph.get_param("/uav1/path_planner/planner") == "dijkstra"
        assert graph.topic_info("/uav1/path").publishers == ("/uav1/path_planner",)


def test_a_bad_map_file_names_the_node_and_starts_nothing(tmp_path: Path) -> None:
    graph = LocalGraph()
    with pytest.raises(LaunchError) as info:
        launch("fly", {"map_file": str(tmp_path / "absent.yaml")}, graph, node_types=get_node_type)
    message = str(info.value)
    text = (Path(dronenav.launch.__file__).parent / "files" / "fly.launch").read_text()
    line = text[: text.index('<node name="map_server"')].count("\n") + 1
    assert f"fly.launch:{line}:" in message
    assert '<node name="map_server" type="map_server">: failed to start' in message
    assert "absent.yaml" in message
    assert graph.node_names() == []


def test_a_bad_safe_distance_is_the_planners_error() -> None:
    with pytest.raises(LaunchError, match=r"path_planner.*safe_distance"):
        launch("fly", {"safe_distance": "1.5"}, LocalGraph(), node_types=get_node_type)
