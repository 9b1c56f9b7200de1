"""A plain rospy node (Debian's Python and rospy): waits for the drone to reach a point.

``gps_probe.py X Y Z TOLERANCE SECONDS``: prints ``listening``, then ``reached X Y Z`` once a
pose on /uav/sensors/gps lies within TOLERANCE metres of (X, Y, Z), or ``timeout X Y Z`` with
the last pose heard (``timeout none`` when none came) after SECONDS.
"""

import math
import sys
import threading

import rospy
from geometry_msgs.msg import PoseStamped


def main():
    goal = tuple(float(v) for v in sys.argv[1:4])
    tolerance, seconds = float(sys.argv[4]), float(sys.argv[5])
    rospy.init_node("gps_probe", anonymous=True, disable_signals=True)
    last = []
    reached = threading.Event()

    def heard(msg):
        p = msg.pose.position
        last[:] = [p.x, p.y, p.z]
        if math.dist(last, goal) <= tolerance:
            reached.set()

    rospy.Subscriber("/uav/sensors/gps", PoseStamped, heard, queue_size=10)
    print("listening", flush=True)
    done = reached.wait(seconds)
    where = " ".join(f"{v:.3f}" for v in last) if last else "none"
    print(f"{'reached' if done else 'timeout'} {where}", flush=True)
    rospy.signal_shutdown("done")


if __name__ == "__main__":
    main()
