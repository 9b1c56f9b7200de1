"""A plain rospy node (Debian's Python and rospy): the first /uav/path with poses, as JSON.

``path_probe.py SECONDS``: prints ``listening``, then ``[[x, y, z], ...]`` for the first Path
with poses on /uav/path, or ``null`` after SECONDS.
"""

import json
import sys
import threading

import rospy
from nav_msgs.msg import Path


def main():
    rospy.init_node("path_probe", anonymous=True, disable_signals=True)
    got = []
    done = threading.Event()

    def heard(msg):
        if msg.poses and not done.is_set():
            got.append(
                [[p.pose.position.x, p.pose.position.y, p.pose.position.z] for p in msg.poses]
            )
            done.set()

    rospy.Subscriber("/uav/path", Path, heard, queue_size=10)
    print("listening", flush=True)
    done.wait(float(sys.argv[1]))
    print(json.dumps(got[0] if got else None), flush=True)
    rospy.signal_shutdown("done")


if __name__ == "__main__":
    main()
