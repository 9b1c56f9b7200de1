"""PlannerWorker: the user's planner in a process of its own."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from dronenav.planning import InvalidPathError, NoPathError, PlanOptions, build_cost_grid
from dronenav.planning.api import prepare_problem
from dronenav.planning.sandbox import PlannerFailure, PlannerTimeout, PlannerWorker, user_traceback
from tests.planning.user_planners import HANGING, RAISING, TEXTBOOK_ASTAR, returning, write_planner

OCCUPANCY = np.zeros((7, 11), dtype=np.int8)
OCCUPANCY[2:5, 5] = 100
COST = build_cost_grid(OCCUPANCY, PlanOptions(safe_distance=1))
PROBLEM = prepare_problem(COST, (0, 0), (6, 10), occupancy=OCCUPANCY)


def touch(path: Path, source: str) -> None:
    """Rewrite ``path`` and move its modification time on (file systems with coarse times)."""
    path.write_text(source)
    stamp = time.time_ns() + 2_000_000_000
    os.utime(path, ns=(stamp, stamp))


def test_a_file_is_loaded_once_and_again_after_each_edit(tmp_path: Path) -> None:
    path = write_planner(tmp_path, TEXTBOOK_ASTAR)
    with PlannerWorker(f"{path}:AStarPlanner") as worker:
        first = worker.plan(PROBLEM, 60.0)
        assert first.error is None and first.result is not None
        assert first.reloaded is None
        assert first.result.cells[0].tolist() == [0, 0] and first.result.cells[-1].tolist() == [
            6,
            10,
        ]
        assert first.result.planner == "my_astar.py:AStarPlanner"
        assert worker.load_report() == "the lab's shape"
        assert worker.load_report() is None
        assert worker.plan(PROBLEM, 60.0).reloaded is None
        touch(path, RAISING)
        broken = worker.plan(PROBLEM, 60.0)
        assert broken.reloaded == "my_astar.py"
        assert isinstance(broken.error, PlannerFailure)
        assert str(broken.error) == (
            "my_astar.py:AStarPlanner raised ZeroDivisionError: division by zero "
            "(my_astar.py, line 10, in search)"
        )
        assert broken.error.traceback.splitlines()[0] == "Traceback (most recent call last):"
        assert f'File "{path}", line 7, in plan' in broken.error.traceback
        assert "dronenav" not in broken.error.traceback.replace(str(tmp_path), "")
        touch(path, TEXTBOOK_ASTAR + "\ndef broken(:\n")
        syntax = worker.plan(PROBLEM, 60.0)
        assert isinstance(syntax.error, PlannerFailure)
        assert "SyntaxError" in str(syntax.error) and "(my_astar.py, line " in str(syntax.error)
        touch(path, TEXTBOOK_ASTAR)
        fixed = worker.plan(PROBLEM, 60.0)
        assert fixed.error is None and fixed.reloaded == "my_astar.py"


def test_a_hung_plan_is_killed_and_the_next_plan_gets_a_new_process(tmp_path: Path) -> None:
    path = write_planner(tmp_path, HANGING)
    with PlannerWorker(f"{path}:AStarPlanner") as worker:
        pid = worker.pid
        began = time.monotonic()
        answer = worker.plan(PROBLEM, 1.0)
        assert time.monotonic() - began < 5.0
        assert isinstance(answer.error, PlannerTimeout)
        assert str(answer.error) == (
            "my_astar.py:AStarPlanner took longer than planner_timeout = 1 s; the plan was abandoned"
        )
        assert not worker.busy
        assert worker.pid is not None and worker.pid != pid  # a new one, started at once
        with pytest.raises(ProcessLookupError):
            os.kill(pid or 0, 0)  # killed, not left spinning
        touch(path, TEXTBOOK_ASTAR)
        assert worker.plan(PROBLEM, 60.0).result is not None


@pytest.mark.slow
def test_a_process_that_dies_is_reported_and_replaced(tmp_path: Path) -> None:
    path = write_planner(tmp_path, returning("__import__('os')._exit(3)"))
    with PlannerWorker(f"{path}:AStarPlanner") as worker:
        answer = worker.plan(PROBLEM, 60.0)
        assert isinstance(answer.error, PlannerFailure)
        assert str(answer.error) == (
            "my_astar.py:AStarPlanner's process ended while planning (exit code 3)"
        )
        touch(path, TEXTBOOK_ASTAR)
        assert worker.plan(PROBLEM, 60.0).result is not None


PLANNER_FILE = '''
from typing import ClassVar

import numpy as np

from dronenav.planning import Planner, SearchOutcome


class Along(Planner):
    """Walks row 0 to the goal's column, then the column up: only right on an empty map."""

    optimal: ClassVar[bool] = False

    def configure(self, stride=1):
        self.stride = stride

    def create_plan(self, problem):
        (i0, j0), (i1, j1) = problem.start, problem.goal
        cells = [[i0, j] for j in range(j0, j1 + 1, self.stride)]
        cells += [[i, j1] for i in range(i0 + 1, i1 + 1)]
        return SearchOutcome(cells=np.array(cells), expanded=len(cells))
'''


@pytest.mark.slow
def test_a_planner_class_in_a_file_gets_its_parameters_and_its_path_checked(tmp_path: Path) -> None:
    path = write_planner(tmp_path, PLANNER_FILE, "along.py")
    free = build_cost_grid(np.zeros((3, 4), dtype=np.int8), PlanOptions(safe_distance=0))
    problem = prepare_problem(free, (0, 0), (2, 3))
    with PlannerWorker(f"{path}:Along") as worker:
        answer = worker.plan(problem, 60.0)
        assert answer.result is not None, answer.error
        assert answer.result.cells.tolist() == [[0, 0], [0, 1], [0, 2], [0, 3], [1, 3], [2, 3]]
        assert answer.result.expanded == 6
    with PlannerWorker(f"{path}:Along", {"stride": 3}) as worker:
        answer = worker.plan(problem, 60.0)
        assert isinstance(answer.error, InvalidPathError)
        assert str(answer.error) == (
            "along.py:Along returned a path that is not one: step 0 -> 1 jumps from "
            "(i=0, j=0) to (i=0, j=3)"
        )
    with PlannerWorker(f"{path}:Along", {"speed": 3}) as worker:
        answer = worker.plan(problem, 60.0)
        assert isinstance(answer.error, PlannerFailure)
        assert "TypeError" in str(answer.error) and "'speed'" in str(answer.error)


def test_none_is_no_path_and_a_wrong_type_is_named(tmp_path: Path) -> None:
    path = write_planner(tmp_path, returning("None"))
    with PlannerWorker(f"{path}:AStarPlanner") as worker:
        answer = worker.plan(PROBLEM, 60.0)
        assert isinstance(answer.error, NoPathError)
        assert "(my_astar.py:AStarPlanner, 0 cells expanded)" in str(answer.error)
        touch(path, returning("'north'"))
        answer = worker.plan(PROBLEM, 60.0)
        assert isinstance(answer.error, InvalidPathError)
        assert str(answer.error) == (
            "my_astar.py:AStarPlanner: plan returned str 'north', not a list of [x, y] cells "
            "(or None when there is no path)"
        )


def test_user_traceback_keeps_only_the_users_frames() -> None:
    def users_code() -> None:
        raise KeyError("cell")

    try:
        users_code()
    except KeyError as exc:
        line, text = user_traceback(exc)
    assert line.startswith("KeyError: 'cell' (test_sandbox.py, line ")
    assert line.endswith(", in users_code)")
    assert "test_sandbox.py" in text


def test_a_planner_that_cannot_be_loaded_is_reported_when_the_worker_starts(
    tmp_path: Path,
) -> None:
    path = write_planner(tmp_path, "import no_such_module_here\n")
    with PlannerWorker(f"{path}:AStarPlanner") as worker:
        deadline = time.monotonic() + 60
        report = worker.load_report()
        while report is None and time.monotonic() < deadline:
            time.sleep(0.05)
            report = worker.load_report()
        assert isinstance(report, PlannerFailure)
        assert str(report) == (
            "my_astar.py:AStarPlanner raised ModuleNotFoundError: No module named "
            "'no_such_module_here' (my_astar.py, line 1, in <module>)"
        )
        answer = worker.plan(PROBLEM, 60.0)
        assert isinstance(answer.error, PlannerFailure)
        assert "ModuleNotFoundError" in str(answer.error)


@pytest.mark.slow
def test_a_worker_ends_itself_when_its_caller_is_gone(tmp_path: Path) -> None:
    path = write_planner(tmp_path, HANGING)
    caller = f"""
import sys, time
import numpy as np
sys.path.insert(0, {str(Path(__file__).resolve().parents[2])!r})
from tests.planning.test_sandbox import PROBLEM
from dronenav.planning.sandbox import PlannerWorker
worker = PlannerWorker({f"{path}:AStarPlanner"!r})
worker.submit(PROBLEM)
print(worker.pid, flush=True)
time.sleep(60)
"""
    child = subprocess.Popen([sys.executable, "-c", caller], stdout=subprocess.PIPE, text=True)
    try:
        assert child.stdout is not None
        pid = int(child.stdout.readline())
        time.sleep(1.0)  # the worker is spinning in the user's loop by now
    finally:
        child.kill()
        child.wait()
        if child.stdout is not None:
            child.stdout.close()
    deadline = time.monotonic() + 20
    while time.monotonic() < deadline:
        try:
            os.kill(pid, 0)
        except ProcessLookupError:
            return
        time.sleep(0.1)
    os.kill(pid, 9)
    pytest.fail(f"worker {pid} outlived its caller")


def test_a_worker_whose_caller_goes_without_a_word_ends_quietly(
    capfd: pytest.CaptureFixture[str],
) -> None:
    worker = PlannerWorker("astar")
    try:
        assert worker.plan(PROBLEM, 60.0).error is None  # up and planning
        process = worker._process
        assert process is not None
        assert worker._conn is not None
        worker._conn.close()  # the caller stops reading, and its job's answer finds no one
        worker.submit(PROBLEM)
        worker._close_pipe()
        assert process.wait(timeout=20) == 0
    finally:
        worker.close()
    err = capfd.readouterr().err
    assert "Traceback" not in err and "BrokenPipe" not in err, err


def test_a_worker_leaves_ctrl_c_to_its_caller(capfd: pytest.CaptureFixture[str]) -> None:
    # A Ctrl-C in the terminal reaches the whole process group: the caller decides what ends.
    with PlannerWorker("astar") as worker:
        assert worker.plan(PROBLEM, 60.0).error is None
        assert worker.pid is not None
        os.kill(worker.pid, signal.SIGINT)
        time.sleep(0.3)
        answer = worker.plan(PROBLEM, 60.0)
        assert answer.error is None and answer.result is not None
    err = capfd.readouterr().err
    assert "Traceback" not in err and "KeyboardInterrupt" not in err, err
