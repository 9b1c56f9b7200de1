"""path_planner: plans from the drone's cell to the goal and feeds the waypoints one by one.

Subscribes ``/map`` (nav_msgs/OccupancyGrid), ``/uav/sensors/gps``, ``/uav/input/goal``
(geometry_msgs/Vector3, metres), ``/uav/sensors/at_waypoint`` (std_msgs/Bool) and
``/uav/safety/refused`` (geometry_msgs/Vector3). Publishes:

* ``/uav/path`` (nav_msgs/Path, frame "map", latched): from where the drone is, the waypoints
  to fly, at the goal's altitude: cell centres, then the goal point itself when it lies in a
  cell clear of the inflated zone (else its cell's centre); empty once the goal is reached or
  given up, and when a new map comes while no goal is flown;
* ``/uav/input/position_request`` (geometry_msgs/Vector3): the current waypoint;
* ``/uav/planner/inflated`` (nav_msgs/OccupancyGrid, latched): 100 obstacle, 1..99 inflated
  (higher nearer an obstacle), 0 free, -1 unknown;
* ``/uav/planner/search`` (std_msgs/Int32MultiArray): the expanded cells in order, then the
  open set, as ``x + width * y`` indices, after each plan while anyone subscribes (the search is
  recorded only then; ``jps`` then runs its recording kernel, which may pick another of the
  equally short paths);
* ``/uav/planner/status`` (std_msgs/String, latched): JSON ``{"state": "idle" | "waiting" |
  "planning" | "following" | "reached" | "failed", "goal": [x, y, z] | null, "reason": str,
  "waypoint": k, "waypoints": n, "plans": p, "stop": [x, y, z] | null}``: ``waypoints`` counts
  the waypoints sent one by one (as the log's "planned n waypoints"); ``stop`` is where the
  path ends, and when that is not the goal itself ``reason`` says where and why.

A goal plans at once, once the "planning" status has gone out (or when the map and the first
pose are known); a new map or a new goal in flight replans from where the drone is. The next
waypoint is sent when ``at_waypoint`` reports the current one reached and the drone's pose
agrees. A goal that cannot be reached is logged with the
reason, the status says "failed", and the drone is told to hold where it is. Service
``~reconfigure`` (std_srvs/Trigger) re-reads the private parameters; refused, it sets the ones
it refused back to the values still in use, so that the parameter server says what runs.

A planner named by a file, a module or an installed package's entry point
(``~planner: my_astar.py:AStarPlanner``) is the user's code: it runs in a worker process of its
own (:class:`~dronenav.planning.sandbox.PlannerWorker`), and the drone holds where it is while
it plans. Its exception fails that goal with the user's traceback (logged; the status's reason
names their file and line); a plan that takes longer than ``~planner_timeout`` is abandoned
(the worker is killed); a returned path that is not one is named and never flown. On a wall
clock the executor never waits for the worker (it is polled); on a simulated clock the executor
waits (at most ``~planner_timeout`` seconds), so that simulated time stands still while the
user's planner thinks, as it does for the built-in ones. The worker reloads the file when it
has changed, so an edit takes effect on the next goal ("reloaded my_astar.py" in the log).
"""

from __future__ import annotations

import itertools
import json
import logging
import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import numpy.typing as npt

from dronenav.graph import ClockMode, LocalGraph, ParameterError
from dronenav.inputs import range_problem
from dronenav.maps import (
    MapError,
    cells_to_world,
    grid_to_array,
    origin_pose,
    world_to_cell,
    world_to_map,
)
from dronenav.msgs import (
    Bool,
    Int32MultiArray,
    MultiArrayDimension,
    MultiArrayLayout,
    OccupancyGrid,
    Path,
    Point,
    Pose,
    PoseStamped,
    String,
    Trigger,
    TriggerRequest,
    TriggerResponse,
    Vector3,
)
from dronenav.nodes._common import StackNode, grid_problem, vector_problem
from dronenav.nodes.position_controller import TURN_TRACKING_ERROR
from dronenav.planning import (
    DEFAULT_PLANNER,
    FREE,
    SAFE_DISTANCE_RANGE,
    CostGrid,
    GoalOccupiedError,
    Inflation,
    NoPathError,
    PlanningError,
    PlanOptions,
    PlanResult,
    SearchProblem,
    StartOccupiedError,
    Unknown,
    build_cost_grid,
    get_planner,
    grid_search,
    obstacle_distance,
    plan_on_cost_grid,
)
from dronenav.planning.api import prepare_problem
from dronenav.planning.planners.registry import check_planner, is_external
from dronenav.planning.sandbox import PlannerFailure, PlannerWorker, WorkerAnswer
from dronenav.planning.simplify import drop_collinear, simplify_path
from dronenav.sim.quadrotor import DRONE_RADIUS

Vec = tuple[float, float, float]

#: ``~unknown`` -> how the cost grid treats unknown cells.
_UNKNOWN = {"blocked": Unknown.OBSTACLE, "free": Unknown.FREE}

#: The clearance kept between the drone's planned line and any obstacle, metres: the simulated
#: drone's radius plus its tracking error on a turn (rounded: the float sum would otherwise
#: read 0.35000000000000003 on the parameter server).
MIN_CLEARANCE = round(DRONE_RADIUS + TURN_TRACKING_ERROR, 9)

#: How soon after a goal its plan starts, seconds of graph time: at once, but after the
#: messages queued before it are delivered.
_SOON_S = 1e-6


@dataclass(frozen=True)
class PathPlannerParams:
    """Parameters of path_planner (private, ``~name``).

    Attributes:
        safe_distance: cells kept between the path and any obstacle.
        planner: a registered planner name (astar, dijkstra, greedy, jps, theta_star, ...),
            an installed package's planner, ``FILE.py:CLASS`` or ``MODULE:CLASS``.
        planner_timeout: wall seconds a planner that is the user's code (a file, a module or
            an entry point) may take for one plan before it is abandoned.
        planner_parameters: keyword arguments for the planner's ``configure`` (a namespace,
            ``~planner_parameters/weight: 2``); for a lab-shape class, its constructor's.
        simplify: fly straight segments between turning points (checked against the inflated
            obstacles) instead of every cell.
        inflation: "square" (the lab's) or "circle".
        corner_cutting: allow a diagonal step past an obstacle's corner.
        waypoint_tolerance: the drone must be within this distance of the waypoint (metres)
            for an ``at_waypoint`` report to count; nearer obstacles, less (see
            ``min_clearance``), so that the drone never cuts a corner into one.
        min_clearance: a straight segment of the simplified path must stay this far from
            every obstacle cell (metres); where it would not, the grid path is flown instead.
            The default is :data:`MIN_CLEARANCE`: the simulated drone's radius
            (:data:`~dronenav.sim.quadrotor.DRONE_RADIUS`) plus the controller's tracking error
            on a turn (:data:`~dronenav.nodes.position_controller.TURN_TRACKING_ERROR`). On
            fine cells the safe distance is raised to the cells
            that keep the path's cell centres this far (:func:`margin_cells`).
            A waypoint nearer than ``waypoint_tolerance + min_clearance`` to an obstacle must
            be approached that much closer before the next one is sent.
        unknown: "blocked" (unknown cells, -1, are obstacles) or "free" (planned through, for
            a map that is being discovered).
        replan: when a new map comes in flight, "always" plan again, or only when it
            "blocked" the rest of the path (an obstacle, or a cell it inflates that the path's
            map left clear, on a segment still to fly): for a map being discovered.
    """

    safe_distance: int = 1
    planner: str = DEFAULT_PLANNER
    planner_timeout: float = 10.0
    planner_parameters: Mapping[str, Any] = field(default_factory=dict)
    simplify: bool = True
    inflation: str = "square"
    corner_cutting: bool = False
    waypoint_tolerance: float = 0.5
    min_clearance: float = MIN_CLEARANCE
    unknown: str = "blocked"
    replan: str = "always"

    def __post_init__(self) -> None:
        problem = range_problem("safe_distance", self.safe_distance, *SAFE_DISTANCE_RANGE, "cells")
        if problem is not None:
            raise ValueError(problem)
        check_planner(self.planner)  # a name, a file that exists, a module name; none loaded
        if not (math.isfinite(self.planner_timeout) and self.planner_timeout > 0):
            raise ValueError(f"planner_timeout must be > 0 s, got {self.planner_timeout}")
        if not is_external(self.planner):
            # dronenav's own planners are trusted: their parameters are checked now, here.
            get_planner(self.planner, **self.planner_parameters)
        if self.inflation not in {m.value for m in Inflation}:
            known = ", ".join(m.value for m in Inflation)
            raise ValueError(f"inflation must be one of {known}, got {self.inflation!r}")
        if not self.min_clearance >= 0:
            raise ValueError(f"min_clearance must be >= 0 m, got {self.min_clearance}")
        if not self.waypoint_tolerance > 0:
            raise ValueError(f"waypoint_tolerance must be positive, got {self.waypoint_tolerance}")
        if self.unknown not in _UNKNOWN:
            raise ValueError(f"unknown must be free or blocked, got {self.unknown!r}")
        if self.replan not in ("always", "blocked"):
            raise ValueError(f"replan must be always or blocked, got {self.replan!r}")

    def safe_distance_at(self, resolution: float | None) -> int:
        """The safe distance planned with on cells of ``resolution`` metres (cells): the
        parameter, raised to :func:`margin_cells` where that is more (a drone flying cell
        centres next to an obstacle on 0.5 m cells would pass 0.25 m from it, within its
        radius plus its tracking error)."""
        if resolution is None:
            return self.safe_distance
        return max(self.safe_distance, margin_cells(self.min_clearance, resolution))

    def options(self, resolution: float | None = None) -> PlanOptions:
        """The planning options; on a map of ``resolution`` metres per cell, the safe distance
        is at least :func:`margin_cells` (``min_clearance`` in cells)."""
        return PlanOptions(
            safe_distance=self.safe_distance_at(resolution),
            inflation=Inflation(self.inflation),
            corner_cutting=self.corner_cutting,
            record_search=True,
            unknown=_UNKNOWN[self.unknown],
        )


def margin_cells(min_clearance: float, resolution: float) -> int:
    """The fewest cells a path's cells must keep from every obstacle for their centres to lie
    ``min_clearance`` metres from it, on cells of ``resolution`` metres: a cell centre ``k``
    cells off an obstacle keeps ``(k + 1/2) * resolution`` (a diagonal neighbour's centre keeps
    ``sqrt(2) / 2`` cells from the corner, more than ``1/2``)."""
    if not (math.isfinite(resolution) and resolution > 0):
        return 0
    return max(0, math.ceil(min_clearance / resolution - 0.5 - 1e-9))


def zone_distance(cost: CostGrid) -> tuple[npt.NDArray[np.intp], npt.NDArray[np.float64]]:
    """The inflated zone's cells (flat indices, row-major) and each one's distance to the nearest
    obstacle cell, in cells: Chebyshev for the square inflation, Euclidean between centres for
    the circle, as :func:`~dronenav.planning.obstacle_distance` gives them.

    Every zone cell lies within ``safe_distance`` of an obstacle, so only the offsets of that
    window are looked at, nearest first: the work follows the zone's size, not the map's. When
    the zone is large against the map and the window wide (a big safe distance), scipy's
    transform over the whole map is the cheaper one.
    """
    blocked = cost.blocked
    zone = np.flatnonzero(cost.inflated & ~blocked)
    distance = np.full(len(zone), np.inf)
    r = cost.safe_distance
    if len(zone) == 0 or r == 0:
        return zone, distance
    if r == 1:  # every zone cell touches an obstacle's side (circle) or side or corner (square)
        return zone, np.ones(len(zone))
    if len(zone) * (2 * r + 1) ** 2 > 4 * blocked.size:
        return zone, obstacle_distance(blocked, cost.inflation).ravel()[zone]
    cols = blocked.shape[1]
    stride = cols + 2 * r
    padded = np.pad(blocked, r).ravel()  # off the map is no obstacle
    i, j = np.divmod(zone, cols)
    at = (i + r) * stride + (j + r)  # the zone cells in the padded map
    span = np.arange(-r, r + 1)
    di, dj = (a.ravel() for a in np.meshgrid(span, span, indexing="ij"))
    if cost.inflation is Inflation.SQUARE:
        d = np.maximum(np.abs(di), np.abs(dj)).astype(np.float64)
    else:
        d = np.sqrt((di * di + dj * dj).astype(np.float64))
    left = np.arange(len(zone))  # zone cells whose nearest obstacle is not found yet
    for k in np.argsort(d, kind="stable"):
        if d[k] == 0 or d[k] > r:
            continue
        hit = padded[at + (di[k] * stride + dj[k])]
        distance[left[hit]] = d[k]
        left, at = left[~hit], at[~hit]
        if len(left) == 0:
            break
    return zone, distance


def inflated_grid(cost: CostGrid, occupancy: npt.NDArray[np.integer[Any]]) -> npt.NDArray[np.int8]:
    """The /uav/planner/inflated cells: 100 obstacle, 1..99 inflated zone (99 next to an
    obstacle, falling with the distance), 0 free, -1 unknown; indexed like ``occupancy``."""
    out = np.zeros(cost.shape, dtype=np.int8)
    zone, distance = zone_distance(cost)
    if len(zone):
        radius = max(cost.safe_distance, 1)
        shade = np.clip(np.round(99.0 * (radius + 1 - distance) / radius), 1, 99)
        out.ravel()[zone] = shade.astype(np.int8)
    out[cost.blocked] = 100
    out[occupancy < 0] = -1
    return out


def world_to_cell_coordinates(grid: OccupancyGrid, x: float, y: float) -> npt.NDArray[np.float64]:
    """World point (metres) as continuous (row, col) cell coordinates: cell centres are whole
    numbers, so cell ``(i, j)`` spans ``i - 0.5 .. i + 0.5`` and ``j - 0.5 .. j + 0.5``."""
    col, row = world_to_map(float(x), float(y), grid.info.resolution, origin_pose(grid))
    return np.array([row, col], dtype=np.float64)


def _point_box_distance(
    points: npt.NDArray[np.float64], centres: npt.NDArray[np.float64]
) -> npt.NDArray[np.float64]:
    """Distance from each point to the unit square around each centre (paired rows)."""
    gap = np.maximum(np.abs(points - centres) - 0.5, 0.0)
    return np.asarray(np.hypot(gap[:, 0], gap[:, 1]))


def _point_segment_distance(
    points: npt.NDArray[np.float64], pa: npt.NDArray[np.float64], pb: npt.NDArray[np.float64]
) -> npt.NDArray[np.float64]:
    d = pb - pa
    length2 = float(d @ d)
    t = np.zeros(len(points)) if length2 == 0 else np.clip((points - pa) @ d / length2, 0, 1)
    closest = pa + t[:, None] * d
    return np.asarray(np.hypot(*(points - closest).T))


def _segment_hits_boxes(
    pa: npt.NDArray[np.float64], pb: npt.NDArray[np.float64], centres: npt.NDArray[np.float64]
) -> npt.NDArray[np.bool_]:
    """Whether the segment crosses each unit square (slab test, borders included)."""
    d = pb - pa
    t0 = np.zeros(len(centres))
    t1 = np.ones(len(centres))
    for axis in range(2):
        low = centres[:, axis] - 0.5 - pa[axis]
        high = centres[:, axis] + 0.5 - pa[axis]
        if d[axis] == 0:
            outside = (low > 0) | (high < 0)
            t0 = np.where(outside, 2.0, t0)
            continue
        ta, tb = low / d[axis], high / d[axis]
        t0 = np.maximum(t0, np.minimum(ta, tb))
        t1 = np.minimum(t1, np.maximum(ta, tb))
    return np.asarray(t0 <= t1)


def _blocked_near(
    blocked: npt.NDArray[np.bool_], pa: npt.NDArray[np.float64], pb: npt.NDArray[np.float64], m: int
) -> npt.NDArray[np.float64]:
    """The blocked cells (rows of (row, col), sorted) within ``m`` cells (Chebyshev) of a sample
    of the segment from ``pa`` to ``pb``: samples half a cell apart, rounded to cells, wide
    enough that every cell whose square comes within ``m - 1.25`` of the segment is among them.

    The samples run monotonically in both coordinates, one cell at most per step, so the
    samples within ``m`` rows of a cell are a contiguous run whose columns span the run's two
    ends: a blocked cell of the segment's bounding box (grown by ``m``) is near when its column
    lies within ``m`` of that span. Only the box is read, not every sample's window.
    """
    n = max(math.ceil(float(np.hypot(*(pb - pa))) * 2), 1) + 1
    samples = np.rint(pa + np.linspace(0.0, 1.0, n)[:, None] * (pb - pa)).astype(np.int64)
    if samples[-1, 0] < samples[0, 0]:
        samples = samples[::-1]  # rows ascending (columns stay monotonic)
    rows, cols = blocked.shape
    r0, r1 = max(int(samples[0, 0]) - m, 0), min(int(samples[-1, 0]) + m, rows - 1)
    c0 = max(int(samples[:, 1].min()) - m, 0)
    c1 = min(int(samples[:, 1].max()) + m, cols - 1)
    if r0 > r1 or c0 > c1:
        return np.zeros((0, 2), dtype=np.float64)
    box = blocked[r0 : r1 + 1, c0 : c1 + 1]
    if not box.any():
        return np.zeros((0, 2), dtype=np.float64)
    ci, cj = np.nonzero(box)
    ci, cj = ci + r0, cj + c0
    first = np.searchsorted(samples[:, 0], ci - m, side="left")
    last = np.searchsorted(samples[:, 0], ci + m, side="right") - 1
    some = first <= last
    first, last = np.minimum(first, n - 1), np.maximum(last, 0)
    low = np.minimum(samples[first, 1], samples[last, 1]) - m
    high = np.maximum(samples[first, 1], samples[last, 1]) + m
    keep = some & (cj >= low) & (cj <= high)
    return np.stack([ci[keep], cj[keep]], axis=1).astype(np.float64)


def segment_clearance(
    blocked: npt.NDArray[np.bool_], a: npt.ArrayLike, b: npt.ArrayLike, reach: float
) -> float:
    """Distance, in cells, between the segment from ``a`` to ``b`` (continuous (row, col)
    cell coordinates; cell ``(i, j)`` is the unit square around ``(i, j)``) and the nearest
    blocked cell. Only cells within ``reach`` (and a little more) of the segment are looked at:
    ``inf`` when none of them is blocked. The work grows with the segment's length times
    ``reach`` squared, never with the size of the map."""
    pa, pb = np.asarray(a, dtype=np.float64), np.asarray(b, dtype=np.float64)
    near = _blocked_near(blocked, pa, pb, math.ceil(reach + 1.25))
    if len(near) == 0:
        return math.inf
    if _segment_hits_boxes(pa, pb, near).any():
        return 0.0
    # Apart, a segment and a square are nearest at an end of one or a corner of the other.
    ends = np.minimum(
        _point_box_distance(np.broadcast_to(pa, near.shape), near),
        _point_box_distance(np.broadcast_to(pb, near.shape), near),
    )
    corners = np.array([[-0.5, -0.5], [-0.5, 0.5], [0.5, -0.5], [0.5, 0.5]])
    points = (near[:, None, :] + corners[None, :, :]).reshape(-1, 2)
    to_corners = _point_segment_distance(points, pa, pb).reshape(-1, 4).min(axis=1)
    return float(np.minimum(ends, to_corners).min())


def point_clearances(
    blocked: npt.NDArray[np.bool_], points: npt.ArrayLike, reach: float
) -> npt.NDArray[np.float64]:
    """:func:`segment_clearance` of each point (a segment of no length) at once: the distance,
    in cells, from each (row, col) point to the nearest blocked cell among those within
    ``reach`` (and a little more) of it, ``inf`` when none is; the same numbers, one call."""
    p = np.asarray(points, dtype=np.float64).reshape(-1, 2)
    m = math.ceil(reach + 1.25)
    span = np.arange(-m, m + 1)
    offsets = np.stack(np.meshgrid(span, span, indexing="ij"), axis=-1).reshape(-1, 2)
    cells = np.rint(p).astype(np.int64)[:, None, :] + offsets[None, :, :]  # (points, window, 2)
    rows, cols = blocked.shape
    inside = (cells[..., 0] >= 0) & (cells[..., 0] < rows) & (cells[..., 1] >= 0)
    inside &= cells[..., 1] < cols
    near = np.zeros(inside.shape, dtype=bool)
    near[inside] = blocked[cells[..., 0][inside], cells[..., 1][inside]]
    centres = cells.astype(np.float64)
    here = p[:, None, :]
    # On or inside a blocked square (its border included): 0.
    inside_box = np.all((centres - 0.5 - here <= 0) & (centres + 0.5 - here >= 0), axis=-1)
    gap = np.maximum(np.abs(here - centres) - 0.5, 0.0)
    distance = np.hypot(gap[..., 0], gap[..., 1])
    for corner in ((-0.5, -0.5), (-0.5, 0.5), (0.5, -0.5), (0.5, 0.5)):
        to = centres + np.array(corner) - here
        distance = np.minimum(distance, np.hypot(to[..., 0], to[..., 1]))
    out = np.where(near, distance, np.inf).min(axis=1, initial=np.inf)
    out[np.any(near & inside_box, axis=1)] = 0.0
    return np.asarray(out)


def cut_to_clearance(
    blocked: npt.NDArray[np.bool_], path: npt.ArrayLike, reach: float
) -> tuple[npt.NDArray[np.int64], npt.NDArray[np.float64] | None]:
    """The path (cells, (row, col)) up to the last point before it first comes nearer than
    ``reach`` cells to a blocked cell, for a path that walks the inflated zone to a goal there:
    the cells kept and, when the path ends partway along the segment after them, that end point
    (else None). A path that begins nearer (a start in the zone) is looked at from its first
    point that keeps ``reach``; the way out to it is flown.

    Points are looked at one grid step apart along each segment: a grid path's cells, and on
    an any-angle planner's longer segment the points where it crosses the next row or column
    (centres), each with the way to it from the segment's start keeping ``reach`` too. So a
    grid path ends at its last cell before the first that does not keep ``reach`` (a zone cell
    next to an obstacle on fine cells: its centre is half a cell off), and an any-angle path
    partway along that segment, not back at the turning point before it. The first cell is
    always kept."""
    cells = np.asarray(path, dtype=np.int64).reshape(-1, 2)
    clear = point_clearances(blocked, cells, reach) >= reach
    if not clear.any():
        return cells[:1], None
    first = int(np.argmax(clear))
    later = np.flatnonzero(~clear[first:])
    if len(later) == 0:
        return cells, None
    k = first + int(later[0])  # the first point nearer than reach, after one that keeps it
    a, b = cells[k - 1].astype(np.float64), cells[k].astype(np.float64)
    steps = int(np.abs(b - a).max())
    if steps < 2:
        return cells[:k], None
    # The way from ``a`` keeps less the farther it goes: the last step that keeps ``reach``
    # is found by bisection (step 0, ``a`` itself, keeps it).
    low, high = 0, steps  # ``low`` keeps it, ``high`` (``b``) does not
    while high - low > 1:
        mid = (low + high) // 2
        point = a + (b - a) * (mid / steps)
        if segment_clearance(blocked, a, point, reach) >= reach:
            low = mid
        else:
            high = mid
    return cells[:k], (a + (b - a) * (low / steps) if low > 0 else None)


def keep_clear(
    raw: npt.NDArray[np.int64],
    simplified: npt.NDArray[np.int64],
    blocked: npt.NDArray[np.bool_],
    reach: float,
) -> npt.NDArray[np.int64]:
    """``simplified`` (a subsequence of the planner's path ``raw``), with every straight
    segment that passes nearer than ``reach`` cells to an obstacle replaced by ``raw``'s
    turning cells between its ends, each of their segments kept clear in turn: flown as it is
    when it keeps ``reach``, else by grid steps (:func:`grid_steps`, which never cut an
    obstacle's corner). ``raw`` may be an any-angle planner's turning points, whose own
    segments can pass a corner as near as its line of sight allows."""
    if len(simplified) < 2:
        return simplified

    def clear_steps(a: npt.NDArray[np.int64], b: npt.NDArray[np.int64]) -> list[Any]:
        """The waypoints after ``a`` that fly from ``a`` to ``b`` keeping ``reach``."""
        if segment_clearance(blocked, a, b, reach) >= reach:
            return [b]
        return list(grid_steps(blocked, a, b)[1:])

    # Where each kept waypoint sits on the grid path (both run from start to goal).
    path = [tuple(c) for c in raw.tolist()]
    positions = []
    k = 0
    for cell in simplified.tolist():
        while k < len(path) and path[k] != tuple(cell):
            k += 1
        positions.append(k)
    out = [simplified[0]]
    for n in range(len(simplified) - 1):
        i, j = positions[n], positions[n + 1]
        a, b = simplified[n], simplified[n + 1]
        if j - i <= 1 or segment_clearance(blocked, a, b, reach) >= reach:
            out.extend(clear_steps(a, b))
            continue
        turns = drop_collinear(raw[i : j + 1])
        for c, d in itertools.pairwise(turns):
            out.extend(clear_steps(c, d))
    return np.asarray(out, dtype=np.int64)


def grid_steps(
    blocked: npt.NDArray[np.bool_], a: npt.NDArray[np.int64], b: npt.NDArray[np.int64]
) -> npt.NDArray[np.int64]:
    """The turning cells of a grid path from ``a`` to ``b`` around ``blocked``, ``a`` and ``b``
    included; ``[a, b]`` when there is none. An any-angle planner's line of sight may pass an
    obstacle's corner closer than the drone's radius; grid steps through cell centres never
    cut one."""
    if np.abs(b - a).max() <= 1:
        return np.asarray([a, b], dtype=np.int64)
    try:
        path = grid_search(blocked, tuple(int(v) for v in a), tuple(int(v) for v in b)).path
    except PlanningError:  # an end in an obstacle: nothing better to fly
        path = None
    if path is None:
        return np.asarray([a, b], dtype=np.int64)
    return drop_collinear(np.asarray(path, dtype=np.int64))


def search_message(result: PlanResult | None, width: int) -> Int32MultiArray:
    """The /uav/planner/search message of a search (empty when nothing was recorded)."""
    expanded = np.zeros((0, 2), np.int64)
    frontier = np.zeros((0, 2), np.int64)
    if result is not None:
        if result.expansion_order is not None:
            expanded = result.expansion_order
        if result.open_cells is not None:
            frontier = result.open_cells
    # Cells are (row = y, col = x): the ROS index is x + width * y.
    data = np.concatenate(
        [expanded[:, 1] + width * expanded[:, 0], frontier[:, 1] + width * frontier[:, 0]]
    ).astype(np.int32)
    layout = MultiArrayLayout(
        dim=[
            MultiArrayDimension(label="expanded", size=len(expanded), stride=len(expanded)),
            MultiArrayDimension(label="frontier", size=len(frontier), stride=len(frontier)),
        ]
    )
    return Int32MultiArray(layout=layout, data=data)


#: How often (graph seconds) a wall-clock node looks for its worker's answer.
WORKER_POLL_S = 0.02


@dataclass(frozen=True)
class _Job:
    """The goal a worker is planning for."""

    goal: Vec
    goal_cell: tuple[int, int]


class PathPlanner(StackNode):
    """Plans and feeds waypoints (see the module docstring)."""

    DEFAULT_NAME = "path_planner"

    def setup(self, args: tuple[str, ...]) -> None:
        self.reject_args(args)
        self.params = self.load_params(PathPlannerParams)
        self.grid: OccupancyGrid | None = None
        # int16, as planners are handed a map: converted once per map, not per goal
        self.occupancy: npt.NDArray[np.int16] | None = None
        self.cost: CostGrid | None = None
        self._path_cost: CostGrid | None = None  # the cost grid the path was planned on
        self.position: Vec | None = None
        self.goal: Vec | None = None
        self.waypoints: list[Vec] = []
        self.radii: list[float] = []
        self.index = 0
        self.status = "idle"
        self.plans = 0
        self.plan_due = False
        self.stop: Vec | None = None
        self.stop_why = ""
        self.applied = self._private_params()
        self.path_pub = self.create_publisher("/uav/path", Path, latch=True, queue_size=1)
        self.request = self.create_publisher("/uav/input/position_request", Vector3, queue_size=10)
        self.inflated = self.create_publisher(
            "/uav/planner/inflated", OccupancyGrid, latch=True, queue_size=1
        )
        self.search = self.create_publisher("/uav/planner/search", Int32MultiArray, queue_size=1)
        self.status_pub = self.create_publisher(
            "/uav/planner/status", String, latch=True, queue_size=10
        )
        self.create_subscription("/map", OccupancyGrid, self._on_map, queue_size=1)
        self.create_subscription("/uav/sensors/gps", PoseStamped, self._on_gps, queue_size=1)
        self.create_subscription("/uav/input/goal", Vector3, self._on_goal, queue_size=10)
        self.create_subscription("/uav/sensors/at_waypoint", Bool, self._on_at_waypoint)
        self.create_subscription("/uav/safety/refused", Vector3, self._on_refused)
        self.create_service("~reconfigure", Trigger, self._on_reconfigure)
        # The user's planner (a file, a module, an entry point) and the plan it is working on.
        self.worker: PlannerWorker | None = None
        self.job: _Job | None = None
        self.replan = False  # a plan was asked for while the worker was busy
        self.sim_clock = (
            isinstance(self.transport, LocalGraph) and self.transport.clock.mode is ClockMode.SIM
        )
        self._start_worker()
        if not self.sim_clock:
            self.create_timer(WORKER_POLL_S, self._poll_worker)
        self._publish_status("idle", "")

    def _start_worker(self) -> None:
        """Start the worker of an external planner (stopping any other first)."""
        if self.worker is not None:
            self.worker.close()
            self.worker, self.job = None, None
        if is_external(self.params.planner):
            self.worker = PlannerWorker(self.params.planner, self.params.planner_parameters)
            self.log.info(
                f"planner {self.worker.label} runs in a worker process (pid "
                f"{self.worker.pid}); planner_timeout {self.params.planner_timeout:g} s"
            )

    @property
    def planner_label(self) -> str:
        """The planner as messages name it: ``astar``, ``my_astar.py:AStarPlanner``."""
        return self.worker.label if self.worker is not None else self.params.planner

    def close(self) -> None:
        worker = getattr(self, "worker", None)
        if worker is not None:
            worker.close()
            self.worker = None
        super().close()

    # --- status -------------------------------------------------------------------------------

    def _publish_status(self, state: str, reason: str) -> None:
        self.status = state
        goal = self.goal
        doc = {
            "state": state,
            # JSON has no NaN: a goal that is not finite is reported as null (the reason says).
            "goal": list(goal) if goal is not None and all(map(math.isfinite, goal)) else None,
            "reason": reason,
            "waypoint": self.index,
            "waypoints": len(self.waypoints),
            "plans": self.plans,
            "stop": list(self.stop) if self.stop is not None else None,
        }
        self.status_pub.publish(String(data=json.dumps(doc)))

    @property
    def flying(self) -> bool:
        """Whether a goal is being followed (or waits for a map or a pose)."""
        return self.goal is not None and self.status in ("following", "waiting", "planning")

    def _fail(self, reason: str, *, hold: bool = True) -> None:
        goal = self.goal
        where = f"goal ({goal[0]:g}, {goal[1]:g}, {goal[2]:g})" if goal else "goal"
        self.log.error(f"cannot reach {where}: {reason}; holding position")
        self.waypoints = []
        self.index = 0
        self.plan_due = False
        self.stop, self.stop_why = None, ""
        self.path_pub.publish(Path(header=self.header("map")))  # no path is being flown now
        if hold and self.position is not None:
            x, y, z = self.position
            self.request.publish(Vector3(x=x, y=y, z=z))
        self._publish_status("failed", reason)

    # --- inputs -------------------------------------------------------------------------------

    def _on_map(self, grid: OccupancyGrid) -> None:
        problem = grid_problem(grid)
        if problem is None:
            try:
                occupancy = np.array(grid_to_array(grid), dtype=np.int16)
                cost = build_cost_grid(occupancy, self.params.options(grid.info.resolution))
            except (MapError, PlanningError) as exc:
                problem = str(exc)
        if problem is not None:
            self.log.error(f"ignoring the map on /map: {problem}")
            return
        previous = self.cost
        self.grid, self.occupancy, self.cost = grid, occupancy, cost
        if previous is None or previous.safe_distance != cost.safe_distance:
            self._note_margin()
        self._publish_inflated()
        if self.flying:
            # A map being discovered changes every second: with ~replan "blocked" only a
            # change in the way of the rest of the path replans.
            if self.params.replan == "always" or not self._path_still_clear(cost):
                self._plan()
        else:  # a path drawn over the old map is no path over this one
            self.path_pub.publish(Path(header=self.header("map")))

    def _path_still_clear(self, cost: CostGrid) -> bool:
        """Whether what is left of the path (from the drone to the waypoints still to fly)
        crosses no obstacle of ``cost`` and no cell it inflates that the path's own map left
        clear: then a new map (one being discovered) needs no new plan."""
        planned = self._path_cost
        if (
            self.status != "following"
            or planned is None
            or planned.shape != cost.shape
            or self.grid is None
            or self.position is None
            or self.index >= len(self.waypoints)
        ):
            return False
        points = [self.position, *self.waypoints[self.index :]]
        cells = np.array([world_to_cell_coordinates(self.grid, p[0], p[1]) for p in points])
        newly = cost.blocked | (cost.inflated & ~planned.inflated)
        rows, cols = cost.shape
        for a, b in itertools.pairwise(cells):
            n = math.ceil(float(np.hypot(*(b - a))) / 0.25) + 2
            line = np.rint(np.linspace(a, b, n)).astype(np.intp)
            inside = (line[:, 0] >= 0) & (line[:, 0] < rows) & (line[:, 1] >= 0)
            inside &= line[:, 1] < cols
            line = line[inside]
            if newly[line[:, 0], line[:, 1]].any():
                return False
        return True

    def _publish_inflated(self) -> None:
        if self.grid is None or self.cost is None or self.occupancy is None:
            return
        cells = inflated_grid(self.cost, self.occupancy)
        self.inflated.publish(
            OccupancyGrid(header=self.header("map"), info=self.grid.info, data=cells.ravel())
        )

    def _on_gps(self, msg: PoseStamped) -> None:
        here = self.pose_position(msg, "/uav/sensors/gps")
        if here is None:
            return
        first = self.position is None
        self.position = here
        if first and self.goal is not None and self.status == "waiting":
            self._plan()

    def _on_goal(self, msg: Vector3) -> None:
        problem = vector_problem(msg)
        self.goal = (float(msg.x), float(msg.y), float(msg.z))
        self.waypoints, self.index = [], 0
        self.stop, self.stop_why = None, ""
        if problem is not None:
            self._fail(f"the goal is not usable: {problem}")
            return
        self.log.info(f"new goal ({msg.x:g}, {msg.y:g}, {msg.z:g})")
        if self.grid is None or self.cost is None or self.position is None:
            self._plan()  # it says what the goal waits for
            return
        # Say "planning" first and plan once what is queued before it is out (this status,
        # the goal on its way to the page and to `topic echo`): a first plan may take seconds
        # while the planners compile, and nobody should watch silence meanwhile.
        self._publish_status("planning", f"planning with {self.planner_label}")
        if not self.plan_due:
            self.plan_due = True
            self.transport.create_timer(self.name, _SOON_S, self._plan_when_due, oneshot=True)

    def _plan_when_due(self) -> None:
        # a goal given up meanwhile (one not finite) or a node closed has no plan due
        if self.plan_due and self.status == "planning" and not self._closed:
            self._plan()

    def _on_at_waypoint(self, msg: Bool) -> None:
        if not msg.data or self.status != "following" or self.position is None:
            return
        if self.index >= len(self.waypoints):
            return
        # A report may predate the controller hearing of the new waypoint: check the pose too.
        if math.dist(self.position, self.waypoints[self.index]) > self.radii[self.index]:
            return
        self.index += 1
        if self.index >= len(self.waypoints):
            goal = self.goal or self.waypoints[-1]
            where = f"goal ({goal[0]:g}, {goal[1]:g}, {goal[2]:g})"
            stopped = self._stop_note("stopped at")
            self.log.info(f"{where} reached; {stopped}" if stopped else f"{where} reached")
            self.path_pub.publish(Path(header=self.header("map")))  # nothing left to fly
            self._publish_status("reached", stopped)
            return
        self._send_waypoint()

    def _on_refused(self, msg: Vector3) -> None:
        if self.status != "following" or self.index >= len(self.waypoints):
            return
        if math.dist((msg.x, msg.y, msg.z), self.waypoints[self.index]) < 1e-6:
            self._fail(
                f"waypoint ({msg.x:g}, {msg.y:g}, {msg.z:g}) was refused by state_safety "
                "(outside the virtual cage)",
                hold=False,
            )

    def _private_params(self) -> dict[str, object]:
        """This node's private parameters as the parameter server holds them, by full name."""
        prefix = self.name + "/"
        names = [n for n in self.transport.param_names() if n.startswith(prefix)]
        return {n: self.transport.get_param(n) for n in names}

    def _restore_params(self) -> None:
        """Set the private parameters back to those of the last accepted configuration (a
        parameter that was not set then is removed): a refused value must not stay on the
        parameter server while the node runs with another."""
        now = self._private_params()
        for name, value in self.applied.items():
            if name not in now or now[name] != value:
                self.transport.set_param(name, value)
        for name in set(now) - set(self.applied):
            self.transport.delete_param(name)

    def _on_reconfigure(self, request: TriggerRequest) -> TriggerResponse:
        try:
            params = self.load_params(PathPlannerParams)
        except ParameterError as exc:
            self._restore_params()
            p = self.params
            kept = f"safe_distance={p.safe_distance} planner={p.planner}"
            return TriggerResponse(
                success=False, message=f"{exc}; kept {kept} (the parameters are set back)"
            )
        previous = self.params
        self.params = params
        self.applied = self._private_params()
        if (params.planner, params.planner_parameters) != (
            previous.planner,
            previous.planner_parameters,
        ) or (self.worker is None and is_external(params.planner)):
            self._start_worker()
        if self.occupancy is not None:
            resolution = self.grid.info.resolution if self.grid is not None else None
            self.cost = build_cost_grid(self.occupancy, params.options(resolution))
            self._note_margin()
            self._publish_inflated()
        if self.flying:
            self._plan()
        text = (
            f"safe_distance={params.safe_distance} planner={params.planner} "
            f"simplify={params.simplify} inflation={params.inflation}"
        )
        self.log.info(f"reconfigured: {text}")
        return TriggerResponse(success=True, message=text)

    def _note_margin(self) -> None:
        """Say in one line when the map's cells raise the safe distance planned with."""
        if self.cost is None or self.grid is None:
            return
        n, used = self.params.safe_distance, self.cost.safe_distance
        if used > n:
            res = self.grid.info.resolution
            self.log.warn(
                f"safe_distance {n} cell{'s' * (n != 1)} keeps the path's cell centres "
                f"{(n + 0.5) * res:g} m from obstacles on this map's {res:g} m cells, nearer "
                f"than min_clearance {self.params.min_clearance:g} m (the drone's radius and "
                f"tracking error): planning with {used} cell{'s' * (used != 1)}"
            )

    # --- planning -----------------------------------------------------------------------------

    def _plan(self) -> None:
        self.plan_due = False  # whatever asked for it, this plan is the one that was due
        goal = self.goal
        if goal is None:
            return
        if self.grid is None or self.cost is None or self.position is None:
            missing = "a map on /map" if self.grid is None else "a pose on /uav/sensors/gps"
            self.log.info(f"goal ({goal[0]:g}, {goal[1]:g}, {goal[2]:g}) waits for {missing}")
            self._publish_status("waiting", f"waiting for {missing}")
            return
        grid, cost = self.grid, self.cost
        x, y, _ = self.position
        try:
            sx, sy = world_to_cell(grid, x, y)
        except MapError as exc:
            self._fail(f"the drone is off the map: {exc}")
            return
        try:
            gx, gy = world_to_cell(grid, goal[0], goal[1])
        except MapError as exc:
            self._fail(f"the goal is off the map: {exc}")
            return
        if self.worker is not None and self.worker.busy:
            self.replan = True  # planned afresh when the worker's current answer comes in
            return
        self.plans += 1
        if self.status != "planning":
            self._publish_status("planning", f"planning with {self.planner_label}")
        occupancy = self.occupancy
        watched = self._search_watched()
        try:
            if self.worker is not None:
                problem = prepare_problem(
                    cost,
                    (sy, sx),
                    (gy, gx),
                    corner_cutting=self.params.corner_cutting,
                    occupancy=occupancy,
                )
                self._submit(problem, goal, (gy, gx))
                return
            result = plan_on_cost_grid(
                cost,
                (sy, sx),
                (gy, gx),
                planner=self.params.planner,
                planner_parameters=self.params.planner_parameters,
                corner_cutting=self.params.corner_cutting,
                record_search=watched,
                occupancy=occupancy,
            )
        except NoPathError as exc:
            self._publish_search(exc.result, watched)
            self._fail(str(exc))
            return
        except GoalOccupiedError:
            self._fail(
                f"the goal lies in map cell (x={gx}, y={gy}), which is "
                f"{self._cell_note(gx, gy)}: no path can end there"
            )
            return
        except StartOccupiedError:
            self._fail(
                f"the drone at ({x:g}, {y:g}) m is in map cell (x={sx}, y={sy}), "
                f"which is {self._cell_note(sx, sy)}: no path can start there"
            )
            return
        except PlanningError as exc:
            self._fail(str(exc))
            return
        except Exception as exc:
            # A fault inside the planner must not leave the drone flying an old path: hold,
            # and say so (the traceback goes to the Python log).
            self.log.error(f"planner {self.params.planner} failed: {type(exc).__name__}: {exc}")
            logging.getLogger(__name__).exception("planner failure")
            self._fail(f"the planner failed: {type(exc).__name__}")
            return
        self._publish_search(result, watched)
        self._follow(result, goal, (gy, gx))

    def _search_watched(self) -> bool:
        """Whether anyone listens to /uav/planner/search: only then is a search recorded and
        published (on a big map the expansion order is millions of cells, and recording it
        costs more than the search). A graph that cannot say (its master or bridge does not
        answer) gets the search, as every plan did before."""
        try:
            return self.search.subscriber_count() > 0
        except Exception:
            return True

    def _publish_search(self, result: PlanResult | None, watched: bool | None = None) -> None:
        """Publish ``result``'s search when anyone listens (``watched``: already asked)."""
        if watched is None:
            watched = self._search_watched()
        if self.grid is not None and watched:
            self.search.publish(search_message(result, self.grid.info.width))

    def _cell_note(self, x: int, y: int) -> str:
        """What map cell (x, y) holds, in the map's terms: "occupied (100)", "unknown (-1)"."""
        if self.occupancy is None:
            return "an obstacle"
        value = int(self.occupancy[y, x])
        return "unknown (-1)" if value < 0 else f"occupied ({value})"

    # --- the user's planner, in its worker -----------------------------------------------------

    def _submit(self, problem: SearchProblem, goal: Vec, goal_cell: tuple[int, int]) -> None:
        """Hand ``problem`` to the worker; the drone holds where it is until the answer."""
        assert self.worker is not None
        self.waypoints, self.index = [], 0
        if self.position is not None:
            x, y, z = self.position
            self.request.publish(Vector3(x=x, y=y, z=z))
        self.replan = False
        self.job = _Job(goal=goal, goal_cell=goal_cell)
        self.worker.submit(problem)
        if self.sim_clock:
            # Simulated time stands still while the executor waits, as for a built-in planner.
            self._on_answer(self.worker.plan_answer(self.params.planner_timeout))

    def _poll_worker(self) -> None:
        """(Wall clock) take the worker's answer when it is there; abandon a plan that has
        taken longer than ``~planner_timeout``."""
        worker = self.worker
        if worker is None:
            return
        self._log_load_report()
        if not worker.busy:
            return
        answer = worker.collect(0.0)
        if answer is None and worker.busy_seconds > self.params.planner_timeout:
            answer = worker.give_up(self.params.planner_timeout)
        if answer is not None:
            self._on_answer(answer)

    def _log_load_report(self) -> None:
        """Say in the log how loading the user's planner went, once per worker process."""
        report = self.worker.load_report() if self.worker is not None else None
        if isinstance(report, PlannerFailure):
            self.log.error(f"cannot load the planner: {report}\n{report.traceback}")
        elif report is not None and self.worker is not None:
            self.log.info(f"planner {self.worker.label} loaded ({report})")

    def _on_answer(self, answer: WorkerAnswer) -> None:
        self._log_load_report()
        job, self.job = self.job, None
        # Said before a failure (the failure is the last word) or after a plan (the page's log
        # line then ends with it).
        if answer.reloaded and answer.error is not None:
            self.log.info(f"reloaded {answer.reloaded}")
        if job is None or self.replan or job.goal != self.goal or self.grid is None:
            # The goal, the map or the planner changed meanwhile: this answer is for nothing.
            if answer.reloaded and answer.error is None:
                self.log.info(f"reloaded {answer.reloaded}")
            self._plan()
            return
        if answer.error is not None:
            error = answer.error
            if isinstance(error, NoPathError):
                self._publish_search(None)
            if isinstance(error, PlannerFailure) and error.traceback:
                self.log.error(f"{error}\n{error.traceback}")
            self._fail(str(error))
            return
        assert answer.result is not None
        self._publish_search(answer.result)
        self._follow(answer.result, job.goal, job.goal_cell)
        if answer.reloaded:
            self.log.info(f"reloaded {answer.reloaded}")

    def _follow(self, result: PlanResult, goal: Vec, goal_cell: tuple[int, int]) -> None:
        if self.grid is None or self.cost is None:
            return
        raw = np.asarray(result.cells)
        cells = raw.astype(np.float64)
        reach = self.params.min_clearance / self.grid.info.resolution
        in_zone = self.cost.classes[goal_cell] != FREE
        short = False
        end: npt.NDArray[np.float64] | None = None
        if in_zone and len(raw) > 1:
            # The path walks the zone to a goal there; a point nearer than min_clearance to an
            # obstacle is not flown to: the path ends at the last one before the first such.
            kept, end = cut_to_clearance(self.cost.blocked, raw, reach)
            short = len(kept) < len(raw)
            raw = kept
            cells = raw.astype(np.float64)
        if self.params.simplify:
            cells = keep_clear(
                raw, simplify_path(raw, self.cost.inflated), self.cost.blocked, reach
            ).astype(np.float64)
        if end is not None:
            cells = np.concatenate([cells, [end]])
        # The exact goal point is flown when its cell keeps the safe distance and the last
        # segment toward it keeps its clearance; otherwise the goal cell's centre.
        exact = world_to_cell_coordinates(self.grid, goal[0], goal[1])
        previous = cells[-2] if len(cells) > 1 else cells[-1]
        if not in_zone and (segment_clearance(self.cost.blocked, previous, exact, reach) >= reach):
            head = cells[:-1] if len(cells) > 1 else cells  # a one-cell path keeps its start
            cells = np.concatenate([head, [exact]])
        # cells are (row = y index, col = x index); cells_to_world takes (x index, y index).
        xy = cells_to_world(self.grid, cells[:, ::-1])
        points = [(float(px), float(py), goal[2]) for px, py in xy]
        # The drone stands in the start cell: fly from where it is to the next waypoint, unless
        # that line would pass nearer an obstacle than the path does; then via the cell centre.
        flown = points[1:] if len(points) > 1 else points
        if len(points) > 1 and self.position is not None:
            here = world_to_cell_coordinates(self.grid, self.position[0], self.position[1])
            if segment_clearance(self.cost.blocked, here, cells[1], reach) < min(
                reach, segment_clearance(self.cost.blocked, cells[0], cells[1], reach)
            ):
                flown = points
        self.waypoints, self.index = flown, 0
        self._path_cost = self.cost
        self.radii = self._advance_radii(flown)
        self.stop = flown[-1]
        self.stop_why = self._stop_why(goal, flown[-1], in_zone, short)
        header = self.header("map")
        # Drawn from where the drone is, not from its cell's centre.
        shown = flown
        if self.position is not None:
            shown = [(self.position[0], self.position[1], goal[2]), *flown]
        poses = [
            PoseStamped(header=header, pose=Pose(position=Point(x=px, y=py, z=pz)))
            for px, py, pz in shown
        ]
        self.path_pub.publish(Path(header=header, poses=poses))
        self.log.info(
            f"planned {len(flown)} waypoint{'' if len(flown) == 1 else 's'} ({result.cost:.1f} cells, {result.expanded} "
            f"expanded, {result.planner}) to ({goal[0]:g}, {goal[1]:g}, {goal[2]:g})"
        )
        if self.stop_why:
            self.log.info(self._stop_note("the path ends at"))
        self._send_waypoint()

    def _stop_why(self, goal: Vec, stop: Vec, in_zone: bool, short: bool = False) -> str:
        """Why the path ends at ``stop`` and not at the goal point; "" when it ends there.
        ``short``: the path ends before the goal's cell, as the way there comes too near an
        obstacle."""
        if math.dist(goal[:2], stop[:2]) < 1e-6:
            return ""
        if in_zone:
            n = self.cost.safe_distance if self.cost is not None else self.params.safe_distance
            lead = f"the goal is within the safe distance ({n} cell{'s' * (n != 1)}) of an obstacle"
            if short:
                return (
                    f"{lead} and the way to it comes nearer than min_clearance "
                    f"({self.params.min_clearance:g} m), so the path ends at the last point "
                    "before that"
                )
            return f"{lead}, so the path ends at the centre of its cell"
        return (
            f"the last stretch to the goal would pass nearer than {self.params.min_clearance:g} "
            "m to an obstacle, so the path ends at the centre of its cell"
        )

    def _stop_note(self, lead: str) -> str:
        """``lead`` and where the path ends, how far from the goal, and why; "" when it ends
        at the goal point itself."""
        goal, stop = self.goal, self.stop
        if not self.stop_why or goal is None or stop is None:
            return ""
        return (
            f"{lead} ({stop[0]:.2f}, {stop[1]:.2f}, {stop[2]:g}), "
            f"{math.dist(goal[:2], stop[:2]):.2f} m from the goal ({goal[0]:g}, {goal[1]:g}, "
            f"{goal[2]:g}): {self.stop_why}"
        )

    def _advance_radii(self, waypoints: list[Vec]) -> list[float]:
        """How near the drone must come to each waypoint before the next one is sent, metres:
        ``~waypoint_tolerance``, less near obstacles so that turning early never takes the drone
        nearer than ``~min_clearance`` to one (at least a tenth of the tolerance)."""
        tolerance = self.params.waypoint_tolerance
        if self.grid is None or self.cost is None:
            return [tolerance] * len(waypoints)
        res = self.grid.info.resolution
        here = [world_to_cell_coordinates(self.grid, w[0], w[1]) for w in waypoints]
        reach = (tolerance + self.params.min_clearance) / res
        clearances = point_clearances(self.cost.blocked, here, reach) * res
        floor = 0.1 * tolerance
        return [
            min(tolerance, max(c - self.params.min_clearance, floor)) for c in clearances.tolist()
        ]

    def _send_waypoint(self) -> None:
        x, y, z = self.waypoints[self.index]
        self.request.publish(Vector3(x=x, y=y, z=z))
        self._publish_status("following", self._stop_note("the path ends at"))
