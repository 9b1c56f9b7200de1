"""Map YAML files: parse and validate the ``map_server`` metadata.

The keys are those of ROS 1 ``map_server`` (``main.cpp``, noetic): ``image``, ``resolution``,
``origin``, ``occupied_thresh``, ``free_thresh`` and ``negate`` are required, ``mode`` is
optional (``trinary`` by default) and any other key is ignored. Like ROS, ``image`` is relative
to the YAML file's folder unless it is absolute.

Where ROS reads a value more loosely than YAML types it, so do we: numbers may be written as
numeric strings (yaml-cpp's ``as<double>()`` accepts ``"0.05"``; PyYAML reads ``5e-2`` as a
string), and ``negate`` may be ``0``/``1`` (ROS 1 reads an int) or ``true``/``false`` (nav2
falls back to a bool). Unlike ROS, nonsense is refused with a :class:`MapError` instead of being
used: a non-finite or non-positive resolution, thresholds outside ``[0, 1]`` or
``free_thresh >= occupied_thresh``.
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

from dronenav.maps.errors import MapError

Mode = Literal["trinary", "scale", "raw"]
#: The interpretation modes of ``map_server`` (``mode:`` in the YAML file).
MODES: tuple[Mode, ...] = ("trinary", "scale", "raw")
#: The thresholds ROS ``map_saver`` writes and the lab's maps use.
DEFAULT_OCCUPIED_THRESH = 0.65
DEFAULT_FREE_THRESH = 0.196
#: Occupancy (0..100) at or above which a map cell is an obstacle, for the planner and the
#: simulated world alike: ``DEFAULT_OCCUPIED_THRESH`` on the OccupancyGrid scale.
DEFAULT_OCCUPIED_THRESHOLD = round(DEFAULT_OCCUPIED_THRESH * 100)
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
            raise MapError(f"{where}: origin must be three finite numbers, got {self.origin!r}")
        check_thresholds(self.free_thresh, self.occupied_thresh, where)
        if self.mode not in MODES:
            raise MapError(f"{where}: mode must be one of {', '.join(MODES)}, got {self.mode!r}")


def check_resolution(resolution: float, where: str) -> None:
    """Raise :class:`MapError` unless ``resolution`` (metres per cell) is finite and > 0."""
    if not math.isfinite(resolution) or resolution <= 0:
        raise MapError(f"{where}: resolution must be a finite number > 0, got {resolution!r}")


def check_thresholds(free_thresh: float, occupied_thresh: float, where: str) -> None:
    """Raise :class:`MapError` unless ``0 <= free_thresh < occupied_thresh <= 1``."""
    for key, value in (("free_thresh", free_thresh), ("occupied_thresh", occupied_thresh)):
        if not (math.isfinite(value) and 0.0 <= value <= 1.0):
            raise MapError(f"{where}: {key} must be in [0, 1], got {value!r}")
    if free_thresh >= occupied_thresh:
        raise MapError(
            f"{where}: free_thresh ({free_thresh!r}) must be smaller than "
            f"occupied_thresh ({occupied_thresh!r})"
        )


def _number(value: Any, where: str, key: str) -> float:
    if isinstance(value, bool):
        raise MapError(f"{where}: {key} must be a number, got {value!r}")
    if isinstance(value, int | float):
        return float(value)
    if isinstance(value, str) and _NUMBER.fullmatch(value.strip()):
        return float(value)
    raise MapError(f"{where}: {key} must be a number, got {value!r}")


def _negate(value: Any, where: str) -> bool:
    if isinstance(value, bool):
        return value
    if isinstance(value, int) and value in (0, 1):
        return bool(value)
    if isinstance(value, str) and value.strip() in ("0", "1"):
        return value.strip() == "1"
    raise MapError(f"{where}: negate must be 0 or 1 (or true/false), got {value!r}")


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
            f"unknown key {k!r} (did you mean {close[0]!r}?)"
            for k in unknown
            if (close := difflib.get_close_matches(k, missing, n=1, cutoff=0.6))
        ]
        lead = "; ".join(typos) + "; " if typos else ""
        raise MapError(f"{where}: {lead}missing key {', '.join(repr(k) for k in missing)}")

    image = doc["image"]
    if not isinstance(image, str):
        raise MapError(f"{where}: image must be a file name, got {image!r}")
    if not image.strip():
        raise MapError(f"{where}: image must not be empty")
    image_path = Path(image)
    if not image_path.is_absolute():
        image_path = yaml_path.parent / image_path

    resolution = _number(doc["resolution"], where, "resolution")
    origin_raw = doc["origin"]
    if not isinstance(origin_raw, list | tuple) or len(origin_raw) != 3:
        raise MapError(f"{where}: origin must be three numbers [x, y, yaw], got {origin_raw!r}")
    origin = cast(
        tuple[float, float, float],
        tuple(_number(v, where, f"origin[{i}]") for i, v in enumerate(origin_raw)),
    )
    if not all(math.isfinite(v) for v in origin):
        raise MapError(f"{where}: origin must be finite numbers, got {origin_raw!r}")
    occupied = _number(doc["occupied_thresh"], where, "occupied_thresh")
    free = _number(doc["free_thresh"], where, "free_thresh")
    negate = _negate(doc["negate"], where)
    mode = doc.get("mode", "trinary")
    if mode not in MODES:
        raise MapError(f"{where}: mode must be one of {', '.join(MODES)}, got {mode!r}")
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
        MapError: the file is missing or unreadable, is not YAML, is not a mapping, or a key is
            missing or has a wrong value; the message names the file and the key.
    """
    path = Path(yaml_path)
    if not path.is_file():
        what = "is a folder, not a map YAML file" if path.is_dir() else "not found"
        raise MapError(f"{path}: map file {what}")
    try:
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise MapError(f"{path}: cannot read the map file: {exc}") from None
    try:
        doc = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        detail = " ".join(str(exc).split())
        raise MapError(f"{path}: not valid YAML: {detail}") from None
    return parse_metadata(doc, path)
