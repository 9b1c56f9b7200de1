"""Naming the planner under test: ``my_astar.py``, ``my_astar.py:AStarPlanner`` or
``mypkg.planning:AStarPlanner``.

The names are dronenav's planner names (:mod:`dronenav.planning.planners.spec`), with one
shorthand for the lab: a file alone means its class :data:`DEFAULT_CLASS`. The class must have
the lab's shape (:func:`dronenav.planning.lab_shape.lab_shape_problem`).
"""

from __future__ import annotations

from dronenav.errors import DronenavError
from dronenav.planning.errors import PlanningError
from dronenav.planning.lab_shape import lab_shape_problem
from dronenav.planning.planners.spec import (
    PlannerSpec,
    SpecKind,
    load_spec_object,
    parse_planner_spec,
)

#: The class a file names when the spec gives none: the lab's.
DEFAULT_CLASS = "AStarPlanner"


class LabSpecError(DronenavError):
    """The planner to test is named wrongly, cannot be found, or has not the lab's shape."""


def lab_spec(text: str) -> PlannerSpec:
    """``text`` parsed as a file or module spec, ``FILE.py`` standing for
    ``FILE.py:AStarPlanner``. Raises :class:`LabSpecError` for a registered name or a missing file."""
    if text.endswith(".py"):
        text = f"{text}:{DEFAULT_CLASS}"
    try:
        spec = parse_planner_spec(text)
    except PlanningError as exc:
        raise LabSpecError(str(exc)) from None
    if spec.kind is SpecKind.NAME:
        raise LabSpecError(
            f"{text!r}: name the class to test by its file (my_astar.py, my_astar.py:CLASS) "
            "or module (mypkg.planning:CLASS); dronenav's own planners need no lab test"
        )
    return spec


def load_lab_class(spec: PlannerSpec) -> type:
    """Import the class ``spec`` names (the user's code runs: its exceptions propagate) and
    check that it has the lab's shape; :class:`LabSpecError` says what it lacks."""
    try:
        planner_class = load_spec_object(spec)
    except PlanningError as exc:
        raise LabSpecError(str(exc)) from None
    why = lab_shape_problem(planner_class)
    if why is not None:
        raise LabSpecError(f"{spec.label} is not a planner in the lab's shape: {why}")
    assert isinstance(planner_class, type)
    return planner_class
