"""Cells <-> world metres (REP 103), arrays, bounds."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from dronenav.maps import (
    MapError,
    array_to_grid,
    cell_to_world,
    cells_to_world,
    grid_to_array,
    in_bounds,
    make_grid,
    map_to_world,
    world_bounds,
    world_to_cell,
    world_to_cells,
    world_to_map,
)
from dronenav.msgs import OccupancyGrid


def _grid(
    width: int = 4,
    height: int = 3,
    res: float = 0.5,
    origin: tuple[float, float, float] = (1.0, -2.0, 0.0),
) -> OccupancyGrid:
    return array_to_grid(np.zeros((height, width), dtype=np.int8), res, origin)


def test_cell_centres_without_yaw() -> None:
    grid = _grid()
    assert cell_to_world(grid, 0, 0) == (1.25, -1.75)
    assert cell_to_world(grid, 3, 2) == (1.0 + 3.5 * 0.5, -2.0 + 2.5 * 0.5)
    assert world_to_cell(grid, 1.0, -2.0) == (0, 0)  # the corner belongs to cell (0, 0)
    assert world_to_cell(grid, 2.99, -0.51) == (3, 2)


def test_yawed_origin() -> None:
    # yaw 90 degrees: the map's x axis points along world +y
    grid = _grid(origin=(1.0, -2.0, math.pi / 2))
    x, y = cell_to_world(grid, 0, 0)
    assert (x, y) == pytest.approx((1.0 - 0.25, -2.0 + 0.25))
    x, y = cell_to_world(grid, 3, 0)
    assert (x, y) == pytest.approx((0.75, -2.0 + 3.5 * 0.5))
    assert world_to_cell(grid, x, y) == (3, 0)
    assert world_bounds(grid) == pytest.approx((1.0 - 1.5, -2.0, 1.0, 0.0))


def test_out_of_map() -> None:
    grid = _grid()
    with pytest.raises(MapError, match=r"outside the map.*cell \(4, 0\).*x 1\.\.3 m"):
        world_to_cell(grid, 3.1, -1.9)
    assert world_to_cell(grid, 3.1, -1.9, check=False) == (4, 0)
    assert not in_bounds(grid, 4, 0) and in_bounds(grid, 3, 2)


@pytest.mark.parametrize("check", [True, False])
@pytest.mark.parametrize(("x", "y"), [(math.nan, 0.0), (1.5, math.inf), (-math.inf, -1.0)])
def test_a_point_that_is_not_finite_is_a_map_error(x: float, y: float, check: bool) -> None:
    # not ValueError / OverflowError from math.floor: callers report MapErrors to the user
    with pytest.raises(MapError, match=r"world point \(.+\) m is not a finite position"):
        world_to_cell(_grid(), x, y, check=check)


@given(
    i=st.integers(0, 49),
    j=st.integers(0, 29),
    yaw=st.floats(-math.pi, math.pi),
    res=st.floats(0.01, 5.0),
    ox=st.floats(-100, 100),
    oy=st.floats(-100, 100),
)
def test_round_trip(i: int, j: int, yaw: float, res: float, ox: float, oy: float) -> None:
    grid = _grid(50, 30, res, (ox, oy, yaw))
    x, y = cell_to_world(grid, i, j)
    assert world_to_cell(grid, x, y) == (i, j)
    x0, y0, x1, y1 = world_bounds(grid)
    assert x0 - 1e-9 <= x <= x1 + 1e-9 and y0 - 1e-9 <= y <= y1 + 1e-9


def test_vectorised_matches_scalar() -> None:
    grid = _grid(7, 5, 0.3, (0.4, 0.1, 0.9))
    cells = np.array([[i, j] for i in range(7) for j in range(5)])
    world = cells_to_world(grid, cells)
    for (i, j), (x, y) in zip(cells, world, strict=True):
        assert (x, y) == pytest.approx(cell_to_world(grid, i, j))
    np.testing.assert_array_equal(world_to_cells(grid, world), cells)


def test_grid_to_array_orientation() -> None:
    array = np.array([[0, 1, 2], [3, 4, 5]], dtype=np.int8)  # row 0 = bottom (y = 0)
    grid = array_to_grid(array, 1.0)
    assert grid.data.tolist() == [0, 1, 2, 3, 4, 5]  # data[x + width * y]
    assert (grid.info.width, grid.info.height) == (3, 2)
    back = grid_to_array(grid)
    np.testing.assert_array_equal(back, array)
    assert back[1, 2] == grid.data[2 + 3 * 1]
    with pytest.raises(ValueError):
        back[0, 0] = 9  # a read-only view


@pytest.mark.parametrize(
    ("array", "res", "origin", "pattern"),
    [
        (np.zeros((0, 3)), 1.0, (0, 0, 0), "non-empty 2-D"),
        (np.zeros(3), 1.0, (0, 0, 0), "non-empty 2-D"),
        (np.full((2, 2), 200), 1.0, (0, 0, 0), "must fit int8"),
        (np.zeros((2, 2)), 1.0, (0, 0, 0), "must be integers"),
        (np.zeros((2, 2), dtype=np.int8), 0.0, (0, 0, 0), "resolution"),
        (np.zeros((2, 2), dtype=np.int8), 1.0, (0, 0), "three finite numbers"),
    ],
)
def test_array_to_grid_errors(array: np.ndarray, res: float, origin: tuple, pattern: str) -> None:
    with pytest.raises(MapError, match=pattern):
        array_to_grid(array, res, origin)


# A rotated, shifted map: 9 x 7 cells of 0.25 m, origin (1.5, -2.0) m, yaw 0.3 rad.
ROTATED = (1.5, -2.0, 0.3)


def test_every_cell_of_a_rotated_map_round_trips() -> None:
    width, height, res = 9, 7, 0.25
    i, j = (a.ravel().astype(np.float64) for a in np.meshgrid(range(width), range(height)))
    x, y = map_to_world(i, j, res, ROTATED)
    u, v = world_to_map(x, y, res, ROTATED)
    np.testing.assert_allclose(u, i, atol=1e-12)
    np.testing.assert_allclose(v, j, atol=1e-12)
    # The rule itself: origin + R(yaw) @ ((cell + 0.5) * resolution).
    c, s = math.cos(0.3), math.sin(0.3)
    np.testing.assert_allclose(x, 1.5 + c * (i + 0.5) * res - s * (j + 0.5) * res, atol=1e-12)
    np.testing.assert_allclose(y, -2.0 + s * (i + 0.5) * res + c * (j + 0.5) * res, atol=1e-12)
    # Numbers give numbers, and the same ones as the arrays.
    assert map_to_world(3.0, 2.0, res, ROTATED) == (x[2 * width + 3], y[2 * width + 3])
    # Every conversion of the map goes through the pair: cell -> world -> cell for every cell.
    grid = make_grid(np.zeros((height, width), np.int8), res, ROTATED)
    cells = np.stack([i, j], axis=1).astype(np.int64)
    np.testing.assert_array_equal(world_to_cells(grid, cells_to_world(grid, cells)), cells)
    for a, b in cells.tolist():
        assert world_to_cell(grid, *cell_to_world(grid, a, b)) == (a, b)


def test_rotated_map_golden_values() -> None:
    # Computed by the conversions as they were before they shared map_to_world / world_to_map.
    grid = make_grid(np.zeros((7, 9), np.int8), 0.25, ROTATED)
    assert cell_to_world(grid, 0, 0) == pytest.approx((1.5824770353080333, -1.8436429130266316))
    assert cell_to_world(grid, 3, 2) == pytest.approx((2.151219298821568, -1.1443345134678242))
    assert cell_to_world(grid, 8, 6) == pytest.approx((3.049869703567236, 0.1804022339844562))
    np.testing.assert_allclose(
        cells_to_world(grid, [[8, 6], [1.25, -0.5]]),
        [[3.049869703567236, 0.1804022339844562], [1.9179597139924527, -1.8707099095856639]],
        rtol=1e-12,
    )
    points = [(1.5, -2.0), (2.0, -1.0), (3.1, -0.4), (0.0, 0.0)]
    expected = [(0, 0), (3, 3), (8, 4), (-4, 9)]
    assert [world_to_cell(grid, x, y, check=False) for x, y in points] == expected
    assert world_to_cells(grid, points).tolist() == [list(c) for c in expected]
    assert world_bounds(grid) == pytest.approx(
        (0.9828396383426558, -2.0, 3.6495071005326136, 0.33675932095782435)
    )
