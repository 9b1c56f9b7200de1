"""Pictures of a search, as RGB arrays (numpy only; saving them is the caller's business).

The picture of a plan shows the map (free white, obstacles black, unknown blue-grey), the
inflated zone in greys, darker nearer the obstacles, the cells the search expanded coloured
by their distance to the goal (green near, red far), the cells still open in blue, and the
path in purple with the start in orange and the goal in magenta. A flight's picture adds the
track flown (light blue early, dark green late) with collisions in red and refused requests in
yellow. Arrays are in grid
orientation: pixel ``[i, j]`` is cell ``grid[i, j]`` (flip rows to put a ROS map's y up).
"""

from __future__ import annotations

import itertools
import math

import numpy as np
import numpy.typing as npt

from dronenav.planning.costmap import BLOCKED, FREE, ZONE, CostGrid, obstacle_distance
from dronenav.planning.result import PlanResult

Image = npt.NDArray[np.uint8]

FREE_RGB = (255, 255, 255)
OBSTACLE_RGB = (0, 0, 0)
UNKNOWN_RGB = (170, 175, 195)
NEAR_RGB = (40, 190, 60)
FAR_RGB = (225, 45, 40)
OPEN_RGB = (40, 100, 235)
PATH_RGB = (130, 0, 170)
START_RGB = (255, 140, 0)
GOAL_RGB = (230, 0, 200)
# A flight's picture (dronenav mission --png): the track from early to late, its incidents.
TRACK_EARLY_RGB = (0, 170, 255)
TRACK_LATE_RGB = (0, 120, 40)
COLLISION_RGB = (230, 0, 0)
REFUSED_RGB = (255, 200, 0)


def map_image(cost_grid: CostGrid, occupancy: npt.ArrayLike | None = None) -> Image:
    """The map with the inflated zone shaded by distance to the nearest obstacle."""
    classes = cost_grid.classes
    image = np.empty((*classes.shape, 3), dtype=np.uint8)
    image[:] = FREE_RGB
    if occupancy is not None:
        image[np.asarray(occupancy) < 0] = UNKNOWN_RGB
    zone = classes == ZONE
    if zone.any():
        distance = obstacle_distance(cost_grid.blocked, cost_grid.inflation)
        span = max(cost_grid.safe_distance - 1, 1)
        # Distance 1 (touching an obstacle) is darkest, the zone's outer edge lightest.
        level = 110 + 100 * np.clip((distance[zone] - 1) / span, 0.0, 1.0)
        image[zone] = np.stack([level, level, level], axis=1).astype(np.uint8)
    image[classes == BLOCKED] = OBSTACLE_RGB
    return image


def blend(a: tuple[int, int, int], b: tuple[int, int, int], t: npt.NDArray[np.float64]) -> Image:
    """Colours from ``a`` (t = 0) to ``b`` (t = 1), one per value of ``t``: ``(N, 3)``."""
    lo = np.asarray(a, dtype=np.float64)
    hi = np.asarray(b, dtype=np.float64)
    return np.rint(lo + (hi - lo) * t[:, None]).astype(np.uint8)


def path_cells(result: PlanResult) -> npt.NDArray[np.int64]:
    """The cells a path runs through (segments rasterised for any-angle paths)."""
    cells = np.asarray(result.cells, dtype=np.int64)
    if not result.any_angle or len(cells) < 2:
        return cells
    parts = [cells[:1]]
    for a, b in itertools.pairwise(cells):
        samples = 2 * int(np.abs(b - a).max()) + 1
        t = np.linspace(0.0, 1.0, samples)[1:, None]
        parts.append(np.rint(a + (b - a) * t).astype(np.int64))
    return np.concatenate(parts)


def search_image(
    cost_grid: CostGrid,
    result: PlanResult,
    start: tuple[int, int],
    goal: tuple[int, int],
    occupancy: npt.ArrayLike | None = None,
    *,
    expanded: int | None = None,
    draw_path: bool = True,
    base: Image | None = None,
) -> Image:
    """The plan picture; ``expanded`` limits it to the first expansions (an animation frame).

    With ``expanded`` set, the open cells shown are the free neighbours of the cells expanded
    so far (the frontier of a grid search); at the end they are the recorded open set.
    ``base`` is :func:`map_image` of the same map, when the caller already has it.
    """
    image = map_image(cost_grid, occupancy) if base is None else base.copy()
    order = result.expansion_order
    if order is not None and len(order):
        shown = order if expanded is None else order[: max(0, expanded)]
        if len(shown):
            dist = np.hypot(shown[:, 0] - goal[0], shown[:, 1] - goal[1])
            # Scaled between the nearest and farthest cells of the whole search (frames agree).
            every = np.hypot(order[:, 0] - goal[0], order[:, 1] - goal[1])
            near, far = float(every.min()), float(every.max())
            t = np.clip((dist - near) / max(far - near, 1e-9), 0.0, 1.0)
            image[shown[:, 0], shown[:, 1]] = blend(NEAR_RGB, FAR_RGB, t)
        if expanded is None or expanded >= len(order):
            frontier = result.open_cells
        else:
            from scipy import ndimage  # scipy.ndimage takes ~0.3 s to import: only where it is used

            done = np.zeros(cost_grid.shape, dtype=bool)
            done[shown[:, 0], shown[:, 1]] = True
            around = ndimage.binary_dilation(done, structure=np.ones((3, 3), dtype=bool))
            frontier = np.argwhere(around & ~done & (cost_grid.classes == FREE))
        if frontier is not None and len(frontier):
            image[frontier[:, 0], frontier[:, 1]] = OPEN_RGB
    if draw_path and result.found:
        cells = path_cells(result)
        image[cells[:, 0], cells[:, 1]] = PATH_RGB
    image[start] = START_RGB
    image[goal] = GOAL_RGB
    return image


def search_frames(
    cost_grid: CostGrid,
    result: PlanResult,
    start: tuple[int, int],
    goal: tuple[int, int],
    occupancy: npt.ArrayLike | None = None,
    frames: int = 40,
) -> list[Image]:
    """Pictures of the search growing, ``frames`` steps, then the final picture with the path."""
    total = 0 if result.expansion_order is None else len(result.expansion_order)
    steps = max(1, min(frames, total))
    base = map_image(cost_grid, occupancy)  # the map and its zone shading, drawn once
    out = [
        search_image(
            cost_grid,
            result,
            start,
            goal,
            occupancy,
            expanded=math.ceil(total * k / steps),
            draw_path=False,
            base=base,
        )
        for k in range(1, steps + 1)
    ]
    out.append(search_image(cost_grid, result, start, goal, occupancy, base=base))
    return out
