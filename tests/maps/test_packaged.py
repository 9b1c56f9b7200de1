"""The packaged map set and the lab's reference maps."""

from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np
import pytest
from scipy import ndimage

from dronenav.maps import (
    MapError,
    data_dir,
    grid_to_array,
    load_map,
    packaged_maps,
    resolve_map,
    world_to_cell,
)
from dronenav.maps.mapset import DESIGNS, main, stale_files, write_all

SIZES = {
    "small0": 10,
    "medium0": 20,
    "medium1": 20,
    "medium2": 20,
    "large0": 50,
    "bug_trap": 30,
    "gap": 20,
}
# Goals the flying tests use (world metres); each must be free with 1 cell of clearance and
# reachable from the centre with safe_distance 1.
GOALS = {"medium0": [(-2, -1)], "small0": [(-4, 0), (-2, 2), (4, -2)], "gap": [(0, 7)]}


def _blocked(name: str, safe_distance: int) -> np.ndarray:
    cells = grid_to_array(load_map(name))
    obstacles = cells != 0
    if safe_distance == 0:
        return obstacles
    square = np.ones((2 * safe_distance + 1,) * 2, dtype=bool)  # Chebyshev inflation
    return ndimage.binary_dilation(obstacles, structure=square)


def _reachable(name: str, start: tuple[float, float], goal: tuple[float, float], d: int) -> bool:
    grid = load_map(name)
    blocked = _blocked(name, d)
    labels, _ = ndimage.label(~blocked)  # 4-connected: no diagonal squeezing
    si, sj = world_to_cell(grid, *start)
    gi, gj = world_to_cell(grid, *goal)
    return bool(labels[sj, si] != 0 and labels[sj, si] == labels[gj, gi])


def test_the_set() -> None:
    assert packaged_maps() == sorted(SIZES)
    assert {d.name for d in DESIGNS} == set(SIZES)


@pytest.mark.parametrize("name", sorted(SIZES))
def test_layout(name: str) -> None:
    size = SIZES[name]
    grid = load_map(name)
    assert (grid.info.width, grid.info.height, grid.info.resolution) == (size, size, 1.0)
    assert (grid.info.origin.position.x, grid.info.origin.position.y) == (-size / 2, -size / 2)
    assert world_to_cell(grid, 0.0, 0.0) == (size // 2, size // 2)
    cells = grid_to_array(grid)
    assert set(np.unique(cells).tolist()) == {0, 100}
    c = size // 2
    assert np.all(cells[c - 2 : c + 2, c - 2 : c + 2] == 0), "the start area must be free"
    assert np.count_nonzero(cells == 100) > 0


@pytest.mark.parametrize(("name", "goal"), [(n, g) for n, gs in GOALS.items() for g in gs])
def test_goals_free_and_reachable(name: str, goal: tuple[float, float]) -> None:
    grid = load_map(name)
    cells = grid_to_array(grid)
    i, j = world_to_cell(grid, *goal)
    around = cells[max(j - 1, 0) : j + 2, max(i - 1, 0) : i + 2]
    assert np.all(around == 0), f"{goal} needs one free cell all around"
    assert _reachable(name, (0.0, 0.0), goal, 1)


def test_gap_semantics() -> None:
    cells = grid_to_array(load_map("gap"))
    row = cells[14]
    assert row.tolist() == [100] * 8 + [0] * 4 + [100] * 3 + [0] * 5
    assert np.count_nonzero(cells) == 11
    # safe_distance 1: through the gap; 2: the gap is closed but the free end is open.
    gap_row_1 = _blocked("gap", 1)[14]
    gap_row_2 = _blocked("gap", 2)[14]
    assert not gap_row_1[9] and not gap_row_1[10]
    assert gap_row_2[8:12].all() and not gap_row_2[17:].any()
    for d in (1, 2):
        assert _reachable("gap", (0, 0), (0, 7), d)


def test_bug_trap_is_a_cup_around_the_start() -> None:
    cells = grid_to_array(load_map("bug_trap"))
    column = cells[:, 15]  # straight up from the start (0, 0) to the goal (0, 10)
    assert column[15] == 0 and column[25] == 0
    assert column[16:25].any(), "the cup's bottom lies between start and goal"
    assert cells[12:22, 6].all() and cells[12:22, 23].all(), "its sides reach past the start"
    assert _reachable("bug_trap", (0, 0), (0, 10), 1)
    assert "Bug 1" in (data_dir() / "bug_trap.yaml").read_text()


def test_three_different_mediums() -> None:
    arrays = [grid_to_array(load_map(f"medium{k}")) for k in range(3)]
    for a in range(3):
        for b in range(a + 1, 3):
            assert not np.array_equal(arrays[a], arrays[b])


def test_large0_rooms_are_connected() -> None:
    for goal in [(-16, -16), (0, 20), (16, 16), (16, -16), (-16, 16), (-22, 0)]:
        assert _reachable("large0", (0, 0), goal, 1), goal


def test_generator_reproduces_the_files(tmp_path: Path) -> None:
    assert stale_files(data_dir()) == [], "run: python -m dronenav.maps.mapset"
    write_all(tmp_path)
    for path in tmp_path.iterdir():
        assert path.read_bytes() == (data_dir() / path.name).read_bytes()
    assert main(["--check", str(tmp_path)]) == 0
    (tmp_path / "gap.pgm").write_bytes(b"P5\n1 1\n255\n\x00")
    assert main(["--check", str(tmp_path)]) == 1


def test_resolve_map(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    assert resolve_map("medium0") == data_dir() / "medium0.yaml"
    assert resolve_map("medium0.yaml") == data_dir() / "medium0.yaml"
    assert resolve_map(data_dir() / "gap.yaml") == data_dir() / "gap.yaml"
    # an existing file of that name wins over the packaged map
    monkeypatch.chdir(tmp_path)
    (tmp_path / "medium0.yaml").write_text("x: 1\n")
    assert resolve_map("medium0.yaml") == Path("medium0.yaml")
    with pytest.raises(MapError, match="not a packaged map: bug_trap, gap"):
        resolve_map("medium9")
    with pytest.raises(MapError, match="not found"):
        resolve_map("some/dir/medium0.yaml")


def test_the_labs_map_names_and_saved_maps_are_suggested(tmp_path: Path) -> None:
    # the lab's files are map_NAME.yaml: the packaged name is suggested
    with pytest.raises(MapError) as caught:
        resolve_map("map_small0.yaml")
    assert str(caught.value).startswith("map_small0.yaml: map file not found (")
    assert str(caught.value).endswith(
        "; did you mean small0? (the lab's own map_small0.yaml is a file: give its path)"
    )
    # a map saved in the maps folder is found by its name, and near names are suggested
    folder = tmp_path / "maps"
    folder.mkdir()
    for suffix in (".yaml", ".pgm"):
        shutil.copy(data_dir() / f"gap{suffix}", folder / f"my_trap{suffix}")
    assert resolve_map("my_trap", [folder]) == folder / "my_trap.yaml"
    assert resolve_map("my_trap.yaml", [folder]) == folder / "my_trap.yaml"
    with pytest.raises(MapError) as caught:
        resolve_map("my_trapp", [folder])
    assert str(caught.value).endswith(
        f"; none saved as my_trapp.yaml in {folder}; did you mean my_trap or bug_trap?"
    )
    with pytest.raises(MapError, match=r"map file not found \(and not a packaged map: [^;]*\)$"):
        resolve_map("zzz")  # nothing near: no guess


REFERENCE = {
    "map_small0": (10, -5.0),
    "map_medium0": (20, -10.0),
    "map_medium1": (20, -10.0),
    "map_medium2": (20, -10.0),
    "map_large0": (50, -25.0),
    "custom_map": (20, -10.0),
}


@pytest.mark.parametrize("name", sorted(REFERENCE))
def test_lab_reference_maps(lab_maps: Path, name: str) -> None:
    from PIL import Image

    size, origin = REFERENCE[name]
    grid = load_map(lab_maps / f"{name}.yaml")
    assert (grid.info.width, grid.info.height, grid.info.resolution) == (size, size, 1.0)
    assert (grid.info.origin.position.x, grid.info.origin.position.y) == (origin, origin)
    with Image.open(lab_maps / f"{name}.png") as image:
        rgba = np.asarray(image.convert("RGBA"))
    black = (rgba[..., :3] == 0).all(axis=2)[::-1]  # bottom row first, like the grid
    cells = grid_to_array(grid)
    assert np.all(cells[black] == 100) and np.all(cells[~black] == 0)
    assert black.any() and (~black).any()


def test_gap_with_the_planner() -> None:
    from dronenav.planning import plan

    grid = load_map("gap")
    cells = grid_to_array(grid)  # planner order: [row, column] = [y, x]
    si, sj = world_to_cell(grid, 0, 0)
    gi, gj = world_to_cell(grid, 0, 7)
    crossings = {}
    for d in (1, 2):
        result = plan(cells, (sj, si), (gj, gi), safe_distance=d)
        assert result.found
        path = np.asarray(result.cells)
        crossings[d] = path[path[:, 0] == 14][:, 1].tolist()  # columns where it crosses y = 4 m
    assert all(8 <= c <= 11 for c in crossings[1])  # through the gap
    assert all(c >= 15 for c in crossings[2])  # around the 3-cell wall's free end
