"""Running the cases against planner files in a child process: errors, hangs, exits, output."""

from __future__ import annotations

import subprocess
import sys
import time
from pathlib import Path

import pytest

from dronenav.labkit import CaseResult, LabSpecError, Limits, lab_cases, run_cases, select
from dronenav.labkit.report import report_text
from tests.labkit import planners

#: The two straight cases: quick, and enough to see one case fail while the next runs.
STRAIGHT = ["straight"]


def _cases(*words: str) -> list:  # type: ignore[type-arg]
    return list(select(lab_cases(random_count=3), list(words)))


@pytest.fixture
def here(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    """A fresh working folder, as a student's lab folder."""
    monkeypatch.chdir(tmp_path)
    return tmp_path


def test_a_textbook_a_star_passes_and_the_long_path_is_measured(here: Path) -> None:
    planners.write(here, planners.source())
    report = run_cases("my_astar.py", _cases("published", "long", "cul_de_sac", "random"))
    assert report.passed, report_text(report)
    assert len(report.results) == 4 + 1 + 1 + 3
    long = next(r for r in report.results if r.case.name == "long_path")
    assert long.run.cells is not None and len(long.run.cells) >= 10_000
    assert long.run.seconds is not None and long.run.seconds > 0
    # The lists of a 10 152-cell path alone take some 0.8 MB: the peak is measured, not zero.
    assert long.run.peak_bytes is not None and long.run.peak_bytes > 500_000
    assert "peak memory" in long.verdict.detail and "10,152 cells" in long.verdict.detail


def test_an_exception_names_the_planners_file_and_line(here: Path) -> None:
    path = planners.write(here, planners.RAISING)
    line = next(
        n for n, text in enumerate(path.read_text().splitlines(), 1) if "cost[node]" in text
    )
    report = run_cases("my_astar.py", _cases(*STRAIGHT))
    assert not report.passed
    first = report.results[0]
    assert first.run.error is not None
    assert first.run.error.where == f"my_astar.py:{line}"
    assert first.verdict.detail == (
        f"raised TypeError: unhashable type: 'list' (my_astar.py, line {line}, in plan)"
    )
    # The traceback starts in the planner's file: none of dronenav's frames.
    trace = first.run.error.traceback
    assert trace.splitlines()[1].strip() == f'File "{path}", line {line}, in plan'
    assert "dronenav" not in trace
    text = report_text(report)
    assert trace.rstrip() in text
    assert "--- straight_y: the same TypeError as straight_x" in text


def test_a_hung_case_is_abandoned_and_the_next_case_runs(here: Path) -> None:
    hang_on_x = planners.source(
        "        if goal_position == [1, 5]:\n            while True:\n                pass\n"
        + planners.TEXTBOOK
    )
    planners.write(here, hang_on_x)
    begin = time.monotonic()
    seen: list[CaseResult] = []  # as each case finished
    report = run_cases("my_astar.py", _cases(*STRAIGHT), Limits(case_s=1.0), seen.append)
    assert time.monotonic() - begin < 30
    assert seen == report.results
    x, y = report.results
    assert x.run.timed_out_s == 1.0 and x.verdict.detail == "timed out after 1 s"
    assert y.verdict.passed, y.verdict.detail  # run by a fresh child


def test_a_planner_that_ends_its_process_fails_that_case_only(here: Path) -> None:
    exit_on_x = planners.source(
        "        if goal_position == [1, 5]:\n            import os\n\n            os._exit(3)\n"
        + planners.TEXTBOOK
    )
    planners.write(here, exit_on_x)
    x, y = run_cases("my_astar.py", _cases(*STRAIGHT)).results
    assert x.verdict.detail == "the planner's process ended during the case (exit status 3)"
    assert y.verdict.passed


def test_what_a_planner_printed_before_its_process_died_is_shown(here: Path) -> None:
    dying = planners.source(
        "        import os\n\n        print('about to die')\n        os._exit(3)\n"
    )
    planners.write(here, dying)
    report = run_cases("my_astar.py", _cases("straight_x"))
    (result,) = report.results
    assert result.verdict.detail == "the planner's process ended during the case (exit status 3)"
    assert result.run.output == "about to die\n"
    assert "what the planner printed (last lines):\n  about to die" in report_text(report)


def test_what_the_planner_prints_is_kept_and_shown_on_failure(here: Path) -> None:
    noisy = planners.source(
        "        import os, sys\n\n"
        "        print('expanding', drone_position, 'read', repr(sys.stdin.read()))\n"
        "        os.write(1, b'straight to the descriptor\\n')\n"
        "        return [drone_position]\n"
    )
    planners.write(here, noisy)
    report = run_cases("my_astar.py", _cases("straight"))
    # Neither the planner's output nor its reading of stdin disturbs the requests and replies.
    result, second = report.results
    assert second.run.output == result.run.output == "expanding [5, 5] read ''\n"
    assert result.verdict.detail == "the path ends at [5, 5], not at the goal [1, 5]"
    assert "what the planner printed (last lines):\n  expanding [5, 5]" in report_text(report)


def test_planners_that_do_not_load(here: Path) -> None:
    planners.write(here, "def broken(:\n    pass\n", "syntax.py")
    report = run_cases("syntax.py", _cases("straight_x"))
    assert report.results == [] and report.load_error is not None
    assert report.load_error.type == "SyntaxError"
    assert report.load_error.where == "syntax.py:1"
    assert report.load_error.traceback.startswith(f'  File "{here / "syntax.py"}", line 1')
    assert "could not load the planner: SyntaxError" in report_text(report)

    planners.write(here, "class Planner:\n    pass\n", "other.py")
    error = run_cases("other.py", _cases("straight_x")).load_error
    assert error is not None
    assert "other.py has no 'AStarPlanner' (its classes: Planner)" in error.message

    error = run_cases("other.py:Planner", _cases("straight_x")).load_error
    assert error is not None
    assert "not a planner in the lab's shape: it has no plan(" in error.message

    planners.write(here, "import time\nwhile True:\n    time.sleep(0.05)\n", "stuck.py")
    error = run_cases("stuck.py", _cases("straight_x"), Limits(case_s=1.0)).load_error
    assert error is not None and error.message == "importing the planner timed out after 1 s"

    planners.write(here, "raise RuntimeError('no map server here')\n", "early.py")
    error = run_cases("early.py", _cases("straight_x")).load_error
    assert error is not None and error.where == "early.py:1"
    assert error.line() == "RuntimeError: no map server here (early.py, line 1, in <module>)"
    # The traceback is the file's own: not the importer's frames.
    assert (
        error.traceback.splitlines()[1].strip()
        == f'File "{here / "early.py"}", line 1, in <module>'
    )
    assert "frozen" not in error.traceback


def test_specs_that_name_no_class_file_are_refused_at_once(here: Path) -> None:
    with pytest.raises(LabSpecError, match=r"there is no file missing\.py"):
        run_cases("missing.py", _cases("straight_x"))
    with pytest.raises(LabSpecError, match="name the class to test by its file"):
        run_cases("astar", _cases("straight_x"))


@pytest.mark.slow
def test_dronenavs_own_lab_planner_passes_every_case(here: Path) -> None:
    report = run_cases("dronenav.planning.lab:AStarPlanner", lab_cases(random_count=5))
    assert report.passed, report_text(report)
    assert len(report.results) == 4 + 1 + 1 + 12 + 5


@pytest.mark.slow
def test_the_long_path_is_timed_untraced_and_measured_traced(here: Path) -> None:
    # A planner that never ends while tracemalloc traces it: the plain call's path and time
    # still count; only the peak memory is missing, and the table says why. (The cases run in
    # the report's order: straight_x first.)
    stalls_when_traced = planners.source(
        "        import tracemalloc\n\n"
        "        while tracemalloc.is_tracing():\n"
        "            pass\n" + planners.TEXTBOOK
    )
    planners.write(here, stalls_when_traced)
    report = run_cases("my_astar.py", _cases("long_path", "straight_x"), Limits(long_s=5.0))
    before, long = report.results
    assert long.verdict.passed, long.verdict.detail
    assert long.run.seconds is not None and long.run.seconds < 5.0
    assert long.run.peak_bytes is None
    assert long.verdict.detail.endswith(
        "peak memory not measured: the traced call timed out after 5 s"
    )
    assert before.verdict.passed


def _alive(pid: int) -> bool:
    try:
        state = Path(f"/proc/{pid}/stat").read_text().split(")")[-1].split()[0]
    except (FileNotFoundError, ProcessLookupError):
        return False
    return state != "Z"  # a zombie has ended; only its parent's wait is missing


def test_the_planners_process_ends_when_dronenav_lab_test_is_killed(here: Path) -> None:
    spin = planners.source(
        "        import os, pathlib\n\n"
        "        pathlib.Path('worker.pid').write_text(str(os.getpid()))\n"
        "        while True:\n            pass\n"
    )
    planners.write(here, spin)
    parent = subprocess.Popen(
        [sys.executable, "-m", "dronenav", "lab", "test", "my_astar.py", "-k", "straight_x"],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    try:
        deadline = time.monotonic() + 60
        while not (here / "worker.pid").exists() and time.monotonic() < deadline:
            time.sleep(0.1)
        worker = int((here / "worker.pid").read_text())
        assert _alive(worker)
    finally:
        parent.kill()
        parent.wait(timeout=10)
    deadline = time.monotonic() + 10
    while _alive(worker) and time.monotonic() < deadline:
        time.sleep(0.1)
    assert not _alive(worker), "the planner's process outlived dronenav lab test"
