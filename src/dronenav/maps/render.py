"""Pictures of a map: a terminal preview and a PNG with world axes in metres (Pillow only)."""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import numpy.typing as npt
from PIL import Image, ImageDraw, ImageFont

from dronenav.maps.errors import MapError
from dronenav.maps.grid import grid_to_array, world_bounds, world_to_cells
from dronenav.msgs import OccupancyGrid

# Preview characters, by increasing precedence when several cells share one character.
_FREE, _UNKNOWN, _PARTIAL, _OCCUPIED = ".", "?", "+", "#"


def _classes(cells: npt.NDArray[np.int8]) -> npt.NDArray[np.uint8]:
    """0 free, 1 unknown / other, 2 partial (1..99), 3 occupied (100)."""
    out = np.ones(cells.shape, dtype=np.uint8)
    out[cells == 0] = 0
    out[(cells > 0) & (cells < 100)] = 2
    out[cells == 100] = 3
    return out


def text_preview(grid: OccupancyGrid, max_columns: int = 80) -> str:
    """The map as text, top row first: ``#`` occupied, ``+`` partly, ``?`` unknown, ``.`` free.

    Small maps use two characters per cell (terminal characters are about twice as tall as
    wide); large ones are shrunk by blocks, each showing its most occupied cell.
    """
    if max_columns < 1:
        raise MapError(f"preview width must be at least 1 column, got {max_columns}")
    classes = _classes(grid_to_array(grid))[::-1]
    height, width = classes.shape
    if 2 * width <= max_columns:
        block, repeat = 1, 2
    else:
        block, repeat = math.ceil(width / max_columns), 1
    rows_per_line = block * 2 if repeat == 1 else block
    # Pad to whole blocks, then take the maximum class of each block.
    pad_h = (-height) % rows_per_line
    pad_w = (-width) % block
    padded = np.pad(classes, ((0, pad_h), (0, pad_w)), constant_values=0)
    h2, w2 = padded.shape
    pooled = padded.reshape(h2 // rows_per_line, rows_per_line, w2 // block, block).max(axis=(1, 3))
    chars = np.array([_FREE, _UNKNOWN, _PARTIAL, _OCCUPIED])[pooled]
    return "\n".join("".join(c * repeat for c in row) for row in chars)


def _nice_step(span: float, ticks: int = 6) -> float:
    raw = span / max(ticks, 1)
    power = 10 ** math.floor(math.log10(raw)) if raw > 0 else 1.0
    for mult in (1, 2, 5, 10):
        if raw <= mult * power:
            return mult * power
    return 10 * power


def _fmt(value: float, step: float) -> str:
    decimals = max(0, -math.floor(math.log10(step))) if step < 1 else 0
    text = f"{value:.{decimals}f}"
    return "0" if text in ("-0", "-0.0", "-0.00") else text


@dataclass(frozen=True)
class PlotFrame:
    """Where a map's world box sits in a picture: the plot area and its scale.

    Attributes:
        bounds: ``(x_min, y_min, x_max, y_max)`` of the map, metres.
        px_per_m: pixels per metre (the same along x and y).
        left, top: the plot area's top-left corner in the picture, pixels.
        width, height: the plot area's size, pixels.
    """

    bounds: tuple[float, float, float, float]
    px_per_m: float
    left: int
    top: int
    width: int
    height: int

    def to_pixel(self, x: float, y: float) -> tuple[float, float]:
        """The picture position (column, row; y up on the map is up in the picture) of a
        world point in metres."""
        x0, _, _, y1 = self.bounds
        return self.left + (x - x0) * self.px_per_m, self.top + (y1 - y) * self.px_per_m

    @property
    def picture_size(self) -> tuple[int, int]:
        """The picture's (width, height) with the axes' margins (more on the right is the
        caller's, see :func:`plot_frame`)."""
        return self.left + self.width + _RIGHT, self.top + self.height + _BOTTOM


# Margins around the plot area for the axes' ticks and labels, pixels.
_LEFT, _BOTTOM, _TOP, _RIGHT = 64, 48, 16, 24


def plot_frame(grid: OccupancyGrid, size: int = 640) -> PlotFrame:
    """The frame of :func:`render_image`: ``size`` is the plot area's longest side, pixels."""
    if size < 1:
        raise MapError(f"picture size must be at least 1 pixel, got {size}")
    x0, y0, x1, y1 = world_bounds(grid)
    px_per_m = size / max(x1 - x0, y1 - y0)
    return PlotFrame(
        bounds=(x0, y0, x1, y1),
        px_per_m=px_per_m,
        left=_LEFT,
        top=_TOP,
        width=max(1, round((x1 - x0) * px_per_m)),
        height=max(1, round((y1 - y0) * px_per_m)),
    )


def plot_cells(
    grid: OccupancyGrid, frame: PlotFrame
) -> tuple[npt.NDArray[np.int64], npt.NDArray[np.bool_]]:
    """The cell ``(x index, y index)`` under each plot pixel's centre, row by row from the top,
    and whether it lies on the map (works for any yaw): ``(H*W, 2)`` and ``(H*W,)``."""
    x0, _, _, y1 = frame.bounds
    u = (np.arange(frame.width) + 0.5) / frame.px_per_m + x0
    v = y1 - (np.arange(frame.height) + 0.5) / frame.px_per_m
    xx, yy = np.meshgrid(u, v)
    ij = world_to_cells(grid, np.stack([xx.ravel(), yy.ravel()], axis=1))
    info = grid.info
    inside = (ij[:, 0] >= 0) & (ij[:, 0] < info.width) & (ij[:, 1] >= 0) & (ij[:, 1] < info.height)
    return ij, inside


#: Outside the map's cells (a yawed map's corners): a light blue-grey background.
OUTSIDE_RGB = (235, 240, 250)


def plot_picture(
    grid: OccupancyGrid,
    frame: PlotFrame,
    cell_rgb: npt.NDArray[np.uint8],
    extra_right: int = 0,
) -> Image.Image:
    """A picture with ``cell_rgb`` (``[y index, x index]`` -> RGB, the grid's own orientation)
    drawn in ``frame`` with the axes in metres; ``extra_right`` pixels more on the right."""
    ij, inside = plot_cells(grid, frame)
    rgb = np.empty((ij.shape[0], 3), dtype=np.uint8)
    rgb[:] = OUTSIDE_RGB
    rgb[inside] = cell_rgb[ij[inside, 1], ij[inside, 0]]
    width, height = frame.picture_size
    canvas = Image.new("RGB", (width + extra_right, height), "white")
    plot = rgb.reshape(frame.height, frame.width, 3)
    canvas.paste(Image.fromarray(np.ascontiguousarray(plot), "RGB"), (frame.left, frame.top))
    draw_axes(ImageDraw.Draw(canvas), frame)
    return canvas


def draw_axes(draw: ImageDraw.ImageDraw, frame: PlotFrame) -> None:
    """The plot's border, x and y ticks in metres, and the world origin's small red cross."""
    font = ImageFont.load_default()
    x0, y0, x1, y1 = frame.bounds
    left, top = frame.left, frame.top
    plot_w, plot_h = frame.width, frame.height
    draw.rectangle([left - 1, top - 1, left + plot_w, top + plot_h], outline="black")
    step = _nice_step(max(x1 - x0, y1 - y0))
    tick = math.ceil(x0 / step) * step
    while tick <= x1 + 1e-9:
        px = frame.to_pixel(tick, y1)[0]
        draw.line([px, top + plot_h, px, top + plot_h + 5], fill="black")
        label = _fmt(tick, step)
        tw = draw.textlength(label, font=font)
        draw.text((px - tw / 2, top + plot_h + 8), label, fill="black", font=font)
        tick += step
    tick = math.ceil(y0 / step) * step
    while tick <= y1 + 1e-9:
        py = frame.to_pixel(x0, tick)[1]
        draw.line([left - 6, py, left - 1, py], fill="black")
        label = _fmt(tick, step)
        tw = draw.textlength(label, font=font)
        draw.text((left - 9 - tw, py - 6), label, fill="black", font=font)
        tick += step
    draw.text((left + plot_w / 2 - 15, top + plot_h + 26), "x [m]", fill="black", font=font)
    draw.text((4, top + 2), "y [m]", fill="black", font=font)
    if x0 <= 0 <= x1 and y0 <= 0 <= y1:
        cx, cy = frame.to_pixel(0.0, 0.0)
        draw.line([cx - 5, cy, cx + 5, cy], fill=(220, 0, 0), width=2)
        draw.line([cx, cy - 5, cx, cy + 5], fill=(220, 0, 0), width=2)


def nice_length(span: float) -> float:
    """A round length (1, 2 or 5 times a power of ten) of about a fifth of ``span``, for a
    scale bar."""
    return _nice_step(span, ticks=5)


def render_image(grid: OccupancyGrid, size: int = 640) -> Image.Image:
    """Draw the map in world coordinates with x/y axes in metres.

    Free cells are white, occupied black, unknown grey, partly occupied shades of grey; the
    world origin is marked with a small red cross when it lies on the map. ``size`` is the
    longest side of the plot area in pixels.
    """
    cells = grid_to_array(grid).astype(np.int16)
    grey = np.full(cells.shape, 160, dtype=np.uint8)  # unknown and out-of-range values
    known = (cells >= 0) & (cells <= 100)
    grey[known] = np.rint(255 * (100 - cells[known]) / 100).astype(np.uint8)
    return plot_picture(grid, plot_frame(grid, size), np.repeat(grey[..., None], 3, axis=2))


def save_png(grid: OccupancyGrid, out: str | Path, *, overwrite: bool = False) -> Path:
    """Render :func:`render_image` to ``out`` (a PNG); never replaces a file unless told to."""
    path = Path(out)
    if path.exists() and not overwrite:
        raise MapError(f"{path}: already exists (use --force to replace it)")
    if not path.parent.is_dir():
        raise MapError(f"{path.parent}: folder does not exist")
    try:
        render_image(grid).save(path, format="PNG")
    except OSError as exc:
        raise MapError(f"{path}: cannot write the picture: {exc}") from None
    return path
