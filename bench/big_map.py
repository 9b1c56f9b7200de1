"""From a goal to the first waypoint on a big map, end to end through the nodes.

Run: python bench/big_map.py [--size 4000] [--runs 3] [--planners default astar ...]
Builds the "rooms" map of ``bench/plan.py`` (``--size`` cells a side, 1 m cells), starts a
``path_planner`` node on a local graph with the given planner (``default``: the stack's
default, :data:`dronenav.planning.DEFAULT_PLANNER`), sends it the map, the drone's pose in one
corner and a goal in the other, and times, with the wall clock, the moment the goal is
published to the moment the first waypoint arrives on ``/uav/input/position_request``, and the
process's CPU time meanwhile (the graph runs in this thread; on a loaded machine the wall time
counts the other processes too, the CPU time does not):

* ``first goal``: the map and the goal sent together, so the map's inflation (and the
  ``/uav/planner/inflated`` picture) is part of the wait;
* ``next goal``: a goal on the map already received (planning, simplification and
  publication only).

Each run is a fresh process (``--one PLANNER`` runs one and prints its figures as JSON), as a
user's ``dronenav fly`` is: its first goal also pays what a process does once (the search's
per-thread tables). The table gives the median of ``--runs`` processes, their range, and the
machine's load average before and after.
"""

from __future__ import annotations

import argparse
import json
import logging
import os
import statistics
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

#: The figures of one run, in the order ``one_run`` returns them.
FIGURES = ("first_wall_s", "next_wall_s", "first_cpu_s", "next_cpu_s")


def one_run(planner: str, size: int) -> dict[str, float]:
    """Seconds from goal to first waypoint, wall and CPU, for the first goal (map sent with
    it) and the next one, in this process."""
    from dronenav.graph import LocalGraph, Node
    from dronenav.maps import make_grid
    from dronenav.msgs import Point, Pose, PoseStamped, Vector3
    from dronenav.nodes.path_planner import PathPlanner

    sys.path.insert(0, str(Path(__file__).resolve().parent))
    from plan import make_occupancy

    # make_grid takes ROS order (row 0 = bottom); the rooms map is symmetric enough either way.
    grid = make_grid(make_occupancy(size), 1.0)
    graph = LocalGraph()
    graph.set_param("/path_planner", {"planner": planner, "safe_distance": 1})
    probe = Node("probe", graph)
    arrived: list[tuple[float, float]] = []
    probe.create_subscription(
        "/uav/input/position_request",
        Vector3,
        lambda _msg: arrived.append((time.perf_counter(), time.process_time())),
        queue_size=0,
    )
    map_pub = probe.create_publisher("/map", type(grid), latch=True)
    gps = probe.create_publisher("/uav/sensors/gps", PoseStamped)
    goal = probe.create_publisher("/uav/input/goal", Vector3)
    PathPlanner(graph)
    gps.publish(PoseStamped(pose=Pose(position=Point(x=2.5, y=2.5, z=0.0))))
    graph.spin(0.01)

    def wait_for(count: int, began: tuple[float, float]) -> tuple[float, float]:
        while len(arrived) < count:
            graph.spin(0.001)
            if time.perf_counter() - began[0] > 120:
                raise SystemExit(f"{planner}: no waypoint within 120 s")
        wall, cpu = arrived[count - 1]
        return wall - began[0], cpu - began[1]

    began = (time.perf_counter(), time.process_time())
    map_pub.publish(grid)
    goal.publish(Vector3(x=size - 2.5, y=size - 2.5, z=5.0))
    first = wait_for(1, began)
    began = (time.perf_counter(), time.process_time())
    goal.publish(Vector3(x=size - 2.5, y=2.5, z=5.0))
    later = wait_for(2, began)
    graph.shutdown()
    return dict(zip(FIGURES, (first[0], later[0], first[1], later[1]), strict=True))


def fresh_run(planner: str, size: int) -> dict[str, float]:
    """:func:`one_run` in a new interpreter."""
    done = subprocess.run(
        [sys.executable, __file__, "--one", planner, "--size", str(size)],
        capture_output=True,
        text=True,
        check=False,
        timeout=600,
    )
    if done.returncode != 0:
        raise SystemExit(f"{planner}: the run failed: {done.stderr.strip()[-500:]}")
    figures: dict[str, float] = json.loads(done.stdout.strip().splitlines()[-1])
    return figures


def cell(values: list[float]) -> str:
    """``median (min-max)`` of seconds."""
    return f"{statistics.median(values):.3f} ({min(values):.3f}-{max(values):.3f})"


def load() -> str:
    return "/".join(f"{x:.1f}" for x in os.getloadavg())


def main() -> None:
    parser = argparse.ArgumentParser(description=(__doc__ or "").splitlines()[0])
    parser.add_argument("--size", type=int, default=4000)
    parser.add_argument("--runs", type=int, default=3, help="fresh processes per planner")
    parser.add_argument(
        "--planners",
        nargs="+",
        default=["default", "astar"],
        help="planner names; 'default' is the stack's default planner",
    )
    parser.add_argument("--one", metavar="PLANNER", help=argparse.SUPPRESS)
    args = parser.parse_args()
    logging.disable(logging.WARNING)
    if args.one is not None:
        print(json.dumps(one_run(args.one, args.size)))
        return
    from dronenav.planning import DEFAULT_PLANNER

    print(
        f"rooms {args.size} x {args.size}, 1 m cells, safe distance 1, corner to corner; "
        f"median (range) of {args.runs} fresh processes; load average (1/5/15 min) {load()}"
    )
    print("| planner | first goal s CPU | next goal s CPU | first goal s wall | next goal s wall |")
    print("|---|---|---|---|---|")
    for name in args.planners:
        planner = DEFAULT_PLANNER if name == "default" else name
        runs: list[dict[str, Any]] = [fresh_run(planner, args.size) for _ in range(args.runs)]
        shown = f"{planner} (default)" if planner == DEFAULT_PLANNER else planner
        order = ("first_cpu_s", "next_cpu_s", "first_wall_s", "next_wall_s")
        cells = [cell([float(r[k]) for r in runs]) for k in order]
        print(f"| {shown} | {' | '.join(cells)} |", flush=True)
    print(f"load average after: {load()}")


if __name__ == "__main__":
    main()
