"""Pictures of a mission: the map, the safe distance, the goals, the plans and the track flown.

:func:`flight_image` draws a :class:`~dronenav.stack.mission.MissionReport` over its map, in
world metres with the axes of :func:`dronenav.maps.render.render_image` and the colours of
:mod:`dronenav.planning.render` (the inflated zone in greys, plans in purple, the goals in
magenta, the start in orange); the track is coloured by time, light blue early to dark green
late; a red cross marks where a collision began and a yellow triangle each position request the
safety node refused. A legend and a scale bar sit on the right. :func:`flight_frames` gives the
same picture at times along the flight, for an animation. Both are pure: the caller saves them.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
from PIL import Image, ImageDraw, ImageFont

from dronenav.maps import grid_to_array
from dronenav.maps.render import PlotFrame, nice_length, plot_frame, plot_picture
from dronenav.msgs import OccupancyGrid
from dronenav.planning import PlanOptions, build_cost_grid
from dronenav.planning.render import (
    COLLISION_RGB,
    GOAL_RGB,
    OBSTACLE_RGB,
    PATH_RGB,
    REFUSED_RGB,
    START_RGB,
    TRACK_EARLY_RGB,
    TRACK_LATE_RGB,
    blend,
    map_image,
)
from dronenav.stack.mission import GoalReport, MissionError, MissionReport

#: The legend's width on the right of the plot, pixels.
LEGEND_WIDTH = 190
#: Radius of a goal's disc, pixels.
GOAL_RADIUS = 6
#: Most frames an animation may have (each frame is a full picture).
MAX_FRAMES = 300

RGB = tuple[int, int, int]
# A plan replaced by a later one for the same goal: the plan colour, faded toward white.
_OLD_PATH_RGB: RGB = tuple(int(c) for c in blend(PATH_RGB, (255, 255, 255), np.array([0.6]))[0])  # type: ignore[assignment]


@dataclass(frozen=True)
class FlightPicture:
    """What to draw and how big.

    Attributes:
        size: the plot area's longest side, pixels.
        until_s: draw the flight up to this simulated time (``None``: all of it).
    """

    size: int = 640
    until_s: float | None = None

    def __post_init__(self) -> None:
        if not 16 <= self.size <= 4000:
            raise MissionError(f"picture size must be 16..4000 pixels, got {self.size}")


def _track_colours(times: np.ndarray, total_s: float) -> np.ndarray:
    t = np.clip(times / max(total_s, 1e-9), 0.0, 1.0)
    return blend(TRACK_EARLY_RGB, TRACK_LATE_RGB, t)


def _background(
    grid: OccupancyGrid, report: MissionReport, size: int
) -> tuple[Image.Image, PlotFrame]:
    """The map with its inflated zone, the axes and the legend: what every frame shares."""
    occupancy = grid_to_array(grid)
    cost_grid = build_cost_grid(occupancy, PlanOptions(safe_distance=report.safe_distance))
    frame = plot_frame(grid, size)
    canvas = plot_picture(grid, frame, map_image(cost_grid, occupancy), extra_right=LEGEND_WIDTH)
    _legend(ImageDraw.Draw(canvas), frame, report)
    return canvas, frame


def _legend(draw: ImageDraw.ImageDraw, frame: PlotFrame, report: MissionReport) -> None:
    font = ImageFont.load_default()
    x = frame.left + frame.width + 34
    y = frame.top + 4

    def row(label: str) -> tuple[float, float]:
        nonlocal y
        centre = (x + 8, y + 6)
        draw.text((x + 22, y), label, fill="black", font=font)
        y += 18
        return centre

    cx, cy = row("obstacle")
    draw.rectangle([cx - 6, cy - 6, cx + 6, cy + 6], fill=OBSTACLE_RGB)
    cx, cy = row(f"safe distance ({report.safe_distance} cell{'s' * (report.safe_distance != 1)})")
    draw.rectangle([cx - 6, cy - 6, cx + 6, cy + 6], fill=(150, 150, 150), outline="black")
    cx, cy = row("start")
    _disc(draw, (cx, cy), 5, START_RGB)
    cx, cy = row("goal (in order)")
    _disc(draw, (cx, cy), GOAL_RADIUS, GOAL_RGB)
    cx, cy = row("planned path")
    draw.line([cx - 8, cy, cx + 8, cy], fill=PATH_RGB, width=2)
    cx, cy = row("track flown, by time:")
    y += 2
    bar_w = 120
    colours = _track_colours(np.linspace(0.0, 1.0, bar_w), 1.0)
    for k in range(bar_w):
        draw.line([x + k, y, x + k, y + 8], fill=tuple(int(c) for c in colours[k]))
    draw.text((x, y + 11), "0 s", fill="black", font=font)
    end = f"{report.sim_time_s:.0f} s"
    draw.text((x + bar_w - draw.textlength(end, font=font), y + 11), end, fill="black", font=font)
    y += 30
    cx, cy = row(f"collision ({report.collisions})")
    _cross(draw, (cx, cy), COLLISION_RGB)
    cx, cy = row(f"refused request ({report.refused_requests})")
    _triangle(draw, (cx, cy), REFUSED_RGB)
    # The scale bar: a round length in metres, drawn at the plot's scale.
    x0, y0, x1, y1 = frame.bounds
    metres = nice_length(max(x1 - x0, y1 - y0))
    length = metres * frame.px_per_m
    while length > LEGEND_WIDTH - 50 and metres > 1e-9:
        # the next round length down: 5 -> 2 -> 1 -> 0.5 ...
        metres = metres * 0.4 if f"{metres:e}".startswith("5") else metres / 2
        length = metres * frame.px_per_m
    y += 10
    draw.line([x, y, x + length, y], fill="black", width=3)
    for end_x in (x, x + length):
        draw.line([end_x, y - 4, end_x, y + 4], fill="black")
    draw.text((x, y + 7), f"{metres:g} m", fill="black", font=font)


def _disc(draw: ImageDraw.ImageDraw, at: tuple[float, float], r: float, fill: RGB) -> None:
    draw.ellipse([at[0] - r, at[1] - r, at[0] + r, at[1] + r], fill=fill, outline="black")


def _cross(draw: ImageDraw.ImageDraw, at: tuple[float, float], fill: RGB) -> None:
    x, y = at
    for dx in (-1, 1):
        draw.line([x - 6, y - 6 * dx, x + 6, y + 6 * dx], fill="black", width=5)
        draw.line([x - 6, y - 6 * dx, x + 6, y + 6 * dx], fill=fill, width=3)


def _triangle(draw: ImageDraw.ImageDraw, at: tuple[float, float], fill: RGB) -> None:
    x, y = at
    draw.polygon([(x, y - 7), (x - 7, y + 5), (x + 7, y + 5)], fill=fill, outline="black")


def _current_plans(
    goals: Sequence[GoalReport], t: float | None
) -> list[tuple[list[list[float]], bool]]:
    """The plans to draw at time ``t``, each with whether it is the last of its goal.

    The whole flight (``t`` None) shows every plan; a moment of it, the latest plan of the goal
    being flown at that moment (the planner withdraws it once the goal is reached or failed).
    """
    out: list[tuple[list[list[float]], bool]] = []
    for goal in goals:
        paths = goal.paths
        if t is None:
            out.extend((p.points, k == len(paths) - 1) for k, p in enumerate(paths))
            continue
        if not goal.sent_s <= t < goal.sent_s + goal.sim_time_s:
            continue
        shown = [p for p in paths if p.sim_time_s <= t]
        if shown:
            out.append((shown[-1].points, True))
    return out


def _draw_flight(
    canvas: Image.Image, frame: PlotFrame, report: MissionReport, until: float | None
) -> None:
    draw = ImageDraw.Draw(canvas)
    # The track wide, about a fifth of a metre (4 .. 7 px), and the plans thin on top of it:
    # the track's colour shows on both sides of the plan it flew.
    width = min(7, max(4, round(frame.px_per_m / 5)))
    plan_width = 1 if frame.px_per_m < 20 else 2
    track = [s for s in report.track if until is None or s[0] <= until]
    pixels = [frame.to_pixel(s[1], s[2]) for s in track]
    if track:
        colours = _track_colours(np.array([s[0] for s in track]), report.sim_time_s)
        for k in range(1, len(pixels)):
            colour = tuple(int(c) for c in colours[k])
            draw.line([pixels[k - 1], pixels[k]], fill=colour, width=width)
            # round joints: segments of a wide line leave notches at the turns
            r = (width - 1) / 2
            draw.ellipse(
                [pixels[k][0] - r, pixels[k][1] - r, pixels[k][0] + r, pixels[k][1] + r],
                fill=colour,
            )
    for points, last in _current_plans(report.goals, until):
        if len(points) < 2:
            continue
        colour = PATH_RGB if last else _OLD_PATH_RGB
        draw.line([frame.to_pixel(px, py) for px, py in points], fill=colour, width=plan_width)
    if pixels:
        _disc(draw, pixels[0], 5, START_RGB)
    for index, goal in enumerate(report.goals, 1):
        centre = frame.to_pixel(goal.goal[0], goal.goal[1])
        if until is not None and goal.sent_s > until:  # not sent yet: a ring
            box = [c + d for d in (-GOAL_RADIUS, GOAL_RADIUS) for c in centre]
            draw.ellipse([box[0], box[1], box[2], box[3]], outline=GOAL_RGB, width=2)
        else:
            _disc(draw, centre, GOAL_RADIUS, GOAL_RGB)
        label = str(index)
        if not goal.reached and (until is None or until >= goal.sent_s + goal.sim_time_s):
            label += " not reached"
        draw.text((centre[0] + GOAL_RADIUS + 2, centre[1] - GOAL_RADIUS - 10), label, fill="black")
    for sample in report.refused_points:
        if until is None or sample[0] <= until:
            _triangle(draw, frame.to_pixel(sample[1], sample[2]), REFUSED_RGB)
    for sample in report.collision_points:
        if until is None or sample[0] <= until:
            _cross(draw, frame.to_pixel(sample[1], sample[2]), COLLISION_RGB)
    if until is not None and track:
        # The drone where it is at this moment, and the moment itself.
        _disc(draw, pixels[-1], 4, (255, 255, 255))
        goal_now = sum(1 for g in report.goals if g.sent_s <= until)
        draw.text(
            (frame.left + 4, frame.top + 4),
            f"t = {until:5.1f} s   goal {max(goal_now, 1)} of {len(report.goals)}",
            fill="black",
        )


def flight_image(
    grid: OccupancyGrid, report: MissionReport, picture: FlightPicture = FlightPicture()
) -> Image.Image:
    """The mission over its map (see the module)."""
    canvas, frame = _background(grid, report, picture.size)
    _draw_flight(canvas, frame, report, picture.until_s)
    return canvas


def frame_times(report: MissionReport, frames: int) -> list[float]:
    """``frames`` simulated times from the first goal to the end, evenly spaced, the last at
    the end; at most :data:`MAX_FRAMES`."""
    if not 1 <= frames <= MAX_FRAMES:
        raise MissionError(f"frames must be 1..{MAX_FRAMES}, got {frames}")
    begin = report.goals[0].sent_s if report.goals else 0.0
    end = max(report.sim_time_s, begin)
    return [begin + (end - begin) * k / frames for k in range(1, frames + 1)]


def flight_frames(
    grid: OccupancyGrid,
    report: MissionReport,
    frames: int = 60,
    size: int = 480,
    on_frame: Callable[[int, int], None] | None = None,
) -> list[Image.Image]:
    """The flight at ``frames`` moments (:func:`frame_times`), each a picture ``size`` pixels
    on its plot's longest side, in one shared palette (ready for a GIF); the map, the zone
    and the legend are drawn once. ``on_frame(k, frames)`` is called as frame k is drawn."""
    FlightPicture(size)  # validates the size
    times = frame_times(report, frames)
    base, frame = _background(grid, report, size)
    pictures = []
    for k, t in enumerate(times, 1):
        if on_frame is not None:
            on_frame(k, len(times))
        canvas = base.copy()
        _draw_flight(canvas, frame, report, t)
        pictures.append(canvas)
    # The last frame holds every colour the others use: its palette serves them all, which is
    # far quicker than a palette per frame and keeps the colours from flickering.
    palette = pictures[-1].quantize(colors=128, method=Image.Quantize.MEDIANCUT)
    return [p.quantize(palette=palette, dither=Image.Dither.NONE) for p in pictures]
