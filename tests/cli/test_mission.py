"""``dronenav mission``: text and JSON reports, exit status."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from PIL import Image

from dronenav.cli import main
from dronenav.maps import data_dir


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


def test_a_refused_goal_has_no_path(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["mission", "--map", "medium0", "--goal", "0", "0", "15"]) == 1
    out = capsys.readouterr().out
    line = next(line for line in out.splitlines() if "min clearance" in line)
    assert line.endswith(", path none"), line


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


def test_png_and_gif_are_written(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    png, gif = tmp_path / "flight.png", tmp_path / "flight.gif"
    args = ["mission", "--map", "gap", "--goal", "0", "7", "--png", str(png), "--gif", str(gif)]
    assert main([*args, "--frames", "8"]) == 0
    out = capsys.readouterr().out
    assert f"wrote {png}\n" in out and f"wrote {gif} (8 frames)\n" in out
    with Image.open(png) as picture:
        assert picture.format == "PNG" and 600 < picture.width < 1200
    with Image.open(gif) as animation:
        assert animation.format == "GIF" and animation.n_frames == 8
        assert max(animation.size) < 800
    # the files exist now: replacing them needs --force, said before anything is flown
    assert main(args) == 2
    assert (
        capsys.readouterr().err
        == f"dronenav mission: error: --png {png}: exists; pass --force to replace it\n"
    )


def test_with_json_stdout_stays_json(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    png = tmp_path / "f.png"
    assert main(["mission", "--map", "gap", "--goal", "0", "7", "--png", str(png), "--json"]) == 0
    captured = capsys.readouterr()
    doc = json.loads(captured.out)
    assert doc["track"] and doc["goals"][0]["paths"]
    assert captured.err == f"wrote {png}\n" and png.is_file()


@pytest.mark.parametrize(
    ("where", "says"),
    [
        ("missing/flight.png", "cannot write it, folder {tmp}/missing does not exist"),
        ("", "is a folder; give a file name, e.g. {tmp}/flight.png"),
    ],
)
def test_a_bad_output_path_is_one_line_before_flying(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], where: str, says: str
) -> None:
    out = tmp_path / where if where else tmp_path
    for option in ("--png", "--gif"):
        assert main(["mission", "--map", "gap", "--goal", "0", "7", option, str(out)]) == 2
        captured = capsys.readouterr()
        assert captured.out == ""
        assert captured.err == (
            f"dronenav mission: error: {option} {out}: {says.format(tmp=tmp_path)}\n"
        )


def test_frames_out_of_range_is_one_line(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["mission", "--map", "gap", "--goal", "0", "7", "--frames", "0"]) == 2
    assert capsys.readouterr().err == "dronenav mission: error: --frames must be 1..300, got 0\n"


def test_an_output_that_cannot_be_made_is_one_line_and_leaves_nothing(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    # /proc takes no new files, whoever asks (root included): the try to write fails
    assert main(["mission", "--map", "gap", "--goal", "0", "7", "--png", "/proc/flight.png"]) == 2
    assert capsys.readouterr().err == (
        "dronenav mission: error: --png /proc/flight.png: cannot write it: No such file or directory\n"
    )
    # a folder that can be written: the try leaves no file behind when the mission fails early
    out = tmp_path / "f.gif"
    assert main(["mission", "--map", "nowhere", "--goal", "0", "7", "--gif", str(out)]) == 2
    assert not out.exists()


def test_a_map_saved_in_the_maps_folder_is_found_by_name(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    # as the editor of `dronenav fly --maps-dir DIR` saves it: DIR/my_trap.yaml beside its image
    maps = tmp_path / "maps"
    maps.mkdir()
    (maps / "small0.pgm").write_bytes((data_dir() / "small0.pgm").read_bytes())
    (maps / "my_trap.yaml").write_text((data_dir() / "small0.yaml").read_text())
    goal = ["--goal", "-4", "0", "5", "--json"]
    assert main(["mission", "--map", "my_trap", "--maps-dir", str(maps), *goal]) == 0
    assert json.loads(capsys.readouterr().out)["goals"][0]["reached"]
    # the default folder is fly's: ~/dronenav-maps
    monkeypatch.setenv("HOME", str(tmp_path))
    maps.rename(tmp_path / "dronenav-maps")
    assert main(["mission", "--map", "my_trap", *goal]) == 0
    capsys.readouterr()
    assert main(["mission", "--map", "not_saved", "--maps-dir", str(tmp_path), *goal]) == 2
    err = capsys.readouterr().err
    assert f"none saved as not_saved.yaml in {tmp_path}" in err and err.count("\n") == 1
