"""The map folders the page may touch, and maps as the page's editor sends and reads them.

Pure functions under the HTTP handler of :mod:`dronenav.web.server`: listing the map YAML files
of the two folders (the packaged maps and the maps folder), turning a map id (``ROOT/PATH``) or a
URL path into a file that stays inside its folder, reading a map as the editor's JSON, and
checking and saving an edited map. A request they refuse raises :class:`WebError` with the HTTP
status to answer and one line that names the key or path at fault.
"""

from __future__ import annotations

import base64
import binascii
import math
import re
import urllib.parse
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt

from dronenav.errors import DronenavError
from dronenav.inputs import quote, range_problem
from dronenav.maps import (
    RESOLUTION_RANGE,
    MapError,
    data_dir,
    geometry_problem,
    load_map_array,
    make_grid,
    origin_problem,
    save_map,
)

#: The root names under which map folders are served.
PACKAGED = "packaged"
USER = "maps"
#: A map's YAML file ends in one of these.
MAP_YAML_SUFFIXES = (".yaml", ".yml")
#: The files a map folder serves: YAML files and the images they name.
MAP_FILE_SUFFIXES = (*MAP_YAML_SUFFIXES, ".png", ".pgm", ".bmp", ".jpg", ".jpeg", ".gif", ".tif")
#: A saved map's name: a file stem, no folders, nothing a shell or URL would trip on.
MAP_NAME = re.compile(r"[A-Za-z0-9][A-Za-z0-9_.-]{0,63}")
#: Largest editor map, cells (the page's editor limit; 4000 x 4000).
MAX_CELLS = 16_000_000


class WebError(DronenavError):
    """A request the server refuses; ``status`` is the HTTP status it answers with."""

    def __init__(self, status: int, message: str) -> None:
        super().__init__(message)
        self.status = status


def packaged_maps_dir() -> Path:
    """The folder of the maps that ship with dronenav."""
    return data_dir()


# --- map folders --------------------------------------------------------------------------------


def resolve_under(root: Path, relative: str) -> Path:
    """The file ``relative`` names inside ``root``; :class:`WebError` 403 if it leaves ``root``.

    ``relative`` is a URL path (``/`` separated, already percent-decoded). Refused: an empty
    path, an absolute path, a ``..`` or empty segment, a backslash or NUL, and anything whose
    real path (symbolic links followed) is outside ``root``'s real path.
    """
    if not relative or "\x00" in relative or "\\" in relative or relative.startswith("/"):
        raise WebError(403, f"refused path {quote(relative)}: not a plain path inside the folder")
    parts = relative.split("/")
    if any(p in ("", ".", "..") for p in parts):
        raise WebError(403, f"refused path {quote(relative)}: it leaves its folder")
    real_root = root.resolve()
    target = real_root.joinpath(*parts).resolve()
    if not target.is_relative_to(real_root):
        raise WebError(403, f"refused path {quote(relative)}: it points outside its folder")
    return target


def _map_entry(root_name: str, root: Path, yaml_file: Path) -> dict[str, Any]:
    """How the page knows the map ``yaml_file`` of the folder ``root`` (a real path)."""
    rel = yaml_file.relative_to(root).as_posix()
    # /change_map takes a packaged map by its bare name and any other map by absolute path.
    map_url = rel if root_name == PACKAGED else str(yaml_file.resolve())
    return {
        "id": f"{root_name}/{rel}",
        "name": yaml_file.stem,
        "root": root_name,
        "path": rel,
        "map_url": map_url,
        "file_url": f"/maps/{root_name}/{urllib.parse.quote(rel)}",
    }


def _yaml_files(real_root: Path, depth: int) -> list[Path]:
    """The map YAML files in ``real_root`` and ``depth - 1`` levels of sub-folders below it,
    skipping hidden names, unreadable folders and links that point out of ``real_root``."""
    found: list[Path] = []
    level = [real_root]
    for _ in range(depth):
        following: list[Path] = []
        for folder in level:
            try:
                children = sorted(folder.iterdir())
            except OSError:
                continue
            for child in children:
                if child.name.startswith("."):
                    continue
                if child.is_dir():
                    following.append(child)
                elif child.suffix.lower() in MAP_YAML_SUFFIXES and child.resolve().is_relative_to(
                    real_root
                ):
                    found.append(child)
        level = following
    return sorted(found)


def list_maps(roots: Mapping[str, Path], depth: int = 2) -> list[dict[str, Any]]:
    """The map YAML files in each folder (and up to ``depth - 1`` sub-folders), sorted by root
    then path. Missing folders list nothing."""
    entries: list[dict[str, Any]] = []
    for root_name, root in roots.items():
        if root.is_dir():
            real_root = root.resolve()
            entries.extend(
                _map_entry(root_name, real_root, f) for f in _yaml_files(real_root, depth)
            )
    return entries


def split_map_id(map_id: str, roots: Mapping[str, Path]) -> Path:
    """The file a map id (``ROOT/PATH``) names; 404 for an unknown root, 403 for an escape."""
    root_name, _, rel = map_id.partition("/")
    root = roots.get(root_name)
    if root is None:
        raise WebError(404, f"unknown map folder {quote(root_name)}; folders: {', '.join(roots)}")
    return resolve_under(root, rel)


# --- map content --------------------------------------------------------------------------------


@dataclass(frozen=True)
class MapUpload:
    """A map the editor sends to be saved.

    Attributes:
        name: file stem inside the maps folder.
        width, height: cells.
        resolution: metres per cell.
        origin: ``(x, y, yaw)`` of cell (0, 0)'s outer corner, metres, metres, radians.
        cells: ``(height, width)`` int8, ``cells[y, x]``, row 0 at the bottom (ROS order):
            OccupancyGrid values, 0..100 the probability of occupied (percent), -1 unknown
            (the editor's are 100, 0 and -1); saved trinary, as map_saver splits them.
        overwrite: replace an existing map of that name.
        image_format: the image written beside the YAML: "png" (the editor's) or "pgm"
            (map_saver's, as the page saves the map it shows).
    """

    name: str
    width: int
    height: int
    resolution: float
    origin: tuple[float, float, float]
    cells: npt.NDArray[np.int8]
    overwrite: bool = False
    image_format: str = "png"


#: The keys of an upload's JSON body; all but ``overwrite`` and ``format`` are required.
UPLOAD_KEYS = ("name", "width", "height", "resolution", "origin", "cells", "overwrite", "format")
#: The image formats an upload may be saved in (``format``), the first by default.
UPLOAD_FORMATS = ("png", "pgm")


def _refuse(key: str, problem: str) -> WebError:
    """The 400 answer for the upload key ``key``: one line that starts with its name."""
    return WebError(400, f"save map: {key!r} {problem}")


def _field(body: Mapping[str, Any], key: str, kind: type | tuple[type, ...]) -> Any:
    """``body[key]`` if it is there and of ``kind`` (a JSON ``true`` is no number)."""
    if key not in body:
        raise WebError(400, f"save map: missing key {key!r}")
    value = body[key]
    if (isinstance(value, bool) and kind is not bool) or not isinstance(value, kind):
        raise _refuse(key, f"has the wrong type: {quote(value)}")
    return value


def _name(body: Mapping[str, Any]) -> str:
    name: str = _field(body, "name", str)
    if not MAP_NAME.fullmatch(name) or name.endswith((*MAP_YAML_SUFFIXES, ".png", ".pgm")):
        raise _refuse(
            "name",
            f"{quote(name)} must be 1-64 letters, digits, '_', '-' or '.', "
            "starting with a letter or digit, without a file suffix",
        )
    return name


def _size(body: Mapping[str, Any]) -> tuple[int, int]:
    width: int = _field(body, "width", int)
    height: int = _field(body, "height", int)
    if width < 1 or height < 1 or width * height > MAX_CELLS:
        raise WebError(
            400,
            f"save map: 'width' x 'height' = {width} x {height} cells is outside "
            f"1 .. {MAX_CELLS} cells",
        )
    return width, height


def _resolution(body: Mapping[str, Any]) -> float:
    value = _field(body, "resolution", (int, float))
    problem = range_problem("resolution", value, *RESOLUTION_RANGE, "metres per cell")
    if problem is not None:
        raise _refuse("resolution", problem.removeprefix("resolution "))
    return float(value)


def _origin(body: Mapping[str, Any]) -> tuple[float, float, float]:
    raw = _field(body, "origin", list)
    if len(raw) != 3 or not all(
        isinstance(v, int | float) and not isinstance(v, bool) and math.isfinite(v) for v in raw
    ):
        raise _refuse("origin", f"must be three finite numbers, got {quote(raw)}")
    origin = (float(raw[0]), float(raw[1]), float(raw[2]))
    problem = origin_problem(origin)
    if problem is not None:
        raise _refuse("origin", problem)
    return origin


def _cells(body: Mapping[str, Any], width: int, height: int) -> npt.NDArray[np.int8]:
    try:
        raw = base64.b64decode(_field(body, "cells", str), validate=True)
    except binascii.Error as exc:
        raise _refuse("cells", f"are not base64: {exc}") from None
    if len(raw) != width * height:
        raise _refuse(
            "cells", f"hold {len(raw)} values, expected {width} x {height} = {width * height}"
        )
    cells = np.frombuffer(raw, dtype=np.int8).reshape(height, width)
    bad = (cells < -1) | (cells > 100)
    if bad.any():
        y, x = (int(v) for v in np.argwhere(bad)[0])
        raise _refuse("cells", f"cell ({x}, {y}) is {int(cells[y, x])}; cells must be 0..100 or -1")
    return cells


def parse_upload(body: Any) -> MapUpload:
    """Validate the JSON body of ``POST /api/maps``: :class:`WebError` 400 naming the key at
    fault (the first one, in the order of :data:`UPLOAD_KEYS`)."""
    if not isinstance(body, dict):
        raise WebError(400, "save map: the body must be a JSON object")
    unknown = sorted(str(key) for key in body if key not in UPLOAD_KEYS)
    if unknown:
        raise WebError(
            400, f"save map: unknown key {quote(unknown[0])}; keys: {', '.join(UPLOAD_KEYS)}"
        )
    name = _name(body)
    width, height = _size(body)
    resolution = _resolution(body)
    origin = _origin(body)
    problem = geometry_problem(width, height, resolution, origin)
    if problem is not None:
        raise WebError(400, f"save map: {problem}")
    cells = _cells(body, width, height)
    overwrite = body.get("overwrite", False)
    if not isinstance(overwrite, bool):
        raise _refuse("overwrite", f"must be true or false, got {quote(overwrite)}")
    image_format = body.get("format", UPLOAD_FORMATS[0])
    if image_format not in UPLOAD_FORMATS:
        raise _refuse("format", f"must be {' or '.join(UPLOAD_FORMATS)}, got {quote(image_format)}")
    return MapUpload(name, width, height, resolution, origin, cells, overwrite, image_format)


def map_as_json(yaml_file: Path) -> dict[str, Any]:
    """A map file read as ROS map_server reads it, in the editor's JSON form."""
    try:
        loaded = load_map_array(yaml_file)
    except MapError as exc:
        raise WebError(422, str(exc)) from None
    meta = loaded.metadata
    return {
        "width": loaded.width,
        "height": loaded.height,
        "resolution": meta.resolution,
        "origin": list(meta.origin),
        "cells": base64.b64encode(np.ascontiguousarray(loaded.cells).tobytes()).decode("ascii"),
    }


def save_upload(upload: MapUpload, maps_dir: Path) -> dict[str, Any]:
    """Write ``upload`` as PNG (or PGM) + YAML (trinary, as map_saver) into ``maps_dir``.

    Raises :class:`WebError` 409 when the map exists and ``upload.overwrite`` is false.
    """
    try:
        maps_dir.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise WebError(500, f"cannot create the maps folder {maps_dir}: {exc}") from None
    stem = maps_dir / upload.name
    # a name may hold dots ("v1.2"): the files are the name plus a suffix, never a replaced one
    files = (maps_dir / f"{upload.name}.yaml", maps_dir / f"{upload.name}.{upload.image_format}")
    existing = [p for p in files if p.exists()]
    if existing and not upload.overwrite:
        raise WebError(409, f"map {quote(upload.name)} already exists: {existing[0]}")
    grid = make_grid(upload.cells, upload.resolution, upload.origin)
    try:
        yaml_path, image_path = save_map(
            grid, stem, "trinary", upload.image_format, overwrite=upload.overwrite
        )
    except MapError as exc:
        # another save may have won the race since the check above
        status = 409 if "already exists" in str(exc) else 400
        raise WebError(status, str(exc)) from None
    entry = _map_entry(USER, maps_dir.resolve(), yaml_path.resolve())
    return entry | {"yaml": str(yaml_path), "image": str(image_path)}


__all__ = [
    "MAP_FILE_SUFFIXES",
    "MAP_YAML_SUFFIXES",
    "MAX_CELLS",
    "PACKAGED",
    "UPLOAD_FORMATS",
    "UPLOAD_KEYS",
    "USER",
    "MapUpload",
    "WebError",
    "list_maps",
    "map_as_json",
    "packaged_maps_dir",
    "parse_upload",
    "resolve_under",
    "save_upload",
    "split_map_id",
]
