"""``--ros1`` for ``dronenav launch`` and ``dronenav fly``: the nodes as ROS 1 processes on a
real master (docs/ros1.md)."""

from __future__ import annotations

import argparse
import sys
import webbrowser
from typing import TYPE_CHECKING

from dronenav.errors import DronenavError
from dronenav.launch import LaunchPlan
from dronenav.ros1 import ros_packages

if TYPE_CHECKING:
    from dronenav.stack import PageOptions
    from dronenav.stack.ros1.launcher import Ros1Launch

# The launcher is imported where it runs: it pulls in the nodes, numba and scipy.

__all__ = ["add_ros1_option", "ros_packages", "run_fly_ros1", "run_ros1"]


def add_ros1_option(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--ros1",
        action="store_true",
        help="run each node as a process of its own on a real ROS 1 master (ROS_MASTER_URI; "
        "a roscore is started, and stopped after, when none answers); see docs/ros1.md",
    )


def run_ros1(
    plan: LaunchPlan,
    args: argparse.Namespace,
    what: str,
    *,
    bridge: bool,
    bridge_port: int | None,
    page: PageOptions | None = None,
    open_browser: bool = False,
) -> int:
    """Run ``plan`` on ROS 1 until Ctrl-C or SIGTERM, telling on stderr what runs (and
    opening the page in a browser when asked and there is a display)."""
    from dronenav.cli._util import has_display
    from dronenav.cli.run import access_arguments
    from dronenav.stack.ros1.launcher import Ros1Launch, Ros1LaunchOptions, run_until_stopped

    if getattr(args, "speed", 1.0) != 1.0:
        raise DronenavError(
            "--speed needs dronenav's own graph: over ROS 1 time is the wall clock "
            "(or /clock with /use_sim_time)"
        )
    options = Ros1LaunchOptions(
        bridge=bridge, bridge_port=bridge_port, page=page, **access_arguments(args)
    )
    launch = Ros1Launch(plan, options, what=what)

    def ready(launch: Ros1Launch) -> None:
        up = [p.name for p in launch.processes if p.info is not None]
        launch.say(
            f"started {len(up)} node(s) on the ROS master {launch.master_uri}: "
            f"{', '.join(up) or 'none'}"
        )
        info = launch.bridge_info() or {}
        if "bridge" in info:
            launch.say(f"rosbridge serving {info['bridge']}")
        if "page" in info:
            print(f"open {info['page']}  (Ctrl-C stops)", flush=True)
            if open_browser and has_display():
                webbrowser.open(info["page"])
        launch.say("running; press Ctrl-C to stop")

    reason = run_until_stopped(launch, ready=ready)
    print(f"{what}: {reason}: stopped", file=sys.stderr, flush=True)
    return 0


def run_fly_ros1(args: argparse.Namespace) -> int:
    """``dronenav fly --ros1``: fly.launch's nodes, the rosbridge endpoint and the page as ROS
    1 processes."""
    from dronenav.cli.fly import options_from_args
    from dronenav.stack import fly_page, fly_plan, map_argument

    options = options_from_args(args)
    if getattr(options, "record", None) is not None:
        raise DronenavError(
            "--record records dronenav's own graph; over ROS 1 record with rosbag record -a"
        )
    map_file = map_argument(options.map_file, options.maps_dir)
    page = fly_page(options, map_file)
    print(
        f"dronenav fly: map {options.map_file}, safe distance {options.safe_distance}, "
        f"planner {options.planner}, over ROS 1",
        flush=True,
    )
    plan = fly_plan(map_file, options.safe_distance, options.planner, map_source=options.map_source)
    return run_ros1(
        plan,
        args,
        "dronenav fly",
        bridge=True,
        bridge_port=options.bridge_port,
        page=page,
        open_browser=options.open_browser,
    )
