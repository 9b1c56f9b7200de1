"""From a goal to the first waypoint on a big map, end to end through the nodes.

Run: python bench/big_map.py [--size 4000] [--repeat 3] [--planners astar jps ...]
Builds the "rooms" map of ``bench/plan.py`` (``--size`` cells a side, 1 m cells), starts a
``path_planner`` node on a local graph with the given planner, sends it the map, the drone's
pose in one corner and a goal in the other, and times, with the wall clock, the moment the goal
is published to the moment the first waypoint arrives on ``/uav/input/position_request``, and
the process's CPU time meanwhile (the graph runs in this thread; on a loaded machine the wall
time counts the other processes too, the CPU time does not):

* ``first goal``: the map and the goal sent together, so the map's inflation (and the
  ``/uav/planner/inflated`` picture) is part of the wait;
* ``next goal``: a goal on the map already received (planning, simplification and
  publication only).
"""

from __future__ import annotations

import argparse
import logging
import statistics
import sys
import time
from pathlib import Path
from typing import Any

from dronenav.graph import LocalGraph, Node
from dronenav.maps import make_grid
from dronenav.msgs import Point, Pose, PoseStamped, Vector3
from dronenav.nodes.path_planner import PathPlanner

sys.path.insert(0, str(Path(__file__).resolve().parent))
from plan import make_occupancy


def one_run(planner: str, grid: Any, size: int) -> tuple[float, float, float, float]:
    """Seconds from goal to first waypoint, wall then CPU: the first goal (map sent with it),
    the next one."""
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
    return first[0], later[0], first[1], later[1]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--size", type=int, default=4000)
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--planners", nargs="+", default=["astar", "jps"])
    args = parser.parse_args()
    logging.disable(logging.WARNING)
    # make_grid takes ROS order (row 0 = bottom); the rooms map is symmetric enough either way.
    grid = make_grid(make_occupancy(args.size), 1.0)
    print(f"rooms {args.size} x {args.size}, 1 m cells, safe distance 1, corner to corner")
    print(
        "| planner | first goal s wall (best / median) | next goal s wall | "
        "first goal s CPU | next goal s CPU |"
    )
    print("|---|---|---|---|---|")
    for name in args.planners:
        runs = [one_run(name, grid, args.size) for _ in range(args.repeat)]
        cells = []
        for k in range(4):
            values = [r[k] for r in runs]
            cells.append(f"{min(values):.3f} / {statistics.median(values):.3f}")
        print(f"| {name} | {' | '.join(cells)} |", flush=True)


if __name__ == "__main__":
    main()
