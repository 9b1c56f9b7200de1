"""A plain rospy node (Debian's Python and rospy): the first message on a topic, as JSON.

``rospy_listener.py TOPIC TYPE [SECONDS]``: prints ``subscribed``, then for the first message
``{"latency": seconds since subscribing, ...}`` (OccupancyGrid: width, height, data sum); with
SECONDS, counts the messages of /rosout for that long and prints them instead.
"""

import json
import sys
import threading
import time

import roslib.message
import rospy


def main():
    topic, type_name = sys.argv[1], sys.argv[2]
    count_for = float(sys.argv[3]) if len(sys.argv) > 3 else None
    rospy.init_node("listener", anonymous=True, disable_signals=True)
    got = []
    done = threading.Event()
    start = time.monotonic()

    def heard(msg):
        got.append((time.monotonic() - start, msg))
        if count_for is None:
            done.set()

    rospy.Subscriber(topic, roslib.message.get_message_class(type_name), heard)
    print("subscribed", flush=True)
    if count_for is None:
        if not done.wait(30.0):
            print(json.dumps({"error": "no message within 30 s"}), flush=True)
            return
        latency, msg = got[0]
        out = {"latency": latency}
        if type_name == "nav_msgs/OccupancyGrid":
            out |= {"width": msg.info.width, "height": msg.info.height, "sum": sum(msg.data)}
        print(json.dumps(out), flush=True)
    else:
        time.sleep(count_for)
        print(json.dumps([{"name": m.name, "msg": m.msg} for _, m in got]), flush=True)
    rospy.signal_shutdown("done")


if __name__ == "__main__":
    main()
