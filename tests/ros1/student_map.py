"""A student's map publisher in plain rospy (Debian's Python and rospy): a latched /map.

``student_map.py``: a 16 x 16 grid of 0.5 m cells (origin (-4, -4)) with a wall of cells at
row 10 (y = 1 .. 1.5 m) from x = -4 to x = 2 m; prints ``published``, then spins.
"""

import rospy
from nav_msgs.msg import OccupancyGrid

WIDTH = HEIGHT = 16
WALL_ROW, WALL_END = 10, 12  # the wall: cells (0 .. 11, 10)


def main():
    rospy.init_node("student_map_server")
    grid = OccupancyGrid()
    grid.header.frame_id = "map"
    grid.info.width, grid.info.height, grid.info.resolution = WIDTH, HEIGHT, 0.5
    grid.info.origin.position.x = grid.info.origin.position.y = -4.0
    grid.info.origin.orientation.w = 1.0
    cells = [0] * (WIDTH * HEIGHT)
    for i in range(WALL_END):
        cells[i + WALL_ROW * WIDTH] = 100
    grid.data = cells
    publisher = rospy.Publisher("/map", OccupancyGrid, queue_size=1, latch=True)
    publisher.publish(grid)
    print("published", flush=True)
    rospy.spin()


if __name__ == "__main__":
    main()
