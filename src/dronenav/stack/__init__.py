"""The one place a running system is assembled: a launch plan's nodes on one graph, with its
clock (simulated, or wall time at a speed), the sim_control node, the rosbridge endpoint, the
page, signal handling and an orderly shutdown.

* :class:`Stack` and :class:`StackOptions` (:class:`PageOptions` for the page): start and
  stop everything a :class:`~dronenav.launch.LaunchPlan` and the options describe.
* :func:`run_until_stopped`: start a stack and keep it running until SIGINT or SIGTERM.
* :func:`fly_stack` (:class:`FlyOptions`): what ``dronenav fly`` runs; :class:`RunOptions`:
  what ``dronenav launch`` and ``dronenav run`` run.
* :func:`play_stack` (:class:`PlayOptions`): what ``dronenav play`` runs (a recording into
  the page).
* :func:`run_mission` (:class:`MissionConfig`): fly goals headless in simulated time and
  report (see ``docs/mission.md``); :func:`flight_image` and :func:`flight_frames` draw the
  report over its map.

>>> from dronenav.launch import load_launch
>>> from dronenav.stack import Stack, StackOptions
>>> plan = load_launch("fly.launch", {"map_file": "gap.yaml"})
>>> with Stack(plan, StackOptions(bridge_port=0)).start() as stack:  # doctest: +SKIP
...     print(stack.bridge_url)
"""

from typing import TYPE_CHECKING, Any

from dronenav.stack.assembly import NodeFactory, Stack, pick_port
from dronenav.stack.fly import (
    DEFAULT_MAP,
    MAP_SOURCES,
    FlyOptions,
    default_maps_dir,
    fly_page,
    fly_plan,
    fly_stack,
    map_argument,
)
from dronenav.stack.options import (
    DEFAULT_BRIDGE_PORT,
    HOST,
    PageOptions,
    RunOptions,
    StackOptions,
)
from dronenav.stack.running import configure_logging, run_until_stopped

if TYPE_CHECKING:
    from dronenav.stack.mission import (
        DEFAULT_ALTITUDE,
        EXPLORE_BEAMS,
        NAVIGATOR_BEAMS,
        NAVIGATORS,
        GoalReport,
        MappingReport,
        MissionConfig,
        MissionError,
        MissionProgress,
        MissionReport,
        TimedPath,
        planner_words,
        run_mission,
    )
    from dronenav.stack.picture import FlightPicture, flight_frames, flight_image
    from dronenav.stack.play import PlayOptions, play_stack
    from dronenav.web.server import DEFAULT_HTTP_PORT

#: What is imported only when asked for: a command loads what it runs (a mission neither the
#: page's HTTP server nor the playback, ``dronenav fly`` no mission, and neither draws with
#: Pillow unless a picture is asked for).
_MISSION_NAMES = frozenset(
    {
        "DEFAULT_ALTITUDE",
        "EXPLORE_BEAMS",
        "NAVIGATOR_BEAMS",
        "NAVIGATORS",
        "GoalReport",
        "MappingReport",
        "MissionConfig",
        "MissionError",
        "MissionProgress",
        "MissionReport",
        "TimedPath",
        "planner_words",
        "run_mission",
    }
)
_PICTURE_NAMES = frozenset({"FlightPicture", "flight_frames", "flight_image"})
_PLAY_NAMES = frozenset({"PlayOptions", "play_stack"})


def __getattr__(name: str) -> Any:
    if name in _MISSION_NAMES:
        from dronenav.stack import mission

        return getattr(mission, name)
    if name in _PICTURE_NAMES:
        from dronenav.stack import picture

        return getattr(picture, name)
    if name in _PLAY_NAMES:
        from dronenav.stack import play

        return getattr(play, name)
    if name == "DEFAULT_HTTP_PORT":
        from dronenav.web.server import DEFAULT_HTTP_PORT

        return DEFAULT_HTTP_PORT
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


__all__ = [
    "DEFAULT_ALTITUDE",
    "DEFAULT_BRIDGE_PORT",
    "DEFAULT_HTTP_PORT",
    "DEFAULT_MAP",
    "EXPLORE_BEAMS",
    "HOST",
    "MAP_SOURCES",
    "NAVIGATORS",
    "NAVIGATOR_BEAMS",
    "FlightPicture",
    "FlyOptions",
    "GoalReport",
    "MappingReport",
    "MissionConfig",
    "MissionError",
    "MissionProgress",
    "MissionReport",
    "NodeFactory",
    "PageOptions",
    "PlayOptions",
    "RunOptions",
    "Stack",
    "StackOptions",
    "TimedPath",
    "configure_logging",
    "default_maps_dir",
    "flight_frames",
    "flight_image",
    "fly_page",
    "fly_plan",
    "fly_stack",
    "map_argument",
    "pick_port",
    "planner_words",
    "play_stack",
    "run_mission",
    "run_until_stopped",
]
