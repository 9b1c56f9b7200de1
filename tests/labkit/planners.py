"""Planner files a student might write, right and wrong, for the lab tests to run.

Each is the starter file of ``dronenav lab init`` with its ``plan`` written (or broken) in one
way; :func:`write` puts one into a folder as ``my_astar.py``.
"""

from __future__ import annotations

from pathlib import Path

from dronenav.labkit.starter import starter_text

#: The line of the starter that a student replaces with the search.
TODO = '        raise NotImplementedError("plan: the A* search is yours to write")\n'

#: A textbook A*: a heapq of (f, [x, y]), costs and parents in dicts, parents replaced only for
#: a strictly cheaper cost, the goal test when the goal leaves the queue.
TEXTBOOK = """\
        import heapq

        start, goal = list(drone_position), list(goal_position)
        frontier = [(0.0, start)]
        came_from = {tuple(start): None}
        cost = {tuple(start): 0.0}
        while frontier:
            _, node = heapq.heappop(frontier)
            if node == goal:
                path, at = [], tuple(node)
                while at is not None:
                    path.append(list(at))
                    at = came_from[at]
                return path[::-1]
            for neighbor in self.get_neighbors(node, map_data):
                new_cost = cost[tuple(node)] + math.dist(node, neighbor)
                if tuple(neighbor) not in cost or new_cost < cost[tuple(neighbor)]:
                    cost[tuple(neighbor)] = new_cost
                    came_from[tuple(neighbor)] = tuple(node)
                    heapq.heappush(frontier, (new_cost + math.dist(neighbor, goal), neighbor))
        return None
"""


def source(plan_body: str = TEXTBOOK, extra: str = "") -> str:
    """The starter with ``plan_body`` in place of its TODO line and ``extra`` (methods of the
    class) appended."""
    text = starter_text("my_astar.py")
    assert TODO in text, "the starter's plan no longer ends with the TODO line"
    return text.replace(TODO, plan_body) + extra


#: Only the 4 straight neighbours: every diagonal path comes out longer.
FOUR_CONNECTED = source(
    extra="""
    def get_neighbors(self, node_in, map_in):
        x, y = node_in
        cells = [[x - 1, y], [x, y - 1], [x, y + 1], [x + 1, y]]
        return [
            [cx, cy]
            for cx, cy in cells
            if 0 <= cx < map_in.shape[0] and 0 <= cy < map_in.shape[1] and map_in[cx][cy] == 0
        ]
"""
)

#: Plans on the map as given: the obstacles are never grown.
NO_SAFE_DISTANCE = source().replace(
    "        map_data = self.expand_obstacles(map_data, self.safe_distance)\n", ""
)

#: A slip in the search: a KeyError on the first neighbour.
RAISING = source(TEXTBOOK.replace("cost[tuple(node)] + math", "cost[node] + math"))

#: Never returns.
HANGING = source("        while True:\n            pass\n")

#: Ends its own process.
EXITING = source("        import os\n\n        os._exit(3)\n")

#: Returns tuples, which the lab's assertEqual against lists refuses.
TUPLES = source(TEXTBOOK.replace("return path[::-1]", "return [tuple(c) for c in path[::-1]]"))


def write(folder: Path, text: str, name: str = "my_astar.py") -> Path:
    """Write ``text`` as ``folder/name`` and return the path."""
    path = folder / name
    path.write_text(text, encoding="utf-8")
    return path
