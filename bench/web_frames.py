"""Frame times of the browser view: a 1000 x 1000 map, position updates at 20 Hz, a long flight.

Starts `dronenav fly` on a generated map (rooms and pillars, 0.1 m per cell, 100 m x 100 m),
opens the page in headless Chromium, sends a goal across the map and records, for a while, how
long each canvas frame takes to draw (``MapView._frame``) and the time between drawn frames
(requestAnimationFrame). Then it forces a redraw on every animation frame for a few seconds to
see the most the view can draw. Also reported: the time from opening the page to the map being
on screen, and the time the page spends turning /map into its offscreen image.

    python bench/web_frames.py [--size 1000] [--seconds 10] [--speed 2]

Needs /usr/bin/chromium and the playwright package. Timings are wall-clock on this machine and
with software rendering (--disable-gpu); a desktop browser with a GPU draws faster.
"""

from __future__ import annotations

import argparse
import json
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
from playwright.sync_api import sync_playwright

from dronenav.maps import make_grid, save_map
from dronenav.stack import FlyOptions, fly_stack

# The browser and its options are the browser tests' (tests/web/headless.py).
sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
from tests.web.headless import launch_chromium


def rooms_map(size: int, seed: int = 1) -> np.ndarray:
    """A ``size`` x ``size`` grid of walled rooms with doors and scattered pillars (ROS order)."""
    rng = np.random.default_rng(seed)
    cells = np.zeros((size, size), dtype=np.int8)
    step = size // 10
    for k in range(step, size, step):
        cells[k : k + 3, :] = 100
        cells[:, k : k + 3] = 100
        wide = max(step // 8, 12)  # at least 1.2 m: a drone with a safe distance gets through
        for d in range(0, size, step):  # a door in every wall segment
            door = d + int(rng.integers(step // 4, step // 2))
            cells[k : k + 3, door : door + wide] = 0
            cells[door : door + wide, k : k + 3] = 0
    for _ in range(size // 2):
        x, y = rng.integers(0, size - 6, size=2)
        cells[y : y + 5, x : x + 5] = 100
    mid = size // 2
    cells[mid - 20 : mid + 20, mid - 20 : mid + 20] = 0  # the start is free
    cells[:12, :12] = 0
    return cells


def summary(name: str, stats: dict[str, float]) -> str:
    if not stats.get("n"):
        return f"{name}: no frames"
    return (
        f"{name}: n={stats['n']:.0f} mean={stats['mean']:.2f} ms "
        f"p95={stats['p95']:.2f} ms max={stats['max']:.2f} ms"
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--size", type=int, default=1000, help="cells per side (1000)")
    parser.add_argument("--seconds", type=float, default=10.0, help="flight to record (10 s)")
    parser.add_argument("--speed", type=float, default=2.0, help="clock speed factor (2)")
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        resolution = 0.1
        half = args.size * resolution / 2
        grid = make_grid(rooms_map(args.size), resolution, (-half, -half, 0.0))
        yaml_path, _ = save_map(grid, folder / "rooms", "trinary", "png")
        options = FlyOptions(
            map_file=str(yaml_path),
            bridge_port=0,
            http_port=0,
            maps_dir=folder,
            speed=args.speed,
            open_browser=False,
        )
        with fly_stack(options).start() as stack, sync_playwright() as pw:
            browser = launch_chromium(pw)
            page = browser.new_page(viewport={"width": 1280, "height": 800})
            started = time.perf_counter()
            page.goto(stack.url)
            page.wait_for_function(
                "() => window.dronenav && window.dronenav.view.map", timeout=120_000
            )
            page.evaluate("() => new Promise((r) => requestAnimationFrame(r))")
            to_map = time.perf_counter() - started
            setmap_ms = page.evaluate(
                "() => { const v = window.dronenav.view; const m = v.map;"
                " const msg = {info: {width: m.width, height: m.height, resolution: m.resolution,"
                " origin: {position: {x: m.ox, y: m.oy}}}, data: Array.from(m.data)};"
                " const t = performance.now(); v.setMap(msg); return performance.now() - t; }"
            )
            page.wait_for_function("() => window.dronenav.view.drone !== null", timeout=60_000)
            # a goal across the map: a long path, a big search, the drone moving all the time
            page.evaluate(
                "([x, y]) => window.dronenav.ros.publish('/uav/input/goal',"
                " 'geometry_msgs/Vector3', {x, y, z: 5})",
                [-half + 0.6, -half + 0.6],
            )
            page.wait_for_function("() => window.dronenav.state.state === 'MOVING'", timeout=60_000)
            page.evaluate("() => window.dronenav.view.resetStats()")
            time.sleep(args.seconds)
            flight = page.evaluate("() => window.dronenav.view.stats()")
            gps_count = page.evaluate("() => window.dronenav.view.trail.length")
            page.evaluate(
                "() => { const v = window.dronenav.view; v.resetStats(); v.forceUntil ="
                " performance.now() + 3000; const tick = () => { if (performance.now() <"
                " v.forceUntil) { v.dirty = true; requestAnimationFrame(tick); } }; tick(); }"
            )
            time.sleep(3.5)
            forced = page.evaluate("() => window.dronenav.view.stats()")
            search = page.evaluate(
                "() => { const s = window.dronenav.view.search; return s ? s.expanded.length : 0; }"
            )
            browser.close()
    print(f"map {args.size} x {args.size} cells; page open -> map drawn: {to_map:.2f} s")
    print(f"/map -> offscreen image (setMap): {setmap_ms:.1f} ms")
    print(
        f"flight of {args.seconds:.0f} s at {args.speed}x, gps throttled to 20 Hz "
        f"({gps_count} trail points), search of {search} cells:"
    )
    print("  " + summary("draw", flight["draw"]))
    print("  " + summary("interval between drawn frames", flight["interval"]))
    print("redraw on every animation frame for 3 s:")
    print("  " + summary("draw", forced["draw"]))
    print("  " + summary("interval", forced["interval"]))
    print(json.dumps({"flight": flight, "forced": forced}, indent=None))


if __name__ == "__main__":
    main()
