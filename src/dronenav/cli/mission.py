"""``dronenav mission``: fly goals over a map in simulated time, no screen, and report."""

from __future__ import annotations

import argparse
import json
import logging
import math
from pathlib import Path

from dronenav.cli._util import add_command
from dronenav.maps import load_map
from dronenav.planning.planners.registry import planner_names
from dronenav.stack import (
    DEFAULT_ALTITUDE,
    GoalReport,
    MissionConfig,
    MissionError,
    MissionReport,
    run_mission,
)


def register(subparsers: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Add ``dronenav mission``."""
    parser = add_command(
        subparsers,
        "mission",
        "Fly the whole stack over a map in simulated time (as fast as the CPU allows) and "
        "report each goal: reached or why not, time, path, distance flown, clearance; and "
        "collisions and cage violations. Exit status 1 when a goal is missed or anything "
        "went wrong.",
        "dronenav mission --map small0 --goal -4 0 5 --goal -2 2 --goal 4 -2 --json",
    )
    parser.add_argument(
        "--map", required=True, help="map YAML file, or a packaged map's name (medium0)"
    )
    parser.add_argument(
        "--goal",
        action="append",
        nargs="+",
        type=float,
        required=True,
        metavar="X Y [Z]",
        help=f"a goal in metres (Z defaults to {DEFAULT_ALTITUDE:g}); repeat for more, "
        "flown in order",
    )
    parser.add_argument(
        "--safe-distance", type=int, default=1, help="cells kept from obstacles (default 1)"
    )
    parser.add_argument(
        "--planner",
        default="astar",
        metavar="NAME|FILE.py:CLASS|MODULE:CLASS",
        help=f"one of {', '.join(planner_names())} (default astar), or your own class: "
        "my_astar.py:AStarPlanner",
    )
    parser.add_argument(
        "--timeout",
        type=float,
        default=120.0,
        metavar="SIM_SECONDS",
        help="simulated seconds allowed per goal (default 120)",
    )
    parser.add_argument(
        "--no-simplify", action="store_true", help="fly every cell of the path as a waypoint"
    )
    parser.add_argument(
        "--record",
        type=Path,
        default=None,
        metavar="FILE.bag|FILE.mcap",
        help="record every topic of the flight to a ROS 1 bag or an MCAP file",
    )
    parser.add_argument("--json", action="store_true", help="print the report as JSON")
    parser.add_argument(
        "-v", "--verbose", action="store_true", help="show the nodes' info log on stderr"
    )
    parser.set_defaults(func=run)


def _goals(raw: list[list[float]]) -> list[tuple[float, float, float]]:
    goals = []
    for values in raw:
        if len(values) not in (2, 3):
            raise MissionError(f"--goal takes X Y or X Y Z (metres), got {len(values)} numbers")
        if not all(math.isfinite(v) for v in values):
            raise MissionError(f"--goal must be finite numbers, got {values}")
        x, y, *rest = values
        goals.append((x, y, rest[0] if rest else DEFAULT_ALTITUDE))
    return goals


def _fmt(v: float) -> str:
    return f"{v:g}" if v == int(v) else f"{v:.2f}"


def _goal_line(index: int, g: GoalReport) -> str:
    where = ", ".join(_fmt(v) for v in g.goal)
    if g.reached:
        outcome = f"reached; {g.reason}" if g.reason else "reached"
    else:
        outcome = f"NOT reached: {g.reason}"
    clearance = "inf" if math.isinf(g.min_clearance_m) else f"{g.min_clearance_m:.2f} m"
    path = " -> ".join(f"({_fmt(x)}, {_fmt(y)})" for x, y in g.path) or "none"
    return (
        f"goal {index} ({where}): {outcome}\n"
        f"  {g.sim_time_s:.2f} s simulated, flown {g.flown_m:.2f} m, "
        f"min clearance {clearance}, path {path}"
    )


def format_report(report: MissionReport) -> str:
    """The report as text for people."""
    lines = [_goal_line(i, g) for i, g in enumerate(report.goals, 1)]
    lines.append(
        f"collisions {report.collisions}, cage violations {report.cage_violations}, "
        f"refused requests {report.refused_requests}; {report.sim_time_s:.1f} s simulated "
        f"in {report.wall_time_s:.2f} s"
    )
    lines.append("mission succeeded" if report.success else "mission FAILED")
    return "\n".join(lines)


def run(args: argparse.Namespace) -> int:
    """Fly the mission; 0 when every goal was reached with no collision or cage violation."""
    # Warnings (refused requests, collisions) always show; the info log only when asked.
    logging.basicConfig(
        level=logging.INFO if args.verbose else logging.WARNING, format="%(message)s"
    )
    load_map(args.map)  # a bad map is its own one-line error here, not a node failing to start
    config = MissionConfig(
        map_file=args.map,
        goals=_goals(args.goal),
        safe_distance=args.safe_distance,
        planner=args.planner,
        timeout_s=args.timeout,
        simplify=not args.no_simplify,
        record=args.record,
    )
    report = run_mission(config)
    if args.json:
        print(json.dumps(report.to_dict(), indent=2))
    else:
        print(format_report(report))
    return 0 if report.success else 1
