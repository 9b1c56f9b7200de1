"""Planners by name: one constant table. Adding one: a module with a :class:`Planner`
subclass, and its class in :data:`PLANNERS` below."""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from types import MappingProxyType

from dronenav.planning.errors import InvalidOptionError, UnknownPlannerError
from dronenav.planning.planners.astar import AStar
from dronenav.planning.planners.base import Planner
from dronenav.planning.planners.dijkstra import Dijkstra
from dronenav.planning.planners.greedy import GreedyBestFirst
from dronenav.planning.planners.jps import JumpPointSearch
from dronenav.planning.planners.theta_star import ThetaStar


def planner_table(classes: Iterable[type[Planner]]) -> Mapping[str, type[Planner]]:
    """A read-only table of ``classes`` by their ``name``.

    Raises:
        InvalidOptionError: a class has no lower-case ``name``, or two share one.
    """
    table: dict[str, type[Planner]] = {}
    for cls in classes:
        name = getattr(cls, "name", None)
        if not isinstance(name, str) or not name or name != name.lower():
            raise InvalidOptionError(f"planner class {cls.__name__} needs a lower-case name")
        existing = table.get(name)
        if existing is not None and existing is not cls:
            raise InvalidOptionError(
                f"planner name {name!r} is taken by {existing.__module__}.{existing.__qualname__}"
            )
        table[name] = cls
    return MappingProxyType(table)


#: Every planner by name (read-only).
PLANNERS: Mapping[str, type[Planner]] = planner_table(
    (AStar, Dijkstra, GreedyBestFirst, JumpPointSearch, ThetaStar)
)


def planner_names() -> tuple[str, ...]:
    """Names of the planners, sorted."""
    return tuple(sorted(PLANNERS))


def planner_class(name: str) -> type[Planner]:
    """The planner class named ``name``; raises :class:`UnknownPlannerError` listing the rest."""
    try:
        return PLANNERS[name]
    except (KeyError, TypeError):
        known = ", ".join(planner_names())
        raise UnknownPlannerError(f"unknown planner {name!r}; registered: {known}") from None


def get_planner(name: str, **parameters: object) -> Planner:
    """A new instance of the planner ``name``, configured with ``parameters``."""
    planner = planner_class(name)()
    planner.configure(**parameters)
    return planner
