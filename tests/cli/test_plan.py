"""``dronenav plan``: world coordinates in, path and counts out, pictures of the search."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from dronenav.cli import main
from dronenav.maps import cell_to_world, grid_to_array, load_map, make_grid, save_map
from dronenav.planning import DEFAULT_PLANNER, plan
from dronenav.planning.render import FAR_RGB, GOAL_RGB, NEAR_RGB, OPEN_RGB, PATH_RGB, START_RGB


def _run(capsys: pytest.CaptureFixture[str], *argv: str) -> tuple[int, str, str]:
    status = main(["plan", *argv])
    out, err = capsys.readouterr()
    return status, out, err


def _waypoints(out: str) -> list[tuple[float, float]]:
    lines = out.split("x y in metres):\n", 1)[1].strip().splitlines()
    return [(float(a), float(b)) for a, b in (line.split() for line in lines)]


def test_prints_path_length_and_expansions(capsys: pytest.CaptureFixture[str]) -> None:
    status, out, err = _run(capsys, "--map", "medium0", "--start", "0", "0", "--goal", "8", "8")
    assert status == 0, err
    grid = load_map("medium0")
    # The same plan through the library, on grid[row = y index, col = x index].
    expected = plan(grid_to_array(grid), (10, 10), (18, 18), safe_distance=1)
    assert f"planner {DEFAULT_PLANNER}: {len(expected.cells)} cells" in out
    assert f"length {expected.cost:.3f} cells = {expected.cost:.3f} m" in out
    assert f"{expected.expanded} cells expanded" in out
    points = _waypoints(out)
    assert len(points) == len(expected.cells)
    assert points[0] == cell_to_world(grid, 10, 10) == (0.5, 0.5)
    assert points[-1] == cell_to_world(grid, 18, 18)


def test_png_shows_map_search_frontier_and_path(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out_png = tmp_path / "plan.png"
    status, out, err = _run(
        capsys, "--map", "medium0", "--start", "-9", "-9", "--goal", "9", "9",
        "--planner", "astar", "--png", str(out_png), "--scale", "4",
    )  # fmt: skip
    assert status == 0, err
    assert f"wrote {out_png}" in out
    picture = np.asarray(Image.open(out_png).convert("RGB"))
    assert picture.shape == (80, 80, 3)
    colours = {tuple(c) for c in picture.reshape(-1, 3)}
    for colour in (PATH_RGB, OPEN_RGB, START_RGB, GOAL_RGB, (0, 0, 0), (255, 255, 255)):
        assert colour in colours, colour
    # (-9, -9) m is cell (1, 1) from the bottom-left, (9, 9) m the top-right cell (19, 19).
    assert tuple(picture[-6, 5]) == START_RGB
    assert tuple(picture[1, -2]) == GOAL_RGB
    # Expanded cells run from green (near the goal) to red (far).
    reds = [c for c in colours if c[0] > 150 and c[1] < 120 and c[2] < 90]
    greens = [c for c in colours if c[1] > 150 and c[0] < 120 and c[2] < 90]
    assert reds and greens
    assert NEAR_RGB != FAR_RGB


def test_gif_animates_the_search(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out_gif = tmp_path / "search.gif"
    status, _, err = _run(
        capsys, "--map", "medium1", "--start", "0", "0", "--goal", "-8", "5",
        "--gif", str(out_gif), "--frames", "12", "--planner", "dijkstra",
    )  # fmt: skip
    assert status == 0, err
    with Image.open(out_gif) as gif:
        assert gif.n_frames == 13
        gif.seek(0)
        first = np.asarray(gif.convert("RGB")).copy()
        gif.seek(gif.n_frames - 1)
        last = np.asarray(gif.convert("RGB")).copy()
    path = np.all(last == PATH_RGB, axis=2).sum()
    assert path > 0 and np.all(first == PATH_RGB, axis=2).sum() == 0


def test_simplify_prints_fewer_waypoints(capsys: pytest.CaptureFixture[str]) -> None:
    argv = ["--map", "medium0", "--start", "-9", "-9", "--goal", "9", "9"]
    _, full, _ = _run(capsys, *argv)
    status, short, err = _run(capsys, *argv, "--simplify")
    assert status == 0, err
    assert "simplified:" in short
    assert 2 <= len(_waypoints(short)) < len(_waypoints(full))
    assert _waypoints(short)[0] == _waypoints(full)[0]
    assert _waypoints(short)[-1] == _waypoints(full)[-1]


@pytest.mark.parametrize(
    ("argv", "words"),
    [
        (
            ["--goal", "-5.5", "-3.5"],
            "goal at (-5.5, -3.5) m: goal (i=6, j=4) is on a cell that is occupied (100)",
        ),
        (["--goal", "50", "3"], "goal (50, 3) m"),
        (["--goal", "3", "3", "--planner", "rrt"], "unknown planner 'rrt'; registered: astar"),
        (["--goal", "3", "3", "--safe-distance", "-1"], "safe_distance must lie in"),
    ],
)
def test_user_errors_are_one_line(
    capsys: pytest.CaptureFixture[str], argv: list[str], words: str
) -> None:
    status, _, err = _run(capsys, "--map", "medium0", "--start", "0", "0", *argv)
    assert status == 2
    assert words in err
    assert err.count("\n") == 1 and "Traceback" not in err


def test_no_path_still_draws_the_search(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    # A wall across the map with a 3-cell door: a safe distance of 2 closes the door.
    cells = np.zeros((12, 12), dtype=np.int8)
    cells[6, :] = 100
    cells[6, 4:7] = 0
    yaml_path, _ = save_map(make_grid(cells, 0.5, (0.0, 0.0, 0.0)), tmp_path / "door")
    out_png = tmp_path / "fail.png"
    argv = ["--map", str(yaml_path), "--start", "2.6", "0.6", "--goal", "2.6", "5.6"]
    status, out, err = _run(capsys, *argv, "--safe-distance", "1")
    assert status == 0, err
    status, out, err = _run(capsys, *argv, "--safe-distance", "2", "--png", str(out_png))
    assert status == 2
    assert "no path from start (i=1, j=5) to goal (i=11, j=5)" in err
    assert out_png.exists() and f"wrote {out_png}" in out


def test_existing_output_needs_force(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out_png = tmp_path / "plan.png"
    out_png.write_bytes(b"keep")
    argv = ["--map", "small0", "--start", "0", "0", "--goal", "3", "3", "--png", str(out_png)]
    status, _, err = _run(capsys, *argv)
    assert status == 2 and "exists; pass --force" in err
    assert out_png.read_bytes() == b"keep"
    status, _, err = _run(capsys, *argv, "--force")
    assert status == 0, err
    assert Image.open(out_png).size[0] > 0


def test_help_ends_with_an_example(capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit):
        main(["plan", "--help"])
    out = capsys.readouterr().out
    assert "example:" in out and "dronenav plan --map medium0" in out


def test_your_own_planner_from_a_file_plans_and_its_failure_is_your_traceback(
    capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    from tests.planning.user_planners import RAISING, TEXTBOOK_ASTAR, write_planner

    good = write_planner(tmp_path, TEXTBOOK_ASTAR)
    status, out, _ = _run(
        capsys,
        "--map",
        "medium0",
        "--start",
        "0",
        "0",
        "--goal",
        "8",
        "8",
        "--planner",
        f"{good}:AStarPlanner",
    )
    assert status == 0
    assert out.startswith("planner my_astar.py:AStarPlanner: ")
    assert "expansions not counted" in out.splitlines()[0]
    assert _waypoints(out)[0] == (0.5, 0.5) and _waypoints(out)[-1] == (8.5, 8.5)
    bad = write_planner(tmp_path, RAISING, "bad.py")
    status, out, err = _run(
        capsys,
        "--map",
        "medium0",
        "--start",
        "0",
        "0",
        "--goal",
        "8",
        "8",
        "--planner",
        f"{bad}:AStarPlanner",
    )
    assert status == 2 and out == ""
    assert f'File "{bad}", line 10, in search' in err
    assert err.rstrip().splitlines()[-1] == (
        "dronenav plan: error: bad.py:AStarPlanner raised ZeroDivisionError: division by zero "
        "(bad.py, line 10, in search)"
    )
