"""The rosbridge endpoint driven by roslibjs (the JavaScript client) under Node.js.

Needs ``node`` and the pinned roslibjs in tests/web/roslibjs (``npm ci --prefix
tests/web/roslibjs``); skipped without them, failed without them in CI.
"""

from __future__ import annotations

import json
import shutil
import subprocess
from pathlib import Path

import pytest

from dronenav.msgs import Vector3
from tests.support import require
from tests.web.bridge_stack import running_stack, wait_for

pytestmark = pytest.mark.bridge

CHECK = Path(__file__).parent / "roslibjs"


@pytest.mark.slow
def test_roslibjs_client() -> None:
    node = shutil.which("node")
    require(node is not None, "Node.js is not installed (apt-get install nodejs npm)")
    require(
        (CHECK / "node_modules" / "roslib").is_dir(),
        "roslibjs is not installed: npm ci --prefix tests/web/roslibjs",
    )
    with running_stack() as stack:
        done = subprocess.run(
            [node, "check.mjs", str(stack.port)],
            cwd=CHECK,
            capture_output=True,
            text=True,
            timeout=60,
            check=False,
        )
        assert done.returncode == 0, done.stdout + done.stderr
        out = json.loads(done.stdout.strip().splitlines()[-1])
        assert stack.gps.goals.get(timeout=5) == Vector3(x=-2, y=-1, z=5)
        assert wait_for(lambda: "/js/toggle" not in stack.graph.service_types())  # closed
    topics = dict(zip(out["topics"]["topics"], out["topics"]["types"], strict=True))
    assert topics["/uav/sensors/gps"] == "geometry_msgs/PoseStamped"
    assert {"/fake_gps", "/rosapi", "/rosbridge_websocket"} <= set(out["nodes"])
    assert out["details"]["services"] == ["/fake_gps/enable"]
    assert out["param"] == {"k": [1, 2]} and "/fake_gps/gain/k" in out["params"]
    assert out["decoded"]["header"] == {"seq": "uint32", "stamp": "time", "frame_id": "string"}
    assert out["decoded"]["pose"]["orientation"]["w"] == "float64"
    raw = dict(zip(out["rawTypes"]["topics"], out["rawTypes"]["typedefs_full_text"], strict=True))
    assert raw["/uav/sensors/gps"].startswith("Header header\nPose pose\n")  # as gendeps --cat
    assert "\nMSG: std_msgs/Header\n" in raw["/uav/sensors/gps"]
    for compression in ("none", "cbor"):
        gps = out[f"gps_{compression}"]
        assert gps["header"]["frame_id"] == "map" and gps["pose"]["position"]["y"] == -1.5
    assert out["call"] == {"success": True, "message": "was on"}
    assert "no service /nope" in out["failed"]
    assert out["own"] == {"success": True, "message": "js true"}
