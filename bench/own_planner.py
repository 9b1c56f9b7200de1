"""Your own planner: the adapter's cost, the worker's cost, and `dronenav fly` to the first goal.

Run: python bench/own_planner.py [--size 1000] [--repeat 5] [--fly]

* adapter: dronenav's own lab-shape ``AStarPlanner`` (compiled kernel) on a SIZE x SIZE map of
  rooms, called directly on ``map_data[x][y]`` and through the lab-shape adapter
  (``plan_on_cost_grid`` with the class adapted: the map transposed, the end points swapped, the
  returned list read and checked, the cells swapped back, the result's costs). The difference is
  the adapter's overhead. Best of ``--repeat``; the cost grid is built once, outside the timing,
  as the path_planner node builds it once per map.
* worker: the same plan through :class:`~dronenav.planning.sandbox.PlannerWorker` (the map sent
  once, then only the query), wall time per plan against the time spent inside the worker.
* fly (``--fly``): ``dronenav fly --planner FILE:CLASS`` with a textbook pure-Python A* in the
  lab's shape, started as a subprocess: seconds from the start of the command to the rosbridge
  answering, and to the goal (-2, -1, 5) on medium0 being flown (the path published and the
  first waypoint sent: status "following"), sent as soon as the bridge answers; and the same
  with ``--planner astar``.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from bench.plan import make_occupancy

from dronenav.planning import AStarPlanner, PlanOptions, build_cost_grid
from dronenav.planning.api import plan_on_cost_grid, prepare_problem
from dronenav.planning.lab_shape import (
    check_lab_path,
    lab_map,
    lab_path_array,
    lab_shape_planner,
)
from dronenav.planning.sandbox import PlannerWorker


def best(fn: object, repeat: int) -> float:
    times = []
    for _ in range(repeat):
        began = time.perf_counter()
        fn()  # type: ignore[operator]
        times.append(time.perf_counter() - began)
    return min(times)


def adapter(size: int, repeat: int) -> None:
    occupancy = make_occupancy(size)
    cost = build_cost_grid(occupancy, PlanOptions(safe_distance=1))
    start, goal = (2, 2), (size - 3, size - 3)
    map_data = lab_map(occupancy)  # the lab's own input, prepared outside the timing
    lab = AStarPlanner(safe_distance=1)
    path = lab.plan(map_data, [start[1], start[0]], [goal[1], goal[0]])
    assert path is not None
    occ16 = occupancy.astype(np.int16)

    class Replay:
        """A lab-shape class that returns the planner's path without searching: what is left
        of a plan through the adapter is the adapter's own work."""

        def __init__(self, safe_distance: int = 1) -> None:
            pass

        def plan(self, map_data: object, drone: object, goal: object) -> list[list[int]]:
            return path  # type: ignore[return-value]

    replay = lab_shape_planner(Replay, "replay")()
    adapted = lab_shape_planner(AStarPlanner, "lab")()

    direct = best(lambda: lab.plan(map_data, [start[1], start[0]], [goal[1], goal[0]]), repeat)
    whole = best(
        lambda: plan_on_cost_grid(cost, start, goal, planner=adapted, occupancy=occ16), repeat
    )
    overhead = best(
        lambda: plan_on_cost_grid(cost, start, goal, planner=replay, occupancy=occ16), repeat
    )
    t_map = best(lambda: lab_map(occ16), repeat)
    t_read = best(lambda: lab_path_array(path), repeat)
    cells = lab_path_array(path)
    assert cells is not None
    t_check = best(
        lambda: check_lab_path(cost.classes, cells, [start[1], start[0]], [goal[1], goal[0]]),
        repeat,
    )
    print(f"map {size} x {size}, path {len(path)} cells, best of {repeat}")
    print(f"  planner alone (AStarPlanner.plan on map_data): {1000 * direct:8.1f} ms")
    print(f"  through the adapter (plan_on_cost_grid):       {1000 * whole:8.1f} ms")
    print(
        f"  the adapter's own work (the same call, the path replayed): {1000 * overhead:.1f} ms"
        f" = {100 * overhead / direct:.1f} % of the planner; of it: map transposed "
        f"{1000 * t_map:.1f} ms, path read {1000 * t_read:.2f} ms, path checked "
        f"{1000 * t_check:.2f} ms"
    )
    folder = Path(tempfile.mkdtemp())
    file = folder / "lab_astar.py"
    file.write_text("from dronenav.planning import AStarPlanner\n")
    problem = prepare_problem(cost, start, goal, occupancy=occ16)
    with PlannerWorker(f"{file}:AStarPlanner") as worker:
        first = time.perf_counter()
        answer = worker.plan(problem, 60.0)
        first = time.perf_counter() - first
        assert answer.result is not None, answer.error
        walls, inside = [], []
        for _ in range(repeat):
            began = time.perf_counter()
            answer = worker.plan(problem, 60.0)
            walls.append(time.perf_counter() - began)
            inside.append(answer.seconds)
    print(
        f"  in a worker process: first plan {1000 * first:.0f} ms (the worker starting and the "
        f"map sent), then {1000 * min(walls):.1f} ms per plan of which "
        f"{1000 * min(inside):.1f} ms inside the worker"
    )


TEXTBOOK = Path(__file__).resolve().parents[1] / "tests" / "planning" / "user_planners.py"


def fly(planner: str | None, label: str) -> None:
    from tests.support import free_port

    from dronenav.graph import Node, open_transport
    from dronenav.msgs import String, Vector3
    from dronenav.web.bridge import NoStackError

    folder = Path(tempfile.mkdtemp())
    if planner is None:
        sys.path.insert(0, str(TEXTBOOK.parents[2]))
        from tests.planning.user_planners import TEXTBOOK_ASTAR

        (folder / "my_astar.py").write_text(TEXTBOOK_ASTAR)
        planner = "my_astar.py:AStarPlanner"
    port, http = free_port(), free_port()
    command = [sys.executable, "-m", "dronenav", "fly", "--no-browser", "--map", "medium0"]
    command += ["--planner", planner, "--port", str(port), "--http-port", str(http)]
    command += ["--maps-dir", str(folder)]
    began = time.monotonic()
    child = subprocess.Popen(
        command,
        cwd=folder,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
        env=dict(os.environ),
    )
    try:
        while True:
            try:
                transport = open_transport("rosbridge", port=port, timeout=5.0)
                break
            except (NoStackError, OSError):
                if time.monotonic() - began > 120:
                    raise
                time.sleep(0.05)
        ready = time.monotonic() - began
        node = Node("bench", transport)
        states: list[tuple[float, str]] = []
        node.create_subscription(
            "/uav/planner/status",
            String,
            lambda m: states.append((time.monotonic(), json.loads(m.data)["state"])),
        )
        goal = node.create_publisher("/uav/input/goal", Vector3)
        time.sleep(0.3)  # the subscription and the publisher settle
        sent = time.monotonic()
        goal.publish(Vector3(x=-2.0, y=-1.0, z=5.0))
        while not any(s == "following" and t >= sent for t, s in states):
            if time.monotonic() - sent > 60:
                raise TimeoutError(f"no plan: {states}")
            time.sleep(0.01)
        flown = next(t for t, s in states if s == "following" and t >= sent)
        print(
            f"  fly --planner {label}: bridge answers {ready:.2f} s after the command, goal "
            f"flown {flown - began:.2f} s after it ({flown - sent:.2f} s after the goal was sent)"
        )
        node.close()
        transport.close()
    finally:
        child.terminate()
        child.wait(30)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--size", type=int, default=1000)
    parser.add_argument("--repeat", type=int, default=5)
    parser.add_argument("--fly", action="store_true")
    args = parser.parse_args()
    adapter(args.size, args.repeat)
    if args.fly:
        fly(None, "my_astar.py:AStarPlanner")
        fly("astar", "astar")


if __name__ == "__main__":
    main()
