#!/usr/bin/python3
"""A student's path planner for the lab, in plain rospy (Debian's Python and rospy): textbook
A* on the occupancy grid, 4-connected, Manhattan heuristic; nothing of dronenav.

Subscribes /map, /uav/sensors/gps, /uav/input/goal and /uav/sensors/at_waypoint; publishes
the plan on /uav/path (latched, frame "map") and the current waypoint on
/uav/input/position_request, the next one each time the drone reports it reached one.
"""

import heapq
import math

import rospy
from geometry_msgs.msg import PoseStamped, Vector3
from nav_msgs.msg import OccupancyGrid, Path
from std_msgs.msg import Bool


class AStarPlanner:
    def __init__(self):
        self.grid = None
        self.position = None
        self.waypoints = []
        self.index = 0
        self.path_pub = rospy.Publisher("/uav/path", Path, queue_size=1, latch=True)
        self.request_pub = rospy.Publisher("/uav/input/position_request", Vector3, queue_size=10)
        rospy.Subscriber("/map", OccupancyGrid, self.on_map, queue_size=1)
        rospy.Subscriber("/uav/sensors/gps", PoseStamped, self.on_gps, queue_size=1)
        rospy.Subscriber("/uav/input/goal", Vector3, self.on_goal, queue_size=10)
        rospy.Subscriber("/uav/sensors/at_waypoint", Bool, self.on_at_waypoint, queue_size=10)

    def on_map(self, msg):
        self.grid = msg

    def on_gps(self, msg):
        p = msg.pose.position
        self.position = (p.x, p.y, p.z)

    def to_cell(self, x, y):
        info = self.grid.info
        return (
            math.floor((x - info.origin.position.x) / info.resolution),
            math.floor((y - info.origin.position.y) / info.resolution),
        )

    def to_world(self, cell):
        info = self.grid.info
        return (
            info.origin.position.x + (cell[0] + 0.5) * info.resolution,
            info.origin.position.y + (cell[1] + 0.5) * info.resolution,
        )

    def free(self, cell):
        info = self.grid.info
        i, j = cell
        if not (0 <= i < info.width and 0 <= j < info.height):
            return False
        value = self.grid.data[i + j * info.width]
        return 0 <= value < 50

    def astar(self, start, goal):
        open_set = [(0, start)]
        came_from = {}
        g = {start: 0}
        while open_set:
            _, current = heapq.heappop(open_set)
            if current == goal:
                path = [current]
                while current in came_from:
                    current = came_from[current]
                    path.append(current)
                return path[::-1]
            for di, dj in ((1, 0), (-1, 0), (0, 1), (0, -1)):
                neighbour = (current[0] + di, current[1] + dj)
                if not self.free(neighbour):
                    continue
                cost = g[current] + 1
                if cost < g.get(neighbour, float("inf")):
                    came_from[neighbour] = current
                    g[neighbour] = cost
                    h = abs(goal[0] - neighbour[0]) + abs(goal[1] - neighbour[1])
                    heapq.heappush(open_set, (cost + h, neighbour))
        return None

    def on_goal(self, msg):
        if self.grid is None or self.position is None:
            rospy.logwarn("no map or no position yet")
            return
        start = self.to_cell(self.position[0], self.position[1])
        cells = self.astar(start, self.to_cell(msg.x, msg.y))
        if cells is None:
            rospy.logerr("no path to (%g, %g)", msg.x, msg.y)
            return
        # keep the corners only: a straight run needs no stop on every cell
        corners = [
            c
            for k, c in enumerate(cells)
            if k in (0, len(cells) - 1)
            or (c[0] - cells[k - 1][0], c[1] - cells[k - 1][1])
            != (cells[k + 1][0] - c[0], cells[k + 1][1] - c[1])
        ]
        points = [self.to_world(c) for c in corners[1:]] or [self.to_world(start)]
        points[-1] = (msg.x, msg.y)
        self.waypoints = [(x, y, msg.z) for x, y in points]
        self.index = 0
        path = Path()
        path.header.frame_id = "map"
        path.header.stamp = rospy.Time.now()
        for x, y, z in self.waypoints:
            pose = PoseStamped()
            pose.header.frame_id = "map"
            pose.pose.position.x, pose.pose.position.y, pose.pose.position.z = x, y, z
            pose.pose.orientation.w = 1.0
            path.poses.append(pose)
        self.path_pub.publish(path)
        rospy.loginfo("student A*: %d cells, %d waypoints", len(cells), len(self.waypoints))
        self.send()

    def send(self):
        x, y, z = self.waypoints[self.index]
        self.request_pub.publish(Vector3(x, y, z))

    def on_at_waypoint(self, msg):
        if not msg.data or self.index >= len(self.waypoints) or self.position is None:
            return
        if math.dist(self.position, self.waypoints[self.index]) > 0.6:
            return  # a report about an earlier waypoint
        if self.index + 1 < len(self.waypoints):
            self.index += 1
            self.send()


if __name__ == "__main__":
    rospy.init_node("path_planner")
    AStarPlanner()
    rospy.spin()
