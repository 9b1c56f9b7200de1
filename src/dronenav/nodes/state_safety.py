"""state_safety: the geofence and mission state between the planner and the controller.

Subscribes ``/uav/input/position_request`` (geometry_msgs/Vector3), ``/uav/sensors/gps`` and
``/map_metadata``; publishes ``/uav/input/position`` (the accepted setpoint), ``/uav/state``
(std_msgs/String, latched: ``HOVERING``, ``VERIFYING`` or ``MOVING``) and
``/uav/safety/refused`` (geometry_msgs/Vector3: each request it refused). Service
``~toggle_cage`` (std_srvs/SetBool) turns the virtual cage on or off.

A request is VERIFYING while it is checked against the virtual cage: ``|x| <= virtual_cage/x``,
``|y| <= virtual_cage/y``, ``0 <= z <= virtual_cage/z`` (metres), each bound kept 5 cm inside
(``REQUEST_MARGIN``: the drone settling on a request at the boundary would overshoot it). A half-extent that is not set
falls back to the loaded map's bounds (x, y) and 10 m (z). Inside: forwarded, MOVING until the
drone is within ``~acceptance_range`` of it, then HOVERING. Outside: refused and logged, and the
drone is told to hold where it is (HOVERING).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from dronenav.inputs import range_problem
from dronenav.maps import MAX_MAP_METRES, world_bounds
from dronenav.msgs import (
    MapMetaData,
    PoseStamped,
    SetBool,
    SetBoolRequest,
    SetBoolResponse,
    String,
    Vector3,
)
from dronenav.nodes._common import StackNode, vector_problem

HOVERING = "HOVERING"
VERIFYING = "VERIFYING"
MOVING = "MOVING"

#: The cage's height when ``virtual_cage/z`` is not set, metres.
DEFAULT_CAGE_HEIGHT = 10.0

#: How far inside the cage's sides and top a request must lie, metres: the drone settles on a
#: setpoint with an overshoot of up to a centimetre, so a request on the boundary itself would
#: take it out of the cage. The floor needs none (the ground holds the drone).
REQUEST_MARGIN = 0.05


#: The cage's physical ranges: half extents as large as the largest map, 1 km up.
_CAGE_SIDE = (0.1, MAX_MAP_METRES, "m")
_CAGE_HEIGHT = (0.1, 1000.0, "m")
_ACCEPTANCE = (0.001, 100.0, "m")


@dataclass(frozen=True)
class StateSafetyParams:
    """Parameters of state_safety (private, ``~name``).

    Attributes:
        cage_x, cage_y, cage_z: the cage's half extents in x and y and its height, metres
            (``~virtual_cage/x`` etc.); None: the map's bounds, and 10 m up.
        acceptance_range: a request is reached within this distance, metres.
    """

    cage_x: float | None = field(default=None, metadata={"ros_name": "virtual_cage/x"})
    cage_y: float | None = field(default=None, metadata={"ros_name": "virtual_cage/y"})
    cage_z: float | None = field(default=None, metadata={"ros_name": "virtual_cage/z"})
    acceptance_range: float = 0.5

    def __post_init__(self) -> None:
        for name, value, (low, high, unit) in (
            ("virtual_cage/x", self.cage_x, _CAGE_SIDE),
            ("virtual_cage/y", self.cage_y, _CAGE_SIDE),
            ("virtual_cage/z", self.cage_z, _CAGE_HEIGHT),
            ("acceptance_range", self.acceptance_range, _ACCEPTANCE),
        ):
            problem = None if value is None else range_problem(name, value, low, high, unit)
            if problem is not None:
                raise ValueError(problem)
        for name, value in (
            ("virtual_cage/x", self.cage_x),
            ("virtual_cage/y", self.cage_y),
            ("virtual_cage/z", self.cage_z),
        ):
            if value is not None and not value > 0:
                raise ValueError(f"{name} must be a positive number of metres, got {value}")
        if not self.acceptance_range > 0:
            raise ValueError(
                f"acceptance_range must be positive metres, got {self.acceptance_range}"
            )


@dataclass(frozen=True)
class Cage:
    """An axis-aligned box, metres: ``x_min <= x <= x_max`` etc."""

    x_min: float
    x_max: float
    y_min: float
    y_max: float
    z_min: float
    z_max: float

    def contains(self, x: float, y: float, z: float) -> bool:
        """Whether the point (metres) lies in the cage, its boundary included (the drone is
        counted out of the cage beyond it)."""
        return self.admits(x, y, z, 0.0)

    def accepts(self, x: float, y: float, z: float) -> bool:
        """Whether a position request (metres) may be flown: at least :data:`REQUEST_MARGIN`
        inside the sides and the top, so that the drone settling on it stays :meth:`contains`."""
        return self.admits(x, y, z, REQUEST_MARGIN)

    def admits(self, x: float, y: float, z: float, margin: float) -> bool:
        """Whether the point lies ``margin`` metres inside the sides and the top (the one rule
        behind :meth:`contains` and :meth:`accepts`)."""
        return (
            self.x_min + margin <= x <= self.x_max - margin
            and self.y_min + margin <= y <= self.y_max - margin
            and self.z_min <= z <= self.z_max - margin
        )

    def describe(self) -> str:
        return (
            f"x in [{self.x_min:g}, {self.x_max:g}], y in [{self.y_min:g}, {self.y_max:g}], "
            f"z in [{self.z_min:g}, {self.z_max:g}] m"
        )


def cage_for(params: StateSafetyParams, bounds: tuple[float, float, float, float] | None) -> Cage:
    """The cage the parameters describe; ``bounds`` is the map's (x_min, x_max, y_min, y_max)
    in metres, used for the half extents that are not set (unbounded when there is no map)."""
    inf = math.inf
    x_min, x_max, y_min, y_max = bounds if bounds is not None else (-inf, inf, -inf, inf)
    if params.cage_x is not None:
        x_min, x_max = -params.cage_x, params.cage_x
    if params.cage_y is not None:
        y_min, y_max = -params.cage_y, params.cage_y
    z_max = params.cage_z if params.cage_z is not None else DEFAULT_CAGE_HEIGHT
    return Cage(x_min, x_max, y_min, y_max, 0.0, z_max)


def map_bounds(info: MapMetaData) -> tuple[float, float, float, float] | None:
    """(x_min, x_max, y_min, y_max) of a map in metres, or None when its metadata is unusable."""
    res = info.resolution
    position = info.origin.position
    if not (math.isfinite(res) and res > 0 and info.width > 0 and info.height > 0):
        return None
    if not (math.isfinite(position.x) and math.isfinite(position.y)):
        return None
    x_min, y_min, x_max, y_max = world_bounds(info)
    return (x_min, x_max, y_min, y_max)


class StateSafety(StackNode):
    """The virtual cage and the HOVERING / VERIFYING / MOVING state (see the module)."""

    DEFAULT_NAME = "state_safety"

    def setup(self, args: tuple[str, ...]) -> None:
        self.reject_args(args)
        self.params = self.load_params(StateSafetyParams)
        self.cage_enabled = True
        self.bounds: tuple[float, float, float, float] | None = None
        self.cage = cage_for(self.params, None)
        self.position: tuple[float, float, float] | None = None
        self.target: tuple[float, float, float] | None = None
        self.state = ""
        self.setpoint = self.create_publisher("/uav/input/position", Vector3, queue_size=10)
        self.state_pub = self.create_publisher("/uav/state", String, latch=True, queue_size=1)
        self.refused = self.create_publisher("/uav/safety/refused", Vector3, queue_size=10)
        self.create_subscription(
            "/uav/input/position_request", Vector3, self._on_request, queue_size=10
        )
        self.create_subscription("/uav/sensors/gps", PoseStamped, self._on_gps, queue_size=1)
        self.create_subscription("/map_metadata", MapMetaData, self._on_map, queue_size=1)
        self.create_service("~toggle_cage", SetBool, self._on_toggle)
        self._set_state(HOVERING)

    def _set_state(self, state: str) -> None:
        if state != self.state:
            self.state = state
            self.state_pub.publish(String(data=state))

    def _on_map(self, info: MapMetaData) -> None:
        bounds = map_bounds(info)
        if bounds is None:
            self.log.error("ignoring /map_metadata: no positive size or resolution, or bad origin")
            return
        self.bounds = bounds
        self.cage = cage_for(self.params, bounds)
        self.log.info(f"virtual cage: {self.cage.describe()}")

    def _on_toggle(self, request: SetBoolRequest) -> SetBoolResponse:
        self.cage_enabled = bool(request.data)
        text = f"virtual cage {'on' if self.cage_enabled else 'off'}"
        self.log.info(text)
        return SetBoolResponse(success=True, message=text)

    def _on_gps(self, msg: PoseStamped) -> None:
        here = self.pose_position(msg, "/uav/sensors/gps")
        if here is None:
            return
        self.position = here
        target = self.target
        if (
            self.state == MOVING
            and target is not None
            and math.dist(self.position, target) <= self.params.acceptance_range
        ):
            self._set_state(HOVERING)

    def _on_request(self, msg: Vector3) -> None:
        self._set_state(VERIFYING)
        problem = vector_problem(msg)
        if problem is None and self.cage_enabled and not self.cage.accepts(msg.x, msg.y, msg.z):
            where = (
                "outside"
                if not self.cage.contains(msg.x, msg.y, msg.z)
                else (f"within {REQUEST_MARGIN:g} m of the boundary of")
            )
            problem = f"{where} the virtual cage ({self.cage.describe()})"
        if problem is not None:
            self.log.warn(
                f"refused position request ({msg.x}, {msg.y}, {msg.z}): {problem}; hovering"
            )
            self.refused.publish(msg)
            self._hold()
            return
        self.target = (float(msg.x), float(msg.y), float(msg.z))
        self.setpoint.publish(Vector3(x=msg.x, y=msg.y, z=msg.z))
        self._set_state(MOVING)

    def _hold(self) -> None:
        """Stop where the drone is (at the last accepted setpoint before it has flown)."""
        hold = self.position or self.target
        if hold is not None:
            self.target = hold
            self.setpoint.publish(Vector3(x=hold[0], y=hold[1], z=hold[2]))
        self._set_state(HOVERING)
