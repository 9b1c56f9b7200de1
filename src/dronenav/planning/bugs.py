"""The Bug algorithms: navigators that see only a range sensor's readings, with no map.

Bug 0, Bug 1, Bug 2 and Tangent Bug (Lumelsky and Stepanov; Kamon, Rivlin and Rimon) as one
:class:`BugNavigator`: each :meth:`BugNavigator.step` takes the drone's position and one scan
(beam directions in the world frame and their ranges, metres) and returns the next setpoint, a
short ``step`` ahead, and the navigator's mode. The navigator is deterministic and does no I/O:
the same positions and scans give the same setpoints, hit points and leave points.

Two behaviours make up every algorithm:

* **motion to goal**: straight toward the goal while the corridor ahead (as wide as the
  boundary distance) is clear. Tangent Bug instead reads the scan's discontinuities (the
  endpoints of the local tangent graph): it heads for the goal while the scan shows the way to
  it free, else for the endpoint ``O`` nearer the goal than the drone that minimises the
  heuristic distance ``d(x, O) + d(O, goal)``, and starts following the boundary when that
  distance starts to grow (or no endpoint is nearer the goal);
* **boundary following**: along the obstacle at ``follow_distance`` metres, steered by the
  nearest reading: the tangent to it, plus a pull toward (or push away from) the obstacle in
  proportion to the distance error.

The side the obstacle is followed on (the turning rule, :func:`turning_side`): Bug 0 and Bug 1
always keep it on the right (a left turn at the hit point). Bug 2 takes the shorter way round
as the scan shows it at the hit point: the visible boundary of the blocking obstacle is walked
from the goal's direction to its two ends (where the scan jumps or stops), and the drone turns
toward the end with the smaller ``d(x, O) + d(O, goal)``; left on a tie or when the obstacle
closes all round within the sensor's range. Tangent Bug keeps going the way it was heading: the
side of the endpoint it was flying for, or the rule above when it was flying for the goal.

They differ in when boundary following ends (the leave point):

* Bug 0: as soon as the way toward the goal is clear. A hit point met twice is "no progress".
* Bug 1: after a full circumnavigation (back at the hit point), at the boundary point that was
  closest to the goal, reached again along the shorter way round. When that point is no
  better than the hit point, or the goal is blocked from it, the goal is unreachable.
* Bug 2: on the m-line (start to goal) at a point closer to the goal than the hit point, with
  the way toward the goal clear. Back at the hit point without one: unreachable.
* Tangent Bug: keeps ``d_followed``, the least distance to the goal of the followed obstacle's
  boundary seen since following began, and ``d_reach``, the least distance to the goal of the
  free space the scan shows within reach (points along the beams whose disc of radius
  ``follow_distance`` the scan shows free, :func:`reach_distance`). It leaves when
  ``d_reach < d_followed`` (by a quarter follow distance): it flies
  straight to that nearest free point (until it is nearer the goal than ``d_followed``), then
  resumes motion to goal. Back where it first came to the boundary (the loop closed):
  unreachable.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import numpy.typing as npt

__all__ = [
    "BUG_ALGORITHMS",
    "BugNavigator",
    "BugParams",
    "BugStep",
    "TangentEndpoint",
    "fence_ranges",
    "reach_distance",
    "tangent_endpoints",
    "turning_side",
]

FloatArray = npt.NDArray[np.float64]
Point = tuple[float, float]

#: The navigators' names, as ``navigator:=`` takes them.
BUG_ALGORITHMS = ("bug0", "bug1", "bug2", "tangent")

_LABELS = {"bug0": "Bug 0", "bug1": "Bug 1", "bug2": "Bug 2", "tangent": "Tangent Bug"}

MOTION_TO_GOAL = "motion-to-goal"
BOUNDARY_FOLLOWING = "boundary-following"


@dataclass(frozen=True)
class BugParams:
    """How a Bug navigator moves.

    Attributes:
        algorithm: one of :data:`BUG_ALGORITHMS`.
        follow_distance: the distance kept from the boundary while following it, metres;
            also the width of the corridor that must be clear for motion to goal.
        step: how far ahead of the drone each setpoint lies, metres.
        goal_tolerance: the goal is reached within this distance, metres.
        point_tolerance: the drone is back at a hit point (or at Bug 1's leave point, or on
            Bug 2's m-line) within this distance, metres.
        sensor_range: how far the range sensor sees, metres (Tangent Bug counts what lies
            beyond it as unseen, not as free: its range function ends there).
        max_travel: metres the navigator may fly for one goal before it reports no progress.
    """

    algorithm: str = "bug1"
    follow_distance: float = 1.0
    step: float = 0.8
    goal_tolerance: float = 0.5
    point_tolerance: float = 0.6
    sensor_range: float = 10.0
    max_travel: float = 500.0

    def __post_init__(self) -> None:
        if self.algorithm not in BUG_ALGORITHMS:
            raise ValueError(
                f"algorithm must be one of {', '.join(BUG_ALGORITHMS)}, got {self.algorithm!r}"
            )
        for name in (
            "follow_distance",
            "step",
            "goal_tolerance",
            "point_tolerance",
            "sensor_range",
            "max_travel",
        ):
            value = getattr(self, name)
            if not (isinstance(value, int | float) and math.isfinite(value) and value > 0):
                raise ValueError(f"{name} must be a positive number of metres, got {value!r}")


@dataclass(frozen=True)
class BugStep:
    """One decision of the navigator.

    Attributes:
        setpoint: where to fly next (x, y) in metres, or None once the goal is done.
        mode: "motion-to-goal" or "boundary-following".
        outcome: "" while flying; "reached", "unreachable" or "no progress" at the end.
        reason: a sentence for an outcome other than "reached".
    """

    setpoint: Point | None
    mode: str
    outcome: str = ""
    reason: str = ""


@dataclass(frozen=True)
class TangentEndpoint:
    """An endpoint of the local tangent graph: where the range function is discontinuous.

    Attributes:
        edge: the reading next to the jump, the obstacle's visible edge (x, y), metres.
        aim: the edge moved ``clearance`` metres across the beam to its open side: the point
            motion to goal flies for, so as to pass the edge, not touch it.
        side: +1 when the open side is counter-clockwise of the edge (passing it keeps the
            obstacle on the right), -1 when clockwise.
        heuristic: ``d(x, aim) + d(aim, goal)``, metres.
    """

    edge: Point
    aim: Point
    side: float
    heuristic: float


@dataclass
class _Encounter:
    """One obstacle being followed: where it was hit and what was seen along it."""

    hit: Point
    side: float = 1.0  # +1: the obstacle on the right; -1: on the left
    travelled: float = 0.0  # metres along the boundary since the hit point
    left_hit: bool = False  # has the drone been away from the hit point yet
    loop: Point | None = None  # where the drone first came within reach of the boundary
    loop_at: float = 0.0  # metres along the boundary there
    closest: Point = (0.0, 0.0)  # Bug 1: the boundary point closest to the goal
    closest_at: float = 0.0  # Bug 1: metres along the boundary to it
    closest_distance: float = math.inf
    circled: float | None = None  # Bug 1: the boundary's length once circumnavigated
    returning: bool = False  # Bug 1: on the way back to the closest point
    followed_min: float = math.inf  # Tangent Bug: d_followed, metres


@dataclass
class BugNavigator:
    """A Bug algorithm flying from ``start`` to ``goal`` (see the module)."""

    params: BugParams
    start: Point
    goal: Point
    mode: str = MOTION_TO_GOAL
    hit_points: list[Point] = field(default_factory=list)
    leave_points: list[Point] = field(default_factory=list)
    travelled: float = 0.0
    _last: Point | None = None
    _encounter: _Encounter | None = None
    _outcome: str = ""
    _reason: str = ""
    _heuristic: float = math.inf  # Tangent Bug: the least heuristic distance in motion to goal
    _tangent_side: float = 0.0  # Tangent Bug: the side of the endpoint flown for (0: the goal)
    _aim: Point | None = None  # Tangent Bug: the point last flown for in motion to goal
    _rising: float = 0.0  # Tangent Bug: metres flown with the heuristic above its minimum
    _at: Point | None = None  # Tangent Bug: the position at the last motion-to-goal step
    _transit: tuple[Point, float] | None = None  # Tangent Bug: (d_reach's point, d_followed)
    _heading: Point | None = None  # the boundary's direction at the last following step
    _followed: Point | None = None  # the nearest reading followed at the last following step

    @property
    def outcome(self) -> str:
        """ "" while flying; "reached", "unreachable" or "no progress" once done."""
        return self._outcome

    # --- the decision --------------------------------------------------------------------------

    def step(self, position: Point, angles: npt.ArrayLike, ranges: npt.ArrayLike) -> BugStep:
        """The next setpoint from ``position`` (x, y metres) and a scan: beam directions in
        the world frame (radians) and their ranges (metres; ``inf`` or NaN: no return)."""
        if self._outcome:
            return BugStep(None, self.mode, self._outcome, self._reason)
        x, y = float(position[0]), float(position[1])
        if self._last is not None:
            moved = math.hypot(x - self._last[0], y - self._last[1])
            self.travelled += moved
            if self._encounter is not None:
                self._encounter.travelled += moved
        self._last = (x, y)
        if math.hypot(self.goal[0] - x, self.goal[1] - y) <= self.params.goal_tolerance:
            return self._finish("reached", "")
        if self.travelled > self.params.max_travel:
            return self._finish(
                "no progress", f"flew {self.travelled:.0f} m without reaching the goal"
            )
        theta = np.asarray(angles, dtype=np.float64).ravel()
        r = np.asarray(ranges, dtype=np.float64).ravel()
        seen = np.isfinite(r) & (r > 0)
        points = np.stack([x + r[seen] * np.cos(theta[seen]), y + r[seen] * np.sin(theta[seen])])
        here = (x, y)
        if self.mode == MOTION_TO_GOAL:
            return self._motion_to_goal(here, points, theta, r)
        return self._follow(here, points, theta, r)

    def _finish(self, outcome: str, reason: str) -> BugStep:
        self._outcome, self._reason = outcome, reason
        return BugStep(None, self.mode, outcome, reason)

    # --- motion to goal ------------------------------------------------------------------------

    def _motion_to_goal(
        self, here: Point, points: FloatArray, theta: FloatArray, r: FloatArray
    ) -> BugStep:
        p = self.params
        if p.algorithm == "tangent":
            return self._tangent_motion(here, points, theta, r)
        gx, gy = self.goal[0] - here[0], self.goal[1] - here[1]
        distance = math.hypot(gx, gy)
        if not _clear(here, (gx / distance, gy / distance), distance, points, p.follow_distance):
            side = 1.0  # Bug 0 and Bug 1 keep left
            if p.algorithm == "bug2":
                side = turning_side(here, theta, r, self.goal, p.follow_distance)
            return self._hit(here, points, side)
        return BugStep(self._toward(here, self.goal, points), MOTION_TO_GOAL)

    def _tangent_motion(
        self, here: Point, points: FloatArray, theta: FloatArray, r: FloatArray
    ) -> BugStep:
        """Tangent Bug's motion to goal (see the module)."""
        p = self.params
        if self._transit is not None:
            # Just off a boundary: straight for the free point that was nearer the goal than
            # the boundary, until the drone is itself nearer than the boundary was.
            point, followed = self._transit
            if math.dist(here, self.goal) < followed or math.dist(here, point) <= p.point_tolerance:
                self._transit = None
            else:
                return BugStep(self._toward(here, point, points), MOTION_TO_GOAL)
        # As the beams sweep an obstacle's edge the endpoint moves by up to a beam's spacing:
        # a difference within that is the scan's grain, not a better endpoint or a minimum
        # of the heuristic passed.
        grain = 0.5 * p.follow_distance + _spacing(theta) * p.sensor_range
        target, heuristic, side = _tangent_subgoal(
            here, theta, r, self.goal, p.follow_distance, p.sensor_range, self._aim, grain
        )
        toward = _unit(here, target)
        blocked = toward is not None and _in_the_way(here, toward, points, p.follow_distance)
        if heuristic > self._heuristic + grain and self._at is not None:
            # metres flown since the last scan while the heuristic stood above its minimum:
            # counted, not reset when it dips back (an endpoint at the sensor's range edge
            # comes and goes as the drone moves to and fro)
            self._rising += math.dist(here, self._at)
        self._at = here
        if self._rising > p.follow_distance or blocked or not math.isfinite(heuristic):
            follow = self._tangent_side
            if follow == 0.0:  # it was flying for the goal: the blocking obstacle decides
                follow = turning_side(here, theta, r, self.goal, p.follow_distance)
            return self._hit(here, points, follow, theta, r)
        self._heuristic = min(self._heuristic, heuristic)
        self._tangent_side, self._aim = side, target
        return BugStep(self._toward(here, target, points), MOTION_TO_GOAL)

    def _toward(self, here: Point, target: Point, points: FloatArray) -> Point:
        """A setpoint ``step`` toward ``target``, pushed away from a reading nearer than
        half the boundary distance (never into an obstacle's corner)."""
        p = self.params
        dx, dy = target[0] - here[0], target[1] - here[1]
        norm = math.hypot(dx, dy)
        if norm < 1e-9:
            return target
        ux, uy = dx / norm, dy / norm
        if points.shape[1]:
            rel = points - np.array([[here[0]], [here[1]]])
            dist = np.hypot(rel[0], rel[1])
            k = int(np.argmin(dist))
            near = float(dist[k])
            if near < 0.5 * p.follow_distance:
                push = (0.5 * p.follow_distance - near) / (0.5 * p.follow_distance)
                ux -= 2.0 * push * rel[0, k] / near
                uy -= 2.0 * push * rel[1, k] / near
                norm = math.hypot(ux, uy) or 1.0
                ux, uy = ux / norm, uy / norm
        reach = min(p.step, norm)
        return (here[0] + reach * ux, here[1] + reach * uy)

    # --- boundary following --------------------------------------------------------------------

    def _hit(
        self,
        here: Point,
        points: FloatArray,
        side: float,
        theta: FloatArray | None = None,
        r: FloatArray | None = None,
    ) -> BugStep:
        p = self.params
        # A hit point met again means the navigator goes round in circles (Bug 0's known
        # failure; for the others a guard that keeps every goal finite).
        for earlier in self.hit_points:
            if math.dist(earlier, here) <= p.point_tolerance:
                self.hit_points.append(here)
                return self._finish(
                    "no progress",
                    f"{_LABELS[p.algorithm]} met its hit point ({here[0]:.1f}, {here[1]:.1f}) "
                    "again: it loops around this obstacle",
                )
        self.hit_points.append(here)
        d = math.dist(here, self.goal)
        self._encounter = _Encounter(hit=here, side=side, closest=here, closest_distance=d)
        if theta is not None and r is not None:
            self._encounter.followed_min = _followed_distance(
                here, theta, r, self.goal, side, p.follow_distance, None
            )
        self.mode = BOUNDARY_FOLLOWING
        self._heading = self._followed = None
        return BugStep(self._along(here, points, side), BOUNDARY_FOLLOWING)

    def _leave(self, here: Point, points: FloatArray | None = None) -> BugStep:
        self.leave_points.append(here)
        self._encounter = None
        self._heading = self._followed = None
        self.mode = MOTION_TO_GOAL
        self._heuristic = math.inf
        self._tangent_side, self._aim = 0.0, None
        self._rising, self._at = 0.0, None
        if self._transit is not None and points is not None:
            return BugStep(self._toward(here, self._transit[0], points), MOTION_TO_GOAL)
        return BugStep(self._toward(here, self.goal, np.zeros((2, 0))), MOTION_TO_GOAL)

    def _follow(self, here: Point, points: FloatArray, theta: FloatArray, r: FloatArray) -> BugStep:
        p = self.params
        e = self._encounter
        assert e is not None
        to_goal = math.dist(here, self.goal)
        gx, gy = self.goal[0] - here[0], self.goal[1] - here[1]
        clear = _clear(here, (gx / to_goal, gy / to_goal), to_goal, points, p.follow_distance)
        if e.loop is None and points.shape[1]:
            # Tangent Bug may begin following metres off the boundary (where its heuristic
            # passed a minimum): its loop closes where it first came to the boundary.
            near = np.hypot(points[0] - here[0], points[1] - here[1]).min()
            if near <= 1.5 * p.follow_distance:
                e.loop, e.loop_at = here, e.travelled
        start = e.hit if p.algorithm != "tangent" or e.loop is None else e.loop
        around = e.travelled - (e.loop_at if p.algorithm == "tangent" else 0.0)
        at_hit = math.dist(here, start) <= p.point_tolerance
        if not at_hit and around > 2 * p.point_tolerance:
            e.left_hit = True
        back = e.left_hit and at_hit and around > 4 * p.follow_distance
        algorithm = p.algorithm
        if algorithm == "bug0":
            if clear and e.travelled > p.point_tolerance:
                return self._leave(here)
        elif algorithm == "bug1":
            if e.circled is None:
                if to_goal < e.closest_distance - 1e-6:
                    e.closest, e.closest_at, e.closest_distance = here, e.travelled, to_goal
                if back:
                    e.circled = e.travelled
                    if e.closest_distance >= math.dist(e.hit, self.goal) - p.point_tolerance:
                        return self._finish(
                            "unreachable",
                            f"Bug 1 went round the obstacle ({e.circled:.1f} m of boundary) "
                            "and found no point closer to the goal than its hit point",
                        )
                    e.returning = True
                    if e.closest_at > e.circled / 2:  # the shorter way back is the other way
                        e.side = -e.side
                        self._heading = None
            elif math.dist(here, e.closest) <= p.point_tolerance:
                if not clear:
                    return self._finish(
                        "unreachable",
                        f"Bug 1 went round the obstacle ({e.circled:.1f} m of boundary); from "
                        f"its closest point ({e.closest[0]:.1f}, {e.closest[1]:.1f}) the way "
                        "to the goal is blocked",
                    )
                return self._leave(here)
        elif algorithm == "bug2":
            if back:
                return self._finish(
                    "unreachable",
                    "Bug 2 went round the obstacle back to its hit point without meeting the "
                    "m-line nearer the goal",
                )
            on_line = _line_distance(self.start, self.goal, here) <= p.point_tolerance / 2
            nearer = to_goal < math.dist(e.hit, self.goal) - p.point_tolerance
            if on_line and nearer and clear:
                return self._leave(here)
        else:  # tangent
            e.followed_min = min(
                e.followed_min,
                _followed_distance(
                    here, theta, r, self.goal, e.side, p.follow_distance, self._heading
                ),
            )
            if back:
                return self._finish(
                    "unreachable",
                    "Tangent Bug went round the obstacle back to where it began following it "
                    f"({e.travelled:.1f} m of boundary) without seeing free space nearer the "
                    "goal than the boundary",
                )
            leave_below = e.followed_min - 0.25 * p.follow_distance
            reach, point = reach_distance(
                here, theta, r, self.goal, p.follow_distance, p.sensor_range, leave_below
            )
            if e.travelled > p.follow_distance and reach < leave_below:
                self._transit = (point, e.followed_min)
                return self._leave(here, points)
        return BugStep(self._along(here, points, e.side), BOUNDARY_FOLLOWING)

    def _along(self, here: Point, points: FloatArray, side: float) -> Point:
        """A setpoint ``step`` along the boundary at ``follow_distance``, the obstacle on the
        right (``side`` +1) or on the left (-1)."""
        p = self.params
        if points.shape[1] == 0:  # the boundary is out of sight: turn toward where it was
            return self._toward(here, self.goal, points)
        rel = points - np.array([[here[0]], [here[1]]])
        dist = np.hypot(rel[0], rel[1])
        if self._heading is not None:
            # Only the followed side, and what lies ahead (a wall to turn at), steer: in a
            # passage two follow distances wide the far wall is as near as the followed one,
            # and flipping between them would hold the drone in place.
            hx, hy = self._heading
            ahead = rel[0] * hx + rel[1] * hy > 0.7 * dist
            followed = side * (hx * rel[1] - hy * rel[0]) <= 0
            if self._followed is not None:
                # and of the followed side only the boundary followed so far (within a
                # follow distance of its last nearest point): rounding a corner into such a
                # passage, its far wall, ahead and on the followed side, is nearer than the
                # corner; only when it is nearer than 0.9 follow distances is it a wall to
                # turn at
                fx, fy = self._followed
                same = np.hypot(points[0] - fx, points[1] - fy) <= p.follow_distance
                followed &= same | (dist < 0.9 * p.follow_distance)
                ahead &= same | (dist < 0.9 * p.follow_distance)
            dist = np.where(ahead | followed, dist, np.inf)
            if not np.isfinite(dist).any():
                dist = np.hypot(rel[0], rel[1])
        k = int(np.argmin(dist))
        self._followed = (float(points[0, k]), float(points[1, k]))
        near = max(float(dist[k]), 1e-6)
        nx, ny = rel[0, k] / near, rel[1, k] / near
        tx, ty = -side * ny, side * nx  # obstacle on the right: the normal turned left
        gain = 1.5 * (near - p.follow_distance) / p.follow_distance
        gain = max(-2.0, min(2.0, gain))
        vx, vy = tx + gain * nx, ty + gain * ny
        norm = math.hypot(vx, vy) or 1.0
        self._heading = (tx, ty)
        return (here[0] + p.step * vx / norm, here[1] + p.step * vy / norm)


def _clear(
    here: Point, direction: Point, distance: float, points: FloatArray, width: float
) -> bool:
    """Whether no reading lies ahead of ``here`` along ``direction`` within ``width``
    metres, in a corridor ``0.8 width`` metres to either side (and no reading short of the
    goal, ``distance`` metres away, when that is nearer)."""
    if points.shape[1] == 0:
        return True
    rel = points - np.array([[here[0]], [here[1]]])
    along = rel[0] * direction[0] + rel[1] * direction[1]
    across = np.abs(rel[0] * direction[1] - rel[1] * direction[0])
    block = (along > -0.1) & (across < 0.8 * width) & (along < min(width, distance + 0.2))
    return not bool(block.any())


def _in_the_way(here: Point, direction: Point, points: FloatArray, width: float) -> bool:
    """Whether a reading lies ahead of ``here`` along ``direction``, between a quarter of
    ``width`` and ``width`` metres ahead, within ``0.8 width`` to either side: in the way,
    not beside the drone."""
    if points.shape[1] == 0:
        return False
    rel = points - np.array([[here[0]], [here[1]]])
    along = rel[0] * direction[0] + rel[1] * direction[1]
    across = np.abs(rel[0] * direction[1] - rel[1] * direction[0])
    return bool(((along > 0.25 * width) & (along < width) & (across < 0.8 * width)).any())


def _unit(a: Point, b: Point) -> Point | None:
    """The unit vector from ``a`` to ``b`` (None when they coincide)."""
    dx, dy = b[0] - a[0], b[1] - a[1]
    norm = math.hypot(dx, dy)
    return None if norm < 1e-9 else (dx / norm, dy / norm)


def _spacing(theta: FloatArray) -> float:
    """The angle between neighbouring beams, radians (0 for a single beam)."""
    if theta.size < 2:
        return 0.0
    steps = np.abs((np.diff(theta) + math.pi) % (2 * math.pi) - math.pi)
    return float(np.median(steps))


def _wraps(theta: FloatArray) -> bool:
    """Whether the beams cover the full circle, the last one next to the first."""
    if theta.size < 3:
        return False
    spacing = _spacing(theta)
    gap = abs((float(theta[0]) - float(theta[-1]) + math.pi) % (2 * math.pi) - math.pi)
    return abs(gap - spacing) < 0.5 * spacing


def _neighbours(n: int, full: bool) -> list[tuple[int, int]]:
    """The pairs of neighbouring beams (i, i + 1), counter-clockwise, the wrap included."""
    pairs = [(i, i + 1) for i in range(n - 1)]
    if full:
        pairs.append((n - 1, 0))
    return pairs


def _continuous(a: float, b: float, jump: float) -> bool:
    """Whether two neighbouring readings lie on one boundary (both returns, no jump)."""
    return math.isfinite(a) and math.isfinite(b) and abs(a - b) <= jump


def _ranges(r: npt.ArrayLike) -> FloatArray:
    """Readings with every non-return (inf, NaN, zero or negative) as ``inf``."""
    ranges = np.asarray(r, dtype=np.float64).ravel()
    return np.where(np.isfinite(ranges) & (ranges > 0), ranges, np.inf)


def _endpoint(
    here: Point,
    theta: FloatArray,
    r: FloatArray,
    k: int,
    side: float,
    goal: Point,
    clearance: float,
) -> TangentEndpoint:
    """The endpoint at beam ``k``'s reading whose open side is ``side`` (+1: the next beam
    counter-clockwise)."""
    c, s = math.cos(float(theta[k])), math.sin(float(theta[k]))
    rk = float(r[k])
    edge = (here[0] + rk * c, here[1] + rk * s)
    aim = (edge[0] - side * clearance * s, edge[1] + side * clearance * c)
    return TangentEndpoint(edge, aim, side, math.dist(here, aim) + math.dist(aim, goal))


def tangent_endpoints(
    position: Point,
    angles: npt.ArrayLike,
    ranges: npt.ArrayLike,
    goal: Point,
    clearance: float,
) -> list[TangentEndpoint]:
    """The endpoints of the local tangent graph seen from ``position`` (x, y metres): one at
    each discontinuity of the range function, where a beam returns and its neighbour does
    not, or both return with readings more than ``2 clearance`` metres apart (the nearer one
    is the edge), in the beams' order.

    ``angles`` are the beams' directions in the world frame (radians, counter-clockwise);
    ``ranges`` their readings (metres; ``inf``, NaN or <= 0: no return within the sensor's
    range). Beams covering the full circle wrap round; a narrower fan does not.
    """
    theta = np.asarray(angles, dtype=np.float64).ravel()
    r = _ranges(ranges)
    if theta.size != r.size:
        raise ValueError(f"{r.size} ranges for {theta.size} angles")
    jump = 2 * clearance
    found = []
    for i, j in _neighbours(r.size, _wraps(theta)):
        a, b = float(r[i]), float(r[j])
        if _continuous(a, b, jump) or not (math.isfinite(a) or math.isfinite(b)):
            continue
        if a < b:  # the open side is counter-clockwise of beam i
            found.append(_endpoint(position, theta, r, i, 1.0, goal, clearance))
        else:
            found.append(_endpoint(position, theta, r, j, -1.0, goal, clearance))
    return found


def _boundary_ends(r: FloatArray, k: int, jump: float, full: bool) -> tuple[int, int] | None:
    """The last beams clockwise and counter-clockwise of beam ``k`` (a return) that stay on
    its boundary; None when the boundary closes all round."""
    n = r.size
    ccw = k
    for _ in range(n):
        nxt = ccw + 1
        if nxt == n:
            if not full:
                break
            nxt = 0
        if nxt == k:
            return None
        if not _continuous(float(r[ccw]), float(r[nxt]), jump):
            break
        ccw = nxt
    cw = k
    for _ in range(n):
        nxt = cw - 1
        if nxt < 0:
            if not full:
                break
            nxt = n - 1
        if not _continuous(float(r[cw]), float(r[nxt]), jump):
            break
        cw = nxt
    return cw, ccw


def _toward_goal_beam(here: Point, theta: FloatArray, r: FloatArray, goal: Point) -> int | None:
    """The returning beam nearest in direction to the goal (None: no beam returns)."""
    finite = np.isfinite(r)
    if not finite.any():
        return None
    bearing = math.atan2(goal[1] - here[1], goal[0] - here[0])
    off = np.abs((theta - bearing + math.pi) % (2 * math.pi) - math.pi)
    return int(np.argmin(np.where(finite, off, np.inf)))


def turning_side(
    position: Point,
    angles: npt.ArrayLike,
    ranges: npt.ArrayLike,
    goal: Point,
    clearance: float,
) -> float:
    """The side to follow the obstacle that blocks the way to ``goal`` on: +1 (a left turn,
    the obstacle on the right) or -1.

    The blocking obstacle's visible boundary is walked from the returning beam nearest the
    goal's direction to its two ends, where the range function jumps or stops
    (:func:`tangent_endpoints`' rule); the drone turns toward the end whose endpoint has the
    smaller ``d(x, O) + d(O, goal)``: the shorter way round as far as the scan shows. Left
    when the two differ by less than ``clearance`` metres, when the boundary closes all round
    within the sensor's range, or when no beam returns.
    """
    theta = np.asarray(angles, dtype=np.float64).ravel()
    r = _ranges(ranges)
    k = _toward_goal_beam(position, theta, r, goal)
    if k is None:
        return 1.0
    ends = _boundary_ends(r, k, 2 * clearance, _wraps(theta))
    if ends is None:
        return 1.0
    cw, ccw = ends
    left = _endpoint(position, theta, r, ccw, 1.0, goal, clearance)
    right = _endpoint(position, theta, r, cw, -1.0, goal, clearance)
    return -1.0 if right.heuristic < left.heuristic - clearance else 1.0


def _tangent_subgoal(
    here: Point,
    theta: FloatArray,
    r: FloatArray,
    goal: Point,
    clearance: float,
    range_max: float,
    aim: Point | None,
    grain: float,
) -> tuple[Point, float, float]:
    """Tangent Bug's subgoal: (the point to fly for, its heuristic distance in metres, the
    side of its endpoint or 0 for the goal). The goal (or the point ``range_max`` toward it)
    while no reading lies in the corridor to it; else, of the endpoints nearer the goal than
    the drone, the one of the least heuristic distance, or the one where the drone was flying (its ``aim`` within ``grain`` metres)
    while that is within ``grain`` metres of the least (between two endpoints about as good,
    turning back and forth would hold the drone in place); ``inf`` when there is none (the
    scan closes all round)."""
    distance = math.dist(here, goal)
    if distance < 1e-9:
        return goal, 0.0, 0.0
    u = ((goal[0] - here[0]) / distance, (goal[1] - here[1]) / distance)
    seen = np.isfinite(r)
    rel = np.stack([r[seen] * np.cos(theta[seen]), r[seen] * np.sin(theta[seen])])
    along = rel[0] * u[0] + rel[1] * u[1]
    across = np.abs(rel[0] * u[1] - rel[1] * u[0])
    # A reading less than a quarter clearance ahead is beside the drone (an edge it is
    # passing), not in its way.
    ahead = (along > 0.25 * clearance) & (along < distance) & (across < 0.8 * clearance)
    if not bool(ahead.any()):
        if distance <= range_max:
            return goal, distance, 0.0
        return (here[0] + range_max * u[0], here[1] + range_max * u[1]), distance, 0.0
    # Only an endpoint nearer the goal than the drone is progress (Kamon, Rimon and Rivlin):
    # one farther away would lead off round the obstacle, and back to it.
    ends = [
        e
        for e in tangent_endpoints(here, theta, r, goal, clearance)
        if math.dist(e.edge, goal) < distance
    ]
    if not ends:
        return goal, math.inf, 0.0
    best = min(ends, key=lambda e: e.heuristic)
    kept = [
        e
        for e in ends
        if aim is not None
        and math.dist(e.aim, aim) <= grain
        and e.heuristic <= best.heuristic + grain
    ]
    if kept:
        best = min(kept, key=lambda e: e.heuristic)
    return best.aim, best.heuristic, best.side


def reach_distance(
    position: Point,
    angles: npt.ArrayLike,
    ranges: npt.ArrayLike,
    goal: Point,
    clearance: float,
    range_max: float,
    within: float = math.inf,
) -> tuple[float, Point]:
    """Tangent Bug's ``d_reach``: the least distance to ``goal`` of the free space the scan
    shows within reach, metres, and that point (x, y).

    Within reach are the drone's own position and the points along each beam, short of its
    reading (and ``clearance`` short of ``range_max``), whose disc of radius ``clearance`` the scan
    shows free (every beam crossing it passes through): where the drone can fly keeping its
    distance from what it sees. Each beam is sampled every ``clearance / 2`` metres, and at
    its point nearest the goal. Only points nearer the goal than ``within`` metres are
    looked at (the others cannot matter to the caller, and cost time): with none, the
    drone's own position and distance.
    """
    theta = np.asarray(angles, dtype=np.float64).ravel()
    r = _ranges(ranges)
    own = math.dist(position, goal)
    if theta.size == 0:
        return own, position
    # what lies past range_max is unseen: a point's disc must end within it
    stretch = np.minimum(r, range_max - clearance)
    c, s = np.cos(theta), np.sin(theta)
    gx, gy = goal[0] - position[0], goal[1] - position[1]
    spacing = 0.5 * clearance
    samples = np.arange(1, int(range_max / spacing) + 1) * spacing
    t = np.concatenate(
        [
            np.broadcast_to(samples, (theta.size, samples.size)),
            np.clip(gx * c + gy * s, 0.0, stretch)[:, None],
        ],
        axis=1,
    )
    t = np.where(t <= stretch[:, None], t, np.nan)
    t = np.where(np.hypot(gx - t * c[:, None], gy - t * s[:, None]) < within, t, np.nan)
    keep = np.nonzero(np.isfinite(t).any(axis=1))[0]  # the beams with a point to look at
    if keep.size == 0:
        return own, position
    t, c, s = t[keep], c[keep], s[keep]
    # A point is within reach when every beam that crosses the disc of radius ``clearance``
    # round it passes right through it: no reading inside the disc, nor short of it
    # (a wall seen at a grazing angle has its readings far apart, but it cuts the beams).
    delta = theta[None, :] - theta[keep][:, None]  # [i, j]: beam j's angle from beam i's
    along = t[:, :, None] * np.cos(delta)[:, None, :]
    across = t[:, :, None] * np.sin(delta)[:, None, :]
    chord = np.sqrt(np.maximum(clearance**2 - across**2, 0.0))
    crosses = (np.abs(across) < clearance) & (along + chord > 0)
    cut = crosses & (r[None, None, :] < along + chord)
    t = np.where(cut.any(axis=2), np.nan, t)
    px, py = t * c[:, None], t * s[:, None]  # relative to the drone
    d = np.hypot(gx - px, gy - py)
    if not np.isfinite(d).any():
        return own, position
    k = int(np.nanargmin(d))
    best = float(d.flat[k])
    if own <= best:
        return own, position
    return best, (position[0] + float(px.flat[k]), position[1] + float(py.flat[k]))


def _followed_distance(
    here: Point,
    theta: FloatArray,
    r: FloatArray,
    goal: Point,
    side: float,
    clearance: float,
    heading: Point | None,
) -> float:
    """The least distance to ``goal`` of the followed obstacle's boundary in this scan,
    metres: the readings continuous with the nearest one on the followed side (``inf``
    when nothing returns)."""
    finite = np.isfinite(r)
    if not finite.any():
        return math.inf
    dist = np.where(finite, r, np.inf)
    if heading is not None:
        c, s = np.cos(theta), np.sin(theta)
        ahead = c * heading[0] + s * heading[1] > 0.7
        followed = side * (heading[0] * s - heading[1] * c) <= 0
        narrowed = np.where(ahead | followed, dist, np.inf)
        if np.isfinite(narrowed).any():
            dist = narrowed
    k = int(np.argmin(dist))
    ends = _boundary_ends(r, k, 2 * clearance, _wraps(theta))
    n = r.size
    if ends is None:
        members = np.arange(n)
    else:
        cw, ccw = ends
        members = (
            np.arange(cw, ccw + 1) if cw <= ccw else np.r_[np.arange(cw, n), np.arange(ccw + 1)]
        )
    px = here[0] + r[members] * np.cos(theta[members])
    py = here[1] + r[members] * np.sin(theta[members])
    return float(np.min(np.hypot(px - goal[0], py - goal[1])))


def _line_distance(a: Point, b: Point, p: Point) -> float:
    """The distance from ``p`` to the line through ``a`` and ``b``, metres."""
    dx, dy = b[0] - a[0], b[1] - a[1]
    norm = math.hypot(dx, dy)
    if norm < 1e-12:
        return math.dist(a, p)
    return abs((p[0] - a[0]) * dy - (p[1] - a[1]) * dx) / norm


def fence_ranges(
    position: Point,
    angles: npt.ArrayLike,
    bounds: tuple[float, float, float, float],
    range_max: float,
) -> FloatArray:
    """How far each beam from ``position`` travels before it leaves the box ``bounds``
    ((x_min, x_max, y_min, y_max), metres), metres; ``inf`` beyond ``range_max``.

    The navigator sees the virtual cage as a wall: taking the smaller of this and each scan
    reading, it follows the cage's edge as it follows an obstacle, instead of asking for
    setpoints that state_safety refuses (which would leave the drone hovering for good).
    """
    theta = np.asarray(angles, dtype=np.float64).ravel()
    x, y = float(position[0]), float(position[1])
    x_min, x_max, y_min, y_max = bounds
    c, s = np.cos(theta), np.sin(theta)
    with np.errstate(divide="ignore", invalid="ignore"):
        tx = np.where(c > 1e-12, (x_max - x) / c, np.where(c < -1e-12, (x_min - x) / c, np.inf))
        ty = np.where(s > 1e-12, (y_max - y) / s, np.where(s < -1e-12, (y_min - y) / s, np.inf))
    t = np.maximum(np.minimum(tx, ty), 0.0)
    return np.where(t <= range_max, t, np.inf)
