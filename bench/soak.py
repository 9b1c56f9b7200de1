"""Soak: one simulated hour of ``dronenav fly`` under random use, its resources sampled.

Run: python bench/soak.py [--sim-seconds 3600] [--speed 30] [--seed 1] [--sample 5]

Starts the fly stack (wall clock at ``--speed`` times real time, the bridge and the page on
free ports) in this process and, until the stack's clock has run ``--sim-seconds``, does at
random: sends a goal inside the current map, changes the map (``/change_map``, a packaged one),
reconfigures the planner (a new ``safe_distance``, then ``/path_planner/reconfigure``),
connects a client that subscribes to the GPS and reads a few messages, then leaves (cleanly,
or by dropping its socket without the closing handshake), and asks the page's server for
``/config.json`` and ``/api/maps``. Every ``--sample`` wall seconds it records the process's
resident memory (MB), threads and open sockets, and prints them; at the end a summary and a
verdict: whether any of them grew from the second quarter of the run to the last.
"""

from __future__ import annotations

import argparse
import base64
import contextlib
import json
import os
import random
import socket
import statistics
import tempfile
import time
import urllib.request
from collections import Counter, defaultdict
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import websockets.sync.client

from dronenav.graph import Node
from dronenav.maps import load_map, packaged_maps
from dronenav.msgs import Point, PoseStamped
from dronenav.stack import FlyOptions, fly_stack


@dataclass(frozen=True)
class Sample:
    wall_s: float
    sim_s: float
    rss_mb: float
    threads: int
    sockets: int


def sample(began: float, sim_s: float) -> Sample:
    status = Path("/proc/self/status").read_text()
    fields = dict(line.split(":", 1) for line in status.splitlines() if ":" in line)
    sockets = 0
    for fd in os.listdir("/proc/self/fd"):
        with contextlib.suppress(OSError):  # closed meanwhile
            sockets += os.readlink(f"/proc/self/fd/{fd}").startswith("socket:")
    return Sample(
        wall_s=time.monotonic() - began,
        sim_s=sim_s,
        rss_mb=int(fields["VmRSS"].split()[0]) / 1024,
        threads=int(fields["Threads"]),
        sockets=sockets,
    )


class Control:
    """One bridge client for the soak's requests (it subscribes to nothing)."""

    def __init__(self, port: int) -> None:
        self.ws = websockets.sync.client.connect(f"ws://127.0.0.1:{port}", proxy=None).__enter__()
        self.ids = 0

    def send(self, op: dict[str, Any]) -> None:
        self.ws.send(json.dumps(op))

    def call(self, service: str, args: dict[str, Any]) -> dict[str, Any]:
        self.ids += 1
        cid = f"soak{self.ids}"
        self.send({"op": "call_service", "id": cid, "service": service, "args": args})
        deadline = time.monotonic() + 30
        while time.monotonic() < deadline:
            reply = json.loads(self.ws.recv(timeout=30))
            if reply.get("op") == "service_response" and reply.get("id") == cid:
                return dict(reply)
        raise TimeoutError(f"no answer from {service}")

    def close(self) -> None:
        self.ws.close()


def inside(extent: tuple[float, float, float, float], here: Point, margin: float = 1.0) -> bool:
    x0, y0, x1, y1 = extent
    return x0 + margin <= here.x <= x1 - margin and y0 + margin <= here.y <= y1 - margin


def bounds(name: str) -> tuple[float, float, float, float]:
    info = load_map(name).info
    x0, y0 = info.origin.position.x, info.origin.position.y
    return x0, y0, x0 + info.width * info.resolution, y0 + info.height * info.resolution


def visit(port: int, rng: random.Random) -> None:
    """A client that subscribes to the GPS, reads a few messages and leaves."""
    with websockets.sync.client.connect(f"ws://127.0.0.1:{port}", proxy=None) as ws:
        # at 20 Hz, as the page does: a client that reads a 100 Hz topic at 30 times real time
        # slower than it comes has its own library stop reading, and its close waits 10 s
        subscribe = {"op": "subscribe", "topic": "/uav/sensors/gps", "throttle_rate": 50}
        ws.send(json.dumps(subscribe))
        for _ in range(rng.randint(1, 5)):
            ws.recv(timeout=10)


def drop_in(port: int) -> None:
    """A client that opens a WebSocket by hand, subscribes to the GPS, reads a little and
    closes its socket without the closing handshake."""
    with socket.create_connection(("127.0.0.1", port), timeout=10) as sock:
        key = base64.b64encode(os.urandom(16)).decode()
        sock.sendall(
            (
                f"GET / HTTP/1.1\r\nHost: 127.0.0.1:{port}\r\nUpgrade: websocket\r\n"
                f"Connection: Upgrade\r\nSec-WebSocket-Key: {key}\r\n"
                "Sec-WebSocket-Version: 13\r\n\r\n"
            ).encode()
        )
        answer = b""
        while b"\r\n\r\n" not in answer:
            chunk = sock.recv(1024)
            if not chunk:
                raise ConnectionError("the bridge closed the handshake")
            answer += chunk
        payload = json.dumps({"op": "subscribe", "topic": "/uav/sensors/gps"}).encode()
        mask = os.urandom(4)
        masked = bytes(b ^ mask[i % 4] for i, b in enumerate(payload))
        sock.sendall(bytes([0x81, 0x80 | len(payload)]) + mask + masked)
        sock.recv(4096)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sim-seconds", type=float, default=3600.0)
    parser.add_argument("--speed", type=float, default=30.0)
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--sample", type=float, default=5.0, help="wall seconds between samples")
    args = parser.parse_args()
    rng = random.Random(args.seed)
    maps = [m for m in packaged_maps() if load_map(m).info.width <= 200]
    extents = {m: bounds(m) for m in maps}
    actions: Counter[str] = Counter()
    took: defaultdict[str, list[float]] = defaultdict(list)
    with tempfile.TemporaryDirectory() as maps_dir:
        stack = fly_stack(
            FlyOptions(
                bridge_port=0,
                http_port=0,
                maps_dir=Path(maps_dir),
                speed=args.speed,
                open_browser=False,
            )
        )
        stack.start()
        try:
            assert stack.bridge is not None and stack.web is not None
            port, page = stack.bridge.port, stack.web.url
            control = Control(port)
            position: list[Point | None] = [None]
            probe = Node("soak_probe", stack.graph)
            probe.create_subscription(
                "/uav/sensors/gps",
                PoseStamped,
                lambda msg: position.__setitem__(0, msg.pose.position),
                queue_size=1,
            )
            current = stack.plan.args.get("map_file", "medium0.yaml").removesuffix(".yaml")
            start_sim = stack.graph.now()
            began = time.monotonic()
            samples = [sample(began, 0.0)]
            next_sample = began + args.sample
            while (sim := stack.graph.now() - start_sim) < args.sim_seconds:
                roll, acted = rng.random(), time.monotonic()
                if roll < 0.45:
                    x0, y0, x1, y1 = extents[current]
                    goal = {
                        "x": rng.uniform(x0, x1),
                        "y": rng.uniform(y0, y1),
                        "z": rng.uniform(1.0, 6.0),
                    }
                    control.send({"op": "publish", "topic": "/uav/input/goal", "msg": goal})
                    kind = "goal"
                elif roll < 0.55:
                    # only maps the drone is over: on another it holds off the map, goal-less
                    here = position[0]
                    over = [m for m in maps if here is not None and inside(extents[m], here)]
                    if not over:
                        continue
                    current = rng.choice(over)
                    reply = control.call("/change_map", {"map_url": current})
                    kind = "map change" if reply["result"] else "map change failed"
                elif roll < 0.65:
                    control.call(
                        "/rosapi/set_param",
                        {"name": "/path_planner/safe_distance", "value": str(rng.randint(0, 2))},
                    )
                    control.call("/path_planner/reconfigure", {})
                    kind = "reconfigure"
                elif roll < 0.9:
                    if rng.random() < 0.3:
                        drop_in(port)
                        kind = "client dropped"
                    else:
                        visit(port, rng)
                        kind = "client left"
                else:
                    for path in ("config.json", "api/maps"):
                        with urllib.request.urlopen(page + path, timeout=10) as resp:
                            resp.read()
                    kind = "page requests"
                actions[kind] += 1
                took[kind].append(time.monotonic() - acted)
                time.sleep(rng.uniform(0.05, 0.3))
                if time.monotonic() >= next_sample:
                    samples.append(sample(began, sim))
                    s = samples[-1]
                    print(
                        f"wall {s.wall_s:7.1f} s  sim {s.sim_s:7.1f} s  rss {s.rss_mb:6.1f} MB  "
                        f"threads {s.threads:3d}  sockets {s.sockets:3d}",
                        flush=True,
                    )
                    next_sample += args.sample
            control.close()
            probe.close()
        finally:
            stack.close()
    report(samples, actions, took)


def report(samples: list[Sample], actions: Counter[str], took: dict[str, list[float]]) -> None:
    print("\nactions (count, median / max wall ms):")
    for what, n in sorted(actions.items()):
        times = took[what]
        print(f"  {what}: {n}, {statistics.median(times) * 1000:.1f} / {max(times) * 1000:.1f} ms")
    quarter = max(1, len(samples) // 4)
    second, last = samples[quarter : 2 * quarter], samples[-quarter:]
    grew = []
    for name in ("rss_mb", "threads", "sockets"):
        values = [getattr(s, name) for s in samples]
        early = statistics.mean(getattr(s, name) for s in second)
        late = statistics.mean(getattr(s, name) for s in last)
        print(
            f"{name}: start {values[0]:.1f}, max {max(values):.1f}, end {values[-1]:.1f}; "
            f"mean of the 2nd quarter {early:.1f}, of the last {late:.1f}"
        )
        # growth beyond noise: 10 % of memory, 2 threads or sockets
        if late - early > (0.1 * early if name == "rss_mb" else 2):
            grew.append(name)
    last_sim = samples[-1].sim_s
    print(f"{last_sim:.0f} simulated s in {samples[-1].wall_s:.0f} wall s")
    print("verdict: " + (f"GREW: {', '.join(grew)}" if grew else "nothing grew"))


if __name__ == "__main__":
    main()
