"""A lab map as text, with the expected and the returned path drawn on it.

The picture is the map as the world sees it: x to the right, y upwards (the lab's
``map_data[x][y]``, row ``y`` printed top-down from the largest y). Cells:

``#`` obstacle, ``+`` within the safe distance of one, ``.`` free, ``e`` on the expected path
only, ``r`` on the returned path only, ``*`` on both, ``S`` the drone, ``G`` the goal and ``!``
the returned path's first wrong cell. Maps larger than the window are cut to the part around
that cell (or around the drone).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import numpy.typing as npt

#: Largest number of cells drawn along x and along y.
WINDOW = (64, 32)

LEGEND = (
    "# obstacle  + within the safe distance  . free  e expected only  r returned only  "
    "* both  S drone  G goal  ! first wrong cell"
)


def _inside(cell: Sequence[int], shape: tuple[int, int]) -> bool:
    return 0 <= cell[0] < shape[0] and 0 <= cell[1] < shape[1]


def _window(size: int, centre: int, span: int) -> tuple[int, int]:
    """First and one-past-last index of a span of ``span`` cells around ``centre``."""
    if size <= span:
        return 0, size
    begin = min(max(centre - span // 2, 0), size - span)
    return begin, begin + span


def draw_lab_map(
    map_data: npt.ArrayLike,
    grown: npt.ArrayLike,
    drone: Sequence[int] | None,
    goal: Sequence[int] | None,
    expected: Sequence[Sequence[int]] | None = None,
    returned: Sequence[Sequence[int]] | None = None,
    focus: int | None = None,
) -> str:
    """The picture of the module docstring, with a line naming the axes (and the window)."""
    raw = np.asarray(map_data)
    if raw.ndim != 2:
        return f"(a map of shape {raw.shape} has no picture)"
    zone = np.asarray(grown)
    shape = (int(raw.shape[0]), int(raw.shape[1]))
    chars = np.full(shape, ".", dtype="<U1")
    chars[zone != 0] = "+"
    chars[raw != 0] = "#"
    expected_cells = {tuple(c) for c in expected or () if _inside(c, shape)}
    returned_cells = {tuple(c) for c in returned or () if _inside(c, shape)}
    for cell in expected_cells - returned_cells:
        chars[cell] = "e"
    for cell in returned_cells - expected_cells:
        chars[cell] = "r"
    for cell in expected_cells & returned_cells:
        chars[cell] = "*"
    for mark, end in (("S", drone), ("G", goal)):
        if end is not None and _inside(end, shape):
            chars[end[0], end[1]] = mark
    centre: Sequence[int] = drone if drone is not None and _inside(drone, shape) else (0, 0)
    if returned is not None and focus is not None and 0 <= focus < len(returned):
        bad = returned[focus]
        if _inside(bad, shape):
            chars[bad[0], bad[1]] = "!"
            centre = bad
    x0, x1 = _window(shape[0], int(centre[0]), WINDOW[0])
    y0, y1 = _window(shape[1], int(centre[1]), WINDOW[1])
    # One text row per y, from the largest y down, x along the row.
    rows = ["".join(chars[x0:x1, y]) for y in range(y1 - 1, y0 - 1, -1)]
    width = len(str(y1 - 1))
    lines = [f"{y:>{width}} {row}" for y, row in zip(range(y1 - 1, y0 - 1, -1), rows, strict=True)]
    ticks = "".join("|" if x % 5 == 0 else " " for x in range(x0, x1))
    lines.append(f"{'':>{width}} {ticks}")
    where = (
        ""
        if (x0, x1, y0, y1) == (0, shape[0], 0, shape[1])
        else f", showing x {x0}..{x1 - 1}, y {y0}..{y1 - 1}"
    )
    lines.append(
        f"{'':>{width}} x to the right (| under x = 0, 5, 10...), y up; map {shape[0]} x {shape[1]}"
        f"{where}"
    )
    return "\n".join(lines)
