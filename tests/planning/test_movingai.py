"""grid_path on the MovingAI benchmark: every sampled path is legal and of optimal length.

The full sweep (all 30k scenarios, with times) is ``bench/movingai_run.py``; this test runs every
scenario of the two small maps and every 12th of the others.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from dronenav.maps import read_movingai_map, read_movingai_scenarios
from dronenav.planning.grid_path import grid_path

SQRT2 = math.sqrt(2.0)
MAPS = [
    "arena",
    "den312d",
    "lak303d",
    "brc202d",
    "Berlin_0_256",
    "Boston_0_512",
    "maze512-1-0",
    "maze512-32-0",
    "random512-10-0",
    "random512-30-0",
    "8room_000",
]
EVERY = {"arena": 1, "den312d": 1}


def legal_length(path: list[tuple[int, int]], blocked: np.ndarray) -> float:
    """The octile length of ``path`` after asserting every move is legal without corner cutting."""
    a = np.asarray(path, dtype=np.int64)
    assert (
        (a >= 0).all() and (a[:, 0] < blocked.shape[0]).all() and (a[:, 1] < blocked.shape[1]).all()
    )
    assert not blocked[a[:, 0], a[:, 1]].any(), "path enters a blocked cell"
    d = np.abs(np.diff(a, axis=0))
    assert (d.max(axis=1) == 1).all(), "a step is not a king move"
    diag = np.flatnonzero(d.min(axis=1) == 1)
    p, q = a[diag], a[diag + 1]
    assert not (blocked[p[:, 0], q[:, 1]] | blocked[q[:, 0], p[:, 1]]).any(), "corner cut"
    return float(len(d) - len(diag) + SQRT2 * len(diag))


@pytest.mark.parametrize("name", MAPS)
@pytest.mark.slow
def test_sampled_scenarios_are_optimal(movingai: Path, name: str) -> None:
    blocked = read_movingai_map(movingai / "maps" / f"{name}.map")
    scenarios = read_movingai_scenarios(movingai / "scen" / f"{name}.map.scen")[
        :: EVERY.get(name, 12)
    ]
    assert scenarios
    for scenario in scenarios:
        start, goal, stored = scenario.start, scenario.goal, scenario.optimal
        path = grid_path(blocked, start, goal)
        assert path is not None, f"{name} {start}->{goal}: no path"
        assert path[0] == start and path[-1] == goal
        length = legal_length(path, blocked)
        assert abs(length - stored) <= max(1e-4, 6e-6 * stored), (
            f"{name} {start}->{goal}: length {length}, stored optimum {stored}"
        )


@pytest.mark.parametrize(
    ("name", "row", "exact"),
    [
        # the 8-decimal street files agree with the exact optimum to 2e-7
        ("Berlin_0_256", -1, 369.44574280),
        # 1-wide corridors admit no diagonal step, so the length is a whole number
        ("maze512-1-0", -1, 4787.0),
        ("arena", -1, 62.1543),
    ],
)
def test_golden_lengths(movingai: Path, name: str, row: int, exact: float) -> None:
    blocked = read_movingai_map(movingai / "maps" / f"{name}.map")
    scenario = read_movingai_scenarios(movingai / "scen" / f"{name}.map.scen")[row]
    start, goal, stored = scenario.start, scenario.goal, scenario.optimal
    assert stored == exact
    path = grid_path(blocked, start, goal)
    assert path is not None
    assert legal_length(path, blocked) == pytest.approx(
        exact, abs=1e-6 if name != "arena" else 1e-4
    )
