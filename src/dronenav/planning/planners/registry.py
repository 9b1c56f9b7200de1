"""Planners by name. Adding one: a module with a :class:`Planner` subclass decorated with
:func:`register_planner`, and its import in :mod:`dronenav.planning.planners`."""

from __future__ import annotations

from typing import TypeVar

from dronenav.planning.errors import InvalidOptionError, UnknownPlannerError
from dronenav.planning.planners.base import Planner

P = TypeVar("P", bound=type[Planner])

_REGISTRY: dict[str, type[Planner]] = {}


def register_planner(cls: P) -> P:
    """Class decorator: make ``cls`` available under ``cls.name``."""
    name = getattr(cls, "name", None)
    if not isinstance(name, str) or not name or name != name.lower():
        raise InvalidOptionError(f"planner class {cls.__name__} needs a lower-case name")
    existing = _REGISTRY.get(name)
    if existing is not None and existing is not cls:
        raise InvalidOptionError(
            f"planner name {name!r} is taken by {existing.__module__}.{existing.__qualname__}"
        )
    _REGISTRY[name] = cls
    return cls


def planner_names() -> tuple[str, ...]:
    """Names of the registered planners, sorted."""
    return tuple(sorted(_REGISTRY))


def planner_class(name: str) -> type[Planner]:
    """The class registered as ``name``; raises :class:`UnknownPlannerError` listing the rest."""
    try:
        return _REGISTRY[name]
    except (KeyError, TypeError):
        known = ", ".join(planner_names())
        raise UnknownPlannerError(f"unknown planner {name!r}; registered: {known}") from None


def get_planner(name: str, **parameters: object) -> Planner:
    """A new instance of the planner ``name``, configured with ``parameters``."""
    planner = planner_class(name)()
    planner.configure(**parameters)
    return planner
