"""Mapping and sensing speed: one log-odds update of a lidar scan, the ray-cast, and a full
exploration in simulated time.

Run: python bench/mapping.py [--repeat 200] [--explore large0]
Prints, in milliseconds: one :meth:`LogOddsGrid.integrate` of 360 beams of 20 m on a
1000 x 1000 grid at 0.05 m (400 cells a beam; half the beams end on an obstacle, half see
nothing), and one :func:`cast_ranges` of 360 beams of 20 m on the same grid; then the
exploration of the map given (``dronenav mission --map M --explore``): simulated and wall
seconds, frontier goals, coverage and accuracy.
"""

from __future__ import annotations

import argparse
import math
import statistics
import time

import numpy as np

from dronenav.maps.logodds import LogOddsGrid
from dronenav.sim.range_sensor import cast_ranges
from dronenav.sim.world import ObstacleField
from dronenav.stack import MissionConfig, run_mission


def timings(fn: object, repeat: int) -> tuple[float, float]:
    """(min, median) milliseconds of ``repeat`` calls."""
    times = []
    for _ in range(repeat):
        began = time.perf_counter()
        fn()  # type: ignore[operator]
        times.append((time.perf_counter() - began) * 1000)
    return min(times), statistics.median(times)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=200)
    parser.add_argument("--explore", default="large0", help="map to explore ('' to skip)")
    args = parser.parse_args()

    cells, resolution, reach_m = 1000, 0.05, 20.0
    angles = np.linspace(-math.pi, math.pi, 360, endpoint=False)
    rng = np.random.default_rng(0)
    ranges = np.where(np.arange(360) % 2 == 0, rng.uniform(2.0, reach_m, 360), np.inf)
    grid = LogOddsGrid(cells, cells)
    # A pose near the centre, moved a little each call, as a flying drone's is.
    poses = [(500.0 + rng.uniform(-5, 5), 500.0 + rng.uniform(-5, 5)) for _ in range(64)]
    state = {"i": 0}

    def update() -> None:
        u, v = poses[state["i"] % len(poses)]
        state["i"] += 1
        grid.integrate(u, v, angles, ranges / resolution, reach_m / resolution)

    update()
    lo, med = timings(update, args.repeat)
    print(
        f"mapping update, 360 beams x 20 m, 1000 x 1000 @ 0.05 m: min {lo:.2f} ms, "
        f"median {med:.2f} ms ({args.repeat} calls)"
    )

    blocked = rng.random((cells, cells)) < 0.001
    world = ObstacleField(blocked, resolution)
    lo, med = timings(lambda: cast_ranges(world, 25.0, 25.0, angles, reach_m), args.repeat)
    print(f"ray-cast, 360 beams x 20 m, same grid: min {lo:.2f} ms, median {med:.2f} ms")
    lo, med = timings(lambda: cast_ranges(world, 25.0, 25.0, angles[::45], 10.0), args.repeat)
    print(f"ray-cast, 8 beams x 10 m, same grid: min {lo:.3f} ms, median {med:.3f} ms")

    if args.explore:
        report = run_mission(MissionConfig(args.explore, [], explore=True))
        m = report.mapping
        assert m is not None
        print(
            f"explore {args.explore}: {report.sim_time_s:.1f} s simulated in "
            f"{report.wall_time_s:.1f} s wall; {m.frontier_goals} frontier goals "
            f"({m.frontier_goals_missed} missed), {m.frontiers_left} frontier cells left; "
            f"coverage {m.coverage:.4f}, accuracy {m.accuracy:.4f}; collisions "
            f"{report.collisions}"
        )


if __name__ == "__main__":
    main()
