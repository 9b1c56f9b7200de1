"""Planners a user would write, as source text, for the tests of bring-your-own planners."""

from __future__ import annotations

from pathlib import Path

#: A textbook A* in the lab's shape: map_data[x][y], [x, y] lists, obstacles grown by hand.
TEXTBOOK_ASTAR = """
import heapq
import math


class AStarPlanner:
    def __init__(self, safe_distance=1):
        self.safe_distance = safe_distance

    def free(self, map_data, x, y):
        d = self.safe_distance
        for i in range(max(0, x - d), min(len(map_data), x + d + 1)):
            for j in range(max(0, y - d), min(len(map_data[0]), y + d + 1)):
                if map_data[i][j] != 0:
                    return False
        return True

    def plan(self, map_data, drone_position, goal_position):
        nx, ny = len(map_data), len(map_data[0])
        start, goal = tuple(drone_position), tuple(goal_position)
        queue = [(0.0, start)]
        cost = {start: 0.0}
        parent = {start: None}
        while queue:
            _, cell = heapq.heappop(queue)
            if cell == goal:
                path = []
                while cell is not None:
                    path.append(list(cell))
                    cell = parent[cell]
                return path[::-1]
            for dx in (-1, 0, 1):
                for dy in (-1, 0, 1):
                    n = (cell[0] + dx, cell[1] + dy)
                    if n == cell or not (0 <= n[0] < nx and 0 <= n[1] < ny):
                        continue
                    if not self.free(map_data, *n):
                        continue
                    g = cost[cell] + math.hypot(dx, dy)
                    if g < cost.get(n, math.inf):
                        cost[n] = g
                        parent[n] = cell
                        heapq.heappush(queue, (g + math.dist(n, goal), n))
        return None
"""

#: Raises inside a helper function, three lines into the file's plan.
RAISING = """
class AStarPlanner:
    def __init__(self, safe_distance=1):
        self.safe_distance = safe_distance

    def plan(self, map_data, drone_position, goal_position):
        return self.search(map_data)

    def search(self, map_data):
        return len(map_data) / 0
"""

#: Never returns: a pure-Python loop.
HANGING = """
class AStarPlanner:
    def __init__(self, safe_distance=1):
        pass

    def plan(self, map_data, drone_position, goal_position):
        while True:
            pass
"""


def returning(path: str) -> str:
    """A lab-shape planner whose plan returns the Python expression ``path``."""
    return f"""
class AStarPlanner:
    def __init__(self, safe_distance=1):
        pass

    def plan(self, map_data, drone_position, goal_position):
        s, g = drone_position, goal_position
        return {path}
"""


def write_planner(folder: Path, source: str, name: str = "my_astar.py") -> Path:
    """Write ``source`` as ``folder/name`` and return the file's path."""
    path = folder / name
    path.write_text(source)
    return path
