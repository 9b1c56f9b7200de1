"""``dronenav launch FILE [name:=value ...]``: start a roslaunch XML file until Ctrl-C."""

from __future__ import annotations

import argparse
from pathlib import Path

from dronenav.cli._util import IntermixedParser, add_command, parse_assignments
from dronenav.cli.run import add_page_options, add_run_options, page_options, run_plan


def _packaged_names() -> str:
    """The packaged launch files, as ``dronenav.launch.packaged_launch_files`` lists them, read
    from their folder without importing the launch package (the summary is read at once)."""
    folder = Path(__file__).resolve().parents[1] / "launch" / "files"
    return ", ".join(sorted(p.name for p in folder.glob("*.launch")))


SUMMARY = (
    "Start the nodes of a roslaunch XML file until Ctrl-C, on wall time, with the "
    "rosbridge endpoint on 127.0.0.1:9090 (and with --page, the web page on 8080). FILE "
    f"is a path or a packaged launch file ({_packaged_names()}); name:=value sets the file's "
    "<arg>s."
)


def register(subparsers: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    parser = add_command(
        subparsers,
        "launch",
        SUMMARY,
        "dronenav launch fly.launch map_file:=gap.yaml safe_distance:=2 --page\n"
        "  dronenav launch fly --print\n"
        "  dronenav launch fly --speed 2 --port 9091",
    )
    # The sub-command parser is made by the shared helper; give it intermixed parsing.
    parser.__class__ = IntermixedParser
    parser.add_argument("file", metavar="FILE", help="a launch file path, or a packaged name")
    parser.add_argument(
        "assignments", nargs="*", metavar="NAME:=VALUE", help="values for the file's <arg>s"
    )
    show = parser.add_mutually_exclusive_group()
    show.add_argument(
        "--print",
        "--dry-run",
        dest="show",
        action="store_const",
        const="summary",
        help="print the resolved args, parameters and nodes, and start nothing",
    )
    show.add_argument(
        "--nodes",
        dest="show",
        action="store_const",
        const="nodes",
        help="print the global name of each node (as roslaunch --nodes), and start nothing",
    )
    show.add_argument(
        "--dump-params",
        dest="show",
        action="store_const",
        const="params",
        help="print the parameters as YAML (as roslaunch --dump-params), and start nothing",
    )
    add_run_options(parser)
    add_page_options(parser)
    from dronenav.cli._ros1 import add_ros1_option

    add_ros1_option(parser)
    parser.set_defaults(func=run, show=None)


def run(args: argparse.Namespace) -> int:
    from dronenav.cli._ros1 import ros_packages, run_ros1
    from dronenav.launch import load_launch
    from dronenav.launch.summary import dump_params, node_names, summary

    # over ROS 1, a launch file may also name the nodes of the ROS packages on ROS_PACKAGE_PATH
    more = ros_packages() if args.ros1 else None
    plan = load_launch(args.file, parse_assignments(args.assignments), more_packages=more)
    if args.show is not None:
        text = {"summary": summary, "nodes": node_names, "params": dump_params}[args.show](plan)
        print(text)
        return 0
    if args.ros1:
        page = page_options(plan, args)
        return run_ros1(
            plan,
            args,
            "dronenav launch",
            bridge=args.bridge,
            bridge_port=args.port,
            page=page,
            open_browser=page is not None and not args.no_browser,
        )
    return run_plan(plan, args, "dronenav launch")
