"""``dronenav lab``: the lab's assignment against your own planner class.

``dronenav lab test my_astar.py`` runs the lab's cases against the class (``AStarPlanner``
unless the spec names another, ``my_astar.py:MyPlanner``) and exits 1 if any fails;
``dronenav lab init DIR`` writes a starting point.
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import TYPE_CHECKING

from dronenav.cli._progress import ProgressLine
from dronenav.cli._util import add_command, add_command_group
from dronenav.errors import DronenavError

if TYPE_CHECKING:
    from dronenav.labkit import CaseResult


class LabUsageError(DronenavError):
    """An option of ``dronenav lab`` is out of range."""


SUMMARY = "The lab's A* assignment with your own planner class: test it, or start one."


def register(subparsers: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Add ``dronenav lab`` and its actions."""
    from dronenav.labkit import (
        DEFAULT_CLASS,
        DEFAULT_LONG_TIMEOUT_S,
        DEFAULT_RANDOM_CASES,
        DEFAULT_TIMEOUT_S,
    )

    sub = add_command_group(
        subparsers,
        "lab",
        SUMMARY,
        "dronenav lab init my_lab && cd my_lab && dronenav lab test my_astar.py",
    )
    test = add_command(
        sub,
        "test",
        "Run the lab's cases against a planner class in the lab's shape "
        "(AStarPlanner(safe_distance=...).plan(map_data, drone_position, goal_position)): the "
        "lab's four published cases, a cul-de-sac, a path of over 10,000 cells (timed, peak "
        "memory), the lab's input validation and seeded random maps against dronenav's "
        "shortest paths. Exit status 1 if any case fails.",
        "dronenav lab test my_astar.py:AStarPlanner --timeout 5",
    )
    test.add_argument(
        "planner",
        help=f"FILE.py (its class {DEFAULT_CLASS}), FILE.py:CLASS or MODULE:CLASS",
    )
    test.add_argument("--json", action="store_true", help="print JSON instead of the table")
    test.add_argument(
        "--timeout",
        type=float,
        default=DEFAULT_TIMEOUT_S,
        metavar="S",
        help=f"seconds each case may take (default {DEFAULT_TIMEOUT_S:g})",
    )
    test.add_argument(
        "--long-timeout",
        type=float,
        default=DEFAULT_LONG_TIMEOUT_S,
        metavar="S",
        help=f"seconds the long-path case may take (default {DEFAULT_LONG_TIMEOUT_S:g})",
    )
    test.add_argument("--seed", type=int, default=0, help="seed of the random maps (default 0)")
    test.add_argument(
        "--random",
        type=int,
        default=DEFAULT_RANDOM_CASES,
        metavar="N",
        help=f"how many random maps (default {DEFAULT_RANDOM_CASES})",
    )
    test.add_argument(
        "-k",
        dest="only",
        action="append",
        default=[],
        metavar="TEXT",
        help="run only the cases whose name or group contains TEXT (repeatable)",
    )
    test.set_defaults(func=run_test)

    init = add_command(
        sub,
        "init",
        "Write a starting point into DIR: my_astar.py (the lab's class with get_neighbors, "
        "validate_data and expand_obstacles written, plan left to write) and test_my_astar.py "
        "(unittest, the lab's four cases).",
        "dronenav lab init my_lab",
    )
    init.add_argument("dir", help="folder to write into (made if missing)")
    init.add_argument("--force", action="store_true", help="replace files that exist")
    init.set_defaults(func=run_init)


def run_test(args: argparse.Namespace) -> int:
    """Run the cases; 0 if every one passed, 1 otherwise."""
    from dronenav.labkit import (
        Limits,
        TableRows,
        lab_cases,
        lab_spec,
        report_head,
        report_json,
        report_tail,
        run_cases,
        select,
    )

    if args.random < 0:
        raise LabUsageError(f"--random must be >= 0, got {args.random}")
    try:
        limits = Limits(args.timeout, args.long_timeout)
    except ValueError as exc:
        raise LabUsageError(f"--timeout / --long-timeout: {exc}") from None
    lab_spec(args.planner)  # a name that is no file or module: one line, before any output
    cases = list(select(lab_cases(args.seed, args.random), args.only))
    if not cases:
        raise LabUsageError(f"no case matches -k {' -k '.join(args.only)}")
    if args.json:
        report = run_cases(args.planner, cases, limits)
        print(report_json(report))
    else:
        # Each row as its case finishes: a slow or hanging planner shows where it is; on a
        # terminal, a line below the rows names the case running (erased before each row).
        rows = TableRows([c.name for c in cases])
        print(report_head(args.planner), flush=True)
        line = ProgressLine()
        finished = 0

        def running() -> None:
            if finished < len(cases):
                name = cases[finished].name
                line.show(f"case {finished + 1} of {len(cases)} running: {name}", force=True)

        def show(result: CaseResult) -> None:
            nonlocal finished
            line.clear()
            print("\n".join(rows.lines(result)), flush=True)
            finished += 1
            running()

        with line:
            running()
            report = run_cases(args.planner, cases, limits, show)
        not_run = rows.not_run(report)
        if not_run:
            print("\n".join(not_run))
        print(report_tail(report))
    return 0 if report.passed else 1


def run_init(args: argparse.Namespace) -> int:
    """Write the starter files and say what to do next."""
    from dronenav.labkit import write_starter

    folder = Path(args.dir)
    written = write_starter(folder, args.force)
    for path in written:
        print(f"wrote {path}")
    print(
        f"next: write AStarPlanner.plan in {written[0]}, then\n"
        f"  cd {folder} && python -m unittest test_my_astar.py\n"
        f"  dronenav lab test {written[0].name}\n"
        f"  dronenav fly --planner {written[0].name}:AStarPlanner"
    )
    return 0
