"""Embedded graph vs ROS 1: goal -> first waypoint latency, and the CPU of the 100 Hz pose topic.

Run: python bench/ros1.py [--map gap.yaml] [--goals 12] [--window 10]
(needs Debian's ROS 1 and ``python -m dronenav.ros1.setup_venv``; it starts its own roscore on
a free port). In one run, the lab (fly.launch: map_server, path_planner, state_safety,
position_controller, quadrotor_sim) runs first on dronenav's in-process graph, then as one
process per node on the roscore (``dronenav launch --ros1``'s launcher). For each:

* latency: a goal published on /uav/input/goal to the first waypoint on
  /uav/input/position_request, seen by a node of the bench (on the same graph; over ROS, a
  rospy node of the bench's own process), goals alternating between two points, the first
  (numba's warm-up) left out; milliseconds;
* CPU: user + system time of the lab's process(es) over ``--window`` s of hovering, as % of
  one core: the quadrotor_sim's 100 Hz /uav/sensors/gps (with its 200 Hz physics) and its
  three subscribers (path_planner, state_safety, position_controller, whose own 100 Hz loop
  publishes /uav/input/velocity), i.e. what the pose topic costs each way.
"""

from __future__ import annotations

import argparse
import os
import socket
import statistics
import tempfile
import threading
import time
from pathlib import Path

from dronenav.graph import Node, Transport, open_transport
from dronenav.msgs import Vector3
from dronenav.ros1 import Roscore
from dronenav.stack import Stack, StackOptions, fly_plan
from dronenav.stack.ros1.launcher import Ros1Launch, Ros1LaunchOptions

GOALS = ((-2.0, -1.0, 5.0), (3.0, -3.0, 5.0))
_TICK = os.sysconf("SC_CLK_TCK")


def cpu_seconds(pid: int) -> float:
    """User + system CPU time of process ``pid`` so far, seconds."""
    fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / _TICK


def cpu_percent(pids: dict[str, int], window: float) -> dict[str, float]:
    """Each process's CPU over ``window`` wall seconds, % of one core."""
    before = {name: cpu_seconds(pid) for name, pid in pids.items()}
    began = time.monotonic()
    time.sleep(window)
    spent = time.monotonic() - began
    return {name: 100 * (cpu_seconds(pid) - before[name]) / spent for name, pid in pids.items()}


def pose_rate(transport: Transport, seconds: float = 3.0) -> float:
    """The rate /uav/sensors/gps arrives at a node of the bench, Hz (the topic is alive)."""
    from dronenav.msgs import PoseStamped

    node = Node("/bench_rate", transport)
    count = [0]
    node.create_subscription(
        "/uav/sensors/gps", PoseStamped, lambda m: count.__setitem__(0, count[0] + 1)
    )
    time.sleep(1.0)
    count[0] = 0
    time.sleep(seconds)
    node.close()
    return count[0] / seconds


def latencies(transport: Transport, goals: int) -> list[float]:
    """Goal -> first waypoint, ms, for ``goals`` goals (the first one left out)."""
    node = Node("/bench", transport)
    heard = threading.Event()
    arrived = [0.0]

    def on_waypoint(msg: Vector3) -> None:
        if not heard.is_set():
            arrived[0] = time.perf_counter()
            heard.set()

    node.create_subscription("/uav/input/position_request", Vector3, on_waypoint, queue_size=10)
    goal_pub = node.create_publisher("/uav/input/goal", Vector3, queue_size=10)
    time.sleep(1.0)  # the connections form, the first pose arrives
    times = []
    for k in range(goals + 1):
        x, y, z = GOALS[k % 2]
        heard.clear()
        sent = time.perf_counter()
        goal_pub.publish(Vector3(x=x, y=y, z=z))
        if not heard.wait(30.0):
            raise SystemExit(f"no waypoint within 30 s of goal {k}")
        if k:
            times.append((arrived[0] - sent) * 1000)
        time.sleep(0.5)
    node.close()
    return times


def embedded(map_file: str, goals: int, window: float) -> tuple[list[float], dict[str, float]]:
    stack = Stack(fly_plan(map_file, 1, "astar"), StackOptions(bridge=False)).start()
    try:
        time.sleep(1.0)
        cpu = cpu_percent({"the lab (one process)": os.getpid()}, window)
        cpu["/uav/sensors/gps, Hz"] = pose_rate(stack.graph)
        return latencies(stack.graph, goals), cpu
    finally:
        stack.close()


def _free_port() -> int:
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        return int(probe.getsockname()[1])


def ros1(map_file: str, goals: int, window: float) -> tuple[list[float], dict[str, float]]:
    folder = Path(tempfile.mkdtemp(prefix="dronenav-bench-ros1-"))
    os.environ["ROS_HOME"] = str(folder)
    with Roscore(_free_port(), log=folder / "roscore.log") as core:
        options = Ros1LaunchOptions(master_uri=core.uri, start_master=False)
        with Ros1Launch(fly_plan(map_file, 1, "astar"), options, say=lambda line: None) as lab:
            time.sleep(1.0)
            pids = {p.name: p.child.pid for p in lab.processes}
            cpu = cpu_percent(pids, window)
            cpu["the lab (sum)"] = sum(cpu.values())
            with open_transport("ros1", master_uri=core.uri, node_name="bench") as transport:
                cpu["/uav/sensors/gps, Hz"] = pose_rate(transport)
                return latencies(transport, goals), cpu


def summary(times: list[float]) -> str:
    q = statistics.quantiles(times, n=10)
    return (
        f"median {statistics.median(times):.1f}  p10 {q[0]:.1f}  p90 {q[-1]:.1f}  "
        f"min {min(times):.1f}  max {max(times):.1f}"
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--map", default="gap.yaml")
    parser.add_argument("--goals", type=int, default=12)
    parser.add_argument("--window", type=float, default=10.0, help="CPU window, seconds")
    args = parser.parse_args()
    os.environ.pop("DRONENAV_TOKEN", None)
    results = {
        "embedded": embedded(args.map, args.goals, args.window),
        "ROS 1": ros1(args.map, args.goals, args.window),
    }
    print(f"map {args.map}, {args.goals} goals, CPU over {args.window:g} s of hovering")
    for name, (times, cpu) in results.items():
        print(f"{name:9s} goal -> first waypoint, ms: {summary(times)}")
        for proc, value in cpu.items():
            if proc.endswith("Hz"):
                print(f"{'':9s} {proc} heard by the bench: {value:.0f}")
            else:
                print(f"{'':9s} CPU {value:6.1f} %  {proc}")


if __name__ == "__main__":
    main()
