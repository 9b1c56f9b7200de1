"""docs/lab-walkthrough.md, Checkpoint 2, played through as a student would: start from
``dronenav lab init``, write ``plan``, ``dronenav lab test``, break it, fly it, break it while
it flies and fix it."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
import urllib.request
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest
from websockets.sync.client import ClientConnection, connect

from dronenav.cli import main
from tests.labkit import planners
from tests.support import Lines

SPEC = "my_astar.py:AStarPlanner"


def _lab(capsys: pytest.CaptureFixture[str], *argv: str) -> tuple[int, str]:
    status = main(["lab", *argv])
    out, err = capsys.readouterr()
    assert err == "", err
    return status, out


@pytest.fixture
def lab_folder(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> Path:
    """``dronenav lab init my_lab``, and the student working in it."""
    monkeypatch.chdir(tmp_path)
    status, out = _lab(capsys, "init", "my_lab")
    assert status == 0 and "wrote my_lab/my_astar.py" in out
    folder = tmp_path / "my_lab"
    monkeypatch.chdir(folder)
    return folder


@pytest.mark.slow
def test_write_the_class_test_it_and_break_it(
    lab_folder: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    # As written, plan is the student's to write: the path cases fail on it, by name.
    status, out = _lab(capsys, "test", "my_astar.py", "-k", "straight_x")
    assert status == 1
    assert (
        "raised NotImplementedError: plan: the A* search is yours to write (my_astar.py, line"
        in out
    )

    # A textbook A* in place of the TODO: every case passes.
    planners.write(lab_folder, planners.source())
    status, out = _lab(capsys, "test", "my_astar.py")
    assert status == 0, out
    assert out.splitlines()[-1].startswith("PASSED: 38 passed, 0 failed of 38 cases")
    assert "long_path" in out and "10,152 cells" in out and "peak memory" in out

    # Four neighbours only: the diagonal cases fail, each with the map and both paths drawn.
    planners.write(lab_folder, planners.FOUR_CONNECTED)
    status, out = _lab(capsys, "test", "my_astar.py", "-k", "published", "-k", "cul_de_sac")
    assert status == 1
    rows = {line.split()[1]: line for line in out.splitlines() if line.startswith("  ")}
    assert rows["straight_x"].split()[0] == "pass"
    assert rows["diagonal"].split()[0] == "FAIL"
    assert rows["diagonal"].endswith("length 8.000, the lab's path is 5.657 (2.343 longer)")
    assert "length 31.000, the shortest is 27.485 (3.515 longer)" in rows["cul_de_sac"]
    section = out.split("--- diagonal", 1)[1].split("\n---", 1)[0]
    picture = [line for line in section.splitlines() if line[:2] in {f"{y} " for y in range(10)}]
    assert picture[4] == "5 ....rS...." and picture[8] == "1 .G........"
    assert out.splitlines()[-1].startswith("FAILED: 2 passed, 3 failed of 5 cases")

    # The obstacles never grown: the first cell too near one is named and marked.
    planners.write(lab_folder, planners.NO_SAFE_DISTANCE)
    status, out = _lab(capsys, "test", "my_astar.py", "-k", "obstacle")
    assert status == 1
    assert "FAIL  obstacle" in out
    assert "cell 1 [5, 4] is within the safe distance (1 cell) of an obstacle" in out
    assert "4 ...++!+e.." in out


# --- flying it ------------------------------------------------------------------------------


class Bridge:
    """A rosbridge client of the running stack: publishes goals, reads the planner's status
    and /rosout."""

    def __init__(self, ws: ClientConnection) -> None:
        self.ws = ws
        self.log: list[str] = []
        for topic in ("/uav/planner/status", "/rosout"):
            self.ws.send(json.dumps({"op": "subscribe", "topic": topic}))
        self.ws.send(
            json.dumps(
                {"op": "advertise", "topic": "/uav/input/goal", "type": "geometry_msgs/Vector3"}
            )
        )

    def goal(self, x: float, y: float, z: float = 5.0) -> None:
        message = {"x": x, "y": y, "z": z}
        self.ws.send(json.dumps({"op": "publish", "topic": "/uav/input/goal", "msg": message}))

    def _next(self, deadline: float) -> dict[str, Any] | None:
        """The next planner status (None for a /rosout line, kept in :attr:`log`)."""
        reply = json.loads(self.ws.recv(timeout=max(0.1, deadline - time.monotonic())))
        if reply.get("op") != "publish":
            return None
        if reply["topic"] == "/rosout":
            self.log.append(reply["msg"]["msg"])
            return None
        status: dict[str, Any] = json.loads(reply["msg"]["data"])
        return status

    def status(self, states: set[str], timeout_s: float = 60.0) -> dict[str, Any]:
        """The next planner status in one of ``states``."""
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline:
            status = self._next(deadline)
            if status is not None and status["state"] in states:
                return status
        raise AssertionError(f"no planner status in {states} within {timeout_s} s; log: {self.log}")

    def logged(self, text: str, timeout_s: float = 30.0) -> str:
        """The first /rosout line (seen so far or next) holding ``text``."""
        deadline = time.monotonic() + timeout_s
        while True:
            for entry in self.log:
                if text in entry:
                    return entry
            if time.monotonic() >= deadline:
                raise AssertionError(f"no /rosout line with {text!r}; log: {self.log}")
            self._next(deadline)


@pytest.fixture
def flying(lab_folder: Path, tmp_path: Path) -> Iterator[tuple[Lines, int, str]]:
    """``dronenav fly --map small0 --planner my_astar.py:AStarPlanner`` from the lab folder, on
    free ports, four times faster than real time; its stdout, bridge port and page address."""
    env = dict(os.environ, HOME=str(tmp_path), PYTHONUNBUFFERED="1")
    env.pop("DISPLAY", None)
    env.pop("WAYLAND_DISPLAY", None)
    proc = subprocess.Popen(
        [
            sys.executable,
            "-m",
            "dronenav",
            "fly",
            "--no-browser",
            "--port",
            "0",
            "--http-port",
            "0",
            "--map",
            "small0",
            "--speed",
            "4",
            "--planner",
            SPEC,
        ],
        cwd=lab_folder,
        env=env,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    out, err = Lines(proc.stdout, "stdout"), Lines(proc.stderr, "stderr")
    try:
        port = int(out.wait_for("rosbridge on ", timeout_s=90).split(":")[2].split()[0])
        url = out.wait_for("open http://", timeout_s=30).split()[1]
        yield err, port, url
    finally:
        proc.send_signal(signal.SIGINT)
        try:
            proc.wait(timeout=30)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait(timeout=10)
        out.rest(), err.rest()


@pytest.mark.slow
def test_fly_it_see_it_on_the_page_break_it_and_fix_it(
    lab_folder: Path, flying: tuple[Lines, int, str]
) -> None:
    err, port, url = flying
    path = planners.write(lab_folder, planners.source())
    with urllib.request.urlopen(url + "config.json", timeout=10) as resp:
        config = json.load(resp)
    # The page's planner list offers the class (by its file's full path), selected.
    assert config["planner"] == f"{path}:AStarPlanner"
    assert config["planner"] in config["planners"]
    with connect(f"ws://127.0.0.1:{port}", open_timeout=20) as ws:
        bridge = Bridge(ws)
        bridge.goal(-4.0, 0.0)
        assert bridge.status({"following"})["reason"] == ""
        assert bridge.status({"reached"}, timeout_s=90)["state"] == "reached"

        # Broken on purpose: the goal fails with the student's file and line; the stack runs on.
        planners.write(lab_folder, planners.RAISING)
        line = next(n for n, t in enumerate(path.read_text().splitlines(), 1) if "cost[node]" in t)
        bridge.goal(-2.0, 2.0)
        failed = bridge.status({"failed"})
        assert "my_astar.py:AStarPlanner raised TypeError" in failed["reason"]
        assert f"(my_astar.py, line {line}, in plan)" in failed["reason"]
        bridge.logged(f'File "{path}", line {line}, in plan')

        # Fixed: the next goal loads the file afresh and flies.
        planners.write(lab_folder, planners.source())
        bridge.goal(-2.0, 2.0)
        assert bridge.status({"following"})["reason"] == ""
        assert bridge.status({"reached"}, timeout_s=90)["state"] == "reached"
        bridge.logged("reloaded my_astar.py")
    # The terminal shows the traceback too (the node's log).
    assert err.wait_for(f'File "{path}", line {line}, in plan', timeout_s=10)
