"""Typed, validated options of a planning query."""

from __future__ import annotations

from dataclasses import dataclass
from enum import StrEnum
from typing import TypeVar

from dronenav.inputs import range_problem
from dronenav.maps import DEFAULT_OCCUPIED_THRESHOLD
from dronenav.planning.defaults import DEFAULT_PLANNER
from dronenav.planning.errors import InvalidOptionError

E = TypeVar("E", bound=StrEnum)
#: The obstacle inflation radius a plan may use, cells (an inflation larger than any map is
#: no plan at all, and past int64 it overflows the kernels).
SAFE_DISTANCE_RANGE = (0, 1000)


class Inflation(StrEnum):
    """The shape of the safety zone grown around every obstacle cell.

    ``SQUARE`` marks every cell within Chebyshev distance ``safe_distance`` (the lab's rule);
    ``CIRCLE`` every cell whose centre lies within Euclidean distance ``safe_distance``.
    """

    SQUARE = "square"
    CIRCLE = "circle"


class Unknown(StrEnum):
    """How cells of unknown occupancy (-1 in an OccupancyGrid) are treated."""

    OBSTACLE = "obstacle"
    FREE = "free"


def _enum_value(kind: type[E], value: object, name: str) -> E:
    """Coerce a string or enum member to ``kind``, or raise naming the allowed values."""
    try:
        if not isinstance(value, str):
            raise ValueError(value)
        return kind(value)
    except ValueError:
        allowed = ", ".join(repr(m.value) for m in kind)
        raise InvalidOptionError(f"{name} must be one of {allowed}, got {value!r}") from None


def parse_inflation(value: Inflation | str) -> Inflation:
    """``value`` as an :class:`Inflation`, or :class:`InvalidOptionError` naming the choices."""
    return _enum_value(Inflation, value, "inflation")


def parse_unknown(value: Unknown | str) -> Unknown:
    """``value`` as an :class:`Unknown`, or :class:`InvalidOptionError` naming the choices."""
    return _enum_value(Unknown, value, "unknown")


@dataclass(frozen=True, slots=True)
class PlanOptions:
    """Everything but the grid and the end points that decides a plan.

    Attributes:
        planner: name of a registered planner (see :func:`dronenav.planning.planner_names`;
            default :data:`~dronenav.planning.defaults.DEFAULT_PLANNER`).
        safe_distance: obstacle inflation radius, in cells (0 turns inflation off).
        inflation: shape of the inflation (:class:`Inflation`).
        corner_cutting: ``False`` (default): a diagonal step needs both orthogonal neighbours
            traversable (the MovingAI rule); ``True``: only the target cell (the lab's rule).
        unknown: whether unknown cells (-1) are obstacles or free (:class:`Unknown`).
        occupied_threshold: occupancy (0..100) from which a known cell is an obstacle.
        record_search: keep the expansion order and the final open set in the result.
    """

    planner: str = DEFAULT_PLANNER
    safe_distance: int = 1
    inflation: Inflation = Inflation.SQUARE
    corner_cutting: bool = False
    unknown: Unknown = Unknown.OBSTACLE
    occupied_threshold: int = DEFAULT_OCCUPIED_THRESHOLD
    record_search: bool = False

    def __post_init__(self) -> None:
        if not isinstance(self.planner, str) or not self.planner:
            raise InvalidOptionError(f"planner must be a non-empty name, got {self.planner!r}")
        if isinstance(self.safe_distance, bool) or not isinstance(self.safe_distance, int):
            raise InvalidOptionError(
                f"safe_distance must be an integer number of cells, got {self.safe_distance!r}"
            )
        problem = range_problem("safe_distance", self.safe_distance, *SAFE_DISTANCE_RANGE, "cells")
        if problem is not None:
            raise InvalidOptionError(problem)
        object.__setattr__(self, "inflation", _enum_value(Inflation, self.inflation, "inflation"))
        object.__setattr__(self, "unknown", _enum_value(Unknown, self.unknown, "unknown"))
        if not isinstance(self.corner_cutting, bool):
            raise InvalidOptionError(
                f"corner_cutting must be True or False, got {self.corner_cutting!r}"
            )
        if not isinstance(self.record_search, bool):
            raise InvalidOptionError(
                f"record_search must be True or False, got {self.record_search!r}"
            )
        threshold = self.occupied_threshold
        if (
            isinstance(threshold, bool)
            or not isinstance(threshold, int)
            or not 1 <= threshold <= 100
        ):
            raise InvalidOptionError(
                f"occupied_threshold must be an integer in 1..100, got {threshold!r}"
            )
