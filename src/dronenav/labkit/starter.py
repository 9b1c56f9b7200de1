"""``dronenav lab init``: a starting point for writing the lab's planner class.

Two files: ``my_astar.py``, the class with the lab's interface whose helper methods
(``get_neighbors``, ``validate_data``, ``expand_obstacles``) are written and whose ``plan`` is
left to write, and ``test_my_astar.py``, unit tests in the lab's style (``unittest``) with the
lab's four published cases.
"""

from __future__ import annotations

from importlib import resources
from pathlib import Path

from dronenav.errors import DronenavError
from dronenav.labkit.cases import LAB_CORNER_VALUE, LAB_DRONE, OBSTACLE, published_cases

#: The files written, by name, and the template each comes from.
STARTER_FILES = {
    "my_astar.py": "my_astar.py.txt",
    "test_my_astar.py": "test_my_astar.py.txt",
}


class StarterExistsError(DronenavError):
    """A starter file exists already and replacing it was not asked for, or the folder cannot
    be made."""


def _fill(text: str) -> str:
    """The test template with the published cases' goals and paths written in."""
    values = {
        "@CORNER@": str(LAB_CORNER_VALUE),
        "@DRONE@": str(list(LAB_DRONE)),
        "@OBSTACLE_VALUE@": str(OBSTACLE),
    }
    for case in published_cases():
        assert case.lab_path is not None
        key = case.name.upper()
        values[f"@{key}_GOAL@"] = str(case.goal)
        values[f"@{key}@"] = str([list(cell) for cell in case.lab_path])
    for key, value in values.items():
        text = text.replace(key, value)
    return text


def starter_text(name: str) -> str:
    """The text of starter file ``name`` (a key of :data:`STARTER_FILES`)."""
    template = resources.files("dronenav.labkit").joinpath("templates", STARTER_FILES[name])
    return _fill(template.read_text(encoding="utf-8"))


def write_starter(folder: Path, force: bool = False) -> list[Path]:
    """Write the starter files into ``folder`` (made if missing) and return their paths.

    Raises:
        StarterExistsError: a file exists and ``force`` is false (nothing is written), or the
            folder cannot be made.
    """
    targets = [folder / name for name in STARTER_FILES]
    existing = [str(t) for t in targets if t.exists()]
    if existing and not force:
        raise StarterExistsError(f"{', '.join(existing)} exists; pass --force to replace it")
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise StarterExistsError(f"cannot make folder {folder}: {exc.strerror}") from None
    for target in targets:
        target.write_text(starter_text(target.name), encoding="utf-8")
    return targets
