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
from collections.abc import Callable, Mapping, Sequence
from dataclasses import asdict, dataclass, field
from pathlib import Path as FilePath
from typing import Any

import numpy as np
import numpy.typing as npt

from dronenav.bags import Recorder, recording_format
from dronenav.errors import DronenavError
from dronenav.graph import ClockMode, LocalGraph, Node
from dronenav.maps import (
    DEFAULT_OCCUPIED_THRESHOLD,
    cells_to_world,
    grid_to_array,
    load_map,
    save_map,
    world_to_cell,
)
from dronenav.maps.exploration import (
    frontier_cells,
    map_accuracy,
    map_coverage,
    reachable_free,
)
from dronenav.msgs import OccupancyGrid, Path, String, Vector3
from dronenav.nodes.mission_observer import MissionObserver
from dronenav.planning import DEFAULT_PLANNER
from dronenav.planning.bugs import BUG_ALGORITHMS
from dronenav.stack.assembly import Stack
from dronenav.stack.fly import MAP_SOURCES, fly_plan, planner_argument
from dronenav.stack.options import StackOptions

#: A mission's stack: simulated time, spun by the mission itself; no sim_control, bridge or page.
_MISSION_STACK = StackOptions(clock=ClockMode.SIM, spin_in_background=False, bridge=False)

#: The lab's flying altitude when a goal gives only x and y, metres.
DEFAULT_ALTITUDE = 5.0

#: The range sensor's beams when exploring: with the lab's 8 fixed beams most cells between
#: them stay unseen, and exploring would be a sweep of many short legs.
EXPLORE_BEAMS = 72

#: Who may fly to the goals: the planner, or a Bug algorithm on the range sensor alone.
NAVIGATORS = ("planner", *BUG_ALGORITHMS)

#: The range sensor's beams for a Bug navigator: boundary following needs the nearest point of
#: the boundary, which the lab's 8 beams (45 degrees apart) mostly miss.
NAVIGATOR_BEAMS = 72

#: Frontier goals nearer the drone than this (metres) are taken only when no other is left:
#: a frontier next to the drone usually sits between two beams and is seen on the way.
_FRONTIER_NEAR_M = 2.0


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
        map_source: "file" (the map file on /map) or "sensed" (the map is built in flight by
            slam_mapping from range_sensor's scans; the file is the world the sensor sees).
        unknown: how the planner treats unknown cells, "free" or "blocked"; None: free on a
            sensed map, blocked on a file.
        explore: fly to frontiers until none is reachable (the map is sensed; ``goals`` are
            then flown first, and may be empty).
        save_map: where to save the sensed map at the end (a YAML path), or None.
        beams, range_max, sensor_noise: the range sensor's beams (None: 8, as in the lab's
            figure; 72 when exploring), reach (metres) and noise (metres), on a sensed map.
        explore_timeout_s: simulated seconds the exploration may take in all.
        coverage_every_s: simulated seconds between samples of the coverage (sensed maps).
        navigator: "planner" (path_planner), or a Bug algorithm flying on the range sensor
            alone: bug0, bug1, bug2 or tangent (its beams then default to 72).
        record: a ``.bag`` or ``.mcap`` file to record every topic of the flight to (its
            times are the simulated ones from the wall time the mission started); None: none.
    """

    map_file: str
    goals: Sequence[tuple[float, float, float]]
    safe_distance: int = 1
    planner: str = DEFAULT_PLANNER
    timeout_s: float = 120.0
    simplify: bool = True
    params: Mapping[str, Any] = field(default_factory=dict)
    settle_s: float = 1.0
    map_source: str = "file"
    unknown: str | None = None
    explore: bool = False
    save_map: str | None = None
    beams: int | None = None
    range_max: float = 10.0
    sensor_noise: float = 0.0
    coverage_every_s: float = 5.0
    explore_timeout_s: float = 3600.0
    navigator: str = "planner"
    record: FilePath | None = None

    def __post_init__(self) -> None:
        if self.navigator not in NAVIGATORS:
            raise MissionError(
                f"navigator must be one of {', '.join(NAVIGATORS)}, got {self.navigator!r}"
            )
        if self.navigator != "planner" and self.beams is None:
            object.__setattr__(self, "beams", NAVIGATOR_BEAMS)
        if self.record is not None:
            recording_format(FilePath(self.record))
        if self.explore:
            object.__setattr__(self, "map_source", "sensed")
        if not self.goals and not self.explore:
            raise MissionError("a mission needs at least one goal (or --explore)")
        if self.map_source not in MAP_SOURCES:
            raise MissionError(
                f"map source must be {' or '.join(MAP_SOURCES)}, got {self.map_source!r}"
            )
        if self.unknown not in (None, "free", "blocked"):
            raise MissionError(f"unknown must be free or blocked, got {self.unknown!r}")
        if self.save_map is not None and self.map_source != "sensed":
            raise MissionError("--save-map saves the sensed map: give --explore or --sensed")
        if self.beams is None:
            object.__setattr__(self, "beams", EXPLORE_BEAMS if self.explore else 8)
        if isinstance(self.beams, bool) or not isinstance(self.beams, int) or self.beams < 1:
            raise MissionError(f"beams must be a whole number >= 1, got {self.beams!r}")
        for name in ("range_max", "coverage_every_s", "explore_timeout_s"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0):
                raise MissionError(f"{name} must be a positive number, got {value}")
        if not (math.isfinite(self.sensor_noise) and self.sensor_noise >= 0):
            raise MissionError(f"sensor noise must be >= 0 m, got {self.sensor_noise}")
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
class TimedPath:
    """A plan as the planner published it.

    Attributes:
        sim_time_s: simulated seconds from the mission's start.
        points: [[x, y], ...] in metres.
    """

    sim_time_s: float
    points: list[list[float]]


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
        sent_s: simulated time the goal was sent, seconds from the mission's start.
        paths: every plan published for this goal, in order, each with its simulated time.
        navigator: a Bug navigator's account (None with the planner): ``algorithm``,
            ``outcome`` ("reached", "unreachable", "no progress"), ``hit_points`` and
            ``leave_points`` ([[x, y], ...] metres).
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
    sent_s: float = 0.0
    paths: list[TimedPath] = field(default_factory=list)
    navigator: dict[str, Any] | None = None


@dataclass(frozen=True)
class MappingReport:
    """How the map built in flight (``map_source`` "sensed") went.

    Attributes:
        coverage: the fraction (0..1) of the true map's free cells reachable from the start
            that the sensed map knows, at the end.
        coverage_over_time: ``[simulated seconds, coverage]`` samples during the flight.
        accuracy: the fraction (0..1) of the cells known in the sensed map that agree with
            the true map (occupied or free).
        explored: whether the mission explored (flew to frontiers).
        frontier_goals: how many frontier goals were flown; ``frontier_goals_missed`` of them
            were not reached.
        frontiers_left: reachable frontier cells at the end (0: the exploration is complete).
        saved_map: the sensed map's YAML, when saved.
    """

    coverage: float
    coverage_over_time: list[list[float]]
    accuracy: float
    explored: bool
    frontier_goals: int
    frontier_goals_missed: int
    frontiers_left: int
    saved_map: str | None


@dataclass(frozen=True)
class MissionReport:
    """The outcome of a mission; ``collisions`` and ``cage_violations`` over the whole flight.

    ``track`` is the flight as (t, x, y, z) samples (simulated seconds, metres) every
    :data:`~dronenav.nodes.mission_observer.TRACK_PERIOD_S`; ``collision_points`` where the drone
    was when each collision began and ``refused_points`` each position request state_safety
    refused, in the same form. ``safe_distance`` is the planner's, in cells.
    """

    map_file: str
    goals: list[GoalReport]
    collisions: int
    cage_violations: int
    refused_requests: int
    sim_time_s: float
    wall_time_s: float
    safe_distance: int = 1
    track: list[tuple[float, float, float, float]] = field(default_factory=list)
    collision_points: list[tuple[float, float, float, float]] = field(default_factory=list)
    refused_points: list[tuple[float, float, float, float]] = field(default_factory=list)
    mapping: MappingReport | None = None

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
            if goal["navigator"] is None:
                del goal["navigator"]  # the planner's report is as it always was
        for key in ("track", "collision_points", "refused_points"):
            doc[key] = [[round(v, 3) for v in sample] for sample in doc[key]]
        if doc["mapping"] is None:
            del doc["mapping"]  # a map file's report is as it always was
        else:
            doc.update(doc.pop("mapping"))
        doc["success"] = self.success
        return doc


@dataclass(frozen=True)
class MissionProgress:
    """Where a mission is, for a progress line.

    Attributes:
        goal: which goal is flown, from 1.
        goals: how many goals the mission has.
        sim_time_s: simulated seconds since the mission started.
        goal_time_s: simulated seconds since this goal was sent.
        timeout_s: simulated seconds this goal is allowed.
        planner: the planner's state in words (``planning``, ``following waypoint 2 of 4``...).
    """

    goal: int
    goals: int
    sim_time_s: float
    goal_time_s: float
    timeout_s: float
    planner: str


#: Simulated seconds between two progress reports (a report costs a callback, not a frame).
PROGRESS_PERIOD_S = 0.25


def planner_words(status: Mapping[str, Any] | None) -> str:
    """The planner's status (its ``/uav/planner/status`` JSON) as a few words, as the page
    says them (``waypoint`` counts from 0 there, from 1 here); ``None``: nothing heard yet."""
    if status is None:
        return "goal sent"
    state = str(status.get("state", "?"))
    if state == "following":
        return f"following waypoint {int(status.get('waypoint', 0)) + 1} of {status.get('waypoints', '?')}"
    if state in ("waiting", "planning"):
        return str(status.get("reason") or state)
    return state


class _Commander:
    """The mission's own node: sends goals and listens to the planner's status and path."""

    def __init__(self, graph: LocalGraph) -> None:
        self.node = Node("mission", graph)
        self.goal_pub = self.node.create_publisher("/uav/input/goal", Vector3)
        self.statuses: list[dict[str, Any]] = []
        self.path: list[list[float]] = []
        self.paths: list[TimedPath] = []
        self.node.create_subscription("/uav/planner/status", String, self._on_status)
        self.node.create_subscription("/uav/path", Path, self._on_path)
        self.map: OccupancyGrid | None = None
        self.node.create_subscription("/map", OccupancyGrid, self._on_map, queue_size=1)

    def _on_map(self, msg: OccupancyGrid) -> None:
        self.map = msg

    def _on_status(self, msg: String) -> None:
        self.statuses.append(json.loads(msg.data))

    def _on_path(self, msg: Path) -> None:
        # The planner withdraws its path (an empty one) once the goal is reached or given up:
        # the report keeps the last plan.
        if msg.poses:
            self.path = [[p.pose.position.x, p.pose.position.y] for p in msg.poses]
            self.paths.append(TimedPath(self.node.now(), self.path))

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


def run_mission(
    config: MissionConfig, progress: Callable[[MissionProgress], None] | None = None
) -> MissionReport:
    """Fly ``config``'s goals in simulated time and report each one (see the module).

    ``progress``, when given, is called every :data:`PROGRESS_PERIOD_S` simulated seconds
    while a goal is flown, and once when each goal is sent.
    """
    began = time.perf_counter()
    params = {
        **config.params,
        **_observer_params(config.params),
        "/path_planner/simplify": config.simplify,
    }
    sensed = config.map_source == "sensed"
    args = {} if config.unknown is None else {"unknown": config.unknown}
    if config.navigator != "planner":
        args["navigator"] = config.navigator
    if sensed or config.navigator != "planner":
        args.update(
            beams=str(config.beams),
            range_max=repr(float(config.range_max)),
            sensor_noise=repr(float(config.sensor_noise)),
        )
    plan = fly_plan(
        config.map_file,
        config.safe_distance,
        config.planner,
        map_source=config.map_source,
        extra_args=args,
    )
    mapping: MappingReport | None = None
    extra = []
    if config.record is not None:
        record, started = config.record, time.time()
        extra.append(lambda t: Recorder(t, record, time_offset=started))
    with Stack(plan, _MISSION_STACK, params=params, extra_nodes=extra).start() as stack:
        graph = stack.graph
        # Latched /map and /map_metadata reach the observer although it joins after map_server.
        # On a sensed map the observer judges clearance against the world, not the map.
        observer = MissionObserver(graph, remaps={"/map": "/world"} if sensed else None)
        commander = _Commander(graph)
        reports: list[GoalReport] = []
        survey = _Survey(config, commander, observer, graph) if sensed else None
        try:
            graph.spin(config.settle_s)
            if survey is not None:
                survey.begin()
            for index, goal in enumerate(config.goals, 1):
                tell = None
                if progress is not None:
                    tell = _progress_teller(progress, index, len(config.goals), config.timeout_s)
                reports.append(_fly_goal(graph, commander, observer, goal, config.timeout_s, tell))
            if survey is not None and config.explore:
                survey.explore()
            if survey is not None:
                mapping = survey.finish()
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
        safe_distance=config.safe_distance,
        track=list(snapshot.track),
        collision_points=list(snapshot.collision_points),
        refused_points=list(snapshot.refused_points),
        mapping=mapping,
    )


def _progress_teller(
    progress: Callable[[MissionProgress], None], index: int, goals: int, timeout_s: float
) -> Callable[[float, float, Mapping[str, Any] | None], None]:
    """A function (now, sent, status) that calls ``progress`` at most every period."""
    last = -math.inf

    def tell(now: float, sent: float, status: Mapping[str, Any] | None) -> None:
        nonlocal last
        if now - last < PROGRESS_PERIOD_S:
            return
        last = now
        progress(MissionProgress(index, goals, now, now - sent, timeout_s, planner_words(status)))

    return tell


class _Survey:
    """The sensed map's side of a mission: coverage samples, frontier goals, the saved map."""

    def __init__(
        self,
        config: MissionConfig,
        commander: _Commander,
        observer: MissionObserver,
        graph: LocalGraph,
    ) -> None:
        self.config = config
        self.commander = commander
        self.observer = observer
        self.graph = graph
        self.truth_grid = load_map(config.map_file)
        self.truth = np.asarray(grid_to_array(self.truth_grid))
        self.reachable = np.zeros(self.truth.shape, dtype=np.bool_)
        self.coverage: list[list[float]] = []
        self.frontier_goals = 0
        self.missed = 0
        self.frontiers_left = 0

    def begin(self) -> None:
        """Fix the true map's reachable free cells (from where the drone starts) and start
        sampling the coverage."""
        here = self._cell()
        if here is not None:
            self.reachable = drone_reachable(self.truth, here, self.config.safe_distance)
        self._sample()
        self.commander.node.create_timer(self.config.coverage_every_s, self._sample)

    def _sensed(self) -> npt.NDArray[np.int8] | None:
        grid = self.commander.map
        if grid is None or (grid.info.height, grid.info.width) != self.truth.shape:
            return None
        return np.asarray(grid_to_array(grid))

    def _sample(self) -> None:
        sensed = self._sensed()
        value = 0.0 if sensed is None else map_coverage(sensed, self.reachable)
        self.coverage.append([round(self.graph.now(), 3), round(value, 4)])

    def _cell(self) -> tuple[int, int] | None:
        """The (row, col) of the drone's cell, or None before a pose or off the map."""
        position = self.observer.snapshot().position
        if position is None:
            return None
        col, row = world_to_cell(self.truth_grid, position[0], position[1], check=False)
        rows, cols = self.truth.shape
        return (row, col) if 0 <= row < rows and 0 <= col < cols else None

    def _frontiers(self, missed: list[tuple[float, float]]) -> npt.NDArray[np.intp]:
        sensed, here = self._sensed(), self._cell()
        if sensed is None or here is None:
            return np.zeros((0, 2), dtype=np.intp)
        cells = frontier_cells(sensed, here, self.config.safe_distance)
        if missed and len(cells):
            res = float(self.truth_grid.info.resolution)
            xy = cells_xy(self.truth_grid, cells)
            keep = np.ones(len(cells), dtype=np.bool_)
            for mx, my in missed:
                keep &= np.hypot(xy[:, 0] - mx, xy[:, 1] - my) > 2 * res
            cells = cells[keep]
        return cells

    def explore(self) -> None:
        """Fly to the nearest reachable frontier, again and again, until none is left (a
        frontier whose goal was missed is not tried again) or the time is up."""
        missed: list[tuple[float, float]] = []
        ends = self.graph.now() + self.config.explore_timeout_s
        while self.graph.now() < ends:
            self.graph.spin(self.config.settle_s)  # the latest scans are in the map
            cells = self._frontiers(missed)
            position = self.observer.snapshot().position
            if len(cells) == 0 or position is None:
                break
            xy = cells_xy(self.truth_grid, cells)
            distance = np.hypot(xy[:, 0] - position[0], xy[:, 1] - position[1])
            far = distance >= _FRONTIER_NEAR_M
            pick = int(np.argmin(np.where(far, distance, np.inf) if far.any() else distance))
            goal = (float(xy[pick, 0]), float(xy[pick, 1]), DEFAULT_ALTITUDE)
            leg_time = min(self.config.timeout_s, max(ends - self.graph.now(), 1e-3))
            report = _fly_goal(self.graph, self.commander, self.observer, goal, leg_time)
            self.frontier_goals += 1
            if not report.reached:
                self.missed += 1
                missed.append(goal[:2])
        self.frontiers_left = len(self._frontiers([]))

    def finish(self) -> MappingReport:
        """The mapping report; saves the map when asked."""
        self._sample()
        sensed = self._sensed()
        accuracy = 0.0 if sensed is None else map_accuracy(sensed, self.truth)
        if sensed is not None and not self.config.explore:
            here = self._cell()
            self.frontiers_left = 0 if here is None else len(frontier_cells(sensed, here))
        saved = None
        if self.config.save_map is not None:
            grid = self.commander.map
            if grid is None:
                raise MissionError("no sensed map to save: slam_mapping published none")
            stem = self.config.save_map
            stem = stem[: -len(".yaml")] if stem.endswith(".yaml") else stem
            yaml_path, _ = save_map(grid, stem, "trinary", "pgm", overwrite=True)
            saved = str(yaml_path)
        return MappingReport(
            coverage=self.coverage[-1][1],
            coverage_over_time=self.coverage,
            accuracy=round(accuracy, 4),
            explored=self.config.explore,
            frontier_goals=self.frontier_goals,
            frontier_goals_missed=self.missed,
            frontiers_left=self.frontiers_left,
            saved_map=saved,
        )


def drone_reachable(
    truth: npt.NDArray[np.int8], start: tuple[int, int], safe_distance: int
) -> npt.NDArray[np.bool_]:
    """The true map's free cells the drone from cell ``start`` can fly to or beside: those it
    reaches keeping ``safe_distance`` cells from obstacles, and the free cells within
    ``safe_distance`` of them (which its sensor sees on the way)."""
    core = reachable_free(truth, start, safe_distance)
    if safe_distance > 0 and core.any():
        from scipy import ndimage  # scipy.ndimage takes ~0.3 s to import: only where it is used

        eight = np.ones((3, 3), dtype=np.bool_)
        core = ndimage.binary_dilation(core, eight, iterations=safe_distance)
    return np.asarray(core & (truth >= 0) & (truth < DEFAULT_OCCUPIED_THRESHOLD))


def cells_xy(grid: OccupancyGrid, cells: npt.NDArray[np.intp]) -> npt.NDArray[np.float64]:
    """World (x, y) in metres of the centres of ``(row, col)`` cells."""
    return cells_to_world(grid, cells[:, ::-1])


def _fly_goal(
    graph: LocalGraph,
    commander: _Commander,
    observer: MissionObserver,
    goal: tuple[float, float, float],
    timeout_s: float,
    tell: Callable[[float, float, Mapping[str, Any] | None], None] | None = None,
) -> GoalReport:
    graph.spin_until_idle()  # what the previous goal left queued is not this goal's news
    plans_before = commander.plans()
    commander.statuses.clear()
    commander.path = []
    commander.paths = []
    observer.start_leg()
    sent = graph.now()
    commander.goal_pub.publish(Vector3(x=goal[0], y=goal[1], z=goal[2]))
    if tell is None:
        graph.spin(timeout_s, until=lambda: commander.outcome() is not None)
    else:

        def done() -> bool:
            now = graph.now()
            tell(now, sent, commander.statuses[-1] if commander.statuses else None)
            return commander.outcome() is not None

        done()
        graph.spin(timeout_s, until=done)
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
        sent_s=sent,
        paths=commander.paths,
        navigator=_navigator_account(
            outcome or (commander.statuses[-1] if commander.statuses else None), reached
        ),
    )


def _navigator_account(outcome: dict[str, Any] | None, reached: bool) -> dict[str, Any] | None:
    """A Bug navigator's hit and leave points from its last status (None: the planner)."""
    if outcome is None or "navigator" not in outcome:
        return None
    return {
        "algorithm": outcome["navigator"],
        "outcome": "reached" if reached else outcome.get("outcome") or "not reached",
        "hit_points": outcome.get("hit_points", []),
        "leave_points": outcome.get("leave_points", []),
    }
