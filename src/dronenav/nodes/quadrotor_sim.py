"""quadrotor_sim: the simulated drone, flying the velocity command, reporting its pose.

Subscribes ``/uav/input/velocity`` (geometry_msgs/Twist, world frame, m/s) and ``/map`` (for the
obstacle columns); publishes ``/uav/sensors/gps`` (geometry_msgs/PoseStamped, frame "map",
orientation included) at ``~rate`` Hz and ``/uav/sensors/collision`` (std_msgs/Bool: true on
entering a collision, false on leaving it). The physics (:mod:`dronenav.sim.quadrotor`) runs at
its own fixed step, so the flight is the same whatever the publishing rate.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields

from dronenav.maps import ORIGIN_LIMIT
from dronenav.msgs import Bool, OccupancyGrid, Point, Pose, PoseStamped, Quaternion, Twist
from dronenav.nodes._common import Range, StackNode, check_ranges
from dronenav.sim.quadrotor import (
    DRONE_RADIUS,
    GRAVITY,
    Quadrotor,
    QuadrotorParams,
    QuadrotorState,
    VelocityCommand,
)
from dronenav.sim.world import ObstacleField

#: The physics defaults, whose single definition is :class:`QuadrotorParams`.
_PHYSICS = QuadrotorParams()
#: The node parameters that are physics constants under the same name (all but ``step``).
PHYSICS_PARAMETERS = tuple(f.name for f in fields(QuadrotorParams) if f.name != "step")


#: The physical ranges of the simulator's parameters; the physics constants are checked by
#: :class:`~dronenav.sim.quadrotor.QuadrotorParams`.
_SIM_RANGES: dict[str, Range] = {
    "physics_rate": (50.0, 100_000.0, "Hz"),
    "rate": (50.0, 10_000.0, "Hz"),
    "start_x": (-ORIGIN_LIMIT, ORIGIN_LIMIT, "m"),
    "start_y": (-ORIGIN_LIMIT, ORIGIN_LIMIT, "m"),
    "start_z": (0.0, 1000.0, "m"),
    "radius": (0.0, 100.0, "m"),
    "hard_landing_speed": (0.0, 1000.0, "m/s"),
    "command_timeout": (0.0, 3600.0, "s"),
}


@dataclass(frozen=True)
class QuadrotorSimParams:
    """Parameters of quadrotor_sim (private, ``~name``).

    Each physics constant takes its default from :class:`~dronenav.sim.quadrotor.QuadrotorParams`
    (its integration step as a rate, ``physics_rate``).

    Attributes:
        mass: kilograms.
        max_thrust: newtons.
        drag: linear drag, N per m/s.
        attitude_tau: roll/pitch time constant, seconds.
        max_tilt: largest commanded tilt, radians.
        velocity_gain: inner velocity loop gain, 1/s.
        physics_rate: fixed integration rate, Hz (1 / the physics step: 200).
        rate: how often the pose is published, Hz (100; at least 50).
        start_x, start_y, start_z: where the drone starts, metres (z = 0: on the ground).
        radius: the drone's radius for obstacle contact, metres.
        hard_landing_speed: touching the ground faster than this (m/s) is a collision.
        command_timeout: without a velocity command for this long (seconds) the drone is told
            to hold still, as a flight controller does when its link drops.
    """

    mass: float = _PHYSICS.mass
    max_thrust: float = _PHYSICS.max_thrust
    drag: float = _PHYSICS.drag
    attitude_tau: float = _PHYSICS.attitude_tau
    max_tilt: float = _PHYSICS.max_tilt
    velocity_gain: float = _PHYSICS.velocity_gain
    physics_rate: float = 1.0 / _PHYSICS.step
    rate: float = 100.0
    start_x: float = 0.0
    start_y: float = 0.0
    start_z: float = 0.0
    radius: float = DRONE_RADIUS
    hard_landing_speed: float = 1.0
    command_timeout: float = 0.5

    def __post_init__(self) -> None:
        check_ranges(self, _SIM_RANGES)
        if not self.rate >= 50:
            raise ValueError(f"rate must be at least 50 Hz, got {self.rate}")
        if not self.physics_rate >= self.rate:
            raise ValueError(
                f"physics_rate ({self.physics_rate} Hz) must be at least rate ({self.rate} Hz)"
            )
        if self.start_z < 0:
            raise ValueError(f"start_z must be >= 0 m (above the ground), got {self.start_z}")
        for name in ("radius", "hard_landing_speed", "command_timeout"):
            if getattr(self, name) < 0:
                raise ValueError(f"{name} must be >= 0, got {getattr(self, name)}")
        self.physics  # noqa: B018 -- builds the physics constants, which checks them

    @property
    def physics(self) -> QuadrotorParams:
        """The physics constants these parameters describe."""
        constants = {name: getattr(self, name) for name in PHYSICS_PARAMETERS}
        return QuadrotorParams(**constants, step=1.0 / self.physics_rate)


def _command(twist: Twist) -> VelocityCommand | None:
    values = (twist.linear.x, twist.linear.y, twist.linear.z, twist.angular.z)
    if not all(isinstance(v, int | float) and math.isfinite(v) for v in values):
        return None
    return VelocityCommand(*values)


class QuadrotorSim(StackNode):
    """The simulated quadrotor (see the module docstring)."""

    DEFAULT_NAME = "quadrotor_sim"

    def setup(self, args: tuple[str, ...]) -> None:
        self.reject_args(args)
        self.params = self.load_params(QuadrotorSimParams)
        p = self.params
        hovering = p.start_z > 0
        start = QuadrotorState(
            x=p.start_x,
            y=p.start_y,
            z=p.start_z,
            thrust=p.mass * GRAVITY if hovering else 0.0,
            on_ground=not hovering,
        )
        self.body = Quadrotor(p.physics, start)
        self.obstacles: ObstacleField | None = None
        self.in_collision = False
        self.collisions = 0
        self._ground_hit = False
        self._last_command = self.now()
        self._last_tick = self.now()
        self._period = 1.0 / p.rate
        self.gps = self.create_publisher("/uav/sensors/gps", PoseStamped, queue_size=10)
        self.collision = self.create_publisher("/uav/sensors/collision", Bool, queue_size=10)
        self.create_subscription("/uav/input/velocity", Twist, self._on_velocity, queue_size=1)
        self.create_subscription("/map", OccupancyGrid, self._on_map, queue_size=1)
        self.create_timer(self._period, self._tick)

    def _on_velocity(self, twist: Twist) -> None:
        command = _command(twist)
        if command is None:
            self.log.warn(f"ignoring a velocity command that is not finite: {twist.to_dict()}")
            return
        self.body.set_command(command)
        self._last_command = self.now()

    def _on_map(self, grid: OccupancyGrid) -> None:
        field = self.obstacle_field(grid)
        if field is not None:
            self.obstacles = field

    def _tick(self) -> None:
        if self.now() - self._last_command > self.params.command_timeout:
            self.body.set_command(VelocityCommand())
        # Integrate the time that really passed on the graph's clock: one period on a simulated
        # clock; on a wall clock a stalled tick is made up (up to 0.1 s at once).
        now = self.now()
        elapsed = min(max(now - self._last_tick, 0.0), 0.1)
        self._last_tick = now
        events = self.body.advance(elapsed)
        s = self.body.state
        self.gps.publish(
            PoseStamped(
                header=self.header("map"),
                pose=Pose(
                    position=Point(x=s.x, y=s.y, z=s.z),
                    orientation=Quaternion.from_euler(s.roll, s.pitch, s.yaw),
                ),
            )
        )
        hard = [
            e.touchdown_speed for e in events if e.touchdown_speed > self.params.hard_landing_speed
        ]
        if hard:
            self._ground_hit = True
            self.log.warn(
                f"hit the ground at {max(hard):.2f} m/s at ({s.x:.2f}, {s.y:.2f}) "
                f"(more than {self.params.hard_landing_speed} m/s)"
            )
        elif not s.on_ground:
            self._ground_hit = False
        obstacle = self.obstacles is not None and self.obstacles.collides(
            s.x, s.y, self.params.radius
        )
        colliding = obstacle or self._ground_hit
        if colliding and not self.in_collision:
            self.collisions += 1
            if obstacle:
                self.log.warn(f"collided with an obstacle at ({s.x:.2f}, {s.y:.2f}, {s.z:.2f})")
            self.collision.publish(Bool(data=True))
        elif self.in_collision and not colliding:
            self.collision.publish(Bool(data=False))
        self.in_collision = colliding
