"""``dronenav fly``: the whole stack on the wall clock, a rosbridge endpoint, and the web page.

It runs :func:`dronenav.stack.fly_stack`: ``fly.launch`` (map_server, path_planner,
state_safety, position_controller, quadrotor_sim) with the map, safe distance and planner given,
the sim_control node for the clock, the rosbridge WebSocket endpoint (``--port``, 9090) and the
page's HTTP server (``--http-port``, 8080) on 127.0.0.1 (``--host``; any other address needs a
token); it prints the page's address (with ``?token=...`` when there is one) and opens it in a
browser when there is a display. Ctrl-C (or SIGTERM) stops everything.

fly.launch's own args are taken as ``roslaunch`` takes them, beside the options:
``dronenav fly map_file:=gap.yaml safe_distance:=2 planner:=jps`` is ``--map gap.yaml
--safe-distance 2 --planner jps``; ``map_source:=sensed`` is ``--map-source sensed`` (the map
built in flight by slam_mapping, the map file being the world the range sensor sees).
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import TYPE_CHECKING, Any

from dronenav.cli._util import (
    IntermixedParser,
    add_command,
    check_output,
    has_display,
    parse_assignments,
)
from dronenav.cli.run import (
    access_arguments,
    add_access_options,
    add_server_ports,
    add_service_timeout_option,
)
from dronenav.errors import DronenavError

if TYPE_CHECKING:
    from dronenav.stack import FlyOptions, Stack

#: fly.launch's args as ``NAME:=VALUE`` words, and the option each one is.
LAUNCH_ARGS = {
    "map_file": "map",
    "safe_distance": "safe_distance",
    "planner": "planner",
    "navigator": "navigator",
    "map_source": "map_source",
}


def _defaults() -> dict[str, Any]:
    """The defaults of fly.launch's args (the map's is the stack's)."""
    from dronenav.planning import DEFAULT_PLANNER
    from dronenav.stack import DEFAULT_MAP

    return {
        "map": DEFAULT_MAP,
        "safe_distance": 1,
        "planner": DEFAULT_PLANNER,
        "navigator": "planner",
    }


def _source_default() -> dict[str, Any]:
    """The default of fly.launch's ``map_source`` arg: the map file."""
    from dronenav.stack import MAP_SOURCES

    return {"map_source": MAP_SOURCES[0]}


def _flag(dest: str) -> str:
    return "--" + dest.replace("_", "-")


def launch_args(args: argparse.Namespace) -> dict[str, Any]:
    """The map, safe distance and planner from the options and the ``NAME:=VALUE`` words
    (each given once, either way), with the defaults for the rest."""
    defaults = _defaults() | _source_default()
    values = {dest: getattr(args, dest, None) for dest in defaults}
    for name, text in parse_assignments(getattr(args, "assignments", [])).items():
        dest = LAUNCH_ARGS.get(name)
        if dest is None:
            known = ", ".join(f"{n}:=" for n in LAUNCH_ARGS)
            raise DronenavError(f"{name}:= is not an arg of fly.launch; its args: {known}")
        if values[dest] is not None:
            raise DronenavError(f"{name}:= and {_flag(dest)} both given: give one of them")
        if dest == "safe_distance":
            try:
                values[dest] = int(text)
            except ValueError:
                raise DronenavError(
                    f"safe_distance:= must be a whole number of cells >= 0, got {text!r}"
                ) from None
        else:
            values[dest] = text
    return {dest: defaults[dest] if v is None else v for dest, v in values.items()}


def options_from_args(args: argparse.Namespace) -> FlyOptions:
    from dronenav.stack import FlyOptions, default_maps_dir

    given = launch_args(args)
    return FlyOptions(
        map_file=given["map"],
        safe_distance=given["safe_distance"],
        planner=given["planner"],
        navigator=given["navigator"],
        map_source=given["map_source"],
        bridge_port=args.port,
        http_port=args.http_port,
        maps_dir=args.maps_dir if args.maps_dir is not None else default_maps_dir(),
        speed=args.speed,
        open_browser=not args.no_browser,
        service_timeout=args.service_timeout,
        record=args.record,
        **access_arguments(args),
    )


def run(args: argparse.Namespace) -> int:
    if args.ros1:
        from dronenav.cli._ros1 import run_fly_ros1

        return run_fly_ros1(args)
    from dronenav.stack import DEFAULT_BRIDGE_PORT, fly_stack, run_until_stopped

    check_output(None if args.record is None else str(args.record), args.force, "--record")
    options = options_from_args(args)

    def ready(stack: Stack) -> None:
        print(
            f"dronenav fly: map {options.map_file}"
            + (" (the world; /map is built in flight)" if options.map_source == "sensed" else "")
            + f", safe distance {options.safe_distance}, "
            + (
                f"planner {options.planner}"
                if options.navigator == "planner"
                else f"navigator {options.navigator} (range sensor only, no map)"
            )
        )
        hint = ""
        # Only a port picked in place of the default was "taken"; one given with --port was asked for.
        if options.bridge_port is None and not stack.bridge_url.endswith(f":{DEFAULT_BRIDGE_PORT}"):
            port = stack.bridge_url.rsplit(":", 1)[1]
            hint = f"  ({DEFAULT_BRIDGE_PORT} was taken: give --port {port} to dronenav topic, param, ...)"
        print(f"rosbridge on {stack.access.with_token(stack.bridge_url)}{hint}")
        if options.record is not None:
            print(f"recording every topic to {options.record}")
        print(f"open {stack.url}  (Ctrl-C stops)", flush=True)
        if options.open_browser and has_display():
            import webbrowser  # subprocess, shlex: only when a browser opens

            webbrowser.open(stack.url)

    run_until_stopped(fly_stack(options), ready=ready)
    print("dronenav fly: stopped", flush=True)
    if options.record is not None:
        print(f"wrote {options.record}", flush=True)
    return 0


SUMMARY = "Fly the simulated drone from a web page: the stack, a rosbridge endpoint and the page."


def register(subparsers: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    from dronenav.planning import DEFAULT_PLANNER
    from dronenav.planning.bugs import BUG_ALGORITHMS
    from dronenav.planning.planners.registry import planner_names
    from dronenav.stack import DEFAULT_MAP, MAP_SOURCES

    parser = add_command(
        subparsers,
        "fly",
        SUMMARY,
        "dronenav fly --map bug_trap --safe-distance 2 --no-browser\n"
        "  dronenav fly map_file:=gap.yaml safe_distance:=2",
    )
    # fly.launch's NAME:=VALUE words may sit between the options, as with dronenav launch
    parser.__class__ = IntermixedParser
    parser.add_argument(
        "assignments",
        nargs="*",
        metavar="NAME:=VALUE",
        help="fly.launch's args instead of the options: map_file:=, safe_distance:=, planner:=, "
        "navigator:=, map_source:=",
    )
    parser.add_argument(
        "--map",
        default=None,
        metavar="NAME|PATH",
        help=f"a packaged map (medium0, gap, bug_trap, ...), a map saved in --maps-dir, or a "
        f"map YAML file (default {DEFAULT_MAP})",
    )
    parser.add_argument(
        "--safe-distance",
        type=int,
        default=None,
        metavar="N",
        help="cells kept from obstacles (1)",
    )
    parser.add_argument(
        "--planner",
        default=None,
        metavar="NAME|FILE.py:CLASS|MODULE:CLASS",
        help=f"one of {', '.join(planner_names())} ({DEFAULT_PLANNER}; astar: the lab's A*), "
        "or your own class: my_astar.py:AStarPlanner (the lab's shape or a dronenav Planner; it runs in a "
        "process of its own and is reloaded when you edit the file)",
    )
    parser.add_argument(
        "--navigator",
        default=None,
        choices=("planner", *BUG_ALGORITHMS),
        help="who flies to the goals: the planner (default), or a Bug algorithm on the "
        "range sensor alone, no map",
    )
    parser.add_argument(
        "--map-source",
        default=None,
        choices=MAP_SOURCES,
        help="where /map comes from: the map file (default), or sensed: built in flight from "
        "the range sensor (slam_mapping), the map file being the world the sensor sees",
    )
    add_server_ports(parser)
    parser.add_argument(
        "--maps-dir",
        type=Path,
        default=None,
        metavar="DIR",
        help="where the map editor saves maps (default ~/dronenav-maps)",
    )
    parser.add_argument(
        "--speed", type=float, default=1.0, help="simulated time per wall second (1.0)"
    )
    parser.add_argument(
        "--record",
        type=Path,
        default=None,
        metavar="FILE.bag|FILE.mcap",
        help="record every topic to a ROS 1 bag or an MCAP file until stopped",
    )
    parser.add_argument("--force", action="store_true", help="replace a --record file that exists")
    parser.add_argument("--no-browser", action="store_true", help="do not open a web browser")
    add_service_timeout_option(parser)
    add_access_options(parser)
    from dronenav.cli._ros1 import add_ros1_option

    add_ros1_option(parser)
    parser.set_defaults(func=run)
