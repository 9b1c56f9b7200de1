"""Maps: ROS ``map_server`` map files (YAML + image) in and out, and map coordinates.

``load_map`` reads a map the way ROS 1 map_server does (or nav2's map_io with
``flavor="nav2"``), ``save_map`` writes one the way map_saver does, and the coordinate helpers
convert between cells and world metres (REP 103). See ``docs/maps.md``.
"""

from dronenav.maps.errors import MapError, MapExistsError, NotAMapFileError
from dronenav.maps.grid import (
    array_to_grid,
    cell_counts,
    cell_to_world,
    cells_to_world,
    grid_to_array,
    in_bounds,
    make_grid,
    map_to_world,
    origin_pose,
    world_bounds,
    world_to_cell,
    world_to_cells,
    world_to_map,
)
from dronenav.maps.image import DEFAULT_MAX_PIXELS, DecodedImage, decode_image
from dronenav.maps.loader import LoadedMap, load_map, load_map_array
from dronenav.maps.metadata import (
    DEFAULT_FREE_THRESH,
    DEFAULT_OCCUPIED_THRESH,
    DEFAULT_OCCUPIED_THRESHOLD,
    MAX_MAP_METRES,
    MODES,
    ORIGIN_LIMIT,
    RESOLUTION_RANGE,
    YAW_LIMIT,
    MapMetadata,
    geometry_problem,
    origin_problem,
    read_metadata,
)
from dronenav.maps.movingai import Scenario, read_movingai_map, read_movingai_scenarios
from dronenav.maps.occupancy import FLAVORS, image_to_cells
from dronenav.maps.packaged import data_dir, packaged_maps, resolve_map
from dronenav.maps.saver import save_map

__all__ = [
    "DEFAULT_FREE_THRESH",
    "DEFAULT_MAX_PIXELS",
    "DEFAULT_OCCUPIED_THRESH",
    "DEFAULT_OCCUPIED_THRESHOLD",
    "FLAVORS",
    "MAX_MAP_METRES",
    "MODES",
    "ORIGIN_LIMIT",
    "RESOLUTION_RANGE",
    "YAW_LIMIT",
    "DecodedImage",
    "LoadedMap",
    "MapError",
    "MapExistsError",
    "MapMetadata",
    "NotAMapFileError",
    "Scenario",
    "array_to_grid",
    "cell_counts",
    "cell_to_world",
    "cells_to_world",
    "data_dir",
    "decode_image",
    "geometry_problem",
    "grid_to_array",
    "image_to_cells",
    "in_bounds",
    "load_map",
    "load_map_array",
    "make_grid",
    "map_to_world",
    "origin_pose",
    "origin_problem",
    "packaged_maps",
    "read_metadata",
    "read_movingai_map",
    "read_movingai_scenarios",
    "resolve_map",
    "save_map",
    "world_bounds",
    "world_to_cell",
    "world_to_cells",
    "world_to_map",
]
