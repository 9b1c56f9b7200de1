"""``dronenav run [PKG] TYPE [ARGS] [_param:=value] [from:=to]``: one node, as rosrun starts it."""

from __future__ import annotations

import argparse
import sys
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING, Any

from dronenav.cli._util import add_command, has_display
from dronenav.errors import DronenavError

if TYPE_CHECKING:
    from dronenav.launch import LaunchPlan
    from dronenav.stack import PageOptions, RunOptions, Stack

# The stack and the node classes are imported where a command starts them: they pull in the
# planners, numba and scipy, which parsing options or printing a launch file does not need.

_ACCESS_OPTIONS = ("--host", "--token", "--allow-host", "--allow-origin")
_RUN_OPTIONS = (
    "--speed",
    "--sim-time-speed",
    "--port",
    "--no-bridge",
    "--service-timeout",
    *_ACCESS_OPTIONS,
)


def add_service_timeout_option(parser: argparse.ArgumentParser) -> None:
    """``--service-timeout``: shared by ``fly``, ``launch`` and ``run``."""
    parser.add_argument(
        "--service-timeout",
        type=float,
        default=5.0,
        metavar="S",
        help="seconds a service call waits for its handler, a node's or a bridge client's, "
        "before it fails (default 5)",
    )


def add_access_options(parser: argparse.ArgumentParser) -> None:
    """Where the servers listen and who may connect: shared by ``fly``, ``launch``, ``run``."""
    from dronenav.web.access import TOKEN_ENV
    from dronenav.web.bridge import DEFAULT_HOST

    parser.add_argument(
        "--host",
        default=DEFAULT_HOST,
        metavar="ADDR",
        help=f"address to listen on (default {DEFAULT_HOST}, this machine only; any other "
        "needs a token, made and printed unless given)",
    )
    parser.add_argument(
        "--token",
        default=None,
        help=f"the secret clients must give as ?token= or 'Authorization: token ...' "
        f"(default ${TOKEN_ENV}; none needed on {DEFAULT_HOST} without one)",
    )
    parser.add_argument(
        "--allow-host",
        dest="allow_hosts",
        action="append",
        default=[],
        metavar="NAME",
        help="also accept this name (or NAME:PORT) in the Host header; repeatable",
    )
    parser.add_argument(
        "--allow-origin",
        dest="allow_origins",
        action="append",
        default=[],
        metavar="URL",
        help="also accept WebSocket and HTTP clients from this web origin "
        "(e.g. https://app.foxglove.dev); repeatable",
    )


def access_arguments(args: argparse.Namespace) -> dict[str, Any]:
    """The options' fields the access options give (``host``, ``token``, ``allow_hosts``,
    ``allow_origins``); the token from the environment unless ``--token`` gives one."""
    from dronenav.web.access import given_token

    return {
        "host": args.host,
        "token": given_token(args.token),
        "allow_hosts": tuple(args.allow_hosts),
        "allow_origins": tuple(args.allow_origins),
    }


def add_server_ports(parser: argparse.ArgumentParser) -> None:
    """``--port`` and ``--http-port`` of a command that serves the bridge and the page (each
    the default port, or a free one when that is taken, unless given)."""
    from dronenav.web.bridge import DEFAULT_PORT as DEFAULT_BRIDGE_PORT
    from dronenav.web.server import DEFAULT_HTTP_PORT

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


def add_run_options(parser: argparse.ArgumentParser) -> None:
    """The options shared by ``dronenav launch`` and ``dronenav run``."""
    from dronenav.web.bridge import DEFAULT_PORT as DEFAULT_BRIDGE_PORT

    add_service_timeout_option(parser)
    parser.add_argument(
        "--speed",
        "--sim-time-speed",
        dest="speed",
        type=float,
        default=1.0,
        metavar="N",
        help="run the clock N times faster than wall time (default 1: real time)",
    )
    parser.add_argument(
        "--port",
        type=int,
        default=DEFAULT_BRIDGE_PORT,
        help=f"rosbridge WebSocket port on 127.0.0.1 (default {DEFAULT_BRIDGE_PORT}; "
        "0 picks a free one)",
    )
    parser.add_argument(
        "--no-bridge",
        dest="bridge",
        action="store_false",
        help="do not serve the rosbridge endpoint",
    )
    add_access_options(parser)


def add_page_options(parser: argparse.ArgumentParser) -> None:
    """``--page`` and its options (``dronenav launch``): the page ``dronenav fly`` serves."""
    group = parser.add_argument_group("the web page (as dronenav fly serves it)")
    group.add_argument(
        "--page",
        action="store_true",
        help="also serve the page (map, drone, goals by click, Pause/Speed), on 127.0.0.1:8080 "
        "or a free port when it is taken, and open it in a browser when there is a display",
    )
    group.add_argument(
        "--http-port",
        type=int,
        default=None,
        metavar="P",
        help="the page's port (default 8080, or a free one if taken)",
    )
    group.add_argument(
        "--maps-dir",
        type=Path,
        default=None,
        metavar="DIR",
        help="where the page's map editor saves maps (default ~/dronenav-maps)",
    )
    group.add_argument("--no-browser", action="store_true", help="do not open a web browser")


def page_options(plan: LaunchPlan, args: argparse.Namespace) -> PageOptions | None:
    """The page ``--page`` asks for, told the map, safe distance and planner the plan sets
    (None without ``--page``)."""
    if not getattr(args, "page", False):
        if getattr(args, "http_port", None) is not None:
            raise DronenavError("--http-port is the page's port: give --page too")
        return None
    from dronenav.planning import DEFAULT_PLANNER
    from dronenav.planning.planners.registry import planner_names
    from dronenav.stack import PageOptions, default_maps_dir

    def given(name: str, kind: type, default: Any) -> Any:
        value = plan.params.get(name, default)
        return value if isinstance(value, kind) and not isinstance(value, bool) else default

    return PageOptions(
        maps_dir=args.maps_dir if args.maps_dir is not None else default_maps_dir(),
        http_port=args.http_port,
        planners=tuple(planner_names()),
        safe_distance=given("/path_planner/safe_distance", int, 1),
        planner=given("/path_planner/planner", str, DEFAULT_PLANNER),
        map_file=given("/map_server/map_file", str, ""),
    )


def run_options(args: argparse.Namespace, page: PageOptions | None = None) -> RunOptions:
    from dronenav.stack import RunOptions

    return RunOptions(
        speed=args.speed,
        bridge=args.bridge,
        port=args.port,
        page=page,
        service_timeout=args.service_timeout,
        **access_arguments(args),
    )


def run_plan(plan: LaunchPlan, args: argparse.Namespace, what: str) -> int:
    """Run ``plan``'s nodes on the wall clock with the rosbridge endpoint (as the options say)
    until Ctrl-C or SIGTERM, telling on stderr what runs; ``what`` names the command."""
    from dronenav.nodes import get_node_type
    from dronenav.stack import Stack, configure_logging, run_until_stopped

    options = run_options(args, page_options(plan, args))
    configure_logging()
    stack = Stack(plan, options.stack_options(), node_types=get_node_type)

    def ready(stack: Stack) -> None:
        nodes = stack.launched.nodes
        names = ", ".join(node.name for node in nodes) or "none"
        print(f"{what}: started {len(nodes)} node(s): {names}", file=sys.stderr)
        if stack.bridge is not None:
            url = stack.access.with_token(stack.bridge_url)
            print(f"{what}: rosbridge serving {url}", file=sys.stderr)
        if stack.web is not None:
            print(f"{what}: open {stack.url}", file=sys.stderr)
        speed = f" at {options.speed:g}x" if options.speed != 1.0 else ""
        print(f"{what}: running on wall time{speed}; press Ctrl-C to stop", file=sys.stderr)
        sys.stderr.flush()
        if stack.web is not None and not args.no_browser and has_display():
            import webbrowser  # subprocess, shlex: only when a browser opens

            webbrowser.open(stack.url)

    reason = run_until_stopped(stack, ready=ready)
    print(f"{what}: {reason}: stopped {len(stack.launched.nodes)} node(s)", file=sys.stderr)
    return 0


SUMMARY = (
    "Start one node until Ctrl-C, like rosrun: words after the type are the node's args, "
    "_param:=value sets its private ~param (read as YAML), from:=to remaps a topic, "
    "__name:=NAME and __ns:=NS rename and place it. Options go before the node type."
)


def register(subparsers: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    parser = add_command(
        subparsers,
        "run",
        SUMMARY,
        "dronenav run dronenav path_planner _safe_distance:=2\n"
        "  dronenav run map_server gap.yaml\n"
        "  dronenav run --no-bridge map_server __name:=map /map:=/uav1/map gap.yaml",
    )
    add_run_options(parser)
    parser.add_argument(
        "words",
        nargs=argparse.REMAINDER,
        metavar="[PKG] TYPE ...",
        help="optional package (dronenav), the node type, then its args",
    )
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from dronenav.launch import packages
    from dronenav.launch.rosrun import default_node_name, rosrun_plan

    words: list[str] = list(args.words)
    from dronenav.nodes import get_node_type

    get = get_node_type
    known_packages = packages()
    if not words:
        raise DronenavError("give the node type to run, e.g. dronenav run map_server gap.yaml")
    pkg = "dronenav"
    if words[0] in known_packages:
        pkg = words.pop(0)
        if not words:
            raise DronenavError(f"give the node type to run after the package {pkg}")
    elif len(words) > 1 and not _is_type(get, words[0]) and _is_type(get, words[1]):
        raise DronenavError(
            f"unknown package '{words[0]}'; known packages: {', '.join(sorted(known_packages))}"
        )
    type_name, rest = words[0], words[1:]
    misplaced = [w for w in rest if w.split("=", 1)[0] in _RUN_OPTIONS]
    if misplaced:
        raise DronenavError(
            f"{misplaced[0]} after the node type would be passed to the node as an arg; "
            f"put options before it: dronenav run {misplaced[0]} ... {type_name} ..."
        )
    cls = get(type_name)
    plan = rosrun_plan(pkg, type_name, rest, default_name=default_node_name(cls, type_name))
    return run_plan(plan, args, "dronenav run")


def _is_type(get: Callable[[str], Any], name: str) -> bool:
    try:
        get(name)
    except DronenavError:
        return False
    return True
