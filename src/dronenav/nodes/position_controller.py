"""position_controller: from a position setpoint to a velocity command, by a PID per axis.

Subscribes ``/uav/input/position`` (geometry_msgs/Vector3, metres) and ``/uav/sensors/gps``;
publishes ``/uav/input/velocity`` (geometry_msgs/Twist, world frame, m/s) and
``/uav/sensors/at_waypoint`` (std_msgs/Bool, every tick once a setpoint is known: whether the
drone is within ``~waypoint_tolerance`` of it).

With ``~track_segment`` (the default) the PID does not aim at the setpoint itself but at a point
``~lookahead`` metres ahead of the drone's projection on the segment from the previous setpoint
to the new one, with the way back onto the segment weighted ``~cross_track_gain`` times more:
the drone then flies along the planned line instead of cutting across, which keeps it out of
obstacle corners between waypoints.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from dronenav.msgs import Bool, PoseStamped, Twist, Vector3
from dronenav.nodes._common import Range, StackNode, check_ranges, vector_problem

Vec = tuple[float, float, float]

#: The farthest the simulated drone strays from the planned line on a turn with the default
#: gains, metres: path_planner keeps this much beyond the drone's radius between its path and
#: any obstacle (its ``~min_clearance``).
TURN_TRACKING_ERROR = 0.15


#: The physical ranges of the controller's parameters (a 1e20 m/s speed limit is no limit).
_CONTROLLER_RANGES: dict[str, Range] = {
    "max_speed": (0.01, 50.0, "m/s"),
    "waypoint_tolerance": (0.001, 100.0, "m"),
    "rate": (1.0, 1000.0, "Hz"),
    "lookahead": (0.01, 1000.0, "m"),
    "cross_track_slowdown": (0.001, 1000.0, "m"),
    "integral_limit": (0.0, 1000.0, "m s"),
}


@dataclass(frozen=True)
class PositionControllerParams:
    """Parameters of position_controller (private, ``~name``).

    Attributes:
        p, i, d: PID gains, the same on x, y and z (1/s, 1/s^2, dimensionless): velocity
            command in m/s per metre of error, per metre-second of its integral, per m/s of its
            rate of change.
        max_speed: the velocity command's magnitude is clipped to this, m/s.
        waypoint_tolerance: the drone is "at the waypoint" within this distance, metres.
        rate: control rate, Hz.
        track_segment: follow the segment from the previous setpoint (see the module).
        lookahead: how far ahead along the segment the PID aims, metres.
        cross_track_gain: how much more the way back onto the segment weighs than the way
            along it (1: aim at the tracking point itself).
        cross_track_slowdown: off the segment by this much (metres), the drone moves along
            it at half speed; farther off, slower still, so it regains the line first.
        integral_limit: bound on each axis' error integral, metre-seconds (anti-windup).
    """

    p: float = 1.0
    i: float = 0.0
    d: float = 0.3
    max_speed: float = 2.0
    waypoint_tolerance: float = 0.5
    rate: float = 50.0
    track_segment: bool = True
    lookahead: float = 2.0
    cross_track_gain: float = 3.0
    cross_track_slowdown: float = 0.25
    integral_limit: float = 2.0

    def __post_init__(self) -> None:
        check_ranges(self, _CONTROLLER_RANGES)
        for name in ("p", "i", "d", "integral_limit"):
            if getattr(self, name) < 0:
                raise ValueError(f"{name} must be >= 0, got {getattr(self, name)}")
        for name in (
            "max_speed",
            "waypoint_tolerance",
            "rate",
            "lookahead",
            "cross_track_gain",
            "cross_track_slowdown",
        ):
            if not getattr(self, name) > 0:
                raise ValueError(f"{name} must be positive, got {getattr(self, name)}")


def _sub(a: Vec, b: Vec) -> Vec:
    return (a[0] - b[0], a[1] - b[1], a[2] - b[2])


def _norm(a: Vec) -> float:
    return math.sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2])


def tracking_point(start: Vec, end: Vec, position: Vec, lookahead: float) -> Vec:
    """The point ``lookahead`` metres past the projection of ``position`` on the segment
    ``start``-``end``, never beyond ``end``."""
    carrot, _ = _track(start, end, position, lookahead)
    return carrot


def _track(start: Vec, end: Vec, position: Vec, lookahead: float) -> tuple[Vec, Vec | None]:
    """(tracking point, projection of ``position`` on the segment, or None for a segment of
    no length or once the drone is level with ``end`` or beyond it)."""
    seg = _sub(end, start)
    length = _norm(seg)
    if length < 1e-9:
        return end, None
    ux, uy, uz = seg[0] / length, seg[1] / length, seg[2] / length
    rel = _sub(position, start)
    along = max(rel[0] * ux + rel[1] * uy + rel[2] * uz, 0.0)
    if along >= length:
        return end, None
    s = min(along + lookahead, length)
    carrot = (start[0] + ux * s, start[1] + uy * s, start[2] + uz * s)
    projection = (start[0] + ux * along, start[1] + uy * along, start[2] + uz * along)
    return carrot, projection


def tracking_error(
    start: Vec, end: Vec, position: Vec, lookahead: float, cross_gain: float, slowdown: float
) -> Vec:
    """The error the PID sees when following the segment, metres: the along-track part toward
    the tracking point, scaled down by ``1 / (1 + (d / slowdown)^2)`` when the drone is ``d``
    metres off the line (back on the line first, then onward: no cutting across a corner),
    plus ``cross_gain`` times the way back onto the line. Level with ``end`` or past it, the
    error is simply ``end - position``."""
    carrot, projection = _track(start, end, position, lookahead)
    if projection is None:
        return _sub(carrot, position)
    along = _sub(carrot, projection)
    back = _sub(projection, position)
    off = _norm(back)
    scale = 1.0 / (1.0 + (off / slowdown) ** 2)
    return (
        scale * along[0] + cross_gain * back[0],
        scale * along[1] + cross_gain * back[1],
        scale * along[2] + cross_gain * back[2],
    )


def clip_norm(v: Vec, limit: float) -> Vec:
    """``v`` scaled down to length ``limit`` if it is longer (direction kept)."""
    n = _norm(v)
    if n <= limit:
        return v
    k = limit / n
    return (v[0] * k, v[1] * k, v[2] * k)


class PositionController(StackNode):
    """PID position control (see the module docstring)."""

    DEFAULT_NAME = "position_controller"

    def setup(self, args: tuple[str, ...]) -> None:
        self.reject_args(args)
        self.params = self.load_params(PositionControllerParams)
        self.setpoint: Vec | None = None
        self.segment_start: Vec | None = None
        self.position: Vec | None = None
        self._integral = [0.0, 0.0, 0.0]
        self._last_error: Vec | None = None
        self._period = 1.0 / self.params.rate
        self._last_tick = self.now()
        self.velocity = self.create_publisher("/uav/input/velocity", Twist, queue_size=1)
        self.at_waypoint = self.create_publisher("/uav/sensors/at_waypoint", Bool, queue_size=10)
        self.create_subscription("/uav/input/position", Vector3, self._on_setpoint, queue_size=10)
        self.create_subscription("/uav/sensors/gps", PoseStamped, self._on_gps, queue_size=1)
        self.create_timer(self._period, self._tick)

    def _on_gps(self, msg: PoseStamped) -> None:
        here = self.pose_position(msg, "/uav/sensors/gps")
        if here is not None:
            self.position = here

    def _on_setpoint(self, msg: Vector3) -> None:
        problem = vector_problem(msg)
        if problem is not None:
            self.log.warn(f"ignoring position setpoint {msg.to_dict()}: {problem}")
            return
        new = (float(msg.x), float(msg.y), float(msg.z))
        if new == self.setpoint:
            return
        # Join the new segment at the previous setpoint if the drone got there; otherwise
        # (a hold, a refused request, the first setpoint) start it where the drone is.
        old, here = self.setpoint, self.position
        near_old = (
            old is not None
            and here is not None
            and _norm(_sub(here, old)) <= 2 * self.params.waypoint_tolerance
        )
        self.segment_start = old if near_old else here
        self.setpoint = new
        self._integral = [0.0, 0.0, 0.0]
        self._last_error = None  # no derivative kick from the jump of the setpoint

    def _tick(self) -> None:
        now = self.now()
        # The time since the last tick on the graph's clock (one period on a simulated clock).
        dt = now - self._last_tick if now > self._last_tick else self._period
        self._last_tick = now
        if self.position is None:
            return
        if self.setpoint is None:
            self.velocity.publish(Twist())
            return
        here, goal = self.position, self.setpoint
        if self.params.track_segment and self.segment_start is not None:
            p = self.params
            error = tracking_error(
                self.segment_start,
                goal,
                here,
                p.lookahead,
                p.cross_track_gain,
                p.cross_track_slowdown,
            )
        else:
            error = _sub(goal, here)
        command = self._pid(error, dt)
        twist = Twist(linear=Vector3(x=command[0], y=command[1], z=command[2]))
        self.velocity.publish(twist)
        reached = _norm(_sub(goal, here)) <= self.params.waypoint_tolerance
        self.at_waypoint.publish(Bool(data=reached))

    def _pid(self, error: Vec, dt: float) -> Vec:
        p = self.params
        out = []
        for axis in range(3):
            e = error[axis]
            limit = p.integral_limit
            self._integral[axis] = min(max(self._integral[axis] + e * dt, -limit), limit)
            rate = 0.0 if self._last_error is None else (e - self._last_error[axis]) / dt
            out.append(p.p * e + p.i * self._integral[axis] + p.d * rate)
        self._last_error = error
        return clip_norm((out[0], out[1], out[2]), p.max_speed)
