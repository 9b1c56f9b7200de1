"""Save an occupancy grid as a ``map_server`` map (image + YAML), the way map_saver does.

Modes (ROS 1 ``map_server/src/map_saver.cpp``, noetic, and nav2 ``map_io.cpp``):

- ``trinary``: value ``0..free`` -> 254 (free), ``>= occupied`` -> 0 (occupied), anything else
  (unknown, in between) -> 205, where ``free = rint(free_thresh * 100)`` and
  ``occupied = rint(occupied_thresh * 100)``. The YAML says ``occupied_thresh: 0.65``,
  ``free_thresh: 0.196``, as map_saver's does: those read 254 back as 0, 0 as 100 and 205 as
  -1, so load -> save -> load is lossless for trinary maps.
- ``scale``: grey ``round(255 * (100 - v) / 100)`` for values 0..100 (as nav2's map_saver) and
  a fully transparent pixel for the rest, grey+alpha PNG; the YAML carries ``mode: scale`` and
  the thresholds. (ROS 1's map_saver has no working scale writer: it writes 0 for every value
  in between.)
- ``raw``: the value itself as the grey byte (-1 -> 255); ``mode: raw`` reads it back exactly.

Files are written to temporary names in the target folder and then moved into place (the image
first, so a YAML file never names a missing image); existing files are never replaced unless
``overwrite=True``.
"""

from __future__ import annotations

import contextlib
import io
import os
import tempfile
from pathlib import Path

import numpy as np
import numpy.typing as npt

from dronenav.maps.errors import MapError, MapExistsError
from dronenav.maps.grid import grid_to_array, origin_pose
from dronenav.maps.metadata import (
    DEFAULT_FREE_THRESH,
    DEFAULT_OCCUPIED_THRESH,
    MODES,
    check_thresholds,
    geometry_problem,
)
from dronenav.msgs import OccupancyGrid

#: Image formats save_map writes (lossless ones; JPEG would change the values).
IMAGE_FORMATS = ("pgm", "png", "bmp")
FREE_PIXEL, OCCUPIED_PIXEL, UNKNOWN_PIXEL = 254, 0, 205


def _trinary_pixels(
    cells: npt.NDArray[np.int8], free_thresh: float, occupied_thresh: float
) -> npt.NDArray[np.uint8]:
    free_int = int(np.rint(free_thresh * 100.0))
    occupied_int = int(np.rint(occupied_thresh * 100.0))
    pixels = np.full(cells.shape, UNKNOWN_PIXEL, dtype=np.uint8)
    pixels[cells >= occupied_int] = OCCUPIED_PIXEL
    pixels[(cells >= 0) & (cells <= free_int)] = FREE_PIXEL
    return pixels


def _scale_pixels(
    cells: npt.NDArray[np.int8], free_thresh: float, occupied_thresh: float
) -> npt.NDArray[np.uint8]:
    known = (cells >= 0) & (cells <= 100)
    grey = np.rint(255.0 * (100.0 - np.clip(cells, 0, 100)) / 100.0).astype(np.uint8)
    # Unknown: transparent, and a grey between the thresholds, because ROS 1 only looks at
    # alpha there (map_saver's 205 works with its 0.196 only; nav2 writes 50 % grey).
    middle = 1.0 - (free_thresh + occupied_thresh) / 2.0
    grey[~known] = int(np.rint(255.0 * middle))
    alpha = np.where(known, 255, 0).astype(np.uint8)
    return np.stack([grey, alpha], axis=-1)


def map_image(
    grid: OccupancyGrid,
    mode: str = "trinary",
    free_thresh: float = 0.25,
    occupied_thresh: float = 0.65,
) -> npt.NDArray[np.uint8]:
    """The pixels save_map writes, top row first: ``(h, w)`` grey, or ``(h, w, 2)`` grey+alpha."""
    cells = grid_to_array(grid)[::-1]
    if mode == "trinary":
        return _trinary_pixels(cells, free_thresh, occupied_thresh)
    if mode == "scale":
        return _scale_pixels(cells, free_thresh, occupied_thresh)
    if mode == "raw":
        return cells.view(np.uint8).copy()
    raise MapError(f"unknown map mode {mode!r}; use one of {', '.join(MODES)}")


def _yaml_text(
    image_name: str,
    mode: str,
    resolution: float,
    origin: tuple[float, float, float],
    occupied_thresh: float,
    free_thresh: float,
    comment: str = "",
) -> str:
    lines = [f"# {line}".rstrip() for line in comment.splitlines()] if comment else []
    lines += [
        f"image: {image_name}",
        f"mode: {mode}",
        f"resolution: {resolution!r}",
        f"origin: [{origin[0]!r}, {origin[1]!r}, {origin[2]!r}]",
        "negate: 0",
        f"occupied_thresh: {occupied_thresh!r}",
        f"free_thresh: {free_thresh!r}",
    ]
    return "\n".join(lines) + "\n"


def _encode(pixels: npt.NDArray[np.uint8], image_format: str) -> bytes:
    if image_format == "pgm":
        height, width = pixels.shape[:2]
        header = f"P5\n# CREATOR: dronenav\n{width} {height}\n255\n".encode()
        return header + np.ascontiguousarray(pixels).tobytes()
    from PIL import Image  # Pillow only for the formats it writes here: PGM is ours

    mode = "LA" if pixels.ndim == 3 else "L"
    image = Image.fromarray(np.ascontiguousarray(pixels), mode=mode)
    buffer = io.BytesIO()
    image.save(buffer, format=image_format.upper())
    return buffer.getvalue()


def _publish(data: bytes, target: Path, overwrite: bool) -> None:
    """Write ``data`` to a temporary file beside ``target`` and move it into place."""
    fd, tmp_name = tempfile.mkstemp(dir=target.parent, prefix=f".{target.name}.", suffix=".tmp")
    tmp = Path(tmp_name)
    try:
        with os.fdopen(fd, "wb") as handle:
            handle.write(data)
            handle.flush()
            os.fsync(handle.fileno())
        os.chmod(tmp, 0o644)
        if overwrite:
            os.replace(tmp, target)
        else:
            try:
                # A hard link fails if the target exists: no window to replace someone's file.
                os.link(tmp, target)
            except FileExistsError:
                raise MapExistsError(f"{target}: already exists; nothing was replaced") from None
            finally:
                tmp.unlink(missing_ok=True)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise


def write_map_files(
    stem: str | Path,
    pixels: npt.NDArray[np.uint8],
    yaml_fields: dict[str, object],
    image_format: str,
    *,
    overwrite: bool = False,
) -> tuple[Path, Path]:
    """Write ``pixels`` (top row first) as ``stem.<format>`` and a YAML file ``stem.yaml``.

    ``yaml_fields`` are the arguments of the YAML text: mode, resolution, origin,
    occupied_thresh, free_thresh and an optional comment. Returns ``(yaml_path, image_path)``.
    """
    stem_path = Path(stem)
    if stem_path.suffix == ".yaml":
        stem_path = stem_path.with_suffix("")
    folder = stem_path.parent
    if not folder.is_dir():
        raise MapError(f"{folder}: folder does not exist")
    image_path = stem_path.with_name(f"{stem_path.name}.{image_format}")
    yaml_path = stem_path.with_name(f"{stem_path.name}.yaml")
    if not overwrite:
        for target in (yaml_path, image_path):
            if target.exists():
                raise MapExistsError(f"{target}: already exists; nothing was replaced") from None
    text = _yaml_text(image_path.name, **yaml_fields)  # type: ignore[arg-type]
    image_bytes = _encode(pixels, image_format)
    try:
        _publish(image_bytes, image_path, overwrite)
        try:
            _publish(text.encode("utf-8"), yaml_path, overwrite)
        except BaseException:
            if not overwrite:
                with contextlib.suppress(OSError):
                    image_path.unlink()
            raise
    except OSError as exc:
        raise MapError(f"{stem_path}: cannot write the map: {exc}") from None
    return yaml_path, image_path


def save_map(
    grid: OccupancyGrid,
    stem: str | Path,
    mode: str = "trinary",
    image_format: str | None = None,
    free_thresh: float = 0.25,
    occupied_thresh: float = 0.65,
    *,
    overwrite: bool = False,
) -> tuple[Path, Path]:
    """Save ``grid`` as ``stem.<image_format>`` plus ``stem.yaml``, like ROS map_saver.

    Args:
        grid: the map (``info.resolution`` metres per cell, origin and yaw are written).
        stem: path without extension (``maps/office`` -> ``maps/office.yaml`` + image).
        mode: ``trinary``, ``scale`` or ``raw`` (see the module docstring).
        image_format: ``pgm``, ``png`` or ``bmp``; by default ``png`` for scale (it needs
            transparency) and ``pgm`` otherwise, as nav2's map_saver chooses.
        free_thresh: trinary: values ``0 .. free_thresh * 100`` are written as free; scale:
            written to the YAML.
        occupied_thresh: trinary: values ``>= occupied_thresh * 100`` are written as occupied;
            scale: written to the YAML.
        overwrite: replace existing files (never done otherwise).

    Returns:
        ``(yaml_path, image_path)``.

    Raises:
        MapError: bad mode, format or thresholds, a target that exists, or a write failure.
    """
    if mode not in MODES:
        raise MapError(f"unknown map mode {mode!r}; use one of {', '.join(MODES)}")
    fmt = (image_format or ("png" if mode == "scale" else "pgm")).lower().lstrip(".")
    if fmt not in IMAGE_FORMATS:
        raise MapError(f"unsupported image format {fmt!r}; use one of {', '.join(IMAGE_FORMATS)}")
    if mode == "scale" and fmt != "png":
        raise MapError(f"scale mode needs transparency for unknown cells: use png, not {fmt}")
    check_thresholds(free_thresh, occupied_thresh, "save_map")
    info = grid.info
    problem = geometry_problem(info.width, info.height, info.resolution, origin_pose(grid))
    if problem is not None:  # a map file that the loader would refuse is never written
        raise MapError(f"save_map: {problem}")
    pixels = map_image(grid, mode, free_thresh, occupied_thresh)
    if mode == "trinary":
        # What map_saver writes: these read its three grey levels back exactly.
        yaml_occ, yaml_free = DEFAULT_OCCUPIED_THRESH, DEFAULT_FREE_THRESH
    else:
        yaml_occ, yaml_free = occupied_thresh, free_thresh
    fields: dict[str, object] = {
        "mode": mode,
        "resolution": float(grid.info.resolution),
        "origin": origin_pose(grid),
        "occupied_thresh": yaml_occ,
        "free_thresh": yaml_free,
    }
    return write_map_files(stem, pixels, fields, fmt, overwrite=overwrite)
