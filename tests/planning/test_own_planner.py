"""Planners from a file, a module, an instance or an entry point; the lab's shape, adapted."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path
from typing import ClassVar

import numpy as np
import pytest

from dronenav.maps import MapError, make_grid
from dronenav.planning import (
    DEFAULT_PLANNER,
    AStarPlanner,
    InvalidOptionError,
    Planner,
    SearchOutcome,
    SearchProblem,
    UnknownPlannerError,
    plan,
    planner_class,
    planner_names,
    register_planner,
)
from dronenav.planning.errors import PlannerSpecError
from dronenav.planning.lab_shape import (
    LabShapePlanner,
    cells_from_lab,
    cells_to_lab,
    lab_map,
    lab_position,
    lab_to_world,
    world_to_lab,
)
from dronenav.planning.planners import registry
from dronenav.planning.planners.registry import is_external
from dronenav.planning.planners.spec import SpecKind, parse_planner_spec
from tests.planning.user_planners import TEXTBOOK_ASTAR, write_planner
from tests.support import ROOT

# 7 rows (y) x 11 columns (x), not square, so that a transposition error cannot hide.
OCCUPANCY = np.zeros((7, 11), dtype=np.int8)
OCCUPANCY[2:5, 5] = 100
OCCUPANCY[3, 2] = -1


# --- the adapter's conversions ----------------------------------------------------------------


def test_lab_map_is_the_grid_transposed_into_a_new_int64_array() -> None:
    map_data = lab_map(OCCUPANCY)
    assert map_data.shape == (11, 7) and map_data.dtype == np.int64
    assert map_data.flags.c_contiguous and map_data.flags.writeable
    for x in range(11):
        for y in range(7):
            assert map_data[x][y] == OCCUPANCY[y, x]
    map_data[0][0] = 100
    assert OCCUPANCY[0, 0] == 0  # the planner's map is its own


def test_positions_and_paths_swap_once_and_round_trip() -> None:
    assert lab_position((3, 9)) == [9, 3]
    lab = np.array([[0, 0], [1, 0], [2, 1]], dtype=np.int64)
    cells = cells_from_lab(lab)
    assert cells.tolist() == [[0, 0], [0, 1], [1, 2]] and cells.flags.c_contiguous
    assert cells_to_lab(cells) == lab.tolist()


def test_world_positions_are_the_map_cells_that_hold_them() -> None:
    # The lab's maps: 1 m cells, origin at the lower-left corner, world (0, 0) at the centre.
    grid = make_grid(np.zeros((20, 20), dtype=np.int8), 1.0, (-10.0, -10.0, 0.0))
    assert world_to_lab(grid, 0.0, 0.0) == [10, 10]
    assert world_to_lab(grid, -9.5, 5.2) == [0, 15]
    assert lab_to_world(grid, [[10, 10], [0, 15]]).tolist() == [[0.5, 0.5], [-9.5, 5.5]]
    for cell in ([0, 0], [19, 3], [7, 19]):
        x, y = lab_to_world(grid, [cell])[0]
        assert world_to_lab(grid, x, y) == cell
    with pytest.raises(MapError, match="outside the map"):
        world_to_lab(grid, 10.5, 0.0)


def test_a_lab_class_through_the_adapter_plans_as_it_does_on_its_own(tmp_path: Path) -> None:
    # dronenav's own lab-shape AStarPlanner, run by the adapter and run by hand on the
    # transposed map, gives the same cells: one transposition, in the right place.
    for start, goal in [((0, 0), (6, 10)), ((6, 0), (0, 10)), ((2, 9), (5, 0))]:
        adapted = plan(OCCUPANCY, start, goal, planner=AStarPlanner(safe_distance=1))
        by_hand = AStarPlanner(safe_distance=1).plan(
            OCCUPANCY.T, [start[1], start[0]], [goal[1], goal[0]]
        )
        assert by_hand is not None
        assert adapted.cells.tolist() == [[y, x] for x, y in by_hand]
    # The same class named by its file is adapted the same way.
    path = write_planner(tmp_path, TEXTBOOK_ASTAR)
    result = plan(OCCUPANCY, (0, 0), (6, 10), planner=f"{path}:AStarPlanner")
    assert result.planner == "my_astar.py:AStarPlanner"
    assert result.cells[0].tolist() == [0, 0] and result.cells[-1].tolist() == [6, 10]
    assert result.cost == pytest.approx(adapted.cost) or result.cost >= adapted.cost


# --- naming planners --------------------------------------------------------------------------


def test_specs_parse_without_importing_anything(tmp_path: Path) -> None:
    path = write_planner(tmp_path, TEXTBOOK_ASTAR)
    assert parse_planner_spec("astar").kind is SpecKind.NAME
    spec = parse_planner_spec(f"{path}:AStarPlanner")
    assert (spec.kind, spec.label) == (SpecKind.FILE, "my_astar.py:AStarPlanner")
    assert parse_planner_spec("mypkg.planning:MyPlanner").kind is SpecKind.MODULE
    for text, message in [
        ("", "a planner is a name, FILE.py:CLASS or MODULE:CLASS"),
        (f"{tmp_path}/none.py:AStarPlanner", "there is no file"),
        (f"{path}:1x", "is not a class name"),
        ("my astar:AStarPlanner", "is neither a .py file nor a module name"),
    ]:
        with pytest.raises(PlannerSpecError, match=message):
            parse_planner_spec(text)


def test_a_file_with_no_such_class_lists_its_classes(tmp_path: Path) -> None:
    path = write_planner(tmp_path, TEXTBOOK_ASTAR + "\nclass Helper:\n    pass\n")
    with pytest.raises(
        UnknownPlannerError,
        match=r"my_astar.py has no 'Nope' \(its classes: AStarPlanner, Helper\)",
    ):
        planner_class(f"{path}:Nope")
    with pytest.raises(
        InvalidOptionError, match="class Helper is not a planner: it has no create_plan"
    ):
        planner_class(f"{path}:Helper")
    with pytest.raises(UnknownPlannerError, match="unknown planner 'student'; registered: astar"):
        plan(OCCUPANCY, (0, 0), (6, 10), planner="student")


MODULE = """
from typing import ClassVar

import numpy as np

from dronenav.planning import Planner, SearchOutcome


class MyPlanner(Planner):
    name: ClassVar[str] = "mine"
    optimal: ClassVar[bool] = False

    def __init__(self):
        self.weight = 1

    def configure(self, weight=1):
        self.weight = weight

    def create_plan(self, problem):
        (i, j0), (_, j1) = problem.start, problem.goal
        cells = np.array([[i, j] for j in range(j0, j1 + 1)], dtype=np.int64)
        return SearchOutcome(cells=cells, expanded=self.weight)


class Teleports(MyPlanner):
    def create_plan(self, problem):
        return SearchOutcome(cells=np.array([problem.start, problem.goal]), expanded=0)
"""


def test_a_module_planner_gets_its_parameters_and_its_path_is_checked(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    (tmp_path / "mypkg").mkdir()
    (tmp_path / "mypkg" / "__init__.py").write_text("")
    (tmp_path / "mypkg" / "planning.py").write_text(MODULE)
    monkeypatch.syspath_prepend(str(tmp_path))
    grid = np.zeros((1, 6), dtype=np.int8)
    result = plan(
        grid, (0, 0), (0, 5), planner="mypkg.planning:MyPlanner", planner_parameters={"weight": 7}
    )
    assert result.expanded == 7  # configure received the parameter
    assert result.planner == "mypkg.planning:MyPlanner"  # named as the user named it
    assert is_external("mypkg.planning:MyPlanner")
    with pytest.raises(Exception, match="unexpected keyword argument 'speed'"):
        plan(
            grid,
            (0, 0),
            (0, 5),
            planner="mypkg.planning:MyPlanner",
            planner_parameters={"speed": 1},
        )
    with pytest.raises(
        Exception, match=r"returned a bad path: step 0 -> 1 jumps from \(i=0, j=0\) to \(i=0, j=5\)"
    ):
        plan(grid, (0, 0), (0, 5), planner="mypkg.planning:Teleports", safe_distance=0)
    (tmp_path / "work").mkdir()
    monkeypatch.chdir(tmp_path / "work")  # not on sys.path: a file there is not a module
    (tmp_path / "work" / "loose.py").write_text(MODULE)
    with pytest.raises(
        PlannerSpecError,
        match=r"no module named 'loose' \(for the file, name it loose.py:MyPlanner\)",
    ):
        plan(grid, (0, 0), (0, 5), planner="loose:MyPlanner")
    with pytest.raises(PlannerSpecError, match="no module named 'nopkg'"):
        plan(grid, (0, 0), (0, 5), planner="nopkg.planning:MyPlanner")


def test_dronenav_planners_take_parameters_through_configure_and_refuse_unknown_ones() -> None:
    taken = f"planner '{DEFAULT_PLANNER}' takes no parameters, got weight"
    with pytest.raises(InvalidOptionError, match=taken):
        plan(OCCUPANCY, (0, 0), (6, 10), planner_parameters={"weight": 2})


# --- register_planner -------------------------------------------------------------------------


class NoCreatePlan(Planner):
    name: ClassVar[str] = "half"
    optimal: ClassVar[bool] = False


class NoOptimal(Planner):
    name: ClassVar[str] = "nooptimal"

    def create_plan(self, problem: SearchProblem) -> SearchOutcome:
        raise NotImplementedError


class Duck:
    def create_plan(self, problem: SearchProblem) -> SearchOutcome:
        raise NotImplementedError


class WrongPlan:
    def __init__(self, safe_distance: int = 1) -> None:
        pass

    def plan(self, map_data: object) -> None:
        return None


class NoSafeDistance:
    def __init__(self) -> None:
        pass

    def plan(self, map_data: object, drone_position: object, goal_position: object) -> None:
        return None


@pytest.mark.parametrize(
    ("cls", "message"),
    [
        (3, "a planner is a class, got int 3"),
        (
            dict,
            "class dict is not a planner: it has no create_plan(problem) (subclass dronenav.planning.Planner) and no plan(map_data, drone_position, goal_position) (the lab's shape)",
        ),
        (NoCreatePlan, "planner class NoCreatePlan does not implement create_plan"),
        (NoOptimal, "planner class NoOptimal needs optimal = True or False"),
        (Duck, "class Duck has create_plan but does not subclass dronenav.planning.Planner"),
        (
            WrongPlan,
            "WrongPlan is not a lab planner: its plan cannot be called as plan(map_data, drone_position, goal_position)",
        ),
        (
            NoSafeDistance,
            "NoSafeDistance is not a lab planner: it cannot be built as NoSafeDistance(safe_distance=...)",
        ),
        (
            AStarPlanner,
            "planner class AStarPlanner needs a name: register it with register_planner(AStarPlanner, name='...')",
        ),
    ],
)
def test_register_planner_refuses_a_class_that_is_neither_naming_what_is_missing(
    monkeypatch: pytest.MonkeyPatch, cls: object, message: str
) -> None:
    monkeypatch.setattr(registry, "_REGISTRY", dict(registry._REGISTRY))
    with pytest.raises(InvalidOptionError) as caught:
        register_planner(cls)  # type: ignore[arg-type]
    assert str(caught.value).startswith(message), str(caught.value)
    assert "\n" not in str(caught.value)


def test_a_lab_shape_class_registers_under_a_name_and_plans(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    monkeypatch.setattr(registry, "_REGISTRY", dict(registry._REGISTRY))
    assert register_planner(AStarPlanner, name="student") is AStarPlanner
    assert "student" in planner_names()
    assert issubclass(planner_class("student"), LabShapePlanner)
    result = plan(OCCUPANCY, (0, 0), (6, 10), planner="student")
    assert result.planner == "student" and result.cells[-1].tolist() == [6, 10]
    assert not is_external("student")  # registered in this process: run in it
    register_planner(AStarPlanner, name="student")  # the same class again: fine

    @register_planner(name="other")
    class Other(AStarPlanner):
        pass

    with pytest.raises(
        InvalidOptionError, match=r"'student' is taken by dronenav\.planning\.lab\.AStarPlanner"
    ):
        register_planner(Other, name="student")
    with pytest.raises(InvalidOptionError, match="needs a lower-case name without ':'"):
        register_planner(Other, name="Student")


# --- entry points -----------------------------------------------------------------------------


def install_plugin(folder: Path) -> None:
    """A distribution ``lab-student-planner`` as pip leaves it: the package and its metadata."""
    (folder / "student_planner").mkdir()
    (folder / "student_planner" / "__init__.py").write_text(TEXTBOOK_ASTAR)
    info = folder / "lab_student_planner-1.0.dist-info"
    info.mkdir()
    (info / "METADATA").write_text(
        "Metadata-Version: 2.1\nName: lab-student-planner\nVersion: 1.0\n"
    )
    (info / "entry_points.txt").write_text(
        "[dronenav.planners]\nstudent = student_planner:AStarPlanner\n"
        "broken = student_planner_missing:AStarPlanner\n"
    )


def test_an_installed_packages_entry_point_is_a_planner_everywhere(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    install_plugin(tmp_path)
    monkeypatch.syspath_prepend(str(tmp_path))
    assert {"student", "broken", "astar"} <= set(planner_names())
    assert is_external("student")
    result = plan(OCCUPANCY, (0, 0), (6, 10), planner="student")
    assert result.planner == "student" and result.cells[-1].tolist() == [6, 10]
    with pytest.raises(
        PlannerSpecError,
        match=r"planner 'broken' \(entry point student_planner_missing:AStarPlanner\): ModuleNotFoundError",
    ):
        plan(OCCUPANCY, (0, 0), (6, 10), planner="broken")
    # ... in --planner's list, for a command line started with the package installed.
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([str(tmp_path), str(ROOT / "src")]))
    shown = subprocess.run(
        [sys.executable, "-m", "dronenav", "plan", "--help"],
        capture_output=True,
        text=True,
        env=env,
        timeout=120,
        check=True,
    ).stdout
    assert "student" in " ".join(shown.split())


def test_the_page_lists_entry_points_and_the_planner_flown(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    from dronenav.stack import FlyOptions, fly_stack

    install_plugin(tmp_path)
    monkeypatch.syspath_prepend(str(tmp_path))
    path = write_planner(tmp_path, TEXTBOOK_ASTAR)
    stack = fly_stack(FlyOptions(planner=f"{path}:AStarPlanner", maps_dir=tmp_path))
    page = stack.options.page
    assert page is not None
    assert "student" in page.planners and "astar" in page.planners
    assert page.planner == f"{path}:AStarPlanner" and page.planner in page.planners
