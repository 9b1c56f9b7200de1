"""map_server: publishes the map latched, logs as ROS does, changes map at run time."""

from __future__ import annotations

import threading
import time
from typing import Any

import pytest

from dronenav.graph import Clock, ClockMode, LocalGraph, ParameterError, ServiceError
from dronenav.maps import load_map
from dronenav.msgs import (
    GetMap,
    LoadMap,
    LoadMapRequest,
    LoadMapResponse,
    MapMetaData,
    OccupancyGrid,
)
from dronenav.nodes.map_server import MapServer
from tests.nodes.helpers import Probe


def test_publishes_the_map_latched_and_logs_its_size() -> None:
    graph = LocalGraph()
    probe = Probe(graph)
    MapServer(graph, args=("medium0.yaml",))
    late = Probe(graph, "late")  # latched: a late subscriber still gets the map
    maps = late.record("/map", OccupancyGrid)
    metas = late.record("/map_metadata", MapMetaData)
    graph.spin(0.1)
    assert "Read a 20 X 20 map @ 1.000 m/cell" in probe.log_text("/map_server")
    assert len(maps) == 1 and len(metas) == 1
    expected = load_map("medium0")
    assert (maps[0].data == expected.data).all()
    assert maps[0].header.frame_id == "map"
    assert metas[0].width == 20 and metas[0].resolution == 1.0
    assert metas[0].origin.position.x == -10.0
    assert graph.topic_info("/map").latched


def test_map_file_parameter_and_missing_map() -> None:
    graph = LocalGraph()
    graph.set_param("/map_server/map_file", "small0")
    MapServer(graph).close()
    graph.params.delete("/map_server/map_file")
    with pytest.raises(ParameterError, match="map_file"):
        MapServer(graph)
    with pytest.raises(ParameterError, match=r"/map_server: parameter map_file: .*nosuch"):
        MapServer(graph, args=("nosuch.yaml",))


def test_change_map_at_run_time_and_keep_the_old_one_on_error() -> None:
    graph = LocalGraph()
    MapServer(graph, args=("medium0",))
    probe = Probe(graph)
    maps = probe.record("/map", OccupancyGrid)
    graph.spin(0.1)
    response = graph.call_service("/change_map", LoadMap, LoadMapRequest(map_url="small0"))
    assert isinstance(response, LoadMapResponse)
    assert response.result == LoadMapResponse.RESULT_SUCCESS
    assert response.map.info.width == 10
    graph.spin(0.1)
    assert [m.info.width for m in maps] == [20, 10]
    assert "Read a 10 X 10 map @ 1.000 m/cell" in probe.log_text("/map_server")

    bad = graph.call_service("/change_map", LoadMap, LoadMapRequest(map_url="no/such.yaml"))
    assert isinstance(bad, LoadMapResponse)
    assert bad.result == LoadMapResponse.RESULT_MAP_DOES_NOT_EXIST
    graph.spin(0.1)
    assert len(maps) == 2
    assert "no/such.yaml" in probe.log_text("/map_server")
    current = graph.call_service("/static_map", GetMap, GetMap.request())
    assert current.map.info.width == 10  # type: ignore[attr-defined]


def test_change_map_reports_bad_metadata(tmp_path) -> None:  # type: ignore[no-untyped-def]
    yaml = tmp_path / "broken.yaml"
    yaml.write_text("image: missing.pgm\nresolution: -1\norigin: [0, 0, 0]\n")
    graph = LocalGraph()
    MapServer(graph, args=("small0",))
    response = graph.call_service("/change_map", LoadMap, LoadMapRequest(map_url=str(yaml)))
    assert isinstance(response, LoadMapResponse)
    assert response.result == LoadMapResponse.RESULT_INVALID_MAP_METADATA


def test_change_map_loads_beside_the_executor_and_keeps_the_old_map_meanwhile(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    # A map file that takes a while to read (as a 60 MB YAML did for a minute) must stop
    # neither the clock nor the other nodes, and /map keeps the old map until the new is read.
    import dronenav.nodes.map_server as map_server

    reading, release = threading.Event(), threading.Event()

    def slow_load(*args: Any, **kwargs: Any) -> OccupancyGrid:
        reading.set()
        release.wait(timeout=10)
        return load_map(*args, **kwargs)

    graph = LocalGraph(Clock(ClockMode.WALL), service_timeout=10)
    MapServer(graph, args=("medium0",))
    probe = Probe(graph)
    maps = probe.record("/map", OccupancyGrid)
    ticks: list[float] = []
    probe.node.create_timer(0.01, lambda: ticks.append(graph.now()))
    monkeypatch.setattr(map_server, "load_map", slow_load)
    graph.start()
    try:
        answers: list[Any] = []
        caller = threading.Thread(
            target=lambda: answers.append(
                graph.call_service("/change_map", LoadMap, LoadMapRequest(map_url="small0"))
            ),
            daemon=True,
        )
        caller.start()
        assert reading.wait(timeout=5)
        before = len(ticks)
        time.sleep(0.5)
        assert len(ticks) - before >= 10, "the executor stood still while the map loaded"
        assert [m.info.width for m in maps] == [20]  # the old map, still the only one
        release.set()
        caller.join(timeout=10)
        assert answers and answers[0].result == LoadMapResponse.RESULT_SUCCESS
        deadline = time.monotonic() + 5
        while len(maps) < 2 and time.monotonic() < deadline:
            time.sleep(0.01)
        assert [m.info.width for m in maps] == [20, 10]
    finally:
        release.set()
        graph.shutdown()


def test_a_change_whose_caller_gave_up_is_dropped_not_published_late(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    # The caller was told its call failed (service_timeout): the map must not change later.
    import dronenav.nodes.map_server as map_server

    reading, release = threading.Event(), threading.Event()
    reads: list[str] = []

    def slow_load(path: Any, *args: Any, **kwargs: Any) -> OccupancyGrid:
        reads.append(str(path))
        reading.set()
        release.wait(timeout=10)
        return load_map(path, *args, **kwargs)

    graph = LocalGraph(Clock(ClockMode.WALL), service_timeout=0.3)
    MapServer(graph, args=("medium0",))
    probe = Probe(graph)
    maps = probe.record("/map", OccupancyGrid)
    monkeypatch.setattr(map_server, "load_map", slow_load)
    graph.start()
    try:
        failed: list[str] = []

        def change(url: str) -> None:
            try:
                graph.call_service("/change_map", LoadMap, LoadMapRequest(map_url=url))
            except ServiceError as exc:
                failed.append(str(exc))

        first = threading.Thread(target=change, args=("small0",), daemon=True)
        first.start()
        assert reading.wait(timeout=5)
        second = threading.Thread(target=change, args=("gap",), daemon=True)  # queued behind
        second.start()
        first.join(timeout=5)
        second.join(timeout=5)
        assert len(failed) == 2 and all("did not answer within 0.3 s" in f for f in failed)
        release.set()
        deadline = time.monotonic() + 5
        while "before it was read" not in probe.log_text("/map_server"):
            assert time.monotonic() < deadline, probe.log_text("/map_server")
            time.sleep(0.01)
        log = probe.log_text("/map_server")
        assert "change_map: 'small0' dropped once read: its caller gave up waiting" in log
        assert "change_map: 'gap' dropped before it was read" in log
        assert len(reads) == 1  # the queued change was not even read
        assert [m.info.width for m in maps] == [20]  # the old map, and only it
        assert not graph.has_param("/map_server/map_file")  # a change would have set it
        answer = graph.call_service("/static_map", GetMap)
        assert answer.map.info.width == 20  # type: ignore[attr-defined]
    finally:
        release.set()
        graph.shutdown()
