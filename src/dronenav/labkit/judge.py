"""Whether a planner's answer to a :class:`~dronenav.labkit.cases.LabCase` is right, and why not.

The lab's rules for a path, checked in this order and named by the first one broken:

* ``plan`` returns a list of ``[x, y]`` lists of ints (what the lab's tests compared with
  ``assertEqual``: a tuple, a NumPy array or a float is another value);
* the path starts at the drone's position and ends at the goal;
* every cell lies on the map, and each step goes to one of the 8 neighbouring cells;
* no cell is an obstacle, and none but the drone's own lies within the safe distance of one
  (the obstacles grown into a square of ``safe_distance`` cells, as ``expand_obstacles`` does);
* the path is as long as the shortest legal one (1 per straight step, sqrt(2) per diagonal),
  within :data:`LENGTH_TOLERANCE`; the shortest is found by dronenav's lab planner,
  :class:`dronenav.planning.AStarPlanner`, on the same grown map.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from numbers import Integral
from typing import Any

import numpy as np
import numpy.typing as npt

from dronenav.labkit.cases import Kind, LabCase
from dronenav.planning.lab import AStarPlanner as Reference
from dronenav.planning.result import path_length

#: How far, in cells, a path's length may differ from the shortest and still count as it.
LENGTH_TOLERANCE = 1e-9

Cells = list[list[int]]


@dataclass(frozen=True)
class PlannerError:
    """An exception raised by the planner, as its process reported it.

    Attributes:
        type: the exception's class name (``AssertionError``).
        message: ``str()`` of the exception.
        summary: one line, as dronenav reports a failing planner wherever it runs:
            ``KeyError: (5, 5) (my_astar.py, line 42, in plan)``.
        traceback: the traceback text, the planner's own frames only.
        where: ``file:line`` of the innermost frame in the planner's file, or "" if none.
        assertion: whether the exception is an ``AssertionError`` (or a subclass).
    """

    type: str
    message: str
    summary: str
    traceback: str
    where: str
    assertion: bool

    def line(self) -> str:
        """The summary, or ``type: message`` when there is none."""
        return self.summary or (f"{self.type}: {self.message}" if self.message else self.type)


@dataclass(frozen=True)
class Run:
    """What happened when the planner was given one case.

    Exactly one of ``cells``, ``shape_problem``, ``error``, ``timed_out_s`` and ``ended`` says
    how the call ended (``cells`` may be ``None``: the planner returned ``None``).

    Attributes:
        returned: whether ``plan`` returned (then ``cells`` or ``shape_problem`` holds it).
        cells: the returned path, when it has the lab's shape.
        shape_problem: why the returned value is not a list of ``[x, y]`` int lists.
        error: the exception ``plan`` (or the constructor) raised.
        timed_out_s: the time budget, in seconds, when the call did not finish within it.
        ended: how the planner's process ended mid-case (``exit status 3``).
        seconds: wall time of the ``plan`` call, in seconds (None if it did not return).
        peak_bytes: peak of traced memory during the call, in bytes, for measured cases
            (from a second, traced call: ``seconds`` is the untraced call's).
        memory_note: why a measured case has no ``peak_bytes``.
        output: the last lines the planner printed during the call.
    """

    returned: bool = False
    cells: Cells | None = None
    shape_problem: str = ""
    error: PlannerError | None = None
    timed_out_s: float | None = None
    ended: str = ""
    seconds: float | None = None
    peak_bytes: int | None = None
    memory_note: str = ""
    output: str = ""


@dataclass(frozen=True)
class Verdict:
    """The judgement of one run.

    Attributes:
        passed: whether the answer is right.
        detail: one line: what the planner did, and for a failure what is wrong.
        expected: the path drawn as the expected one (the lab's, or the shortest found by
            dronenav), or None when there is none to draw.
        focus: index of the returned path's first wrong cell, for the picture; None if none.
    """

    passed: bool
    detail: str
    expected: Cells | None = None
    focus: int | None = None


def _is_int(value: object) -> bool:
    return isinstance(value, Integral) and not isinstance(value, bool | np.bool_)


def path_shape(value: object) -> tuple[Cells | None, str]:
    """``value`` as ``[[x, y], ...]`` of Python ints, or ``(None, why not)``; ``None`` itself
    is ``(None, "")``."""
    if value is None:
        return None, ""
    if not isinstance(value, list):
        kind = type(value).__name__
        extra = ""
        if isinstance(value, np.ndarray):
            kind, extra = f"NumPy array of shape {value.shape}", " (.tolist() makes one)"
        return None, (
            f"plan returned a {kind}: the lab's plan returns a list of [x, y] lists{extra}"
        )
    cells: Cells = []
    for k, cell in enumerate(value):
        if not (isinstance(cell, list) and len(cell) == 2 and all(_is_int(v) for v in cell)):
            shown = repr(cell) if len(repr(cell)) <= 40 else repr(cell)[:37] + "..."
            return None, (
                f"path[{k}] is {shown} ({type(cell).__name__}): each cell must be a list "
                "[x, y] of two ints"
            )
        cells.append([int(cell[0]), int(cell[1])])
    return cells, ""


def _cell(value: Sequence[int]) -> str:
    return f"[{value[0]}, {value[1]}]"


def path_problem(
    map_data: npt.ArrayLike,
    grown: npt.ArrayLike,
    safe_distance: int,
    drone: Sequence[int],
    goal: Sequence[int],
    cells: Cells,
) -> tuple[str, int | None]:
    """The first rule of the lab (module docstring) that ``cells`` breaks, and the index of the
    cell where it does; ``("", None)`` for a legal path. ``grown`` is ``map_data`` with its
    obstacles grown by ``safe_distance``."""
    raw = np.asarray(map_data)
    zone = np.asarray(grown)
    nx, ny = raw.shape
    if not cells:
        return "plan returned an empty path", None
    if cells[0] != list(drone):
        return (
            f"the path starts at {_cell(cells[0])}, not at the drone's position {_cell(drone)}",
            0,
        )
    if cells[-1] != list(goal):
        return f"the path ends at {_cell(cells[-1])}, not at the goal {_cell(goal)}", len(cells) - 1
    for k, (x, y) in enumerate(cells):
        if not (0 <= x < nx and 0 <= y < ny):
            return (
                f"cell {k} {_cell((x, y))} is off the map (x 0..{nx - 1}, y 0..{ny - 1})",
                k,
            )
        if k > 0:
            px, py = cells[k - 1]
            step = max(abs(x - px), abs(y - py))
            if step == 0:
                return f"step {k - 1} -> {k} stays on {_cell((x, y))}", k
            if step > 1:
                return f"step {k - 1} -> {k} jumps from {_cell((px, py))} to {_cell((x, y))}", k
        if raw[x, y] != 0:
            return f"cell {k} {_cell((x, y))} is an obstacle", k
        if k > 0 and zone[x, y] != 0:
            unit = "cell" if safe_distance == 1 else "cells"
            return (
                f"cell {k} {_cell((x, y))} is within the safe distance ({safe_distance} {unit}) "
                "of an obstacle",
                k,
            )
    return "", None


def grown_map(case: LabCase) -> npt.NDArray[np.float64]:
    """The case's map with its obstacles grown by its safe distance (the lab's rule)."""
    return Reference(safe_distance=case.safe_distance).expand_obstacles(
        case.map_data, case.safe_distance
    )


def shortest_path(case: LabCase) -> Cells | None:
    """One shortest legal path of ``case`` (dronenav's lab planner), or None if there is none."""
    return Reference(safe_distance=case.safe_distance).plan(case.map_data, case.drone, case.goal)


def _length(cells: Cells) -> float:
    return path_length(cells) if len(cells) > 1 else 0.0


def _failure_of(run: Run) -> str:
    """Why a run that did not return a value failed, or "" if it returned."""
    if run.timed_out_s is not None:
        return f"timed out after {run.timed_out_s:g} s"
    if run.ended:
        return f"the planner's process ended during the case ({run.ended})"
    if run.error is not None:
        return f"raised {run.error.line()}"
    return ""


def _summary(cells: Cells, run: Run) -> str:
    parts = [f"{len(cells):,} cells, length {_length(cells):,.3f}"]
    if run.peak_bytes is not None:
        parts.append(f"peak memory {run.peak_bytes / 1e6:.1f} MB")
    if run.memory_note:
        parts.append(run.memory_note)
    return ", ".join(parts)


def _first_difference(cells: Cells, expected: Cells) -> int:
    for k, (a, b) in enumerate(zip(cells, expected, strict=False)):
        if a != b:
            return k
    return min(len(cells), len(expected))


def judge(case: LabCase, run: Run) -> Verdict:
    """The verdict on ``run``, the planner's answer to ``case``."""
    if case.kind is Kind.REFUSES:
        return _judge_refusal(run)
    expected: Cells | None
    if case.kind is Kind.EXACT:
        assert case.lab_path is not None
        expected = [list(c) for c in case.lab_path]
    else:
        expected = shortest_path(case)
    if expected is None:  # cases are built reachable: a case without a path is a case's bug
        raise ValueError(f"case {case.name} has no path under the lab's rules")
    failure = _failure_of(run)
    if failure:
        return Verdict(False, failure, expected)
    if run.shape_problem:
        return Verdict(False, run.shape_problem, expected)
    optimum = _length(expected)
    if run.cells is None:
        return Verdict(
            False, f"returned None, but there is a path (length {optimum:.3f})", expected
        )
    cells = run.cells
    if case.kind is Kind.EXACT and cells == expected:
        return Verdict(True, _summary(cells, run), expected)
    problem, focus = path_problem(
        case.map_data, grown_map(case), case.safe_distance, case.drone, case.goal, cells
    )
    if problem:
        return Verdict(False, problem, expected, focus)
    length = _length(cells)
    if length > optimum + LENGTH_TOLERANCE:
        what = "the lab's path" if case.kind is Kind.EXACT else "the shortest"
        return Verdict(
            False,
            f"length {length:,.3f}, {what} is {optimum:,.3f} ({length - optimum:,.3f} longer)",
            expected,
        )
    if case.kind is Kind.EXACT:
        k = _first_difference(cells, expected)
        mine = _cell(cells[k]) if k < len(cells) else "the end"
        theirs = _cell(expected[k]) if k < len(expected) else "the end"
        return Verdict(
            False,
            f"a shortest path, but not the lab's, which its test compares whole: cell {k} is "
            f"{mine}, the lab's is {theirs}",
            expected,
            k,
        )
    if not math.isclose(length, optimum, rel_tol=0.0, abs_tol=LENGTH_TOLERANCE):
        return Verdict(  # a legal path shorter than the shortest: the reference is wrong
            False, f"length {length:.3f} is below dronenav's shortest, {optimum:.3f}", expected
        )
    return Verdict(True, _summary(cells, run), expected)


def _judge_refusal(run: Run) -> Verdict:
    failure = _failure_of(run)
    if run.error is not None and run.error.assertion:
        message = run.error.message
        if len(message) > 60:
            message = message[:57] + "..."
        return Verdict(True, f"{run.error.type}: {message}" if message else run.error.type)
    if run.error is not None:
        return Verdict(False, f"raised {run.error.line()}, not an AssertionError")
    if failure:
        return Verdict(False, failure)
    if run.shape_problem:
        return Verdict(False, "returned a value instead of refusing with an AssertionError")
    shown = "None" if run.cells is None else f"a path of {len(run.cells)} cells"
    return Verdict(False, f"returned {shown} instead of refusing with an AssertionError")


def run_from_reply(reply: dict[str, Any]) -> Run:
    """A :class:`Run` from the planner process's JSON reply to one case."""
    error = reply.get("error")
    return Run(
        returned=bool(reply.get("returned")),
        cells=reply.get("cells"),
        shape_problem=str(reply.get("shape_problem", "")),
        error=PlannerError(**error) if error else None,
        seconds=reply.get("seconds"),
        peak_bytes=reply.get("peak_bytes"),
        output=str(reply.get("output", "")),
    )
