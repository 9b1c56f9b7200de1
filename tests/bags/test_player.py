"""The player publishes a recording at its recorded times over the Transport interface, and
``dronenav fly --record`` records the wall-clock stack."""

from __future__ import annotations

import time
from pathlib import Path

import pytest

from dronenav.bags import Player, Recorder, load_recording, read_recording
from dronenav.graph import Clock, ClockMode, LocalGraph, Node
from dronenav.msgs import OccupancyGrid, PoseStamped, Vector3
from dronenav.stack import FlyOptions, fly_stack


def _listen(graph: LocalGraph, topic: str, msg_type: type) -> list[tuple[float, object]]:
    heard: list[tuple[float, object]] = []
    node = Node(f"/listen{len(graph.node_names())}", graph)
    node.create_subscription(topic, msg_type, lambda m: heard.append((graph.now(), m)))
    return heard


def test_the_player_publishes_at_the_recorded_times_latched_where_recorded(
    flight_bag: Path,
) -> None:
    recording = load_recording(flight_bag)
    recorded = [(t, m) for t, c, m in recording.messages if c.topic == "/uav/sensors/gps"]
    graph = LocalGraph(Clock(ClockMode.SIM))
    gps = _listen(graph, "/uav/sensors/gps", PoseStamped)
    player = Player(graph, recording)
    graph.spin(recording.duration_s + 0.5)
    assert player.published == len(recording.messages) and player.rounds == 1
    assert [m for _, m in gps] == [m for _, m in recorded]
    # each one within a tick (10 ms) of its recorded time
    late = [heard - t for (heard, _), (t, _) in zip(gps, recorded, strict=True)]
    assert max(late) < 0.011 and min(late) >= 0
    # a subscriber joining after the end still gets the latched /map
    maps = _listen(graph, "/map", OccupancyGrid)
    graph.spin(0.1)
    assert len(maps) == 1 and maps[0][1] == next(
        m for _, c, m in recording.messages if c.topic == "/map"
    )
    player.close()


def test_a_looped_player_starts_over(flight_mcap: Path) -> None:
    recording = load_recording(flight_mcap)
    graph = LocalGraph(Clock(ClockMode.SIM))
    goals = _listen(graph, "/uav/input/goal", Vector3)
    player = Player(graph, recording, loop=True)
    graph.spin(2 * recording.duration_s + 0.5)
    assert player.rounds == 2 and len(goals) == 2
    player.close()


@pytest.mark.slow
def test_fly_records_the_wall_clock_stack(tmp_path: Path) -> None:
    path = tmp_path / "fly.mcap"
    stack = fly_stack(
        FlyOptions(
            map_file="small0",
            bridge_port=0,
            http_port=0,
            maps_dir=tmp_path,
            open_browser=False,
            record=path,
        )
    ).start()
    try:
        recorder = next(n for n in stack.extra_nodes if isinstance(n, Recorder))
        deadline = time.monotonic() + 20
        while recorder.count < 200 and time.monotonic() < deadline:
            time.sleep(0.1)
    finally:
        stack.close()
    entries = read_recording(path)
    topics = {e.channel.topic for e in entries}
    assert {"/map", "/uav/sensors/gps", "/sim/status"} <= topics, sorted(topics)
    # wall-clock stamps: now, not 1970
    assert abs(entries[-1].stamp_ns * 1e-9 - time.time()) < 60
