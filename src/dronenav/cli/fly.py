"""``dronenav fly``: the whole stack on the wall clock, a rosbridge endpoint, and the web page.

It runs :func:`dronenav.stack.fly_stack`: ``fly.launch`` (map_server, path_planner,
state_safety, position_controller, quadrotor_sim) with the map, safe distance and planner given,
the sim_control node for the clock, the rosbridge WebSocket endpoint (``--port``, 9090) and the
page's HTTP server (``--http-port``, 8080) on 127.0.0.1 (``--host``; any other address needs a
token); it prints the page's address (with ``?token=...`` when there is one) and opens it in a
browser when there is a display. Ctrl-C (or SIGTERM) stops everything.
"""

from __future__ import annotations

import argparse
import os
import sys
import webbrowser
from pathlib import Path
from typing import TYPE_CHECKING

from dronenav.cli._util import add_command
from dronenav.cli.run import access_arguments, add_access_options

if TYPE_CHECKING:  # the stack is imported when the command runs (see dronenav.cli)
    from dronenav.stack import FlyOptions, Stack

SUMMARY = "Fly the simulated drone from a web page: the stack, a rosbridge endpoint and the page."


def has_display() -> bool:
    """Whether a browser window could appear: always on macOS and Windows, and on other
    systems when an X11 or Wayland display is set."""
    if sys.platform in ("darwin", "win32"):
        return True
    return bool(os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))


def options_from_args(args: argparse.Namespace) -> FlyOptions:
    from dronenav.stack import FlyOptions, default_maps_dir

    return FlyOptions(
        map_file=args.map,
        safe_distance=args.safe_distance,
        planner=args.planner,
        bridge_port=args.port,
        http_port=args.http_port,
        maps_dir=args.maps_dir if args.maps_dir is not None else default_maps_dir(),
        speed=args.speed,
        open_browser=not args.no_browser,
        **access_arguments(args),
    )


def run(args: argparse.Namespace) -> int:
    from dronenav.stack import DEFAULT_BRIDGE_PORT, fly_stack, run_until_stopped

    options = options_from_args(args)

    def ready(stack: Stack) -> None:
        print(
            f"dronenav fly: map {options.map_file}, safe distance {options.safe_distance}, "
            f"planner {options.planner}"
        )
        hint = ""
        # Only a port picked in place of the default was "taken"; one given with --port was asked for.
        if options.bridge_port is None and not stack.bridge_url.endswith(f":{DEFAULT_BRIDGE_PORT}"):
            port = stack.bridge_url.rsplit(":", 1)[1]
            hint = f"  ({DEFAULT_BRIDGE_PORT} was taken: give --port {port} to dronenav topic, param, ...)"
        print(f"rosbridge on {stack.access.with_token(stack.bridge_url)}{hint}")
        print(f"open {stack.url}  (Ctrl-C stops)", flush=True)
        if options.open_browser and has_display():
            webbrowser.open(stack.url)

    run_until_stopped(fly_stack(options), ready=ready)
    print("dronenav fly: stopped", flush=True)
    return 0


def register(subparsers: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    from dronenav.planning.planners.registry import planner_names
    from dronenav.stack import DEFAULT_BRIDGE_PORT, DEFAULT_HTTP_PORT, DEFAULT_MAP

    parser = add_command(
        subparsers,
        "fly",
        SUMMARY,
        "dronenav fly --map bug_trap --safe-distance 2 --no-browser",
    )
    parser.add_argument(
        "--map",
        default=DEFAULT_MAP,
        metavar="NAME|PATH",
        help=f"a packaged map (medium0, gap, bug_trap, ...) or a map YAML file (default {DEFAULT_MAP})",
    )
    parser.add_argument(
        "--safe-distance", type=int, default=1, metavar="N", help="cells kept from obstacles (1)"
    )
    parser.add_argument(
        "--planner", default="astar", help=f"one of {', '.join(planner_names())} (astar)"
    )
    parser.add_argument(
        "--port",
        type=int,
        default=None,
        metavar="P",
        help=f"rosbridge WebSocket port (default {DEFAULT_BRIDGE_PORT}, or a free one if taken)",
    )
    parser.add_argument(
        "--http-port",
        type=int,
        default=None,
        metavar="P",
        help=f"the page's port (default {DEFAULT_HTTP_PORT}, or a free one if taken)",
    )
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
    parser.add_argument("--no-browser", action="store_true", help="do not open a web browser")
    add_access_options(parser)
    parser.set_defaults(func=run)
