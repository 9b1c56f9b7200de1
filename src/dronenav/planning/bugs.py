"""The Bug algorithms: navigators that see only a range sensor's readings, with no map.

Bug 0, Bug 1, Bug 2 and Tangent Bug (Lumelsky and Stepanov; Kamon, Rivlin and Rimon) as one
:class:`BugNavigator`: each :meth:`BugNavigator.step` takes the drone's position and one scan
(beam directions in the world frame and their ranges, metres) and returns the next setpoint, a
short ``step`` ahead, and the navigator's mode. The navigator is deterministic and does no I/O:
the same positions and scans give the same setpoints, hit points and leave points.

Two behaviours make up every algorithm:

* **motion to goal**: straight toward the goal while the corridor ahead (as wide as the
  boundary distance) is clear; Tangent Bug heads instead for the endpoint of the local tangent
  graph (a discontinuity of the scan) that minimises the heuristic distance to the goal;
* **boundary following**: along the obstacle at ``follow_distance`` metres, keeping it on the
  right (a left turn at the hit point), steered by the nearest reading: the tangent to it,
  plus a pull toward (or push away from) the obstacle in proportion to the distance error.

They differ in when boundary following ends (the leave point):

* Bug 0: as soon as the way toward the goal is clear. A hit point met twice is "no progress".
* Bug 1: after a full circumnavigation (back at the hit point), at the boundary point that was
  closest to the goal, reached again along the shorter way round. When that point is no
  better than the hit point, or the goal is blocked from it, the goal is unreachable.
* Bug 2: on the m-line (start to goal) at a point closer to the goal than the hit point, with
  the way toward the goal clear. Back at the hit point without one: unreachable.
* Tangent Bug: when the reachable distance (what the scan shows toward the goal) drops below
  the smallest distance to the goal seen while following. Back at the hit point: unreachable.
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
    "fence_ranges",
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
            beyond it as unseen, not as free).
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


@dataclass
class _Encounter:
    """One obstacle being followed: where it was hit and what was seen along it."""

    hit: Point
    side: float = 1.0  # +1: the obstacle on the right; -1: on the left
    travelled: float = 0.0  # metres along the boundary since the hit point
    left_hit: bool = False  # has the drone been away from the hit point yet
    closest: Point = (0.0, 0.0)  # Bug 1: the boundary point closest to the goal
    closest_at: float = 0.0  # Bug 1: metres along the boundary to it
    closest_distance: float = math.inf
    circled: float | None = None  # Bug 1: the boundary's length once circumnavigated
    returning: bool = False  # Bug 1: on the way back to the closest point
    followed_min: float = math.inf  # Tangent Bug: d_followed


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
    _heuristic: float = math.inf  # Tangent Bug: the last heuristic distance in motion to goal
    _heading: Point | None = None  # the boundary's direction at the last following step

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
        gx, gy = self.goal[0] - here[0], self.goal[1] - here[1]
        distance = math.hypot(gx, gy)
        if self.params.algorithm == "tangent":
            target = self._tangent_target(here, theta, r)
            heuristic = math.dist(here, target) + math.dist(target, self.goal)
            stuck = heuristic > self._heuristic + 0.05 and not _clear(
                here, (gx / distance, gy / distance), distance, points, p.follow_distance
            )
            self._heuristic = min(self._heuristic, heuristic)
            if stuck:
                return self._hit(here, points)
            return BugStep(self._toward(here, target, points), MOTION_TO_GOAL)
        if not _clear(here, (gx / distance, gy / distance), distance, points, p.follow_distance):
            return self._hit(here, points)
        return BugStep(self._toward(here, self.goal, points), MOTION_TO_GOAL)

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

    def _tangent_target(self, here: Point, theta: FloatArray, r: FloatArray) -> Point:
        """Tangent Bug's subgoal: the goal when the scan shows the way to it clear, else the
        endpoint of the local tangent graph with the least heuristic distance, moved
        ``follow_distance`` to its open side."""
        p = self.params
        goal_distance = math.dist(here, self.goal)
        finite = np.isfinite(r) & (r > 0)
        n = r.size
        if n == 0:
            return self.goal
        best, best_h = self.goal, math.inf
        horizon = np.where(finite, r, np.inf)
        for i in range(n):
            j = (i + 1) % n
            a, b = horizon[i], horizon[j]
            if not (math.isfinite(a) or math.isfinite(b)):
                continue
            if math.isfinite(a) and math.isfinite(b) and abs(a - b) < 2 * p.follow_distance:
                continue
            # the nearer reading is the obstacle's edge; the open side is the other beam
            k, other = (i, j) if a < b else (j, i)
            rk = float(horizon[k])
            turn = math.asin(min(1.0, p.follow_distance / max(rk, 1e-6)))
            sign = 1.0 if other == j else -1.0
            if n > 1 and abs(((theta[j] - theta[i]) + math.pi) % (2 * math.pi) - math.pi) < 1e-12:
                continue
            direction = float(theta[k]) + sign * turn
            edge = (here[0] + rk * math.cos(direction), here[1] + rk * math.sin(direction))
            h = rk + math.dist(edge, self.goal)
            if h < best_h:
                best, best_h = edge, h
        gx, gy = self.goal[0] - here[0], self.goal[1] - here[1]
        points = np.stack(
            [
                here[0] + r[finite] * np.cos(theta[finite]),
                here[1] + r[finite] * np.sin(theta[finite]),
            ]
        )
        if goal_distance < 1e-9 or _clear(
            here,
            (gx / goal_distance, gy / goal_distance),
            goal_distance,
            points,
            p.follow_distance,
        ):
            return self.goal
        return best

    # --- boundary following --------------------------------------------------------------------

    def _hit(self, here: Point, points: FloatArray) -> BugStep:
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
        self._encounter = _Encounter(hit=here, closest=here, closest_distance=d, followed_min=d)
        self.mode = BOUNDARY_FOLLOWING
        return BugStep(self._along(here, points, 1.0), BOUNDARY_FOLLOWING)

    def _leave(self, here: Point) -> BugStep:
        self.leave_points.append(here)
        self._encounter = None
        self._heading = None
        self.mode = MOTION_TO_GOAL
        self._heuristic = math.inf
        return BugStep(self._toward(here, self.goal, np.zeros((2, 0))), MOTION_TO_GOAL)

    def _follow(self, here: Point, points: FloatArray, theta: FloatArray, r: FloatArray) -> BugStep:
        p = self.params
        e = self._encounter
        assert e is not None
        to_goal = math.dist(here, self.goal)
        gx, gy = self.goal[0] - here[0], self.goal[1] - here[1]
        clear = _clear(here, (gx / to_goal, gy / to_goal), to_goal, points, p.follow_distance)
        at_hit = math.dist(here, e.hit) <= p.point_tolerance
        if not at_hit and e.travelled > 2 * p.point_tolerance:
            e.left_hit = True
        back = e.left_hit and at_hit and e.travelled > 4 * p.follow_distance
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
            e.followed_min = min(e.followed_min, to_goal)
            if back:
                return self._finish(
                    "unreachable",
                    "Tangent Bug went round the obstacle back to where it began following it",
                )
            ahead = _free_toward(
                here, (gx / to_goal, gy / to_goal), to_goal, points, p.follow_distance
            )
            reach = to_goal - min(ahead, p.sensor_range)
            if reach < e.followed_min - p.point_tolerance and ahead > p.follow_distance:
                return self._leave(here)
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
            dist = np.where(ahead | followed, dist, np.inf)
            if not np.isfinite(dist).any():
                dist = np.hypot(rel[0], rel[1])
        k = int(np.argmin(dist))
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


def _free_toward(
    here: Point, direction: Point, distance: float, points: FloatArray, width: float
) -> float:
    """How far along ``direction`` from ``here`` (up to ``distance`` metres) a corridor
    ``width`` metres wide on either side stays free of readings, metres, less the width."""
    if points.shape[1] == 0:
        return distance
    rel = points - np.array([[here[0]], [here[1]]])
    along = rel[0] * direction[0] + rel[1] * direction[1]
    across = np.abs(rel[0] * direction[1] - rel[1] * direction[0])
    block = (along > -0.1) & (across < 0.8 * width) & (along < distance + width)
    if not block.any():
        return distance
    return max(0.0, float(along[block].min()) - width)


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
