"""Load a ``map_server`` map: YAML + image -> occupancy cells -> ``nav_msgs/OccupancyGrid``."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
import numpy.typing as npt

from dronenav.maps.errors import MapError
from dronenav.maps.grid import make_grid
from dronenav.maps.image import DEFAULT_MAX_PIXELS, decode_image
from dronenav.maps.metadata import MapMetadata, geometry_problem, read_metadata
from dronenav.maps.occupancy import FLAVORS, Flavor, image_to_cells
from dronenav.maps.packaged import resolve_map
from dronenav.msgs import OccupancyGrid, Time


@dataclass(frozen=True)
class LoadedMap:
    """A map as arrays: the cells and the YAML metadata they were read with.

    Attributes:
        cells: ``(height, width)`` int8, ``cells[y, x]`` is map cell ``(x, y)``; row 0 is the
            image's bottom row (ROS order, so ``cells.ravel()`` is ``OccupancyGrid.data``).
        metadata: the validated YAML content (resolution in metres per cell, origin, ...).
    """

    cells: npt.NDArray[np.int8]
    metadata: MapMetadata

    @property
    def width(self) -> int:
        """Cells along x (image columns)."""
        return int(self.cells.shape[1])

    @property
    def height(self) -> int:
        """Cells along y (image rows)."""
        return int(self.cells.shape[0])


def load_map_array(
    path: str | Path, flavor: Flavor = "ros1", *, max_pixels: int = DEFAULT_MAX_PIXELS
) -> LoadedMap:
    """Read a map YAML file and its image into cells, without building a message.

    Args:
        path: the YAML file, or the bare name of a packaged map (``"medium0"``).
        flavor: ``"ros1"`` (ROS 1 map_server, the default) or ``"nav2"`` (nav2 map_io), where
            their readings differ.
        max_pixels: refuse images larger than this many pixels.

    Raises:
        MapError: anything wrong with the YAML file or the image, naming the file and key.
    """
    if flavor not in FLAVORS:
        raise MapError(f"unknown map flavor {flavor!r}; use one of {', '.join(FLAVORS)}")
    yaml_path = resolve_map(path)
    meta = read_metadata(yaml_path)
    try:
        image = decode_image(meta.image, max_pixels=max_pixels)
    except MapError as exc:
        raise MapError(f"{yaml_path}: {exc}") from None
    problem = geometry_problem(image.width, image.height, meta.resolution, meta.origin)
    if problem is not None:
        raise MapError(f"{yaml_path}: {problem}")
    return LoadedMap(image_to_cells(image, meta, flavor), meta)


def load_map(
    path: str | Path,
    flavor: Flavor = "ros1",
    *,
    max_pixels: int = DEFAULT_MAX_PIXELS,
    frame_id: str = "map",
    stamp: Time | None = None,
) -> OccupancyGrid:
    """Load a map file as ``map_server`` would publish it on ``/map``.

    Args:
        path: the YAML file, or the bare name of a packaged map (``"medium0"``,
            ``"medium0.yaml"``).
        flavor: ``"ros1"`` (default) or ``"nav2"``; see ``docs/maps.md`` for the differences.
        max_pixels: refuse images larger than this many pixels (decompression bombs).
        frame_id: ``header.frame_id`` (map_server's ``~frame_id``, ``"map"`` by default).
        stamp: ``header.stamp`` and ``info.map_load_time``; ROS uses the load time, this pure
            function uses zero unless given one.

    Returns:
        An ``OccupancyGrid``: ``info.resolution`` in metres per cell, ``info.origin`` the pose
        of cell (0, 0)'s outer corner (yaw as a quaternion about z), ``data`` int8 with
        index ``x + width * y`` and ``y = 0`` the image's bottom row.

    Raises:
        MapError: anything wrong with the YAML file or the image, naming the file and key.
    """
    loaded = load_map_array(path, flavor, max_pixels=max_pixels)
    meta = loaded.metadata
    return make_grid(loaded.cells, meta.resolution, meta.origin, frame_id=frame_id, stamp=stamp)
