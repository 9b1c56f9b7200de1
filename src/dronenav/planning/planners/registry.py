"""Planners by name. Adding one: a module with a :class:`Planner` subclass decorated with
:func:`register_planner`, and its import in :mod:`dronenav.planning.planners`; or, from another
package, an entry point in the ``dronenav.planners`` group; or no registration at all, by naming
its file or module (``my_astar.py:AStarPlanner``, see :mod:`~dronenav.planning.planners.spec`).
"""

from __future__ import annotations

from collections.abc import Callable
from importlib import metadata
from typing import TypeVar, overload

from dronenav.inputs import quote
from dronenav.planning.errors import InvalidOptionError, PlannerSpecError, UnknownPlannerError
from dronenav.planning.planners.base import Planner
from dronenav.planning.planners.spec import (
    ENTRY_POINT_GROUP,
    SpecKind,
    load_spec_object,
    parse_planner_spec,
    planner_type,
)

C = TypeVar("C", bound=type)

_REGISTRY: dict[str, type[Planner]] = {}


@overload
def register_planner(cls: C, /, *, name: str | None = None) -> C: ...
@overload
def register_planner(cls: None = None, /, *, name: str | None = None) -> Callable[[C], C]: ...
def register_planner(cls: C | None = None, /, *, name: str | None = None) -> C | Callable[[C], C]:
    """Make ``cls`` available under ``name`` (default: ``cls.name``); usable as a decorator,
    ``@register_planner`` or ``@register_planner(name="student")``.

    ``cls`` is a :class:`Planner` subclass or a class of the lab's shape
    (``Cls(safe_distance=N).plan(map_data, drone_position, goal_position)``). Returns ``cls``.

    Raises:
        InvalidOptionError: ``cls`` is neither, or lacks a name, or the name is taken; one line
            says what is missing.
    """
    if cls is None:
        return lambda c: register_planner(c, name=name)
    planner = planner_type(cls, name)
    key = planner.name
    if key != key.lower() or ":" in key:
        raise InvalidOptionError(f"planner {key!r} needs a lower-case name without ':'")
    existing = _REGISTRY.get(key)
    if existing is not None and _origin(existing) is not cls:
        origin = _origin(existing)
        raise InvalidOptionError(
            f"planner name {key!r} is taken by {origin.__module__}.{origin.__qualname__}"
        )
    _REGISTRY[key] = planner
    return cls


def _origin(planner: type[Planner]) -> type:
    """The class a registered planner was made from (the lab class of an adapter, the class a
    renamed subclass was made of)."""
    lab = getattr(planner, "lab_class", None)
    if isinstance(lab, type):
        return lab
    origin = planner.__dict__.get("planner_origin")
    return origin if isinstance(origin, type) else planner


def _entry_points() -> dict[str, metadata.EntryPoint]:
    """The installed packages' ``dronenav.planners`` entry points, by name."""
    return {ep.name: ep for ep in metadata.entry_points(group=ENTRY_POINT_GROUP)}


def planner_names() -> tuple[str, ...]:
    """Names of the planners one can name: registered here and declared by installed packages
    (entry point group ``dronenav.planners``), sorted."""
    return tuple(sorted(set(_REGISTRY) | set(_entry_points())))


def registered_names() -> tuple[str, ...]:
    """Names of the planners registered in this process (dronenav's own and
    :func:`register_planner`'s), sorted; no installed package is loaded."""
    return tuple(sorted(_REGISTRY))


def is_entry_point(name: str) -> bool:
    """Whether ``name`` is a planner of an installed package's entry point (not one registered
    in this process; those come first)."""
    return name not in _REGISTRY and name in _entry_points()


def is_external(spec: str) -> bool:
    """Whether ``spec`` names code from outside dronenav and this process: a file, a module or
    an installed package's entry point. Such planners are the user's code; the path_planner node
    runs them in a worker process of their own."""
    parsed = parse_planner_spec(spec)
    return parsed.kind is not SpecKind.NAME or is_entry_point(parsed.text)


def check_planner(spec: object) -> str:
    """``spec`` when it names a planner one could load (a known name, an existing file, a module
    name), without importing anything; else :class:`UnknownPlannerError` listing the names."""
    parsed = parse_planner_spec(spec)
    # A registered name needs no look at the installed packages (which reads every one's
    # metadata: tens of milliseconds per stack started).
    if (
        parsed.kind is SpecKind.NAME
        and parsed.text not in _REGISTRY
        and parsed.text not in planner_names()
    ):
        known = ", ".join(planner_names())
        raise UnknownPlannerError(
            f"unknown planner {quote(parsed.text)}; registered: {known}; or name a class in a file "
            "or a module: my_astar.py:AStarPlanner, mypkg.planning:MyPlanner"
        )
    return parsed.text


def planner_class(name: str, *, reload: bool = False) -> type[Planner]:
    """The :class:`Planner` subclass ``name`` names: a registered name, an entry point's name,
    ``FILE.py:CLASS`` or ``MODULE:CLASS`` (a lab-shape class comes adapted).

    ``reload``: read a file or module afresh. Loading a file or module runs its code; its
    exceptions propagate (the caller shows the user their own traceback).

    Raises:
        UnknownPlannerError: an unknown name (listing the known ones), a missing file, module
            or class (:class:`PlannerSpecError`).
        InvalidOptionError: the class is not a planner (naming what is missing).
    """
    try:
        return _REGISTRY[name]
    except (KeyError, TypeError):
        pass
    parsed = parse_planner_spec(name)
    if parsed.kind is SpecKind.NAME:
        entry = _entry_points().get(parsed.text)
        if entry is None:
            check_planner(parsed.text)
            raise AssertionError("unreachable")  # check_planner raised
        try:
            obj = entry.load()
        except (ImportError, AttributeError) as exc:
            raise PlannerSpecError(
                f"planner {quote(parsed.text)} (entry point {entry.value}): {type(exc).__name__}: {exc}"
            ) from None
        return planner_type(obj, parsed.text)
    return planner_type(load_spec_object(parsed, reload=reload), parsed.label)


def get_planner(name: str | Planner | object, **parameters: object) -> Planner:
    """A configured planner: a new instance of the planner ``name`` names (see
    :func:`planner_class`), or the instance given (a :class:`Planner`, configured only when
    ``parameters`` are given; or an instance of a lab-shape class, whose ``plan`` is then
    called as it is). ``parameters`` go to its
    :meth:`Planner.configure`."""
    if isinstance(name, Planner):
        if parameters:  # an instance comes configured; it is reconfigured only when asked
            name.configure(**parameters)
        return name
    planner: Planner
    if not isinstance(name, str | type) and callable(getattr(name, "plan", None)):
        from dronenav.planning.lab_shape import lab_instance_planner

        planner = lab_instance_planner(name)
    elif isinstance(name, str):
        planner = planner_class(name)()
    else:
        raise UnknownPlannerError(
            f"a planner is a name, FILE.py:CLASS, MODULE:CLASS or a Planner instance, got "
            f"{type(name).__name__} {name!r:.60}"
        )
    planner.configure(**parameters)
    return planner
