"""Missions without a screen: fly the whole stack in simulated time and report what happened.

:func:`run_mission` builds a :class:`~dronenav.stack.Stack` of ``fly.launch`` with a simulated
clock (as fast as the CPU allows, the same result every run) and no bridge or page, adds a
``mission_observer`` node that measures the flight through the topics, and sends the goals on
``/uav/input/goal`` one after the other: each once the previous one is reached or has failed
(as ``/uav/planner/status`` tells) or has run out of time. It returns a :class:`MissionReport`.
"""

from __future__ import annotations

import json
import math
import time
from collections.abc import Mapping, Sequence
from dataclasses import asdict, dataclass, field
from pathlib import Path as FilePath
from typing import Any

from dronenav.bags import Recorder, recording_format
from dronenav.errors import DronenavError
from dronenav.graph import ClockMode, LocalGraph, Node
from dronenav.msgs import Path, String, Vector3
from dronenav.nodes.mission_observer import MissionObserver
from dronenav.stack.assembly import Stack
from dronenav.stack.fly import fly_plan, planner_argument
from dronenav.stack.options import StackOptions

#: A mission's stack: simulated time, spun by the mission itself; no sim_control, bridge or page.
_MISSION_STACK = StackOptions(clock=ClockMode.SIM, spin_in_background=False, bridge=False)

#: The lab's flying altitude when a goal gives only x and y, metres.
DEFAULT_ALTITUDE = 5.0


class MissionError(DronenavError):
    """A mission that cannot be flown as asked (bad goal, bad option)."""


@dataclass(frozen=True)
class MissionConfig:
    """What to fly.

    Attributes:
        map_file: a packaged map's name (``medium0``) or a map YAML path.
        goals: (x, y, z) in metres, flown in order.
        safe_distance: cells kept from obstacles by the planner.
        planner: a planner's name, ``FILE.py:CLASS`` or ``MODULE:CLASS`` (see ``dronenav fly``).
        timeout_s: simulated seconds allowed per goal.
        simplify: fly straight segments between the path's turning points.
        params: further parameters set before the stack starts (global names, e.g.
            ``{"/state_safety/virtual_cage/x": 3.0}``); cage parameters given for state_safety
            are given to the observer too, so both judge the same cage.
        settle_s: simulated seconds to run before the first goal (the map and first poses).
        record: a ``.bag`` or ``.mcap`` file to record every topic of the flight to (its
            times are the simulated ones from the wall time the mission started); None: none.
    """

    map_file: str
    goals: Sequence[tuple[float, float, float]]
    safe_distance: int = 1
    planner: str = "astar"
    timeout_s: float = 120.0
    simplify: bool = True
    params: Mapping[str, Any] = field(default_factory=dict)
    settle_s: float = 1.0
    record: FilePath | None = None

    def __post_init__(self) -> None:
        if self.record is not None:
            recording_format(FilePath(self.record))
        if not self.goals:
            raise MissionError("a mission needs at least one goal")
        for goal in self.goals:
            if len(goal) != 3 or not all(isinstance(v, int | float) for v in goal):
                raise MissionError(f"a goal is (x, y, z) in metres, got {goal!r}")
        if not (math.isfinite(self.timeout_s) and self.timeout_s > 0):
            raise MissionError(
                f"timeout must be a positive number of seconds, got {self.timeout_s}"
            )
        if isinstance(self.safe_distance, bool) or not isinstance(self.safe_distance, int):
            raise MissionError(
                f"safe distance must be a whole number of cells, got {self.safe_distance!r}"
            )
        if self.safe_distance < 0:
            raise MissionError(f"safe distance must be >= 0 cells, got {self.safe_distance}")
        object.__setattr__(self, "planner", planner_argument(self.planner))


@dataclass(frozen=True)
class GoalReport:
    """How one goal went.

    Attributes:
        goal: (x, y, z) metres.
        reached: whether the planner reported the last waypoint reached.
        reason: why not; when reached, "" or where the drone stopped short of the goal and why
            (a goal within the safe distance of an obstacle is flown to its cell's centre).
        sim_time_s: simulated seconds from sending the goal to its outcome.
        path: the last plan for this goal, [[x, y], ...] in metres, from where the drone was.
        flown_m: distance flown toward this goal (3-D), metres.
        min_clearance_m: smallest distance between the drone's x, y and an occupied cell's
            boundary during this leg, metres (``inf`` on a map without obstacles).
        final_position: where the drone was at the outcome, metres.
        plans: how many times the planner planned for this goal (replans included).
    """

    goal: tuple[float, float, float]
    reached: bool
    reason: str
    sim_time_s: float
    path: list[list[float]]
    flown_m: float
    min_clearance_m: float
    final_position: tuple[float, float, float] | None
    plans: int


@dataclass(frozen=True)
class MissionReport:
    """The outcome of a mission; ``collisions`` and ``cage_violations`` over the whole flight."""

    map_file: str
    goals: list[GoalReport]
    collisions: int
    cage_violations: int
    refused_requests: int
    sim_time_s: float
    wall_time_s: float

    @property
    def success(self) -> bool:
        """Every goal reached, nothing hit, the cage never left."""
        return (
            all(g.reached for g in self.goals)
            and self.collisions == 0
            and self.cage_violations == 0
        )

    def to_dict(self) -> dict[str, Any]:
        """The JSON form documented in docs/mission.md (``inf`` clearance becomes null)."""
        doc = asdict(self)
        for goal in doc["goals"]:
            goal["goal"] = list(goal["goal"])
            if not math.isfinite(goal["min_clearance_m"]):
                goal["min_clearance_m"] = None
            if goal["final_position"] is not None:
                goal["final_position"] = list(goal["final_position"])
        doc["success"] = self.success
        return doc


class _Commander:
    """The mission's own node: sends goals and listens to the planner's status and path."""

    def __init__(self, graph: LocalGraph) -> None:
        self.node = Node("mission", graph)
        self.goal_pub = self.node.create_publisher("/uav/input/goal", Vector3)
        self.statuses: list[dict[str, Any]] = []
        self.path: list[list[float]] = []
        self.node.create_subscription("/uav/planner/status", String, self._on_status)
        self.node.create_subscription("/uav/path", Path, self._on_path)

    def _on_status(self, msg: String) -> None:
        self.statuses.append(json.loads(msg.data))

    def _on_path(self, msg: Path) -> None:
        # The planner withdraws its path (an empty one) once the goal is reached or given up:
        # the report keeps the last plan.
        if msg.poses:
            self.path = [[p.pose.position.x, p.pose.position.y] for p in msg.poses]

    def plans(self) -> int:
        """How many plans the planner has made so far (its status counts them)."""
        return max((int(s.get("plans", 0)) for s in self.statuses), default=0)

    def outcome(self) -> dict[str, Any] | None:
        for status in reversed(self.statuses):
            if status.get("state") in ("reached", "failed"):
                return status
        return None


def _observer_params(params: Mapping[str, Any]) -> dict[str, Any]:
    """The cage parameters of state_safety, for the observer as well."""
    prefix = "/state_safety/virtual_cage/"
    return {
        "/mission_observer/virtual_cage/" + name[len(prefix) :]: value
        for name, value in params.items()
        if name.startswith(prefix)
    }


def run_mission(config: MissionConfig) -> MissionReport:
    """Fly ``config``'s goals in simulated time and report each one (see the module)."""
    began = time.perf_counter()
    params = {
        **config.params,
        **_observer_params(config.params),
        "/path_planner/simplify": config.simplify,
    }
    plan = fly_plan(config.map_file, config.safe_distance, config.planner)
    extra = []
    if config.record is not None:
        record, started = config.record, time.time()
        extra.append(lambda t: Recorder(t, record, time_offset=started))
    with Stack(plan, _MISSION_STACK, params=params, extra_nodes=extra).start() as stack:
        graph = stack.graph
        # Latched /map and /map_metadata reach the observer although it joins after map_server.
        observer = MissionObserver(graph)
        commander = _Commander(graph)
        reports: list[GoalReport] = []
        try:
            graph.spin(config.settle_s)
            for goal in config.goals:
                reports.append(_fly_goal(graph, commander, observer, goal, config.timeout_s))
        finally:
            # Nothing is spun from here on: closing in any order leaves the snapshot as is.
            commander.node.close()
            snapshot = observer.snapshot()
            observer.close()
    return MissionReport(
        map_file=config.map_file,
        goals=reports,
        collisions=snapshot.collisions,
        cage_violations=snapshot.cage_violations,
        refused_requests=snapshot.refused_requests,
        sim_time_s=graph.now(),
        wall_time_s=time.perf_counter() - began,
    )


def _fly_goal(
    graph: LocalGraph,
    commander: _Commander,
    observer: MissionObserver,
    goal: tuple[float, float, float],
    timeout_s: float,
) -> GoalReport:
    graph.spin_until_idle()  # what the previous goal left queued is not this goal's news
    plans_before = commander.plans()
    commander.statuses.clear()
    commander.path = []
    observer.start_leg()
    sent = graph.now()
    commander.goal_pub.publish(Vector3(x=goal[0], y=goal[1], z=goal[2]))
    graph.spin(timeout_s, until=lambda: commander.outcome() is not None)
    outcome = commander.outcome()
    elapsed = graph.now() - sent
    snapshot = observer.snapshot()
    if outcome is None:
        reached, reason = False, f"not reached within {timeout_s:g} s of simulated time"
    else:
        reached = outcome["state"] == "reached"
        reason = str(outcome.get("reason", ""))
    return GoalReport(
        goal=(float(goal[0]), float(goal[1]), float(goal[2])),
        reached=reached,
        reason=reason,
        sim_time_s=elapsed,
        path=commander.path,
        flown_m=snapshot.leg_flown_m,
        min_clearance_m=snapshot.leg_min_clearance_m,
        final_position=snapshot.position,
        plans=max(commander.plans() - plans_before, 0),
    )
