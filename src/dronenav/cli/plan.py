"""``dronenav plan``: plan a path on a map between two world points, print it, draw the search.

Start and goal are world coordinates in metres (the map's frame). The map's cells become a
planning grid ``grid[i, j]`` with ``i`` the cell's y index (row, from the map's bottom) and
``j`` its x index, as :func:`dronenav.maps.grid_to_array` lays them out.
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path
from typing import TYPE_CHECKING

from dronenav.cli._util import add_command
from dronenav.errors import DronenavError

if TYPE_CHECKING:  # imported where used: numpy, Pillow and the planners wait until a plan is made
    import numpy as np
    import numpy.typing as npt
    from PIL import Image

    from dronenav.msgs import OccupancyGrid
    from dronenav.planning import CostGrid, PlanOptions, PlanResult

#: Largest picture side, in pixels, that the automatic cell scale aims for.
TARGET_PIXELS = 800
#: Largest GIF frame side, in pixels: bigger maps are shrunk for the animation (only).
MAX_GIF_PIXELS = 1000


class OutputExistsError(DronenavError):
    """An output file exists and ``--force`` was not given."""


SUMMARY = "Plan a path on a map between two world points (metres); print it, draw the search."


def register(subparsers: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Add ``dronenav plan``."""
    from dronenav.planning import DEFAULT_PLANNER, Inflation, Unknown, planner_names

    parser = add_command(
        subparsers,
        "plan",
        SUMMARY,
        "dronenav plan --map medium0 --start 0 0 --goal 8 8 --safe-distance 1 --png plan.png",
    )
    parser.add_argument("--map", required=True, help="map YAML file, or a packaged map's name")
    parser.add_argument(
        "--start",
        nargs=2,
        type=float,
        required=True,
        metavar=("X", "Y"),
        help="start, world x y in metres",
    )
    parser.add_argument(
        "--goal",
        nargs=2,
        type=float,
        required=True,
        metavar=("X", "Y"),
        help="goal, world x y in metres",
    )
    parser.add_argument(
        "--safe-distance",
        type=int,
        default=1,
        metavar="N",
        help="cells kept from obstacles (default 1)",
    )
    parser.add_argument(
        "--planner",
        default=DEFAULT_PLANNER,
        metavar="NAME|FILE.py:CLASS|MODULE:CLASS",
        help=f"one of {', '.join(planner_names())} (default {DEFAULT_PLANNER}; astar: the "
        "lab's A*), or your own class: my_astar.py:AStarPlanner (the lab's shape or a dronenav Planner)",
    )
    parser.add_argument(
        "--planner-timeout",
        type=float,
        default=10.0,
        metavar="SECONDS",
        help="how long your own planner may take before it is stopped (default 10)",
    )
    parser.add_argument(
        "--inflation",
        choices=[m.value for m in Inflation],
        default="square",
        help="zone shape: square (Chebyshev, the lab's) or circle (Euclidean); default square",
    )
    parser.add_argument(
        "--corner-cutting",
        action="store_true",
        help="let diagonal steps pass a blocked corner (only the target cell must be free)",
    )
    parser.add_argument(
        "--unknown",
        choices=[m.value for m in Unknown],
        default="obstacle",
        help="unknown (-1) cells are obstacles or free (default obstacle)",
    )
    parser.add_argument(
        "--simplify",
        action="store_true",
        help="print flight waypoints: shortcuts by line of sight, collinear cells dropped",
    )
    parser.add_argument("--png", metavar="OUT", help="draw the map, the search and the path")
    parser.add_argument("--gif", metavar="OUT", help="animate the search as it grows")
    parser.add_argument("--frames", type=int, default=40, help="GIF frames (default 40)")
    parser.add_argument(
        "--scale", type=int, default=0, help="pixels per cell (default: fit ~800 px)"
    )
    parser.add_argument("--force", action="store_true", help="replace OUT files that exist")
    parser.set_defaults(func=run)


def _cell(grid: OccupancyGrid, point: list[float], name: str) -> tuple[int, int]:
    """Planning cell (row, col) of a world point; a point off the map raises MapError."""
    from dronenav.maps import world_to_cell

    try:
        x_index, y_index = world_to_cell(grid, point[0], point[1])
    except DronenavError as exc:
        raise type(exc)(f"{name} ({point[0]:g}, {point[1]:g}) m: {exc}") from None
    return (y_index, x_index)


def _check_output(path: str | None, force: bool) -> Path | None:
    if path is None:
        return None
    out = Path(path)
    if out.exists() and not force:
        raise OutputExistsError(f"{out} exists; pass --force to replace it")
    if not out.parent.is_dir():
        raise OutputExistsError(f"cannot write {out}: folder {out.parent} does not exist")
    return out


def _to_pil(image: npt.NDArray[np.uint8], scale: int) -> Image.Image:
    """A grid-oriented RGB array as a picture: map y upwards, each cell ``scale`` pixels."""
    import numpy as np
    from PIL import Image

    upright = np.ascontiguousarray(image[::-1])
    picture = Image.fromarray(upright, mode="RGB")
    if scale > 1:
        height, width = upright.shape[:2]
        picture = picture.resize((width * scale, height * scale), Image.Resampling.NEAREST)
    return picture


def _fit(picture: Image.Image, side: int) -> Image.Image:
    """``picture`` shrunk (keeping its aspect) so that neither side exceeds ``side`` pixels."""
    from PIL import Image

    if max(picture.size) <= side:
        return picture
    ratio = side / max(picture.size)
    size = (max(1, round(picture.width * ratio)), max(1, round(picture.height * ratio)))
    return picture.resize(size, Image.Resampling.NEAREST)


def _scale(args: argparse.Namespace, shape: tuple[int, int]) -> int:
    if args.scale < 0:
        raise OutputExistsError(f"--scale must be >= 1 pixel per cell, got {args.scale}")
    return args.scale or max(1, min(32, TARGET_PIXELS // max(shape)))


def run(args: argparse.Namespace) -> int:
    """Plan, print, draw; a path that cannot be found still gets its picture, then exits 2."""
    from dronenav.maps import grid_to_array, load_map
    from dronenav.planning import (
        GoalOccupiedError,
        Inflation,
        NoPathError,
        PlanOptions,
        StartOccupiedError,
        Unknown,
        build_cost_grid,
        plan_on_cost_grid,
    )
    from dronenav.planning.planners.registry import is_external
    from dronenav.planning.render import search_frames, search_image

    png = _check_output(args.png, args.force)
    gif = _check_output(args.gif, args.force)
    if args.frames < 1:
        raise OutputExistsError(f"--frames must be >= 1, got {args.frames}")
    grid = load_map(args.map)
    occupancy = grid_to_array(grid)
    options = PlanOptions(
        planner=args.planner,
        safe_distance=args.safe_distance,
        inflation=Inflation(args.inflation),
        corner_cutting=args.corner_cutting,
        unknown=Unknown(args.unknown),
        record_search=png is not None or gif is not None,
    )
    start = _cell(grid, args.start, "start")
    goal = _cell(grid, args.goal, "goal")
    cost_grid = build_cost_grid(occupancy, options)
    failure: NoPathError | None = None
    try:
        if is_external(options.planner):
            result = _plan_in_worker(cost_grid, start, goal, options, occupancy, args)
        else:
            result = plan_on_cost_grid(
                cost_grid,
                start,
                goal,
                planner=options.planner,
                corner_cutting=options.corner_cutting,
                record_search=options.record_search,
                occupancy=occupancy,
            )
    except NoPathError as exc:
        if exc.result is None:
            raise
        failure, result = exc, exc.result
    except (StartOccupiedError, GoalOccupiedError) as exc:
        name, point = (
            ("start", args.start) if isinstance(exc, StartOccupiedError) else ("goal", args.goal)
        )
        raise type(exc)(f"{name} at ({point[0]:g}, {point[1]:g}) m: {exc}") from None
    scale = _scale(args, cost_grid.shape)
    if png is not None:
        _to_pil(search_image(cost_grid, result, start, goal, occupancy), scale).save(png)
        print(f"wrote {png}")
    if gif is not None:
        frames = [
            _fit(_to_pil(frame, scale), MAX_GIF_PIXELS)
            for frame in search_frames(cost_grid, result, start, goal, occupancy, args.frames)
        ]
        # Linger on the last frame (the path) so that the loop reads well.
        durations = [60] * (len(frames) - 1) + [1500]
        frames[0].save(gif, save_all=True, append_images=frames[1:], duration=durations, loop=0)
        print(f"wrote {gif} ({len(frames)} frames)")
    if failure is not None:
        raise failure
    mask = cost_grid.inflated if args.simplify else None
    _print_result(grid, result, mask, external=is_external(options.planner))
    return 0


def _plan_in_worker(
    cost_grid: CostGrid,
    start: tuple[int, int],
    goal: tuple[int, int],
    options: PlanOptions,
    occupancy: npt.NDArray[np.int8],
    args: argparse.Namespace,
) -> PlanResult:
    """Plan with the user's own planner in a worker process (as the path_planner node does):
    its traceback on stderr, a hung plan stopped after ``--planner-timeout`` seconds."""
    from dronenav.planning.api import prepare_problem
    from dronenav.planning.sandbox import PlannerFailure, PlannerWorker

    if not (math.isfinite(args.planner_timeout) and args.planner_timeout > 0):
        raise OutputExistsError(f"--planner-timeout must be > 0 s, got {args.planner_timeout}")
    problem = prepare_problem(
        cost_grid, start, goal, corner_cutting=options.corner_cutting, occupancy=occupancy
    )
    with PlannerWorker(options.planner) as worker:
        answer = worker.plan(problem, args.planner_timeout)
    if answer.error is not None:
        if isinstance(answer.error, PlannerFailure) and answer.error.traceback:
            print(answer.error.traceback, file=sys.stderr)
        raise answer.error
    assert answer.result is not None
    return answer.result


def _print_result(
    grid: OccupancyGrid,
    result: PlanResult,
    shortcut_mask: npt.NDArray[np.bool_] | None,
    external: bool = False,
) -> None:
    import numpy as np

    from dronenav.maps import cells_to_world
    from dronenav.planning.simplify import simplify_path

    resolution = float(grid.info.resolution)
    cells = result.cells
    if shortcut_mask is not None:
        cells = simplify_path(cells, shortcut_mask)
    # Planning cells are (row = y index, col = x index); the map speaks (x index, y index).
    world = cells_to_world(grid, cells[:, ::-1])
    length_m = float(np.hypot(*np.diff(world, axis=0).T).sum()) if len(world) > 1 else 0.0
    kind = "waypoints" if shortcut_mask is not None or result.any_angle else "cells"
    vertices = "waypoints" if result.any_angle else "cells"
    # A planner of the lab's shape returns a path and nothing else: no count to print.
    counted = result.expanded > 0 or not external
    expanded = f"{result.expanded} cells expanded" if counted else "expansions not counted"
    print(
        f"planner {result.planner}: {len(result.cells)} {vertices}, length {result.cost:.3f} cells "
        f"= {result.cost * resolution:.3f} m, {expanded}, {1000 * result.elapsed_s:.1f} ms"
    )
    if result.zone_cost > 0:
        print(
            f"inside the safety zone (to leave the start / reach the goal): {result.zone_cost:.3f} cells"
        )
    if shortcut_mask is not None:
        print(f"simplified: {len(cells)} waypoints, length {length_m:.3f} m")
    print(f"path ({len(cells)} {kind}, x y in metres):")
    for x, y in world:
        print(f"  {_fmt(x)} {_fmt(y)}")


def _fmt(value: float) -> str:
    return f"{value:.3f}".rstrip("0").rstrip(".") if math.isfinite(value) else str(value)
