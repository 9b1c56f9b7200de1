"""``dronenav map``: inspect, preview, create and convert ROS map_server maps."""

from __future__ import annotations

import argparse
import json
import math
from typing import Any

from dronenav.cli._util import add_command, add_command_group

SUMMARY = "Inspect, preview, create and convert map_server maps (YAML + image)."


def register(subparsers: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Add ``dronenav map`` and its sub-commands."""
    from dronenav.cli._graphtools import add_bridge_options
    from dronenav.maps import FLAVORS, MODES
    from dronenav.maps.saver import IMAGE_FORMATS

    sub = add_command_group(
        subparsers,
        "map",
        SUMMARY,
        "dronenav map info medium0",
    )

    info = add_command(
        sub,
        "info",
        "Size, resolution, origin, world bounds and cell counts of a map.",
        "dronenav map info medium0 --json",
    )
    info.add_argument("file", help="map YAML file, or a packaged map's name (medium0)")
    info.add_argument("--json", action="store_true", help="print JSON instead of text")
    info.add_argument("--flavor", choices=FLAVORS, default="ros1", help="reading (default ros1)")
    info.set_defaults(func=run_info)

    show = add_command(
        sub,
        "show",
        "Preview a map in the terminal, or draw it with world axes (--png).",
        "dronenav map show large0 --png large0.png",
    )
    show.add_argument("file", help="map YAML file, or a packaged map's name")
    show.add_argument("--png", metavar="OUT", help="write a PNG with axes in metres instead")
    show.add_argument("--width", type=int, default=80, help="preview width in columns")
    show.add_argument("--force", action="store_true", help="replace OUT if it exists")
    show.add_argument("--flavor", choices=FLAVORS, default="ros1", help="reading (default ros1)")
    show.set_defaults(func=run_show)

    new = add_command(
        sub,
        "new",
        "Create a blank (all free) map with the origin at its centre, to paint.",
        "dronenav map new office --size 30 30 --resolution 1",
    )
    new.add_argument("name", help="path without extension: writes NAME.yaml and NAME.png")
    new.add_argument(
        "--size",
        nargs=2,
        type=int,
        required=True,
        metavar=("W", "H"),
        help="width and height in cells",
    )
    new.add_argument("--resolution", type=float, default=1.0, help="metres per cell (default 1)")
    new.add_argument("--format", choices=IMAGE_FORMATS, default="png", help="image format")
    new.set_defaults(func=run_new)

    convert = add_command(
        sub,
        "convert",
        "Rewrite a map in another image format and/or mode (like map_saver).",
        "dronenav map convert medium0 medium0_copy --mode trinary --format pgm",
    )
    convert.add_argument("input", help="map YAML file, or a packaged map's name")
    convert.add_argument("output", help="path without extension for the new YAML + image")
    convert.add_argument("--mode", choices=MODES, help="mode to write (default: the input's)")
    convert.add_argument(
        "--format", choices=IMAGE_FORMATS, help="image format (default png for scale, else pgm)"
    )
    convert.add_argument(
        "--free", type=float, default=0.25, help="free threshold for writing (0..1, default 0.25)"
    )
    convert.add_argument(
        "--occupied",
        type=float,
        default=0.65,
        help="occupied threshold for writing (0..1, default 0.65)",
    )
    convert.add_argument("--force", action="store_true", help="replace existing output files")
    convert.set_defaults(func=run_convert)

    save = add_command(
        sub,
        "save",
        "Save the map a running stack publishes on /map (like map_saver): the map file, or "
        "the map built in flight with map_source:=sensed.",
        "dronenav map save sensed_gap",
    )
    save.add_argument("output", help="path without extension (or .yaml) for the YAML + image")
    save.add_argument("--topic", default="/map", help="the map's topic (default /map)")
    save.add_argument("--mode", choices=MODES, default="trinary", help="mode (default trinary)")
    save.add_argument("--format", choices=IMAGE_FORMATS, default="pgm", help="image format")
    save.add_argument("--force", action="store_true", help="replace existing output files")
    add_bridge_options(save)
    save.set_defaults(func=run_save)


def map_summary(file: str, flavor: str = "ros1") -> dict[str, Any]:
    """Everything ``map info`` reports, as plain data (metres, cells, radians)."""
    from dronenav.maps import cell_counts, load_map, read_metadata, resolve_map, world_bounds
    from dronenav.maps.grid import origin_pose

    path = resolve_map(file)
    meta = read_metadata(path)
    grid = load_map(path, flavor)  # type: ignore[arg-type]
    info = grid.info
    x0, y0, x1, y1 = world_bounds(grid)
    x, y, yaw = origin_pose(grid)
    return {
        "file": str(path),
        "image": str(meta.image),
        "width": info.width,
        "height": info.height,
        "resolution": info.resolution,
        "origin": [x, y, yaw],
        "world_bounds": {"x_min": x0, "y_min": y0, "x_max": x1, "y_max": y1},
        "mode": meta.mode,
        "negate": meta.negate,
        "occupied_thresh": meta.occupied_thresh,
        "free_thresh": meta.free_thresh,
        "flavor": flavor,
        "cells": cell_counts(grid),
    }


def run_info(args: argparse.Namespace) -> int:
    summary = map_summary(args.file, args.flavor)
    if args.json:
        print(json.dumps(summary, indent=2))
        return 0
    b = summary["world_bounds"]
    res = summary["resolution"]
    ox, oy, yaw = summary["origin"]
    counts = summary["cells"]
    lines = [
        f"map:          {summary['file']}",
        f"image:        {summary['image']}",
        f"size:         {summary['width']} x {summary['height']} cells "
        f"({summary['width'] * res:g} x {summary['height'] * res:g} m)",
        f"resolution:   {res:g} m/cell",
        f"origin:       x {ox:g} m, y {oy:g} m, yaw {yaw:g} rad ({math.degrees(yaw):g} deg)",
        f"world bounds: x {b['x_min']:g} .. {b['x_max']:g} m, y {b['y_min']:g} .. {b['y_max']:g} m",
        f"mode:         {summary['mode']} (negate {int(summary['negate'])}, occupied > "
        f"{summary['occupied_thresh']:g}, free < {summary['free_thresh']:g})",
        f"cells:        free {counts['free']}, occupied {counts['occupied']}, "
        f"unknown {counts['unknown']}"
        + (f", partial {counts['partial']}" if counts["partial"] else "")
        + (f", other {counts['other']}" if counts["other"] else ""),
    ]
    print("\n".join(lines))
    return 0


def run_show(args: argparse.Namespace) -> int:
    from dronenav.maps import load_map
    from dronenav.maps.render import save_png, text_preview

    grid = load_map(args.file, args.flavor)
    if args.png:
        path = save_png(grid, args.png, overwrite=args.force)
        print(f"wrote {path}")
        return 0
    print(text_preview(grid, args.width))
    return 0


def run_new(args: argparse.Namespace) -> int:
    import numpy as np

    from dronenav.maps import DEFAULT_FREE_THRESH, DEFAULT_OCCUPIED_THRESH, MapError, make_grid
    from dronenav.maps.saver import map_image, write_map_files

    width, height = args.size
    if width < 1 or height < 1:
        raise MapError(f"--size must be at least 1 x 1 cells, got {width} x {height}")
    if width * height > 100_000_000:
        raise MapError(f"--size {width} x {height} is over 100 million cells")
    res = args.resolution
    if not math.isfinite(res) or res <= 0:
        raise MapError(f"--resolution must be a finite number > 0 (metres per cell), got {res}")
    origin = (-width * res / 2, -height * res / 2, 0.0)
    grid = make_grid(np.zeros((height, width), dtype=np.int8), res, origin)
    fields = {
        "mode": "trinary",
        "resolution": float(res),
        "origin": origin,
        "occupied_thresh": DEFAULT_OCCUPIED_THRESH,
        "free_thresh": DEFAULT_FREE_THRESH,
        "comment": f"{width} x {height} cells of {res:g} m, origin at the centre. Paint "
        "obstacles black, free space white, unknown grey (205).",
    }
    yaml_path, image_path = write_map_files(
        args.name, map_image(grid, "trinary"), fields, args.format, overwrite=False
    )
    print(f"wrote {yaml_path} and {image_path}")
    return 0


def run_convert(args: argparse.Namespace) -> int:
    from dronenav.maps import MapExistsError, load_map, read_metadata, resolve_map, save_map

    path = resolve_map(args.input)
    meta = read_metadata(path)
    grid = load_map(path)
    mode = args.mode or meta.mode
    try:
        yaml_path, image_path = save_map(
            grid, args.output, mode, args.format, args.free, args.occupied, overwrite=args.force
        )
    except MapExistsError as exc:
        raise MapExistsError(f"{exc} (--force replaces it)") from None
    print(f"wrote {yaml_path} and {image_path}")
    return 0


def run_save(args: argparse.Namespace) -> int:
    """Wait (up to ``--timeout``) for one map on ``--topic`` of the running stack; save it."""
    from dronenav.cli._graphtools import Inbox, InputError, join_graph, open_transport
    from dronenav.maps import MapExistsError, save_map
    from dronenav.msgs import OccupancyGrid

    stem = args.output[: -len(".yaml")] if args.output.endswith(".yaml") else args.output
    with open_transport(args) as transport:
        inbox = Inbox(transport, join_graph(transport, "map"), args.topic, OccupancyGrid)
        received = inbox.get(args.timeout)
    if received is None:
        raise InputError(f"no map arrived on {args.topic} within --timeout {args.timeout:g} s")
    grid = received[0]
    assert isinstance(grid, OccupancyGrid)
    try:
        yaml_path, image_path = save_map(grid, stem, args.mode, args.format, overwrite=args.force)
    except MapExistsError as exc:
        raise MapExistsError(f"{exc} (--force replaces it)") from None
    print(f"wrote {yaml_path} and {image_path}")
    return 0
