"""End to end: the lab's stack from fly.launch, a goal from ``dronenav topic pub``, the drone
seen arriving on /uav/sensors/gps through the bridge."""

from __future__ import annotations

import math
import time

import pytest

from dronenav.web.bridge import BridgeClient, NoStackError
from tests.cli.bridge_cli import Child, run_cli
from tests.support import free_port

pytestmark = [pytest.mark.bridge, pytest.mark.slow]

GOAL = (-2.0, -1.0, 5.0)  # the lab's goal


def _connect(port: int, timeout: float) -> BridgeClient:
    deadline = time.monotonic() + timeout
    while True:
        try:
            return BridgeClient(port=port, timeout=5.0)
        except NoStackError:
            if time.monotonic() > deadline:
                raise
            time.sleep(0.2)


def test_goal_from_topic_pub_flies_the_drone(capsys: pytest.CaptureFixture[str]) -> None:
    port = free_port()
    stack = Child("launch", "fly.launch", "--port", str(port), "--speed", "2")
    try:
        with _connect(port, timeout=60) as client:
            deadline = time.monotonic() + 30
            while "/uav/sensors/gps" not in client.topics() and time.monotonic() < deadline:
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
            client.subscribe("/uav/sensors/gps", "geometry_msgs/PoseStamped", throttle_ms=100)
            distance = math.inf
            for received in client.messages(timeout=10):
                p = received.msg["pose"]["position"]
                distance = math.dist((p["x"], p["y"], p["z"]), GOAL)
                if distance < 0.3 or time.monotonic() > deadline + 60:
                    break
            assert distance < 0.3, f"the drone stopped {distance:.2f} m from the goal"
    finally:
        stopped = stack.interrupt(timeout=20)
    assert "rosbridge serving ws://127.0.0.1:" in stopped.err + stopped.out
    assert "Traceback" not in stopped.err
