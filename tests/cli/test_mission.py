"""``dronenav mission``: text and JSON reports, exit status."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from dronenav.cli import main


def test_json_report_and_success(capsys: pytest.CaptureFixture[str]) -> None:
    status = main(
        ["mission", "--map", "small0", "--goal", "-4", "0", "5", "--goal", "-2", "2", "--json"]
    )
    assert status == 0
    doc = json.loads(capsys.readouterr().out)
    assert [g["goal"] for g in doc["goals"]] == [[-4.0, 0.0, 5.0], [-2.0, 2.0, 5.0]]  # Z = 5
    assert all(g["reached"] and g["reason"] == "" for g in doc["goals"])
    assert doc["collisions"] == 0 and doc["cage_violations"] == 0
    first = doc["goals"][0]
    assert first["path"][0] == [0.0, 0.0] and first["path"][-1] == [-4.0, 0.0]
    assert first["sim_time_s"] > 0 and first["flown_m"] > 4.0 and first["min_clearance_m"] > 0.3


def test_text_report(capsys: pytest.CaptureFixture[str]) -> None:
    status = main(["mission", "--map", "gap", "--goal", "0", "7", "--safe-distance", "2"])
    out = capsys.readouterr().out
    assert status == 0
    assert "goal 1 (0, 7, 5): reached" in out
    assert "min clearance" in out and "collisions 0, cage violations 0" in out
    assert out.strip().endswith("mission succeeded")


def test_a_goal_the_drone_stops_short_of_says_where_and_why(
    capsys: pytest.CaptureFixture[str],
) -> None:
    # (-5, 5) lies within the safe distance of gap's long wall: its cell's centre is flown
    assert main(["mission", "--map", "gap", "--goal", "-5", "5"]) == 0
    first = capsys.readouterr().out.splitlines()[0]
    assert first == (
        "goal 1 (-5, 5, 5): reached; stopped at (-4.50, 5.50, 5), 0.71 m from the goal "
        "(-5, 5, 5): the goal is within the safe distance (1 cell) of an obstacle, so the path "
        "ends at the centre of its cell"
    )


def test_a_missed_goal_exits_1(capsys: pytest.CaptureFixture[str]) -> None:
    status = main(["mission", "--map", "gap", "--goal", "0", "7", "30", "--json"])
    assert status == 1
    doc = json.loads(capsys.readouterr().out)
    assert not doc["goals"][0]["reached"]
    assert "virtual cage" in doc["goals"][0]["reason"]


def test_a_timeout_exits_1(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["mission", "--map", "medium0", "--goal", "-2", "-1", "--timeout", "1"]) == 1
    assert "NOT reached: not reached within 1 s" in capsys.readouterr().out


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["--map", "nosuch", "--goal", "1", "1"], "nosuch"),
        (["--map", "gap", "--goal", "1", "2", "3", "4"], "X Y or X Y Z"),
        (["--map", "gap", "--goal", "1", "nan"], "finite"),
        (["--map", "gap", "--goal", "1", "1", "--planner", "teleport"], "teleport"),
        (["--map", "gap", "--goal", "1", "1", "--timeout", "-5"], "timeout"),
    ],
)
def test_user_errors_exit_2_with_one_line(
    capsys: pytest.CaptureFixture[str], argv: list[str], message: str
) -> None:
    assert main(["mission", *argv]) == 2
    err = capsys.readouterr().err
    assert message in err
    assert "Traceback" not in err


def test_a_broken_map_file_is_named_before_anything_starts(
    capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    bad = tmp_path / "bad.yaml"
    bad.write_text(
        "image: nothere.png\nresolution: 1\norigin: [0, 0, 0]\n"
        "occupied_thresh: 0.65\nfree_thresh: 0.2\nnegate: 0\n"
    )
    assert main(["mission", "--map", str(bad), "--goal", "1", "1"]) == 2
    err = capsys.readouterr().err.strip()
    assert (
        err == f"dronenav mission: error: {bad}: {tmp_path / 'nothere.png'}: image file not found"
    )
