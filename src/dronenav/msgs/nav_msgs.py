"""nav_msgs: occupancy grids, their metadata, grid cells, and paths."""

from __future__ import annotations

from dataclasses import field

import numpy as np

from dronenav.msgs._base import Message, Time, message
from dronenav.msgs.geometry_msgs import Point, Pose, PoseStamped
from dronenav.msgs.std_msgs import Header


@message(
    "nav_msgs/MapMetaData",
    """
# This hold basic information about the characterists of the OccupancyGrid

# The time at which the map was loaded
time map_load_time
# The map resolution [m/cell]
float32 resolution
# Map width [cells]
uint32 width
# Map height [cells]
uint32 height
# The origin of the map [m, m, rad].  This is the real-world pose of the
# cell (0,0) in the map.
geometry_msgs/Pose origin
""",
)
class MapMetaData(Message):
    map_load_time: Time = field(default_factory=Time)
    resolution: float = 0.0
    width: int = 0
    height: int = 0
    origin: Pose = field(default_factory=Pose)


@message(
    "nav_msgs/OccupancyGrid",
    """
# This represents a 2-D grid map, in which each cell represents the probability of
# occupancy.

Header header

#MetaData for the map
MapMetaData info

# The map data, in row-major order, starting with (0,0).  Occupancy
# probabilities are in the range [0,100].  Unknown is -1.
int8[] data
""",
)
class OccupancyGrid(Message):
    header: Header = field(default_factory=Header)
    info: MapMetaData = field(default_factory=MapMetaData)
    data: np.ndarray = field(default_factory=lambda: np.zeros(0, np.int8))


@message(
    "nav_msgs/Path",
    """
#An array of poses that represents a Path for a robot to follow
Header header
geometry_msgs/PoseStamped[] poses
""",
)
class Path(Message):
    header: Header = field(default_factory=Header)
    poses: list[PoseStamped] = field(default_factory=list)


@message(
    "nav_msgs/GridCells",
    """
#an array of cells in a 2D grid
Header header
float32 cell_width
float32 cell_height
geometry_msgs/Point[] cells
""",
)
class GridCells(Message):
    header: Header = field(default_factory=Header)
    cell_width: float = 0.0
    cell_height: float = 0.0
    cells: list[Point] = field(default_factory=list)
