"""First-call latency of every planner, each in a fresh interpreter, and the cost of one query
on a large map that needs little search.

Run: python bench/first_call.py [--repeat 3]
For each planner: the seconds of the first ``plan()`` call of a fresh process on a 64 x 64 map
(import excluded: whatever the first query pays, compilation included), and then, in one
process, the best search time of an ``astar`` query that expands about 4,000 cells on an empty
4000 x 4000 map (the per-query cost that does not follow the work done).
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys

CHILD = """
import json, sys, time
import numpy as np
from dronenav.planning import plan
grid = np.zeros((64, 64), dtype=np.int8)
grid[20:40, 30] = 100
name = sys.argv[1]
began = time.perf_counter()
plan(grid, (2, 2), (60, 60), planner=name, safe_distance=1)
first = time.perf_counter() - began
began = time.perf_counter()
plan(grid, (2, 2), (60, 60), planner=name, safe_distance=1, record_search=True)
recorded = time.perf_counter() - began
print(json.dumps({"first": first, "recorded": recorded}))
"""


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--planners", nargs="+", default=None)
    args = parser.parse_args()
    import numpy as np

    from dronenav.planning import plan, planner_names
    from dronenav.planning.costmap import build_cost_grid
    from dronenav.planning.options import PlanOptions

    names = args.planners or list(planner_names())
    for name in names:
        runs = []
        for _ in range(args.repeat):
            out = subprocess.run(
                [sys.executable, "-c", CHILD, name], capture_output=True, text=True, check=True
            )
            runs.append(json.loads(out.stdout.strip().splitlines()[-1]))
        first = sorted(r["first"] for r in runs)
        recorded = sorted(r["recorded"] for r in runs)
        print(
            f"{name:10s} first plan() {1000 * first[0]:9.1f} ms (worst {1000 * first[-1]:9.1f})"
            f"  first recorded {1000 * recorded[0]:9.1f} ms"
        )
    del plan
    from dronenav.planning.api import plan_on_cost_grid

    size = 4000
    cost = build_cost_grid(np.zeros((size, size), dtype=np.int8), PlanOptions(safe_distance=1))
    for name in ("astar", "greedy", "theta_star"):
        times = []
        for _ in range(max(args.repeat, 3)):
            result = plan_on_cost_grid(cost, (2, 2), (2 + 3995, 2 + 3995), planner=name)
            times.append(result.elapsed_s)
        print(
            f"{name:10s} on an empty {size} x {size} map, corner to corner:"
            f" {1000 * min(times):8.1f} ms, {result.expanded} expanded"
        )


if __name__ == "__main__":
    main()
