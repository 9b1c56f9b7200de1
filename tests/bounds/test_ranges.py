"""Map values and parameters that parse but break physics are refused where they enter (map
file, editor save, launch args, reconfigure, the bridge), naming the range they must lie in."""

from __future__ import annotations

import http.client
import json
import subprocess
import sys
import time
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from dronenav.graph import LocalGraph, ParameterError
from dronenav.maps import MapError, load_map, make_grid, save_map
from dronenav.msgs import OccupancyGrid, PoseStamped, Trigger, TriggerRequest, TriggerResponse
from dronenav.nodes.path_planner import PathPlanner
from dronenav.nodes.position_controller import PositionController
from dronenav.nodes.quadrotor_sim import QuadrotorSim
from dronenav.nodes.state_safety import StateSafety
from dronenav.planning import InvalidOptionError, PlanOptions
from dronenav.web.maps_api import WebError, parse_upload
from dronenav.web.server import WebConfig, WebServer
from tests.bounds.attacks import map_yaml
from tests.nodes.helpers import Probe, grid_from_rows
from tests.support import ROOT
from tests.web.uploads import sample_cells, upload_body

RESOLUTION = r"resolution must lie in \[0.001, 1000\] metres per cell, got "


@pytest.mark.parametrize(
    ("values", "message"),
    [
        ({"resolution": "1e-320"}, RESOLUTION + "1e-320"),
        ({"resolution": "1e308"}, RESOLUTION + "1e"),
        (
            {"origin": "[1e308, 0, 0]"},
            r"origin\[0\] must lie in \[-1e\+06, 1e\+06\] m, got 1e\+308",
        ),
        ({"origin": "[0, -2e6, 0]"}, r"origin\[1\] must lie in \[-1e\+06, 1e\+06\] m"),
        ({"origin": "[0, 0, 1e30]"}, r"origin\[2\] must lie in \[-6.28319, 6.28319\] rad"),
        ({"origin": "[0, 0, 100000000000000000000000000000000000000000]"}, r"origin\[2\]"),
        (
            {"resolution": "999"},
            r"the map's width \(4 cells x 999 m\) must lie in \[0, 100000\] m, got 3996",
        ),
    ],
)
def test_map_files_outside_the_physical_ranges(
    tmp_path: Path, values: dict[str, str], message: str
) -> None:
    path = map_yaml(tmp_path, **values)
    if "999" in values.get("resolution", ""):
        Image.fromarray(np.full((3, 4), 254, dtype=np.uint8)).save(tmp_path / "ok.png")
        path.write_text(path.read_text().replace("resolution: 999", "resolution: 999.0"))
        # a 4 x 3 map of 999 m cells is only 4 km: make it 101 cells wide (101 km)
        Image.fromarray(np.full((3, 101), 254, dtype=np.uint8)).save(tmp_path / "ok.png")
        message = message.replace("4 cells", "101 cells").replace("3996", "100899")
    with pytest.raises(MapError, match=message):
        load_map(path)


def test_the_lab_maps_still_load(lab_maps: Path) -> None:
    loaded = [load_map(p) for p in sorted(lab_maps.glob("*.yaml"))]
    assert loaded


def test_save_map_refuses_what_the_loader_would(tmp_path: Path) -> None:
    grid = make_grid(np.zeros((2, 2), dtype=np.int8), 1.0, (0.0, 0.0, 0.0))
    grid.info.origin.position.x = 1e308
    with pytest.raises(MapError, match=r"save_map: origin\[0\] must lie in"):
        save_map(grid, tmp_path / "far")
    assert list(tmp_path.iterdir()) == []
    with pytest.raises(MapError, match=RESOLUTION):
        make_grid(np.zeros((2, 2), dtype=np.int8), 1e-320, (0.0, 0.0, 0.0))


@pytest.mark.parametrize(
    ("extra", "message"),
    [
        ({"resolution": 1e-320}, "'resolution' must lie in [0.001, 1000] metres per cell"),
        ({"origin": [1e308, 0, 0]}, "'origin' origin[0] must lie in [-1e+06, 1e+06] m"),
        ({"resolution": 900.0}, "the map's width (8 cells x 900 m) must lie in [0, 100000] m"),
    ],
)
def test_the_editor_save_refuses_values_outside_the_ranges(
    extra: dict[str, object], message: str
) -> None:
    body = upload_body(sample_cells(), **extra)
    if "900" in message:
        body = upload_body(np.zeros((2, 200), dtype=np.int8), **extra)
        message = message.replace("8 cells", "200 cells")
    with pytest.raises(WebError) as info:
        parse_upload(body)
    assert info.value.status == 400
    assert message in str(info.value)


@pytest.fixture
def web(tmp_path: Path) -> Iterator[WebServer]:
    server = WebServer(WebConfig(bridge_port=9191, maps_dir=tmp_path / "maps", port=0))
    server.start()
    yield server
    server.stop()


def test_the_editor_save_over_http(web: WebServer, tmp_path: Path) -> None:
    for extra in ({"resolution": 1e-320}, {"origin": [1e308, 0.0, 0.0]}):
        data = json.dumps(upload_body(sample_cells(), name="bad", **extra)).encode()
        conn = http.client.HTTPConnection("127.0.0.1", web.port, timeout=10)
        conn.request("POST", "/api/maps", body=data, headers={"Content-Type": "application/json"})
        resp = conn.getresponse()
        text = resp.read().decode()
        conn.close()
        assert resp.status == 400, text
        assert "must lie in" in text
    assert not (tmp_path / "maps" / "bad.yaml").exists()


def test_safe_distance_at_launch_is_refused_with_its_range() -> None:
    start = time.monotonic()
    done = subprocess.run(
        [
            sys.executable,
            "-m",
            "dronenav",
            "launch",
            "fly.launch",
            "safe_distance:=99999999999999999999",
            "--no-bridge",
        ],
        capture_output=True,
        text=True,
        timeout=90,
        cwd=ROOT,
        check=False,
    )
    assert time.monotonic() - start < 60
    assert done.returncode == 2, done.stderr[-2000:]
    last = done.stderr.strip().splitlines()[-1]
    assert last.endswith(
        "/path_planner: safe_distance must lie in [0, 1000] cells, got 99999999999999999999"
    ), last


def test_plan_options_and_the_planner_node_share_the_range() -> None:
    with pytest.raises(InvalidOptionError, match=r"safe_distance must lie in \[0, 1000\] cells"):
        PlanOptions(safe_distance=10**20)
    graph = LocalGraph()
    graph.set_param("/path_planner/safe_distance", 10**20)
    with pytest.raises(
        ParameterError, match=r"/path_planner: safe_distance must lie in \[0, 1000\]"
    ):
        PathPlanner(graph)


def test_reconfigure_refuses_a_safe_distance_out_of_range() -> None:
    graph = LocalGraph()
    PathPlanner(graph)
    graph.set_param("/path_planner/safe_distance", 99999999999999999999)
    response = graph.call_service("/path_planner/reconfigure", Trigger, TriggerRequest())
    assert isinstance(response, TriggerResponse)
    assert response.success is False
    assert "safe_distance must lie in [0, 1000] cells" in response.message


@pytest.mark.parametrize(
    ("node", "params", "message"),
    [
        (PositionController, {"max_speed": 1e20}, r"max_speed must lie in \[0.01, 50\] m/s"),
        (PositionController, {"rate": 1e9}, r"rate must lie in \[1, 1000\] Hz"),
        (
            StateSafety,
            {"virtual_cage": {"x": 1e20}},
            r"virtual_cage/x must lie in \[0.1, 100000\] m",
        ),
        (StateSafety, {"virtual_cage": {"z": 1e6}}, r"virtual_cage/z must lie in \[0.1, 1000\] m"),
        (QuadrotorSim, {"start_x": 1e308}, r"start_x must lie in \[-1e\+06, 1e\+06\] m"),
        (QuadrotorSim, {"start_z": 10**400}, r"start_z must be a finite number"),
    ],
)
def test_node_parameters_outside_their_ranges(
    node: type, params: dict[str, object], message: str
) -> None:
    graph = LocalGraph()
    graph.set_param(f"/{node.DEFAULT_NAME}", params)
    with pytest.raises(ParameterError, match=message):
        node(graph)


def test_a_map_from_the_graph_outside_the_ranges_is_ignored_not_flown() -> None:
    graph = LocalGraph()
    probe = Probe(graph)
    poses = probe.record("/uav/sensors/gps", PoseStamped)
    QuadrotorSim(graph)
    grid = grid_from_rows(["..", ".."])
    grid.info.resolution = 1e-320  # as a bridge client could publish it
    probe.send("/map", grid)
    graph.spin(0.25)
    far = grid_from_rows(["..", ".."])
    far.info.origin.position.x = 1e308
    probe.send("/map", far)
    graph.spin(0.25)
    assert len(poses) >= 49  # still flying: no OverflowError 100 times a second
    text = probe.log_text("/quadrotor_sim")
    assert "ignoring the map on /map: resolution must lie in" in text
    assert "ignoring the map on /map: origin[0] must lie in" in text
    assert isinstance(grid, OccupancyGrid)
