"""mission_observer: watches a flight from the outside, through topics only.

Subscribes ``/map``, ``/map_metadata``, ``/uav/sensors/gps``, ``/uav/sensors/collision`` and
``/uav/safety/refused``; measures the distance flown (3-D, metres), the smallest clearance
between the drone's x, y and the nearest occupied cell's boundary (metres, from a Euclidean
distance transform of the map computed once per map), the collisions the simulator reported and
the times the drone left the virtual cage (``~virtual_cage/x``, ``y``, ``z`` as for
state_safety: half extents, z from 0; unset: the map's bounds and 10 m up). It also keeps the
track flown (a pose every :data:`TRACK_PERIOD_S` simulated seconds) and where each collision and
refused request happened, for the mission's picture. Publishes nothing but its log: the mission
runner reads its measurements with :meth:`MissionObserver.snapshot`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from dronenav.msgs import Bool, MapMetaData, OccupancyGrid, PoseStamped, Vector3
from dronenav.nodes._common import StackNode
from dronenav.nodes.state_safety import Cage, StateSafetyParams, cage_for, map_bounds
from dronenav.sim.world import ObstacleField

#: Simulated seconds between two kept track samples (the GPS comes at 100 Hz).
TRACK_PERIOD_S = 0.1

#: A sample: (simulated seconds, x, y, z in metres).
Sample = tuple[float, float, float, float]


@dataclass(frozen=True)
class ObserverSnapshot:
    """The measurements so far (metres, counts); ``leg_*`` since :meth:`start_leg`."""

    flown_m: float
    min_clearance_m: float
    leg_flown_m: float
    leg_min_clearance_m: float
    collisions: int
    cage_violations: int
    refused_requests: int
    position: tuple[float, float, float] | None
    track: tuple[Sample, ...] = ()
    collision_points: tuple[Sample, ...] = ()
    refused_points: tuple[Sample, ...] = ()


class MissionObserver(StackNode):
    """Measures a flight (see the module docstring)."""

    DEFAULT_NAME = "mission_observer"

    def setup(self, args: tuple[str, ...]) -> None:
        self.reject_args(args)
        # The cage is described exactly as state_safety's is, so the two always agree.
        self.cage_params = self.load_params(StateSafetyParams)
        self.cage: Cage = cage_for(self.cage_params, None)
        self.field: ObstacleField | None = None
        self.position: tuple[float, float, float] | None = None
        self.flown = 0.0
        self.min_clearance = math.inf
        self.leg_flown = 0.0
        self.leg_min_clearance = math.inf
        self.collisions = 0
        self.cage_violations = 0
        self.refused = 0
        self._outside = False
        self.track: list[Sample] = []
        self.collision_points: list[Sample] = []
        self.refused_points: list[Sample] = []
        self.create_subscription("/map", OccupancyGrid, self._on_map, queue_size=1)
        self.create_subscription("/map_metadata", MapMetaData, self._on_meta, queue_size=1)
        self.create_subscription("/uav/sensors/gps", PoseStamped, self._on_gps, queue_size=100)
        self.create_subscription("/uav/sensors/collision", Bool, self._on_collision)
        self.create_subscription("/uav/safety/refused", Vector3, self._on_refused)

    def _on_map(self, grid: OccupancyGrid) -> None:
        field = self.obstacle_field(grid)
        if field is not None:
            self.field = field

    def _on_meta(self, info: MapMetaData) -> None:
        bounds = map_bounds(info)
        if bounds is None:
            self.log.error("ignoring /map_metadata: no positive size or resolution, or bad origin")
            return
        self.cage = cage_for(self.cage_params, bounds)

    def _on_gps(self, msg: PoseStamped) -> None:
        here = self.pose_position(msg, "/uav/sensors/gps")
        if here is None:
            return
        if self.position is not None:
            step = math.dist(self.position, here)
            self.flown += step
            self.leg_flown += step
        self.position = here
        now = self.now()
        if not self.track or now - self.track[-1][0] >= TRACK_PERIOD_S - 1e-9:
            self.track.append((now, *here))
        if self.field is not None:
            clearance = self.field.clearance(here[0], here[1])
            self.min_clearance = min(self.min_clearance, clearance)
            self.leg_min_clearance = min(self.leg_min_clearance, clearance)
        outside = not self.cage.contains(*here)
        if outside and not self._outside:
            self.cage_violations += 1
            self.log.warn(
                f"the drone left the virtual cage at ({here[0]:.2f}, {here[1]:.2f}, "
                f"{here[2]:.2f}) "
                f"({self.cage.describe()})"
            )
        self._outside = outside

    def _on_collision(self, msg: Bool) -> None:
        if msg.data:
            self.collisions += 1
            if self.position is not None:
                self.collision_points.append((self.now(), *self.position))

    def _on_refused(self, msg: Vector3) -> None:
        self.refused += 1
        self.refused_points.append((self.now(), msg.x, msg.y, msg.z))

    def start_leg(self) -> None:
        """Start measuring a new leg (the flight toward one goal)."""
        self.leg_flown = 0.0
        self.leg_min_clearance = math.inf
        if self.position is not None and self.field is not None:
            self.leg_min_clearance = self.field.clearance(self.position[0], self.position[1])

    def snapshot(self) -> ObserverSnapshot:
        return ObserverSnapshot(
            flown_m=self.flown,
            min_clearance_m=self.min_clearance,
            leg_flown_m=self.leg_flown,
            leg_min_clearance_m=self.leg_min_clearance,
            collisions=self.collisions,
            cage_violations=self.cage_violations,
            refused_requests=self.refused,
            position=self.position,
            track=tuple(self.track),
            collision_points=tuple(self.collision_points),
            refused_points=tuple(self.refused_points),
        )
