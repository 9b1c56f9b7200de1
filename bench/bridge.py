"""rosbridge endpoint speed: encoding a 1000 x 1000 map, delivering it, and a 100 Hz topic.

Run: python bench/bridge.py [--size 1000] [--repeat 5] [--clients 3]
Prints, in milliseconds: the map's JSON text made the plain way (``json.dumps(to_dict())``) and
by the bridge's codec; the map from publish to a WebSocket client holding the parsed message;
and the delay of 100 Hz pose messages to several clients at once.
"""

from __future__ import annotations

import argparse
import json
import statistics
import threading
import time

import numpy as np
import websockets.sync.client

from dronenav.graph import Clock, ClockMode, LocalGraph, Node
from dronenav.msgs import MapMetaData, OccupancyGrid, PoseStamped
from dronenav.web.bridge import RosbridgeServer
from dronenav.web.bridge.binary import publish_cbor_raw
from dronenav.web.bridge.codec import publish_json


def best_ms(fn: object, repeat: int) -> float:
    times = []
    for _ in range(repeat):
        began = time.perf_counter()
        fn()  # type: ignore[operator]
        times.append((time.perf_counter() - began) * 1000)
    return min(times)


def connect(port: int) -> websockets.sync.client.ClientConnection:
    conn = websockets.sync.client.connect(f"ws://127.0.0.1:{port}", max_size=None, proxy=None)
    return conn.__enter__()


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--size", type=int, default=1000, help="map side in cells")
    parser.add_argument("--repeat", type=int, default=5)
    parser.add_argument("--clients", type=int, default=3)
    args = parser.parse_args()

    cells = np.random.default_rng(0).choice(np.array([-1, 0, 100], np.int8), args.size**2)
    grid = OccupancyGrid(info=MapMetaData(width=args.size, height=args.size), data=cells)
    plain = best_ms(lambda: json.dumps({"op": "publish", "msg": grid.to_dict()}), args.repeat)
    fast = best_ms(lambda: publish_json("/map", grid), args.repeat)
    raw = best_ms(lambda: publish_cbor_raw("/map", grid, grid.header.stamp), args.repeat)
    print(
        f"{args.size}x{args.size} map: json.dumps(to_dict) {plain:.1f} ms, bridge JSON {fast:.1f} ms"
    )
    print(
        f"  cbor-raw frame {raw:.1f} ms, JSON text {len(publish_json('/map', grid)) / 1e6:.1f} MB"
    )

    graph = LocalGraph(Clock(ClockMode.WALL))
    node = Node("bench", graph)
    graph.start()
    server = RosbridgeServer(graph, port=0)
    server.start()
    try:
        map_pub = node.create_publisher("/map", OccupancyGrid)
        client = connect(server.port)
        client.send(
            json.dumps({"op": "subscribe", "topic": "/map", "type": "nav_msgs/OccupancyGrid"})
        )
        time.sleep(0.3)
        delays = []
        for _ in range(args.repeat):
            began = time.perf_counter()
            map_pub.publish(grid)
            msg = json.loads(client.recv(timeout=30))
            delays.append((time.perf_counter() - began) * 1000)
            assert len(msg["msg"]["data"]) == args.size**2
        print(
            f"map publish -> client parsed: best {min(delays):.0f} ms, median {statistics.median(delays):.0f} ms"
        )
        client.close()

        pose_pub = node.create_publisher("/uav/sensors/gps", PoseStamped)
        clients = [connect(server.port) for _ in range(args.clients)]
        for c in clients:
            c.send(
                json.dumps(
                    {
                        "op": "subscribe",
                        "topic": "/uav/sensors/gps",
                        "type": "geometry_msgs/PoseStamped",
                    }
                )
            )
        time.sleep(0.3)
        sent: dict[int, float] = {}
        lags: list[float] = []

        def read(c: websockets.sync.client.ClientConnection) -> None:
            for _ in range(200):
                seq = json.loads(c.recv(timeout=10))["msg"]["header"]["seq"]
                lags.append((time.perf_counter() - sent[seq]) * 1000)

        readers = [threading.Thread(target=read, args=(c,)) for c in clients]
        for r in readers:
            r.start()
        for seq in range(200):
            msg = PoseStamped()
            msg.header.seq = seq
            sent[seq] = time.perf_counter()
            pose_pub.publish(msg)
            time.sleep(0.01)
        for r in readers:
            r.join()
        lags.sort()
        print(
            f"100 Hz pose to {args.clients} clients: median {statistics.median(lags):.1f} ms, "
            f"95th {lags[int(0.95 * len(lags))]:.1f} ms, all {len(lags)} delivered"
        )
        for c in clients:
            c.close()
    finally:
        server.stop()
        graph.shutdown()


if __name__ == "__main__":
    main()
