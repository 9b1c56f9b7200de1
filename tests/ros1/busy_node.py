"""A dronenav node on a ROS 1 graph whose callback is still busy when ``rosnode kill`` stops it
(run by test_interop.py).

Node /busy: a goal on /uav/input/goal starts a callback that says ``busy``, waits until ROS has
asked the process to stop, then publishes on /busy/done, as a planner finishing its work would.
"""

from __future__ import annotations

import sys
import time

from dronenav.graph import Node, open_transport
from dronenav.msgs import Vector3


def say(*words: object) -> None:
    print(*words, flush=True)


def main() -> None:
    with open_transport("ros1", node_name="busy") as transport:
        node = Node("/busy", transport)
        done = node.create_publisher("/busy/done", Vector3)

        def work(goal: Vector3) -> None:
            say("busy")
            deadline = time.monotonic() + 30
            while not transport.shutdown_requested and time.monotonic() < deadline:
                time.sleep(0.02)
            time.sleep(1.0)  # meanwhile the node stops: its publishers close
            done.publish(goal)
            say("published")

        node.create_subscription("/uav/input/goal", Vector3, work)
        say("ready")
        deadline = time.monotonic() + 60
        while not transport.shutdown_requested and time.monotonic() < deadline:
            time.sleep(0.02)
    sys.exit(0)


if __name__ == "__main__":
    main()
