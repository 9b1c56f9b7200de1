"""A dronenav process on a ROS 1 graph, driven line by line on stdin (run by test_interop.py).

It opens the ros1 transport (ROS_MASTER_URI), runs node /talker with a latched 1000x1000 /map,
a subscription to /uav/input/goal and a service /talker/toggle, and answers commands:
``log TEXT`` (log TEXT once through the node's /rosout), ``now`` (the transport's clock),
``quit``.
"""

from __future__ import annotations

import sys

import numpy as np

from dronenav.graph import Node, open_transport
from dronenav.msgs import OccupancyGrid, SetBool, SetBoolResponse, Vector3


def say(*words: object) -> None:
    print(*words, flush=True)


def main() -> None:
    sim = {"sim": True, "wall": False, "auto": None}[sys.argv[1] if len(sys.argv) > 1 else "auto"]
    with open_transport("ros1", node_name="dronenav_talker", use_sim_time=sim) as transport:
        node = Node("/talker", transport)
        grid = OccupancyGrid(data=(np.arange(1_000_000) % 101).astype(np.int8))
        grid.info.width = grid.info.height = 1000
        grid.info.resolution = 0.05
        node.create_publisher("/map", OccupancyGrid, latch=True, queue_size=1).publish(grid)
        node.create_subscription(
            "/uav/input/goal", Vector3, lambda m: say("goal", m.x, m.y, m.z), queue_size=10
        )
        node.create_service(
            "/talker/toggle", SetBool, lambda r: SetBoolResponse(success=r.data, message="ok")
        )
        say("ready", transport.host, int(grid.data.astype(np.int64).sum()))
        for line in sys.stdin:
            command, _, rest = line.strip().partition(" ")
            if command == "log":
                node.log.info(rest)
                say("logged")
            elif command == "now":
                say("now", transport.now())
            elif command == "quit":
                break
        node.close()


if __name__ == "__main__":
    main()
