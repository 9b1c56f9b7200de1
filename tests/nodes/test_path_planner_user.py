"""path_planner with the user's own planner: flown when good, contained when not."""

from __future__ import annotations

import os
import re
import time
from pathlib import Path

import pytest

from dronenav.graph import Clock, ClockMode, LocalGraph, Node, ParameterError
from dronenav.msgs import Trigger, TriggerRequest
from dronenav.nodes.path_planner import PathPlanner
from dronenav.planning import DEFAULT_PLANNER
from tests.nodes.test_path_planner import Rig
from tests.planning.user_planners import (
    HANGING,
    RAISING,
    TEXTBOOK_ASTAR,
    returning,
    write_planner,
)


def user_rig(path: Path, **params: object) -> Rig:
    return Rig({"planner": f"{path}:AStarPlanner", **params})


def test_a_textbook_lab_planner_in_a_file_is_flown(tmp_path: Path) -> None:
    rig = user_rig(write_planner(tmp_path, TEXTBOOK_ASTAR))
    try:
        rig.goal(7.5, 0.5, 5.0)
        assert rig.status()["state"] == "following", rig.status()
        # The same way over the wall as dronenav's own A* (kept 1 cell away: y = 5).
        xy = rig.path_xy()
        assert xy[0] == (0.5, 0.5) and xy[-1] == (7.5, 0.5)
        assert max(y for _, y in xy) == 5.5
        log = rig.probe.log_text()
        assert "my_astar.py:AStarPlanner runs in a worker process" in log
        assert "planner my_astar.py:AStarPlanner loaded (the lab's shape)" in log
    finally:
        rig.node.close()
    assert rig.node.worker is None


def test_an_exception_fails_the_goal_with_the_users_file_and_line_then_an_edit_flies(
    tmp_path: Path,
) -> None:
    path = write_planner(tmp_path, RAISING)
    rig = user_rig(path)
    try:
        rig.goal(7.5, 0.5, 5.0)
        status = rig.status()
        assert status["state"] == "failed"
        reason = status["reason"]
        assert "my_astar.py:AStarPlanner raised ZeroDivisionError" in reason
        assert "(my_astar.py, line 10, in search)" in reason
        log = rig.probe.log_text("/path_planner")
        # The user's own traceback, their frames only, in /rosout (and so the terminal).
        assert f'File "{path}", line 7, in plan' in log
        assert f'File "{path}", line 10, in search' in log
        assert "sandbox.py" not in log
        assert rig.paths[-1].poses == []  # nothing is flown
        # The stack keeps running; the fixed file is read on the next goal.
        time.sleep(0.01)
        write_planner(tmp_path, TEXTBOOK_ASTAR)
        os.utime(path, ns=(time.time_ns(), time.time_ns() + 1_000_000))
        rig.goal(7.5, 0.5, 5.0)
        assert rig.status()["state"] == "following", rig.status()
        assert "reloaded my_astar.py" in rig.probe.log_text("/path_planner")
    finally:
        rig.node.close()


@pytest.mark.parametrize(
    ("path", "reason"),
    [
        # (every rule has its own fast test in tests/planning/test_path_check.py)
        ("[s, [s[0] + 2, s[1]], g]", "step 0 -> 1 jumps from [0, 0] to [2, 0]"),
        ("[s, [1, 0], [2, 0], [3, 0], [4, 0]] + [g]", "cell [4, 0] is an obstacle (path index 4)"),
    ],
)
def test_a_path_that_is_not_one_is_named_and_never_flown(
    tmp_path: Path, path: str, reason: str
) -> None:
    rig = user_rig(write_planner(tmp_path, returning(path)))
    try:
        requests = len(rig.requests)
        rig.goal(7.5, 0.5, 5.0)
        status = rig.status()
        assert status["state"] == "failed"
        assert reason in status["reason"]
        assert rig.paths[-1].poses == []
        # The drone was only ever told to hold where it is.
        assert all((r.x, r.y) == (0.5, 0.5) for r in rig.requests[requests:])
    finally:
        rig.node.close()


def test_a_zone_cell_in_the_middle_of_the_path_is_refused(tmp_path: Path) -> None:
    # Along y = 4, just above the wall's top (y = 3): inside the safe distance of 1 cell.
    cells = "[s] + [[0, y] for y in range(1, 4)] + [[x, 4] for x in range(1, 8)] + [[7, y] for y in (3, 2, 1)] + [g]"
    rig = user_rig(write_planner(tmp_path, returning(cells)))
    try:
        rig.goal(7.5, 0.5, 5.0)
        assert "cell [3, 4] is inside the safe distance of an obstacle" in rig.status()["reason"]
    finally:
        rig.node.close()


def test_no_path_from_the_users_planner_fails_the_goal(tmp_path: Path) -> None:
    rig = user_rig(write_planner(tmp_path, returning("None")))
    try:
        rig.goal(7.5, 0.5, 5.0)
        assert rig.status()["state"] == "failed"
        assert "no path from start" in rig.status()["reason"]
        assert "my_astar.py:AStarPlanner" in rig.status()["reason"]
    finally:
        rig.node.close()


@pytest.mark.slow
def test_a_hanging_plan_is_abandoned_after_planner_timeout_on_a_simulated_clock(
    tmp_path: Path,
) -> None:
    rig = user_rig(write_planner(tmp_path, HANGING), planner_timeout=1.5)
    try:
        assert rig.node.worker is not None
        pid = rig.node.worker.pid
        began = time.monotonic()
        rig.goal(7.5, 0.5, 5.0)
        waited = time.monotonic() - began
        assert rig.status()["state"] == "failed"
        assert "took longer than planner_timeout = 1.5 s" in rig.status()["reason"]
        assert 1.4 < waited < 6.0
        # The worker was killed and a new one started for the next goal.
        assert rig.node.worker is not None and rig.node.worker.pid != pid
    finally:
        rig.node.close()


@pytest.mark.slow
def test_on_a_wall_clock_a_hanging_plan_stalls_neither_the_executor_nor_the_clock(
    tmp_path: Path,
) -> None:
    path = write_planner(tmp_path, HANGING)
    graph = LocalGraph(Clock(ClockMode.WALL))
    graph.set_param("/path_planner", {"planner": f"{path}:AStarPlanner", "planner_timeout": 2.0})
    rig = Rig.__new__(Rig)  # the same probes, on this graph
    ticks: list[float] = []
    other = Node("other", graph)
    other.create_timer(0.05, lambda: ticks.append(time.monotonic()))
    Rig.__init__(rig, None, graph=graph)
    try:
        rig.goal(7.5, 0.5, 5.0)
        graph.spin(0.2)  # the plan is due once the "planning" status is out
        assert rig.status()["state"] == "planning"
        assert rig.status()["reason"] == "planning with my_astar.py:AStarPlanner"
        began = time.monotonic()
        graph.spin(1.0)
        # The other node's timer kept firing at its rate while the user's plan hung.
        during = [t for t in ticks if t >= began]
        assert len(during) >= 10, len(during)
        assert rig.status()["state"] == "planning"
        graph.spin(1.5, until=lambda: rig.status()["state"] == "failed")
        assert "took longer than planner_timeout = 2 s" in rig.status()["reason"]
    finally:
        rig.node.close()
        graph.close()


def test_reconfigure_switches_between_a_users_planner_and_a_built_in(tmp_path: Path) -> None:
    path = write_planner(tmp_path, TEXTBOOK_ASTAR)
    rig = Rig()
    try:
        assert rig.node.worker is None
        rig.graph.set_param("/path_planner/planner", f"{path}:AStarPlanner")
        reply = rig.graph.call_service("/path_planner/reconfigure", Trigger, TriggerRequest())
        assert reply.success, reply.message
        assert rig.node.worker is not None
        rig.goal(7.5, 0.5, 5.0)
        assert rig.status()["state"] == "following"
        rig.graph.set_param("/path_planner/planner", "astar")
        reply = rig.graph.call_service("/path_planner/reconfigure", Trigger, TriggerRequest())
        assert reply.success and rig.node.worker is None
    finally:
        rig.node.close()


def test_a_bad_planner_parameter_is_refused_naming_it(tmp_path: Path) -> None:
    for params, text in [
        ({"planner": "nope"}, "unknown planner 'nope'; registered: astar, "),
        ({"planner": f"{tmp_path / 'none.py'}:AStarPlanner"}, "there is no file"),
        ({"planner": "my astar:AStarPlanner"}, "is neither a .py file nor a module name"),
        ({"planner_timeout": 0.0}, "planner_timeout must be > 0 s"),
        (
            {"planner_parameters": {"weight": 2}},
            f"planner '{DEFAULT_PLANNER}' takes no parameters, got weight",
        ),
        ({"planner_parameters": 3}, "planner_parameters must be a mapping"),
    ]:
        graph = LocalGraph()
        graph.set_param("/path_planner", params)
        with pytest.raises(ParameterError, match=re.escape(text)):
            PathPlanner(graph)


@pytest.mark.slow
def test_a_mission_flies_the_labs_checkpoint_with_the_users_planner(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    from dronenav.stack import MissionConfig, run_mission

    write_planner(tmp_path, TEXTBOOK_ASTAR)
    monkeypatch.chdir(tmp_path)  # named as a user would: relative to the current folder
    config = MissionConfig(
        map_file="small0",
        goals=[(-4.0, 0.0, 5.0), (-2.0, 2.0, 5.0), (4.0, -2.0, 5.0)],
        planner="my_astar.py:AStarPlanner",
    )
    assert config.planner == f"{tmp_path / 'my_astar.py'}:AStarPlanner"
    report = run_mission(config)
    assert report.success, [g.reason for g in report.goals]
    assert report.collisions == 0
