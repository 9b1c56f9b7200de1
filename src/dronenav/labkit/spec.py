"""Naming the planner under test: ``my_astar.py`` or ``my_astar.py:AStarPlanner``."""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path

from dronenav.errors import DronenavError

#: The class a file names when the spec gives none: the lab's.
DEFAULT_CLASS = "AStarPlanner"


class LabSpecError(DronenavError):
    """The planner to test is named wrongly or cannot be found."""


def parse_spec(spec: str) -> tuple[Path, str]:
    """``"dir/my_astar.py:Cls"`` -> ``(Path("dir/my_astar.py"), "Cls")``; the class defaults to
    :data:`DEFAULT_CLASS`. The file must exist."""
    file, _, name = spec.rpartition(":")
    if not (file.endswith(".py") and name.isidentifier()):
        file, name = spec, DEFAULT_CLASS
    path = Path(file)
    if path.suffix != ".py":
        raise LabSpecError(
            f"{spec!r}: name a Python file, e.g. my_astar.py or my_astar.py:AStarPlanner"
        )
    if not path.is_file():
        raise LabSpecError(f"{spec!r}: no file {path}")
    return path, name


def load_planner_class(spec: str) -> tuple[type, Path]:
    """Import the file of ``spec`` as a module and return its class and the file's resolved path.

    The file's folder goes first on ``sys.path``, as when the file is run as a script, so that
    it can import its neighbours.
    """
    path, name = parse_spec(spec)
    path = path.resolve()
    sys.path.insert(0, str(path.parent))
    module_spec = importlib.util.spec_from_file_location(path.stem, path)
    if module_spec is None or module_spec.loader is None:
        raise LabSpecError(f"{spec!r}: cannot import {path}")
    module = importlib.util.module_from_spec(module_spec)
    sys.modules[path.stem] = module
    module_spec.loader.exec_module(module)
    planner_class = getattr(module, name, None)
    if not isinstance(planner_class, type):
        classes = sorted(k for k, v in vars(module).items() if isinstance(v, type))
        raise LabSpecError(
            f"{path.name} has no class {name} (its classes: {', '.join(classes) or 'none'})"
        )
    if not callable(getattr(planner_class, "plan", None)):
        raise LabSpecError(
            f"{path.name}:{name} has no plan method; the lab's class has "
            "plan(map_data, drone_position, goal_position)"
        )
    return planner_class, path
