"""``dronenav mission``: fly goals over a map in simulated time, no screen, and report."""

from __future__ import annotations

import argparse
import json
import logging
import math
import sys
from pathlib import Path
from typing import TYPE_CHECKING

from dronenav.cli._progress import ProgressLine, wants_progress
from dronenav.cli._util import add_command, check_output

if TYPE_CHECKING:
    from dronenav.msgs import OccupancyGrid
    from dronenav.stack import GoalReport, MissionProgress, MissionReport


SUMMARY = (
    "Fly the whole stack over a map in simulated time (as fast as the CPU allows) and "
    "report each goal: reached or why not, time, path, distance flown, clearance; and "
    "collisions and cage violations. Exit status 1 when a goal is missed or anything "
    "went wrong."
)

#: GIF frames by default, and the plot's longest side in a frame, pixels.
DEFAULT_FRAMES = 60
GIF_SIZE = 480


def register(subparsers: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Add ``dronenav mission``."""
    from dronenav.planning import DEFAULT_PLANNER
    from dronenav.planning.planners.registry import planner_names
    from dronenav.stack import DEFAULT_ALTITUDE, EXPLORE_BEAMS, NAVIGATOR_BEAMS, NAVIGATORS

    parser = add_command(
        subparsers,
        "mission",
        SUMMARY,
        "dronenav mission --map small0 --goal -4 0 5 --goal -2 2 --goal 4 -2 --png flight.png",
    )
    parser.add_argument(
        "--map",
        required=True,
        help="map YAML file, a packaged map's name (medium0), or a map saved in --maps-dir",
    )
    parser.add_argument(
        "--maps-dir",
        type=Path,
        default=None,
        metavar="DIR",
        help="where a map given by name is looked for, as dronenav fly's map editor saves "
        "them (default ~/dronenav-maps)",
    )
    parser.add_argument(
        "--goal",
        action="append",
        nargs="+",
        type=float,
        metavar="X Y [Z]",
        help=f"a goal in metres (Z defaults to {DEFAULT_ALTITUDE:g}); repeat for more, "
        "flown in order",
    )
    parser.add_argument(
        "--safe-distance", type=int, default=1, help="cells kept from obstacles (default 1)"
    )
    parser.add_argument(
        "--planner",
        default=DEFAULT_PLANNER,
        metavar="NAME|FILE.py:CLASS|MODULE:CLASS",
        help=f"one of {', '.join(planner_names())} (default {DEFAULT_PLANNER}; astar: the "
        "lab's A*), or your own class: my_astar.py:AStarPlanner",
    )
    parser.add_argument(
        "--navigator",
        choices=NAVIGATORS,
        default="planner",
        help="who flies to the goals: the planner (default) on the map, or a Bug algorithm "
        f"on the range sensor alone (its beams default to {NAVIGATOR_BEAMS})",
    )
    parser.add_argument(
        "--timeout",
        type=float,
        metavar="SIM_SECONDS",
        help="simulated seconds allowed per goal (default 120; 600 with a Bug navigator)",
    )
    parser.add_argument(
        "--no-simplify", action="store_true", help="fly every cell of the path as a waypoint"
    )
    parser.add_argument(
        "--png",
        metavar="OUT",
        help="draw the flight: map, safe distance, goals, every plan, the track by time, "
        "collisions and refused requests, legend and scale",
    )
    parser.add_argument("--gif", metavar="OUT", help="animate the flight (an animated GIF)")
    parser.add_argument(
        "--frames",
        type=int,
        default=DEFAULT_FRAMES,
        metavar="N",
        help=f"GIF frames, 1..300 (default {DEFAULT_FRAMES})",
    )
    parser.add_argument("--force", action="store_true", help="replace OUT files that exist")
    parser.add_argument(
        "--record",
        type=Path,
        default=None,
        metavar="FILE.bag|FILE.mcap",
        help="record every topic of the flight to a ROS 1 bag or an MCAP file",
    )
    sensing = parser.add_argument_group(
        "maps built in flight",
        "The range sensor ray-casts the map file (the world); slam_mapping builds /map from "
        "its scans; the report gains coverage and accuracy.",
    )
    sensing.add_argument(
        "--sensed",
        action="store_true",
        help="fly on the map built in flight (map_source:=sensed) instead of the map file",
    )
    sensing.add_argument(
        "--explore",
        action="store_true",
        help="after the goals (if any), fly to frontiers until none is reachable (implies "
        "--sensed)",
    )
    sensing.add_argument(
        "--save-map",
        metavar="OUT.yaml",
        help="save the sensed map there at the end (trinary PGM + YAML, replacing them)",
    )
    sensing.add_argument(
        "--unknown",
        choices=("free", "blocked"),
        help="plan through unknown cells or around them (default: free on a sensed map, "
        "blocked on a file)",
    )
    sensing.add_argument(
        "--beams",
        type=int,
        help=f"the range sensor's beams (default 8; {EXPLORE_BEAMS} with --explore)",
    )
    sensing.add_argument(
        "--range-max", type=float, default=10.0, help="the sensor's reach, metres (default 10)"
    )
    sensing.add_argument(
        "--sensor-noise",
        type=float,
        default=0.0,
        help="standard deviation of the sensor's noise, metres (default 0)",
    )
    sensing.add_argument(
        "--explore-timeout",
        type=float,
        default=3600.0,
        metavar="SIM_SECONDS",
        help="simulated seconds the exploration may take (default 3600)",
    )
    parser.add_argument("--json", action="store_true", help="print the report as JSON")
    parser.add_argument(
        "-v", "--verbose", action="store_true", help="show the nodes' info log on stderr"
    )
    parser.set_defaults(func=run)


def _goals(raw: list[list[float]]) -> list[tuple[float, float, float]]:
    from dronenav.stack import DEFAULT_ALTITUDE, MissionError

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
    if not g.reached and len({tuple(point) for point in g.path}) <= 1:
        path = "none"  # a refused goal: no plan, only where the drone stood
    if g.navigator is not None:  # a Bug navigator's path is its whole track: its points say more
        points = ", ".join(
            f"{kind} " + (" ".join(f"({x:.1f}, {y:.1f})" for x, y in g.navigator[key]) or "none")
            for kind, key in (("hit", "hit_points"), ("leave", "leave_points"))
        )
        path = f"{len(g.path)} track poses; {points}"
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
    m = report.mapping
    if m is not None:
        explored = (
            f"; explored: {m.frontier_goals} frontier goals ({m.frontier_goals_missed} missed), "
            f"{m.frontiers_left} reachable frontier cells left"
            if m.explored
            else ""
        )
        saved = f"; saved {m.saved_map}" if m.saved_map else ""
        lines.append(
            f"sensed map: coverage {m.coverage:.1%}, accuracy {m.accuracy:.1%}{explored}{saved}"
        )
    lines.append("mission succeeded" if report.success else "mission FAILED")
    return "\n".join(lines)


def run(args: argparse.Namespace) -> int:
    """Fly the mission; 0 when every goal was reached with no collision or cage violation."""
    from dronenav.maps import load_map
    from dronenav.stack import (
        MissionConfig,
        MissionError,
        default_maps_dir,
        map_argument,
        run_mission,
    )

    # Warnings (refused requests, collisions) always show; the info log only when asked.
    logging.basicConfig(
        level=logging.INFO if args.verbose else logging.WARNING, format="%(message)s"
    )
    png = check_output(args.png, args.force, "--png")
    gif = check_output(args.gif, args.force, "--gif")
    record = check_output(None if args.record is None else str(args.record), args.force, "--record")
    if not 1 <= args.frames <= 300:
        raise MissionError(f"--frames must be 1..300, got {args.frames}")
    # a map saved by name in the maps folder is found as fly finds it; a bad map is one line
    # here, not a node failing to start
    maps_dir = args.maps_dir if args.maps_dir is not None else default_maps_dir()
    map_file = args.map if Path(args.map).is_file() else map_argument(args.map, maps_dir)
    grid = load_map(map_file)
    config = MissionConfig(
        map_file=map_file,
        goals=_goals(args.goal or []),
        safe_distance=args.safe_distance,
        planner=args.planner,
        timeout_s=args.timeout or (120.0 if args.navigator == "planner" else 600.0),
        simplify=not args.no_simplify,
        map_source="sensed" if args.sensed or args.explore else "file",
        unknown=args.unknown,
        explore=args.explore,
        save_map=args.save_map,
        beams=args.beams,
        range_max=args.range_max,
        sensor_noise=args.sensor_noise,
        explore_timeout_s=args.explore_timeout,
        navigator=args.navigator,
        record=args.record,
    )
    line = ProgressLine(enabled=wants_progress(sys.stderr, json_output=args.json))
    shown_goal = 0

    def show(p: MissionProgress) -> None:
        nonlocal shown_goal
        line.show(progress_text(p), force=p.goal != shown_goal)  # a new goal: at once
        shown_goal = p.goal

    with line.around_logging():
        report = run_mission(config, show if line.enabled else None)
    if args.json:
        print(json.dumps(report.to_dict(), indent=2))
    else:
        print(format_report(report))
    # With --json, stdout is the JSON alone: what was written goes to stderr.
    told = sys.stderr if args.json else sys.stdout
    if png is not None:
        print(_write_png(grid, report, png), file=told)
    if gif is not None:
        with line:  # a few seconds of drawing: say so on a terminal
            written = _write_gif(grid, report, gif, args.frames, line)
        print(written, file=told)
    if record is not None:
        print(f"wrote {record}", file=told)
    return 0 if report.success else 1


def progress_text(p: MissionProgress) -> str:
    """The progress line: goal k of n, simulated seconds, the planner's state."""
    return (
        f"goal {p.goal} of {p.goals}: {p.goal_time_s:.1f} of {p.timeout_s:g} s "
        f"(mission {p.sim_time_s:.1f} s simulated), planner {p.planner}"
    )


def _write_png(grid: OccupancyGrid, report: MissionReport, out: Path) -> str:
    # Pillow drawing only when a picture is asked for
    from dronenav.stack import MissionError, flight_image

    try:
        flight_image(grid, report).save(out, format="PNG")
    except OSError as exc:
        raise MissionError(f"--png {out}: cannot write the picture: {exc.strerror}") from None
    return f"wrote {out}"


def _write_gif(
    grid: OccupancyGrid, report: MissionReport, out: Path, frames: int, line: ProgressLine
) -> str:
    from dronenav.stack import MissionError, flight_frames

    def drawing(k: int, n: int) -> None:
        # the first frame at once (a new phase of the line), the rest at the line's pace
        line.show(f"drawing {out}: frame {k} of {n}", force=k == 1)

    pictures = flight_frames(grid, report, frames, GIF_SIZE, drawing)
    line.show(f"writing {out}", force=True)
    # 80 ms a frame; the last one lingers so that the loop reads well.
    durations = [80] * (len(pictures) - 1) + [2000]
    try:
        pictures[0].save(
            out,
            format="GIF",
            save_all=True,
            append_images=pictures[1:],
            duration=durations,
            loop=0,
        )
    except OSError as exc:
        raise MissionError(f"--gif {out}: cannot write the animation: {exc.strerror}") from None
    return f"wrote {out} ({len(pictures)} frames)"
