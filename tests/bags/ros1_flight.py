"""fly.launch's nodes on a real ROS master through the ros1 transport, until stdin closes.

``python -m tests.bags.ros1_flight MASTER_URI``: prints ``ready`` once every node runs.
"""

from __future__ import annotations

import sys

from dronenav.graph import open_transport
from dronenav.launch import start_plan
from dronenav.nodes import get_node_type
from dronenav.stack import fly_plan


def main() -> None:
    with open_transport("ros1", master_uri=sys.argv[1]) as transport:
        launched = start_plan(fly_plan("small0", 1, "astar"), transport, node_types=get_node_type)
        print("ready", flush=True)
        sys.stdin.read()
        launched.close()


if __name__ == "__main__":
    main()
