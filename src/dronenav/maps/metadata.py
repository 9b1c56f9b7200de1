"""Map YAML files: parse and validate the ``map_server`` metadata.

The keys are those of ROS 1 ``map_server`` (``main.cpp``, noetic): ``image``, ``resolution``,
``origin``, ``occupied_thresh``, ``free_thresh`` and ``negate`` are required, ``mode`` is
optional (``trinary`` by default) and any other key is ignored. Like ROS, ``image`` is relative
to the YAML file's folder unless it is absolute.

Where ROS reads a value more loosely than YAML types it, so do we: numbers may be written as
numeric strings (yaml-cpp's ``as<double>()`` accepts ``"0.05"``; PyYAML reads ``5e-2`` as a
string), and ``negate`` may be ``0``/``1`` (ROS 1 reads an int) or ``true``/``false`` (nav2
falls back to a bool). Unlike ROS, nonsense is refused with a :class:`MapError` instead of being
used: a resolution, origin or map size outside its physical range (:data:`RESOLUTION_RANGE`,
:data:`ORIGIN_LIMIT`, :data:`YAW_LIMIT`, :data:`MAX_MAP_METRES`: a ``resolution: 1e-320`` would
overflow the simulator's arithmetic), thresholds outside ``[0, 1]`` or
``free_thresh >= occupied_thresh``. The YAML is read within the bounds of
:func:`dronenav.inputs.load_yaml` (no alias bombs, no unbounded nesting), and errors quote at
most a few hundred characters of a value and never a line of the file.
"""

from __future__ import annotations

import difflib
import math
import re
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Literal, cast

import yaml

from dronenav.inputs import file_problem, load_yaml, quote, range_problem, yaml_problem
from dronenav.maps.errors import MapError, NotAMapFileError

Mode = Literal["trinary", "scale", "raw"]
#: The interpretation modes of ``map_server`` (``mode:`` in the YAML file).
MODES: tuple[Mode, ...] = ("trinary", "scale", "raw")
#: The thresholds ROS ``map_saver`` writes and the lab's maps use.
DEFAULT_OCCUPIED_THRESH = 0.65
DEFAULT_FREE_THRESH = 0.196
#: Occupancy (0..100) at or above which a map cell is an obstacle, for the planner and the
#: simulated world alike: ``DEFAULT_OCCUPIED_THRESH`` on the OccupancyGrid scale.
DEFAULT_OCCUPIED_THRESHOLD = round(DEFAULT_OCCUPIED_THRESH * 100)
#: Metres per cell a map may have: 1 mm to 1 km.
RESOLUTION_RANGE = (1e-3, 1e3)
#: How far from the world's origin (metres, along x and along y) a map may lie: 1000 km.
ORIGIN_LIMIT = 1e6
#: The largest origin yaw either way, radians (one full turn).
YAW_LIMIT = math.tau
#: The longest side a map may have, metres (cells times resolution): 100 km.
MAX_MAP_METRES = 1e5
#: The largest map YAML file read, bytes (a map's YAML holds a few lines).
MAX_YAML_BYTES = 1_000_000
REQUIRED_KEYS = ("image", "resolution", "origin", "occupied_thresh", "free_thresh", "negate")

# What yaml-cpp's stream conversion accepts as a double, written out (no hex, no words).
_NUMBER = re.compile(r"[+-]?(\d+\.?\d*|\.\d+)([eE][+-]?\d+)?")


@dataclass(frozen=True)
class MapMetadata:
    """The validated content of a map YAML file.

    Attributes:
        image: the image file, resolved against the YAML file's folder.
        resolution: cell size, metres per cell (finite, > 0).
        origin: ``(x, y, yaw)`` of the map's bottom-left corner (cell (0, 0)'s outer corner):
            metres, metres, radians.
        occupied_thresh: occupancy ratio above which a cell is occupied (0..1).
        free_thresh: occupancy ratio below which a cell is free (0..1, < occupied_thresh).
        negate: whether white means occupied.
        mode: ``trinary``, ``scale`` or ``raw``.
        source: the YAML file the values came from (``None`` when built in code); named in
            error messages.
    """

    image: Path
    resolution: float
    origin: tuple[float, float, float]
    occupied_thresh: float = DEFAULT_OCCUPIED_THRESH
    free_thresh: float = DEFAULT_FREE_THRESH
    negate: bool = False
    mode: Mode = "trinary"
    source: Path | None = None

    def __post_init__(self) -> None:
        where = str(self.source) if self.source is not None else "map metadata"
        check_resolution(self.resolution, where)
        if len(self.origin) != 3 or not all(math.isfinite(v) for v in self.origin):
            raise MapError(
                f"{where}: origin must be three finite numbers, got {quote(self.origin)}"
            )
        check_origin(self.origin, where)
        check_thresholds(self.free_thresh, self.occupied_thresh, where)
        if self.mode not in MODES:
            raise MapError(
                f"{where}: mode must be one of {', '.join(MODES)}, got {quote(self.mode)}"
            )


def check_resolution(resolution: float, where: str) -> None:
    """Raise :class:`MapError` unless ``resolution`` (metres per cell) lies in
    :data:`RESOLUTION_RANGE`."""
    problem = range_problem("resolution", resolution, *RESOLUTION_RANGE, "metres per cell")
    if problem is not None:
        raise MapError(f"{where}: {problem}")


def origin_problem(origin: tuple[float, float, float]) -> str | None:
    """Why a map origin ``(x, y, yaw)`` (metres, metres, radians) is outside its range, or
    None."""
    for i, (value, limit, unit) in enumerate(
        zip(origin, (ORIGIN_LIMIT, ORIGIN_LIMIT, YAW_LIMIT), ("m", "m", "rad"), strict=True)
    ):
        problem = range_problem(f"origin[{i}]", value, -limit, limit, unit)
        if problem is not None:
            return problem
    return None


def check_origin(origin: tuple[float, float, float], where: str) -> None:
    """Raise :class:`MapError` when ``origin`` is outside its range (:func:`origin_problem`)."""
    problem = origin_problem(origin)
    if problem is not None:
        raise MapError(f"{where}: {problem}")


def geometry_problem(
    width: int, height: int, resolution: float, origin: tuple[float, float, float]
) -> str | None:
    """Why a map of ``width`` x ``height`` cells of ``resolution`` metres at ``origin`` is
    outside the physical ranges (resolution, origin, sides up to :data:`MAX_MAP_METRES`), or
    None. The one check of a map's geometry, wherever a map enters."""
    problem = range_problem("resolution", resolution, *RESOLUTION_RANGE, "metres per cell")
    if problem is None:
        problem = origin_problem(origin)
    if problem is None:
        for side, cells in (("width", width), ("height", height)):
            problem = range_problem(
                f"the map's {side} ({cells} cells x {resolution:g} m)",
                cells * resolution,
                0,
                MAX_MAP_METRES,
                "m",
            )
            if problem is not None:
                break
    return problem


def check_thresholds(free_thresh: float, occupied_thresh: float, where: str) -> None:
    """Raise :class:`MapError` unless ``0 <= free_thresh < occupied_thresh <= 1``."""
    for key, value in (("free_thresh", free_thresh), ("occupied_thresh", occupied_thresh)):
        if not (math.isfinite(value) and 0.0 <= value <= 1.0):
            raise MapError(f"{where}: {key} must be in [0, 1], got {quote(value)}")
    if free_thresh >= occupied_thresh:
        raise MapError(
            f"{where}: free_thresh ({free_thresh!r}) must be smaller than "
            f"occupied_thresh ({occupied_thresh!r})"
        )


def _number(value: Any, where: str, key: str) -> float:
    if isinstance(value, bool):
        raise MapError(f"{where}: {key} must be a number, got {quote(value)}")
    if isinstance(value, int) and abs(value) > 2**1023:
        raise MapError(f"{where}: {key} is too large, got {quote(value)}")
    if isinstance(value, int | float):
        return float(value)
    if isinstance(value, str) and len(value) < 100 and _NUMBER.fullmatch(value.strip()):
        return float(value)
    raise MapError(f"{where}: {key} must be a number, got {quote(value)}")


def _negate(value: Any, where: str) -> bool:
    if isinstance(value, bool):
        return value
    if isinstance(value, int) and value in (0, 1):
        return bool(value)
    if isinstance(value, str) and value.strip() in ("0", "1"):
        return value.strip() == "1"
    raise MapError(f"{where}: negate must be 0 or 1 (or true/false), got {quote(value)}")


def parse_metadata(doc: Any, yaml_path: Path) -> MapMetadata:
    """Validate a parsed YAML document; ``yaml_path`` locates the image and names errors."""
    where = str(yaml_path)
    if not isinstance(doc, Mapping):
        kind = "empty" if doc is None else type(doc).__name__
        raise MapError(f"{where}: a map YAML file must be a mapping of keys, got {kind}")
    missing = [key for key in REQUIRED_KEYS if key not in doc]
    if missing:
        # a misspelt key is the likely cause: name it, with the key it was meant to be
        unknown = [k for k in doc if isinstance(k, str) and k not in (*REQUIRED_KEYS, "mode")]
        typos = [
            f"unknown key {quote(k)} (did you mean {close[0]!r}?)"
            for k in unknown
            if (close := difflib.get_close_matches(k, missing, n=1, cutoff=0.6))
        ]
        lead = "; ".join(typos[:3]) + "; " if typos else ""
        raise MapError(f"{where}: {lead}missing key {', '.join(repr(k) for k in missing)}")

    image = doc["image"]
    if not isinstance(image, str):
        raise MapError(f"{where}: image must be a file name, got {quote(image)}")
    if not image.strip():
        raise MapError(f"{where}: image must not be empty")
    image_path = Path(image)
    if not image_path.is_absolute():
        image_path = yaml_path.parent / image_path

    resolution = _number(doc["resolution"], where, "resolution")
    origin_raw = doc["origin"]
    if not isinstance(origin_raw, list | tuple) or len(origin_raw) != 3:
        raise MapError(
            f"{where}: origin must be three numbers [x, y, yaw], got {quote(origin_raw)}"
        )
    origin = cast(
        tuple[float, float, float],
        tuple(_number(v, where, f"origin[{i}]") for i, v in enumerate(origin_raw)),
    )
    if not all(math.isfinite(v) for v in origin):
        raise MapError(f"{where}: origin must be finite numbers, got {quote(origin_raw)}")
    occupied = _number(doc["occupied_thresh"], where, "occupied_thresh")
    free = _number(doc["free_thresh"], where, "free_thresh")
    negate = _negate(doc["negate"], where)
    mode = doc.get("mode", "trinary")
    if mode not in MODES:
        raise MapError(f"{where}: mode must be one of {', '.join(MODES)}, got {quote(mode)}")
    return MapMetadata(
        image=image_path,
        resolution=resolution,
        origin=origin,
        occupied_thresh=occupied,
        free_thresh=free,
        negate=negate,
        mode=cast(Mode, mode),
        source=yaml_path,
    )


def read_metadata(yaml_path: str | Path) -> MapMetadata:
    """Read and validate a map YAML file.

    Raises:
        NotAMapFileError: the file is missing, not a regular file, unreadable, larger than
            :data:`MAX_YAML_BYTES`, not a YAML mapping, or a mapping with none of the keys.
        MapError: a key is missing or has a wrong value; the message names the file and the key.
    """
    path = Path(yaml_path)
    problem = file_problem(path)
    if problem == "is a folder":
        problem = "is a folder, not a map YAML file"
    if problem is not None:
        raise NotAMapFileError(f"{path}: map file {problem}")
    try:
        with path.open("rb") as handle:
            data = handle.read(MAX_YAML_BYTES + 1)
        if len(data) > MAX_YAML_BYTES:
            raise NotAMapFileError(
                f"{path}: map file is larger than {MAX_YAML_BYTES} bytes; a map's YAML holds "
                "a few lines"
            )
        text = data.decode("utf-8")
    except OSError as exc:
        raise NotAMapFileError(f"{path}: cannot read the map file: {exc.strerror}") from None
    except UnicodeDecodeError as exc:
        raise NotAMapFileError(
            f"{path}: cannot read the map file: not UTF-8 text (byte {exc.start})"
        ) from None
    try:
        doc = load_yaml(text)
    except yaml.YAMLError as exc:
        raise NotAMapFileError(f"{path}: not valid YAML: {yaml_problem(exc)}") from None
    if not isinstance(doc, Mapping):
        kind = "empty" if doc is None else type(doc).__name__
        raise NotAMapFileError(f"{path}: a map YAML file must be a mapping of keys, got {kind}")
    if not any(key in doc for key in REQUIRED_KEYS):
        raise NotAMapFileError(
            f"{path}: not a map YAML file: it has none of the keys {', '.join(REQUIRED_KEYS)}"
        )
    return parse_metadata(doc, path)
