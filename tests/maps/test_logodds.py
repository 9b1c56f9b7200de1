"""The log-odds grid: free along each beam, occupied at its end, unknown elsewhere."""

from __future__ import annotations

import math

import numpy as np
import pytest

from dronenav.maps.logodds import InverseSensorModel, LogOddsGrid


def test_one_beam_frees_its_cells_and_marks_its_end() -> None:
    grid = LogOddsGrid(5, 10)
    grid.integrate(0.0, 2.0, [0.0], [6.0], 8.0)  # along row 2, from cell 0, ends in cell 6
    occ = grid.occupancy()
    assert (occ[2, :6] < 50).all() and (occ[2, :6] >= 0).all()
    assert occ[2, 6] > 50
    assert (occ[2, 7:] == -1).all()  # behind the obstacle: not seen
    assert (np.delete(occ, 2, axis=0) == -1).all()


def test_no_return_frees_up_to_the_reach_and_marks_nothing() -> None:
    grid = LogOddsGrid(5, 10)
    grid.integrate(0.0, 2.0, [0.0], [math.inf], 4.0)
    occ = grid.occupancy()
    assert (occ[2, :5] == occ[2, 0]).all() and occ[2, 0] < 50
    assert (occ[2, 5:] == -1).all()


def test_repeated_readings_grow_confident_within_the_clamp() -> None:
    model = InverseSensorModel(free=-0.4, occupied=0.85, clamp=2.0)
    grid = LogOddsGrid(3, 10, model)
    for _ in range(10):
        grid.integrate(0.0, 1.0, [0.0], [5.0], 8.0)
    assert grid.log_odds[1, 5] == pytest.approx(2.0)
    assert grid.log_odds[1, 2] == pytest.approx(-2.0)
    # Many beams over one cell in one scan count once for that scan.
    once = LogOddsGrid(3, 10, model)
    once.integrate(0.0, 1.0, [0.0, 0.001, 0.002], [5.0, 5.0, 5.0], 8.0)
    assert once.log_odds[1, 2] == pytest.approx(-0.4)


def test_a_beam_leaving_the_grid_is_cut_there() -> None:
    grid = LogOddsGrid(4, 4)
    grid.integrate(1.0, 1.0, np.linspace(-math.pi, math.pi, 36, endpoint=False), 50.0, 100.0)
    assert grid.known.all()
    assert (grid.occupancy() < 50).all()


def test_a_bad_model_is_named() -> None:
    with pytest.raises(ValueError, match="free"):
        InverseSensorModel(free=0.1)
    with pytest.raises(ValueError, match="at least one cell"):
        LogOddsGrid(0, 3)


def test_the_clamp_holds_at_the_model_limits() -> None:
    model = InverseSensorModel(free=-2.5, occupied=2.5, clamp=30.0)
    grid = LogOddsGrid(2, 8, model)
    for _ in range(30):
        grid.integrate(0.0, 0.0, [0.0], [4.0], 8.0)
    assert grid.log_odds[0, 4] == pytest.approx(30.0) and grid.log_odds[0, 1] == -30.0
    assert grid.known[0, :5].all() and not grid.known[0, 5:].any()
    with pytest.raises(ValueError, match="clamp"):
        InverseSensorModel(clamp=31.0)
