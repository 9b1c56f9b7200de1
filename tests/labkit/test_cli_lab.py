"""``dronenav lab test`` and ``dronenav lab init`` from the command line."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

from dronenav.cli import main
from dronenav.labkit.starter import STARTER_FILES
from tests.labkit import planners


def _run(capsys: pytest.CaptureFixture[str], *argv: str) -> tuple[int, str, str]:
    status = main(["lab", *argv])
    out, err = capsys.readouterr()
    return status, out, err


@pytest.fixture
def here(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    monkeypatch.chdir(tmp_path)
    return tmp_path


def test_a_passing_planner_exits_0_with_a_table(
    here: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    planners.write(here, planners.source())
    status, out, err = _run(capsys, "test", "my_astar.py", "-k", "published", "--random", "0")
    assert status == 0, out + err
    lines = out.splitlines()
    assert lines[0] == "dronenav lab test my_astar.py"
    assert "the lab's published cases:" in lines
    row = next(line for line in lines if "straight_x" in line)
    assert row.split()[:2] == ["pass", "straight_x"] and row.endswith("5 cells, length 4.000")
    assert lines[-1].startswith("PASSED: 4 passed, 0 failed of 4 cases in ")


def test_a_failing_planner_exits_1_and_json_says_why(
    here: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    planners.write(here, planners.FOUR_CONNECTED)
    status, out, _ = _run(capsys, "test", "my_astar.py:AStarPlanner", "--json", "-k", "diagonal")
    assert status == 1
    document = json.loads(out)
    assert document["planner"] == "my_astar.py:AStarPlanner"
    assert (document["passed"], document["cases_run"], document["cases_failed"]) == (False, 1, 1)
    (case,) = document["cases"]
    assert case["name"] == "diagonal" and case["group"] == "published"
    assert case["detail"] == "length 8.000, the lab's path is 5.657 (2.343 longer)"
    assert case["expected"] == [[5, 5], [4, 4], [3, 3], [2, 2], [1, 1]]
    assert case["returned"][0] == [5, 5] and case["returned"][-1] == [1, 1]
    assert "S" in case["picture"] and "r" in case["picture"]
    assert case["error"] is None and case["seconds"] >= 0


def test_a_long_case_with_its_own_time_limit(
    here: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    planners.write(here, planners.HANGING)
    status, out, _ = _run(
        capsys, "test", "my_astar.py", "-k", "long_path", "--timeout", "30", "--long-timeout", "1"
    )
    assert status == 1
    assert "FAIL  long_path          -  timed out after 1 s" in out


def test_a_planner_that_hangs_stops_the_run_after_three_timeouts_in_a_row(
    here: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    # 4 published cases + 5 more: without the stop, 9 x 0.5 s and a fresh process for each
    planners.write(here, planners.HANGING)
    argv = ["test", "my_astar.py", "-k", "published", "-k", "validation", "--random", "0"]
    status, out, _ = _run(capsys, *argv, "--timeout", "0.5")
    assert status == 1
    marked = ("  FAIL ", "  pass ", "  ---- ")
    rows = [line.split(None, 2) for line in out.splitlines() if line.startswith(marked)]
    marks = [row[0] for row in rows]
    assert marks[:3] == ["FAIL"] * 3 and set(marks[3:]) == {"----"} and len(marks) > 4
    assert all(row[2].strip().endswith("timed out after 0.5 s") for row in rows[:3])
    why = "not run (the planner timed out in 3 cases in a row)"
    assert all(row[2].strip() == why for row in rows[3:])
    not_run = len(marks) - 3
    assert f"-k {rows[3][1]} --timeout 2" in out
    assert out.splitlines()[-1].startswith(
        f"FAILED: 0 passed, 3 failed, {not_run} not run of {len(marks)} cases in "
    )
    status, out, _ = _run(capsys, *argv, "--timeout", "0.5", "--json")
    document = json.loads(out)
    assert status == 1 and document["passed"] is False
    assert document["cases_run"] == 3 and len(document["cases_not_run"]) == not_run
    assert document["stopped"] == "the planner timed out in 3 cases in a row"


@pytest.mark.parametrize(
    ("argv", "words"),
    [
        (["test", "absent.py"], "there is no file absent.py"),
        (["test", "my_astar.py", "-k", "nothing-like-it"], "no case matches -k nothing-like-it"),
        (["test", "my_astar.py", "--timeout", "0"], "--timeout / --long-timeout: a case's time"),
        (["test", "my_astar.py", "--random", "-1"], "--random must be >= 0"),
        (["test", "astar"], "name the class to test by its file"),
    ],
)
def test_usage_errors_are_one_line_and_exit_2(
    here: Path, capsys: pytest.CaptureFixture[str], argv: list[str], words: str
) -> None:
    planners.write(here, planners.source())
    status, out, err = _run(capsys, *argv)
    assert status == 2 and out == ""
    assert err.startswith("dronenav lab: error: ") and words in err
    assert len(err.strip().splitlines()) == 1


def test_init_writes_the_starter_and_refuses_to_overwrite(
    here: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    status, out, _ = _run(capsys, "init", "my_lab")
    assert status == 0
    assert "wrote my_lab/my_astar.py" in out and "wrote my_lab/test_my_astar.py" in out
    assert "dronenav fly --planner my_astar.py:AStarPlanner" in out
    assert sorted(p.name for p in (here / "my_lab").iterdir()) == sorted(STARTER_FILES)
    (here / "my_lab" / "my_astar.py").write_text("# mine\n")
    status, _, err = _run(capsys, "init", "my_lab")
    assert status == 2 and "my_lab/my_astar.py" in err and "--force" in err
    assert (here / "my_lab" / "my_astar.py").read_text() == "# mine\n"
    status, _, _ = _run(capsys, "init", "my_lab", "--force")
    assert status == 0 and "class AStarPlanner" in (here / "my_lab" / "my_astar.py").read_text()


def _unittest(folder: Path) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "unittest", "-v", "test_my_astar.py"],
        cwd=folder,
        capture_output=True,
        text=True,
        timeout=60,
        check=False,
    )


def test_the_starters_unit_tests_run_in_the_labs_way(
    here: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    assert _run(capsys, "init", ".")[0] == 0
    # As written, plan is left to write: the four path tests fail on it, the rest pass or
    # wait to be written.
    first = _unittest(here)
    assert first.returncode == 1
    assert "FAILED (errors=4, skipped=2)" in first.stderr
    assert "NotImplementedError: plan: the A* search is yours to write" in first.stderr
    assert "test_goal_off_the_map_is_refused" in first.stderr
    # With the search written, they pass.
    planners.write(here, planners.source())
    second = _unittest(here)
    assert second.returncode == 0, second.stderr
    assert "OK (skipped=2)" in second.stderr
    assert "skipped 'write the backtracking test'" in second.stderr
