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
  report (see ``docs/mission.md``).

>>> from dronenav.launch import load_launch
>>> from dronenav.stack import Stack, StackOptions
>>> plan = load_launch("fly.launch", {"map_file": "gap.yaml"})
>>> with Stack(plan, StackOptions(bridge_port=0)).start() as stack:  # doctest: +SKIP
...     print(stack.bridge_url)
"""

from dronenav.stack.assembly import NodeFactory, Stack, pick_port
from dronenav.stack.fly import (
    DEFAULT_MAP,
    FlyOptions,
    default_maps_dir,
    fly_plan,
    fly_stack,
    map_argument,
)
from dronenav.stack.mission import (
    DEFAULT_ALTITUDE,
    GoalReport,
    MissionConfig,
    MissionError,
    MissionReport,
    run_mission,
)
from dronenav.stack.options import (
    DEFAULT_BRIDGE_PORT,
    HOST,
    PageOptions,
    RunOptions,
    StackOptions,
)
from dronenav.stack.play import PlayOptions, play_stack
from dronenav.stack.running import configure_logging, run_until_stopped
from dronenav.web.server import DEFAULT_HTTP_PORT

__all__ = [
    "DEFAULT_ALTITUDE",
    "DEFAULT_BRIDGE_PORT",
    "DEFAULT_HTTP_PORT",
    "DEFAULT_MAP",
    "HOST",
    "FlyOptions",
    "GoalReport",
    "MissionConfig",
    "MissionError",
    "MissionReport",
    "NodeFactory",
    "PageOptions",
    "PlayOptions",
    "RunOptions",
    "Stack",
    "StackOptions",
    "configure_logging",
    "default_maps_dir",
    "fly_plan",
    "fly_stack",
    "map_argument",
    "pick_port",
    "play_stack",
    "run_mission",
    "run_until_stopped",
]
