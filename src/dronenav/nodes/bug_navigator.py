"""bug_navigator: flies to a goal with a Bug algorithm, from the range sensor alone (no map).

``fly.launch navigator:=bug0|bug1|bug2|tangent`` runs it in place of path_planner.

Subscribes ``/uav/sensors/scan`` (sensor_msgs/LaserScan), ``/uav/sensors/gps``,
``/uav/input/goal`` (geometry_msgs/Vector3, metres) and ``/map_metadata``, of which it reads
only the map's bounds: state_safety's virtual cage, which the navigator sees as a wall
(:func:`~dronenav.planning.bugs.fence_ranges`) and follows like an obstacle, so that it never
asks for a setpoint the cage refuses. On every scan it asks the navigator
(:class:`dronenav.planning.bugs.BugNavigator`) for the next setpoint, ``~step`` metres ahead,
and publishes it on ``/uav/input/position_request`` at the goal's altitude (through
state_safety, so the virtual cage still holds). Publishes:

* ``/uav/planner/status`` (std_msgs/String, latched): path_planner's JSON (``state`` idle,
  following, reached or failed with a ``reason``; ``goal``), plus ``navigator`` (the
  algorithm), ``mode`` ("motion-to-goal" or "boundary-following"), ``hit_points`` and
  ``leave_points`` ([[x, y], ...] metres), and ``outcome`` ("unreachable" when Bug 1, Bug 2
  or Tangent Bug went round the obstacle without a way on, "no progress" when the navigator
  loops). Sent when the mode, the hit or leave points or the outcome change.
* ``/uav/path`` (nav_msgs/Path, latched): the track flown toward the goal, a pose every
  ``~track_spacing`` metres.

A scan whose ranges disagree with its angles is logged (once) and skipped.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from dronenav.msgs import LaserScan, MapMetaData, Path, PoseStamped, String, Vector3
from dronenav.nodes._common import StackNode, vector_problem
from dronenav.nodes.state_safety import map_bounds
from dronenav.planning.bugs import BugNavigator, BugParams, fence_ranges

#: BugParams' defaults (frozen), which the node's parameters start from.
_NAVIGATOR = BugParams()


@dataclass(frozen=True)
class BugNavigatorParams:
    """Parameters of bug_navigator (private, ``~name``).

    Attributes:
        algorithm: bug0, bug1, bug2 or tangent.
        follow_distance: the distance kept from the boundary while following it, metres.
        step: how far ahead of the drone each setpoint lies, metres.
        goal_tolerance: the goal is reached within this distance, metres.
        point_tolerance: back at a hit point, at Bug 1's leave point, on Bug 2's m-line
            within this distance, metres.
        max_travel: metres flown for one goal before it is given up as no progress.
        track_spacing: metres between the poses of the track on ``/uav/path``.
    """

    # the navigator's own defaults and checks are BugParams' (one source)
    algorithm: str = _NAVIGATOR.algorithm
    follow_distance: float = _NAVIGATOR.follow_distance
    step: float = _NAVIGATOR.step
    goal_tolerance: float = _NAVIGATOR.goal_tolerance
    point_tolerance: float = _NAVIGATOR.point_tolerance
    max_travel: float = _NAVIGATOR.max_travel
    track_spacing: float = 0.5

    def __post_init__(self) -> None:
        if not (math.isfinite(self.track_spacing) and self.track_spacing > 0):
            raise ValueError(f"track_spacing must be positive metres, got {self.track_spacing}")
        self.bug_params(10.0)  # the navigator's own checks, once

    def bug_params(self, sensor_range: float) -> BugParams:
        return BugParams(
            algorithm=self.algorithm,
            follow_distance=self.follow_distance,
            step=self.step,
            goal_tolerance=self.goal_tolerance,
            point_tolerance=self.point_tolerance,
            sensor_range=sensor_range,
            max_travel=self.max_travel,
        )


class BugNavigatorNode(StackNode):
    """The Bug navigator (see the module docstring)."""

    DEFAULT_NAME = "bug_navigator"

    def setup(self, args: tuple[str, ...]) -> None:
        self.reject_args(args)
        self.params = self.load_params(BugNavigatorParams)
        self.position: tuple[float, float, float] | None = None
        self.yaw = 0.0
        self.goal: tuple[float, float, float] | None = None
        self.navigator: BugNavigator | None = None
        self.state = "idle"
        self.reason = ""
        self.track: list[tuple[float, float]] = []
        self._said: tuple[Any, ...] = ()
        self.request = self.create_publisher("/uav/input/position_request", Vector3, queue_size=10)
        self.status_pub = self.create_publisher(
            "/uav/planner/status", String, latch=True, queue_size=10
        )
        self.path_pub = self.create_publisher("/uav/path", Path, latch=True, queue_size=1)
        self.create_subscription("/uav/sensors/gps", PoseStamped, self._on_gps, queue_size=1)
        self.create_subscription("/uav/input/goal", Vector3, self._on_goal, queue_size=10)
        self.create_subscription("/uav/sensors/scan", LaserScan, self._on_scan, queue_size=1)
        self.create_subscription("/map_metadata", MapMetaData, self._on_map, queue_size=1)
        self.bounds: tuple[float, float, float, float] | None = None
        self._publish_status()

    # --- status --------------------------------------------------------------------------------

    def _publish_status(self) -> None:
        nav = self.navigator
        hits = [[round(x, 3), round(y, 3)] for x, y in nav.hit_points] if nav else []
        leaves = [[round(x, 3), round(y, 3)] for x, y in nav.leave_points] if nav else []
        doc: dict[str, Any] = {
            "state": self.state,
            "goal": list(self.goal) if self.goal is not None else None,
            "reason": self.reason,
            "waypoint": 0,
            "waypoints": 0,
            "plans": 0,
            "stop": None,
            "navigator": self.params.algorithm,
            "mode": nav.mode if nav is not None else "",
            "hit_points": hits,
            "leave_points": leaves,
            "outcome": nav.outcome if nav is not None else "",
        }
        said = (self.state, doc["mode"], len(hits), len(leaves))
        if said != self._said or self.state in ("reached", "failed"):
            self._said = said
            self.status_pub.publish(String(data=json.dumps(doc)))

    def _publish_track(self) -> None:
        z = self.goal[2] if self.goal is not None else 0.0
        path = Path(header=self.header("map"))
        for x, y in self.track:
            pose = PoseStamped(header=self.header("map"))
            pose.pose.position.x, pose.pose.position.y, pose.pose.position.z = x, y, z
            path.poses.append(pose)
        self.path_pub.publish(path)

    # --- inputs --------------------------------------------------------------------------------

    def _on_gps(self, msg: PoseStamped) -> None:
        position = self.pose_position(msg, "/uav/sensors/gps")
        if position is None:
            return
        self.position = position
        yaw = msg.pose.orientation.yaw()
        self.yaw = yaw if math.isfinite(yaw) else 0.0

    def _on_map(self, info: MapMetaData) -> None:
        # Only the map's bounds: state_safety's cage when none is set. The cells stay unread.
        bounds = map_bounds(info)
        if bounds is None:
            self.log.error("ignoring /map_metadata: no positive size or resolution, or bad origin")
            return
        self.bounds = bounds

    def _on_goal(self, msg: Vector3) -> None:
        problem = vector_problem(msg)
        if problem is not None:
            self.log.error(f"ignoring goal on /uav/input/goal: {problem}")
            return
        self.goal = (float(msg.x), float(msg.y), float(msg.z))
        self.navigator = None  # made from where the drone is at the first scan
        self.track = []
        self.state, self.reason = "following", ""
        self.log.info(
            f"{self.params.algorithm}: goal ({msg.x:g}, {msg.y:g}, {msg.z:g}) from the range "
            "sensor alone"
        )
        self._publish_status()

    def _on_scan(self, scan: LaserScan) -> None:
        if self.goal is None or self.position is None or self.state != "following":
            return
        ranges = np.asarray(scan.ranges, dtype=np.float64)
        n = ranges.size
        step = scan.angle_increment
        span = (scan.angle_max - scan.angle_min) / step if step else 0.0
        # non-finite angles span no whole number of beams: refused below with the rest
        spanned = round(span) + 1 if math.isfinite(span) and abs(span) < 1e9 else -1
        if n == 0 or spanned != n or not math.isfinite(scan.range_max) or scan.range_max <= 0:
            self.warn_once(
                "scan",
                f"ignoring a scan on /uav/sensors/scan: {n} ranges for angles "
                f"{scan.angle_min:g} .. {scan.angle_max:g} by {scan.angle_increment:g} rad "
                f"({spanned} beams), range_max {scan.range_max:g}",
            )
            return
        # A NaN or negative reading, or one beyond the sensor's limits, is no return.
        usable = np.isfinite(ranges) & (ranges >= scan.range_min) & (ranges <= scan.range_max)
        ranges = np.where(usable, ranges, np.inf)
        x, y, _ = self.position
        if self.navigator is None:
            self.navigator = BugNavigator(
                self.params.bug_params(float(scan.range_max)), (x, y), self.goal[:2]
            )
        angles = self.yaw + scan.angle_min + scan.angle_increment * np.arange(n)
        if self.bounds is not None:
            fence = fence_ranges((x, y), angles, self.bounds, float(scan.range_max))
            ranges = np.minimum(ranges, fence)
        decision = self.navigator.step((x, y), angles, ranges)
        if not self.track or math.dist(self.track[-1], (x, y)) >= self.params.track_spacing:
            self.track.append((x, y))
            self._publish_track()
        z = self.goal[2]
        if decision.setpoint is None:
            if decision.outcome == "reached":
                self.state, self.reason = "reached", ""
                self.request.publish(Vector3(x=self.goal[0], y=self.goal[1], z=z))
                self.log.info(f"{self.params.algorithm}: reached the goal")
            else:
                self.state = "failed"
                self.reason = f"{decision.outcome}: {decision.reason}"
                self.request.publish(Vector3(x=x, y=y, z=z))
                self.log.error(f"{self.params.algorithm}: {self.reason}; holding position")
            self._publish_status()
            return
        self.request.publish(Vector3(x=decision.setpoint[0], y=decision.setpoint[1], z=z))
        self._publish_status()
