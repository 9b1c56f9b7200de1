"""End to end: the lab's stack from fly.launch, a goal from ``dronenav topic pub``, the drone
seen arriving on /uav/sensors/gps through the bridge."""

from __future__ import annotations

import math
import queue
import time

import pytest

from dronenav.graph import Transport, open_transport
from dronenav.msgs import PoseStamped
from dronenav.web.bridge import NoStackError
from tests.cli.bridge_cli import Child, run_cli
from tests.support import free_port

pytestmark = [pytest.mark.bridge, pytest.mark.slow]

GOAL = (-2.0, -1.0, 5.0)  # the lab's goal


def _connect(port: int, timeout: float) -> Transport:
    deadline = time.monotonic() + timeout
    while True:
        try:
            return open_transport("rosbridge", port=port, timeout=5.0)
        except NoStackError:
            if time.monotonic() > deadline:
                raise
            time.sleep(0.2)


def test_goal_from_topic_pub_flies_the_drone(capsys: pytest.CaptureFixture[str]) -> None:
    port = free_port()
    stack = Child("launch", "fly.launch", "--port", str(port), "--speed", "2")
    try:
        with _connect(port, timeout=60) as transport:
            deadline = time.monotonic() + 30
            while "/uav/sensors/gps" not in transport.topic_types():
                if time.monotonic() > deadline:
                    break
                time.sleep(0.1)
            result = run_cli(
                capsys,
                "topic",
                "pub",
                "-1",
                "/uav/input/goal",
                "geometry_msgs/Vector3",
                "{x: -2, y: -1, z: 5}",
                "--port",
                str(port),
            )
            assert result.status == 0, result.err
            poses: queue.SimpleQueue[PoseStamped] = queue.SimpleQueue()
            transport.register_node("/flight_probe")
            transport.subscribe(
                "/flight_probe", "/uav/sensors/gps", PoseStamped, poses.put, queue_size=1
            )
            distance = math.inf
            while True:
                p = poses.get(timeout=10).pose.position
                distance = math.dist((p.x, p.y, p.z), GOAL)
                if distance < 0.3 or time.monotonic() > deadline + 60:
                    break
            assert distance < 0.3, f"the drone stopped {distance:.2f} m from the goal"
    finally:
        stopped = stack.interrupt(timeout=20)
    assert "rosbridge serving ws://127.0.0.1:" in stopped.err + stopped.out
    assert "Traceback" not in stopped.err
