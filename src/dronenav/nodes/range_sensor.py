"""range_sensor: a planar range sensor on the simulated drone, ray-cast against the true world.

Subscribes ``/map`` (nav_msgs/OccupancyGrid: the world, whose occupied cells are obstacle
columns; ``fly.launch map_source:=sensed`` remaps it to ``/world``, the map file) and
``/uav/sensors/gps`` (the drone's pose); publishes ``/uav/sensors/scan`` (sensor_msgs/LaserScan,
frame ``base_link``) at ``~rate`` Hz of graph time. Each beam's range is the distance to the
first obstacle cell (:func:`dronenav.sim.range_sensor.cast_ranges`), plus Gaussian noise drawn
from a generator seeded with ``~seed``, so the same flight in simulated time gives the same
scans; a beam that meets nothing within ``~range_max`` reads ``inf``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from dronenav.msgs import LaserScan, OccupancyGrid, PoseStamped
from dronenav.nodes._common import StackNode
from dronenav.sim.range_sensor import beam_angles, cast_ranges, noisy_ranges
from dronenav.sim.world import ObstacleField


@dataclass(frozen=True)
class RangeSensorParams:
    """Parameters of range_sensor (private, ``~name``).

    Attributes:
        beams: how many beams (8, as in the lab's figure; 360 for a lidar).
        range_max: how far a beam sees, metres.
        range_min: the shortest reading, metres.
        rate: scans per second of graph time, Hz.
        noise: standard deviation of the Gaussian noise on each reading, metres (0: none).
        seed: the noise generator's seed.
        field_of_view: the angle the beams span, centred on the heading, radians (2 pi: all
            around).
        frame_id: the frame of the scans.
    """

    beams: int = 8
    range_max: float = 10.0
    range_min: float = 0.05
    rate: float = 10.0
    noise: float = 0.0
    seed: int = 0
    field_of_view: float = 2 * math.pi
    frame_id: str = "base_link"

    def __post_init__(self) -> None:
        if not 1 <= self.beams <= 3600:
            raise ValueError(f"beams must be 1 .. 3600, got {self.beams}")
        if not (math.isfinite(self.range_max) and 0 < self.range_max <= 1000):
            raise ValueError(f"range_max must be in (0, 1000] metres, got {self.range_max}")
        if not (0 <= self.range_min < self.range_max):
            raise ValueError(
                f"range_min must be >= 0 and below range_max ({self.range_max} m), "
                f"got {self.range_min}"
            )
        if not (math.isfinite(self.rate) and 0 < self.rate <= 1000):
            raise ValueError(f"rate must be in (0, 1000] Hz, got {self.rate}")
        if not (math.isfinite(self.noise) and self.noise >= 0):
            raise ValueError(f"noise must be >= 0 m, got {self.noise}")
        if not (0 < self.field_of_view <= 2 * math.pi + 1e-9):
            raise ValueError(
                f"field_of_view must be in (0, 2 pi] radians, got {self.field_of_view}"
            )
        if not self.frame_id:
            raise ValueError("frame_id must not be empty")


class RangeSensor(StackNode):
    """The simulated range sensor (see the module docstring)."""

    DEFAULT_NAME = "range_sensor"

    def setup(self, args: tuple[str, ...]) -> None:
        self.reject_args(args)
        self.params = p = self.load_params(RangeSensorParams)
        self.angle_min, self.angle_max, self.angle_increment = beam_angles(
            p.beams, min(p.field_of_view, 2 * math.pi)
        )
        self._offsets = self.angle_min + self.angle_increment * np.arange(p.beams)
        self._rng = np.random.default_rng(p.seed)
        self.world: ObstacleField | None = None
        self.pose: tuple[float, float, float] | None = None  # x, y (m), yaw (rad)
        self.scan_pub = self.create_publisher("/uav/sensors/scan", LaserScan, queue_size=10)
        self.create_subscription("/map", OccupancyGrid, self._on_map, queue_size=1)
        self.create_subscription("/uav/sensors/gps", PoseStamped, self._on_gps, queue_size=1)
        self.create_timer(1.0 / p.rate, self._tick)

    def _on_map(self, grid: OccupancyGrid) -> None:
        world = self.obstacle_field(grid)
        if world is not None:
            self.world = world

    def _on_gps(self, msg: PoseStamped) -> None:
        position = self.pose_position(msg, "/uav/sensors/gps")
        if position is None:
            return
        yaw = msg.pose.orientation.yaw()
        self.pose = (position[0], position[1], yaw if math.isfinite(yaw) else 0.0)

    def scan(self) -> LaserScan | None:
        """The scan from the current pose, or None before a world and a pose have arrived."""
        if self.world is None or self.pose is None:
            return None
        p = self.params
        x, y, yaw = self.pose
        ranges = cast_ranges(self.world, x, y, yaw + self._offsets, p.range_max)
        ranges = noisy_ranges(ranges, p.noise, self._rng, p.range_min, p.range_max)
        return LaserScan(
            header=self.header(p.frame_id),
            angle_min=self.angle_min,
            angle_max=self.angle_max,
            angle_increment=self.angle_increment,
            time_increment=0.0,
            scan_time=1.0 / p.rate,
            range_min=p.range_min,
            range_max=p.range_max,
            ranges=ranges.astype(np.float32),
        )

    def _tick(self) -> None:
        scan = self.scan()
        if scan is not None:
            self.scan_pub.publish(scan)
