"""What every node of the flying stack shares: the constructor contract and input checks."""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence

from dronenav.graph import Node, ParameterError, Transport
from dronenav.inputs import quote, range_problem
from dronenav.maps import geometry_problem
from dronenav.msgs import OccupancyGrid, PoseStamped, Vector3
from dronenav.sim.world import ObstacleField

#: A parameter's physical range: ``(low, high, unit)``, both ends included.
Range = tuple[float, float, str]


def check_ranges(params: object, ranges: Mapping[str, Range]) -> None:
    """Raise ValueError naming the range for the first of ``params``' fields (by attribute
    name, a None value skipped) that lies outside its range in ``ranges``. Node parameters
    are checked here wherever they come from: a launch file or its args, ``rosparam``, the
    bridge, a reconfigure."""
    for name, (low, high, unit) in ranges.items():
        value = getattr(params, name)
        if value is None:
            continue
        problem = range_problem(name, value, low, high, unit)
        if problem is not None:
            raise ValueError(problem)


class StackNode(Node):
    """A node built as ``Cls(transport, *, name, namespace, remaps, args)``.

    Subclasses set ``DEFAULT_NAME`` and implement :meth:`setup`, which reads the parameters and
    creates the node's topics; if it raises, the node leaves the graph again, so a bad parameter
    never leaves a half-built node registered.
    """

    DEFAULT_NAME = ""

    def __init__(
        self,
        transport: Transport,
        *,
        name: str | None = None,
        namespace: str = "/",
        remaps: Mapping[str, str] | None = None,
        args: Sequence[str] = (),
    ) -> None:
        super().__init__(name or self.DEFAULT_NAME, transport, namespace=namespace, remaps=remaps)
        try:
            self.setup(tuple(args))
        except BaseException:
            self.close()
            raise

    def setup(self, args: tuple[str, ...]) -> None:
        """Read parameters and create publishers, subscriptions, services and timers."""
        raise NotImplementedError

    def warn_once(self, key: str, text: str) -> None:
        """Log ``text`` as a warning the first time ``key`` comes up: a sensor stream at 100 Hz
        must not flood the log, but its first bad message must not pass silently."""
        seen: set[str] = self.__dict__.setdefault("_warned", set())
        if key not in seen:
            seen.add(key)
            self.log.warn(f"{text} (further ones are not logged)")

    def pose_position(self, msg: PoseStamped, topic: str) -> tuple[float, float, float] | None:
        """The position of a pose in metres, or None (warned once) when it is not finite."""
        p = msg.pose.position
        values = (p.x, p.y, p.z)
        if all(isinstance(v, int | float) and math.isfinite(v) for v in values):
            return (float(p.x), float(p.y), float(p.z))
        self.warn_once(topic, f"ignoring a pose on {topic} that is not finite: {values}")
        return None

    def obstacle_field(self, grid: OccupancyGrid) -> ObstacleField | None:
        """The occupied cells of a map received on ``/map``, or None (logged as an error) when
        the map cannot be used."""
        problem = grid_problem(grid)
        if problem is not None:
            self.log.error(f"ignoring the map on /map: {problem}")
            return None
        origin = grid.info.origin
        return ObstacleField.from_occupancy(
            grid.data,
            grid.info.width,
            grid.info.height,
            grid.info.resolution,
            origin.position.x,
            origin.position.y,
            origin.orientation.yaw(),
        )

    def reject_args(self, args: tuple[str, ...]) -> None:
        """Refuse launch-file ``args=`` for a node that takes none."""
        if args:
            raise ParameterError(f"{self.name}: takes no args, got {quote(' '.join(args))}")


def vector_problem(v: Vector3) -> str | None:
    """Why ``v`` is not a usable position (a non-finite coordinate), or None when it is."""
    for axis in ("x", "y", "z"):
        value = getattr(v, axis)
        if not isinstance(value, int | float) or not math.isfinite(value):
            return f"{axis} is {quote(value)}, not a finite number of metres"
    return None


def grid_problem(grid: OccupancyGrid) -> str | None:
    """Why ``grid`` cannot be used as a map, or None when it can."""
    info = grid.info
    if info.width <= 0 or info.height <= 0:
        return f"map is {info.width} x {info.height} cells"
    if len(grid.data) != info.width * info.height:
        return (
            f"data holds {len(grid.data)} cells, not width x height = "
            f"{info.width} x {info.height} = {info.width * info.height}"
        )
    position = info.origin.position
    if not all(math.isfinite(v) for v in (position.x, position.y, info.resolution)):
        return f"origin ({position.x}, {position.y}) or resolution {info.resolution} is not finite"
    yaw = info.origin.orientation.yaw()
    # the loader's ranges, so that a map published by any client is held to them too
    return geometry_problem(info.width, info.height, info.resolution, (position.x, position.y, yaw))
