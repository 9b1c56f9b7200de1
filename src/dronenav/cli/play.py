"""``dronenav play FILE.bag|FILE.mcap``: a recording played into the page, as ``rosbag play``
plays one into a ROS graph.

The recorded ``/map``, ``/uav/sensors/gps``, ``/uav/path``, ... are published on the embedded
graph at their recorded times (``--speed`` faster, ``--loop`` over and over), with the
rosbridge endpoint and the page, which shows the recorded flight. Ctrl-C stops.
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import TYPE_CHECKING

from dronenav.cli._util import add_command, has_display
from dronenav.cli.run import add_server_ports

if TYPE_CHECKING:
    from dronenav.stack import Stack


def run(args: argparse.Namespace) -> int:
    # The stack (planners, numba) is imported once a command starts one.
    from dronenav.bags import load_recording
    from dronenav.stack import PlayOptions, play_stack, run_until_stopped

    options = PlayOptions(
        recording=args.file,
        speed=args.speed,
        loop=args.loop,
        bridge_port=args.port,
        http_port=args.http_port,
    )
    recording = load_recording(options.recording)

    def ready(stack: Stack) -> None:
        topics = recording.topics()
        print(
            f"dronenav play: {options.recording}: {len(recording.messages)} messages on "
            f"{len(topics)} topics, {recording.duration_s:.1f} s"
            + (f" at speed {options.speed:g}" if options.speed != 1 else "")
            + (", looped" if options.loop else "")
        )
        for why in recording.skipped:
            print(f"left out {why}")
        print(f"rosbridge on {stack.bridge_url}")
        print(f"open {stack.url}  (Ctrl-C stops)", flush=True)
        if not args.no_browser and has_display():
            import webbrowser  # subprocess, shlex: only when a browser opens

            webbrowser.open(stack.url)

    def ended() -> None:
        again = "; starting over" if options.loop else "; Ctrl-C stops"
        print(f"dronenav play: played to the end{again}", flush=True)

    run_until_stopped(play_stack(options, recording, on_end=ended), ready=ready)
    print("dronenav play: stopped", flush=True)
    return 0


SUMMARY = (
    "Play a recording (a ROS 1 bag or an MCAP file) into the page: its topics at their "
    "recorded times, with the rosbridge endpoint and the page."
)


def register(subparsers: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Add ``dronenav play``."""
    parser = add_command(
        subparsers,
        "play",
        SUMMARY,
        "dronenav play flight.bag --speed 2 --loop --no-browser",
    )
    parser.add_argument("file", type=Path, metavar="FILE.bag|FILE.mcap", help="the recording")
    parser.add_argument(
        "--speed", type=float, default=1.0, help="played seconds per wall second (1.0)"
    )
    parser.add_argument("--loop", action="store_true", help="start over at the end")
    add_server_ports(parser)
    parser.add_argument("--no-browser", action="store_true", help="do not open a web browser")
    parser.set_defaults(func=run)
