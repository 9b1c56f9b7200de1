"""The page of a drone that senses: the beams, the map filling in, its frontiers, the paths
replanned on it, saving it, and a Bug navigator's mode and points, in a real Chromium."""

from __future__ import annotations

import itertools
import json
import math
import time
from collections.abc import Callable
from typing import Any

import numpy as np
import pytest

from dronenav.graph import Node
from dronenav.maps import cell_to_world, load_map, make_grid, world_to_cell
from dronenav.maps.exploration import frontier_cells
from dronenav.maps.saver import map_image
from dronenav.msgs import OccupancyGrid, Path, String
from tests.web.conftest import PageUnderTest

pytestmark = [pytest.mark.browser, pytest.mark.slow]

FlyPage = Callable[..., PageUnderTest]


def is_amber(rgb: np.ndarray) -> bool:
    r, g, b = (int(v) for v in rgb)
    return r > 190 and 95 < g < 200 and b < 110 and r > g + 40


def is_violet(rgb: np.ndarray) -> bool:
    r, g, b = (int(v) for v in rgb)
    return b > 170 and 110 < r < 200 and g < 110


def is_grey(rgb: np.ndarray) -> bool:
    return bool(np.all(np.abs(rgb.astype(int) - 180) <= 6))


def patch(shot: np.ndarray, xy: tuple[float, float], r: int = 2) -> np.ndarray:
    x, y = round(xy[0]), round(xy[1])
    return shot[y - r : y + r + 1, x - r : x + r + 1].reshape(-1, 3)


def page_map(put: PageUnderTest) -> tuple[dict[str, Any], np.ndarray]:
    """The map the page shows: its geometry and cells ``[row, col]``."""
    info = put.js(
        "() => { const m = window.dronenav.view.map; return {width: m.width, height: m.height,"
        " resolution: m.resolution, ox: m.ox, oy: m.oy, yaw: m.yaw, data: Array.from(m.data)}; }"
    )
    cells = np.array(info.pop("data"), dtype=np.int8).reshape(info["height"], info["width"])
    return info, cells


def polyline_distance(line: list[tuple[float, float]], point: tuple[float, float]) -> float:
    """Metres from ``point`` to the polyline through ``line``'s points (one point: to it)."""
    p = np.asarray(point, dtype=float)
    pts = np.asarray(line, dtype=float)
    if len(pts) == 1:
        return float(np.hypot(*(pts[0] - p)))
    a, b = pts[:-1], pts[1:]
    ab = b - a
    t = np.clip(((p - a) * ab).sum(1) / np.maximum((ab * ab).sum(1), 1e-12), 0, 1)
    return float(np.hypot(*(a + t[:, None] * ab - p).T).min())


def grid_of(info: dict[str, Any], cells: np.ndarray) -> OccupancyGrid:
    return make_grid(cells, info["resolution"], (info["ox"], info["oy"], info["yaw"]))


def test_the_beams_the_map_filling_in_and_its_frontiers(fly_page: FlyPage) -> None:
    put = fly_page("bug_trap.yaml", map_source="sensed")
    world = load_map("bug_trap")
    world_cells = np.asarray(world.data).reshape(world.info.height, world.info.width)
    put.wait_for("() => window.dronenav.view.scan !== null && window.dronenav.view.drone", 20)
    put.wait_for(
        "() => window.dronenav.view.frontiers && window.dronenav.view.frontiers.length", 20
    )
    # hovering where it took off: nothing moves but the log-odds
    put.wait_for("() => window.dronenav.state.state === 'HOVERING'", 30)

    # --- beams: one per reading, from the drone, ending on an obstacle of the world or at
    # range_max (dashed) when they met nothing
    scan = put.js("() => window.dronenav.view.scan")
    drone = put.js("() => window.dronenav.view.drone")
    beams = put.js("() => window.dronenav.view.beams()")
    assert len(scan["ranges"]) == 8 == len(beams)  # fly.launch's 8 beams, as the lab's figure
    hits = [b for b in beams if b["hit"]]
    misses = [b for b in beams if not b["hit"]]
    assert hits and misses, beams
    for b, a, r in zip(beams, scan["angles"], scan["ranges"], strict=True):
        assert (b["x0"], b["y0"]) == pytest.approx((drone["x"], drone["y"]))
        length = r if b["hit"] else scan["rangeMax"]
        assert b["hit"] == (r is not None and r < scan["rangeMax"])
        t = drone["yaw"] + a
        end = (drone["x"] + length * math.cos(t), drone["y"] + length * math.sin(t))
        assert (b["x1"], b["y1"]) == pytest.approx(end, abs=1e-6)
        if b["hit"]:  # just beyond its end: an obstacle cell of the world the sensor sees
            i, j = world_to_cell(world, end[0] + 0.01 * math.cos(t), end[1] + 0.01 * math.sin(t))
            assert world_cells[j, i] == 100, (b, i, j)
    put.settle()
    shot = put.screenshot()

    def along(b: dict[str, Any], f: float) -> tuple[float, float]:
        return put.to_page(b["x0"] + f * (b["x1"] - b["x0"]), b["y0"] + f * (b["y1"] - b["y0"]))

    long_hits = [b for b in hits if math.dist((b["x0"], b["y0"]), (b["x1"], b["y1"])) > 2]
    assert long_hits
    for b in long_hits:
        assert any(is_amber(p) for p in patch(shot, along(b, 0.7))), b
    for b in misses:  # thin, dashed and grey: never amber
        assert not any(is_amber(p) for p in patch(shot, along(b, 0.7), 1)), b

    # the sensor scans at 10 Hz; the page asks the bridge for at most 10 (throttle_rate)
    start = put.js("() => [window.dronenav.scanCount(), performance.now()]")
    put.page.wait_for_timeout(2000)
    end = put.js("() => [window.dronenav.scanCount(), performance.now()]")
    rate = (end[0] - start[0]) / ((end[1] - start[1]) / 1000)
    assert 0 < rate <= 11, f"{rate:.1f} scans per second"

    # --- the map filling in: known cells only where beams went, the rest unknown and grey
    _, cells = page_map(put)
    assert (cells == -1).mean() > 0.5 and (cells >= 0).sum() > 20
    unknown = np.argwhere(cells == -1)[::37]
    greys = [
        is_grey(patch(shot, put.to_page(*cell_to_world(world, i, j)), 0)[0]) for j, i in unknown
    ]
    assert sum(greys) > 0.9 * len(greys)

    # --- frontiers: what maps.exploration.frontier_cells gives for the map shown and the
    # drone's cell, the safe distance (1) kept, as the explorer flies to them
    def frontier_sets() -> tuple[set[tuple[int, int]], set[tuple[int, int]]]:
        info, cells = page_map(put)
        grid = grid_of(info, cells)
        d = put.js("() => window.dronenav.view.drone")
        i, j = world_to_cell(grid, d["x"], d["y"])
        expected = {(int(c), int(r)) for r, c in frontier_cells(cells, (j, i), 1)}
        shown = put.js("() => window.dronenav.view.frontiers")
        return {world_to_cell(grid, p["x"], p["y"]) for p in shown}, expected

    deadline = time.monotonic() + 15
    shown, expected = frontier_sets()
    while shown != expected and time.monotonic() < deadline:  # a map and its frontiers apart
        put.page.wait_for_timeout(200)
        shown, expected = frontier_sets()
    assert shown == expected and len(shown) > 5
    put.page.uncheck("#show-beams")
    put.settle()
    shot = put.screenshot()
    d = put.js("() => window.dronenav.view.drone")
    far = [
        (i, j) for i, j in shown if math.dist(cell_to_world(world, i, j), (d["x"], d["y"])) > 1.5
    ]
    violet = [
        is_violet(patch(shot, put.to_page(*cell_to_world(world, i, j)), 0)[0]) for i, j in far
    ]
    assert far and sum(violet) > 0.9 * len(violet), violet
    assert not any(is_amber(p) for b in long_hits for p in patch(shot, along(b, 0.7)))
    put.page.uncheck("#show-frontiers")
    put.settle()
    shot = put.screenshot()
    assert not any(
        is_violet(patch(shot, put.to_page(*cell_to_world(world, i, j)), 0)[0]) for i, j in far
    )
    assert put.problems == []


def test_replanned_paths_stay_faded_and_are_counted(fly_page: FlyPage) -> None:
    put = fly_page("bug_trap.yaml", map_source="sensed")
    paths: list[Path] = []
    statuses: list[dict[str, Any]] = []
    watcher = Node("path_watcher", put.stack.graph)
    watcher.create_subscription("/uav/path", Path, paths.append)
    watcher.create_subscription(
        "/uav/planner/status", String, lambda m: statuses.append(json.loads(m.data))
    )
    put.wait_for("() => window.dronenav.state.state === 'HOVERING'", 30)
    # behind the cup, planned through the unknown: the cup is seen on the way, and the path
    # it would cross is replanned
    put.page.fill("#goal-x", "0")
    put.page.fill("#goal-y", "10")
    put.page.click("#send-goal")
    put.wait_for("() => window.dronenav.view.replans >= 1", 60)
    put.wait_for("() => window.dronenav.planner.state === 'reached'", 90)
    put.page.wait_for_timeout(300)  # the last messages through the bridge
    view = put.js(
        "() => { const v = window.dronenav.view; return {replans: v.replans, path: v.path,"
        " replaced: v.replaced}; }"
    )
    # every plan for the goal after the first replaced the path: the planner's count too
    plans = [p for p in paths if p.poses]
    assert view["replans"] == len(plans) - 1 >= 1
    flown = [s for s in statuses if s["goal"] == [0.0, 10.0, 5.0] and s["state"] == "following"]
    assert flown[-1]["plans"] - flown[0]["plans"] == view["replans"]
    assert put.page.locator("#st-replans").inner_text() == str(view["replans"])
    # the last few replaced paths are kept (newest first), as the planner sent them
    assert 1 <= len(view["replaced"]) <= 3
    newest = [(p.pose.position.x, p.pose.position.y) for p in plans[-2].poses]
    assert np.allclose([(q["x"], q["y"]) for q in view["replaced"][0]], newest)
    # drawn faded (dashed pink) where it left the current path
    put.page.uncheck("#show-beams")
    put.page.uncheck("#show-frontiers")
    put.page.uncheck("#show-search")
    put.settle()
    shot = put.screenshot()
    assert view["path"] == []  # reached: no path is flown now, the replaced ones stay
    # drawn dashed and faded, each under the newer ones and under the trail of the drone
    trail = np.array([(q["x"], q["y"]) for q in put.js("() => window.dronenav.view.trail")])

    def pinkish(rgb: np.ndarray) -> bool:
        r, g, b = (int(v) for v in rgb)
        return r > g + 35 and b > g + 15 and r > 180

    # over free or unknown cells (a replaced path may cross the obstacles that replaced it)
    info, cells = page_map(put)
    grid = grid_of(info, cells)
    inflated = put.stack.graph.latched_message("/uav/planner/inflated")
    assert isinstance(inflated, OccupancyGrid)
    shaded = np.asarray(inflated.data).reshape(cells.shape) > 0

    def on_clear_cell(x: float, y: float) -> bool:
        i, j = world_to_cell(grid, x, y)
        return bool(cells[j, i] <= 25 and not shaded[j, i])

    d = put.js("() => window.dronenav.view.drone")
    goal_and_drone = [(0.0, 10.0), (d["x"], d["y"])]
    seen: list[bool] = []  # over every replaced path: one with a sample or two says little alone
    for k, old in enumerate(view["replaced"]):
        # drawn over it: the newer replaced paths, the trail, the goal's cross and the drone
        above = [[(q["x"], q["y"]) for q in p] for p in view["replaced"][:k]]
        above += [[tuple(p) for p in trail]] + [[p] for p in goal_and_drone]
        samples = []
        for a, b in itertools.pairwise(old):
            n = max(2, int(math.dist((a["x"], a["y"]), (b["x"], b["y"])) / 0.25))
            for f in np.linspace(0, 1, n + 1)[1:-1]:
                x, y = a["x"] + f * (b["x"] - a["x"]), a["y"] + f * (b["y"] - a["y"])
                away = all(polyline_distance(line, (x, y)) > 0.6 for line in above if line)
                if away and on_clear_cell(x, y):
                    samples.append((x, y))
        seen += [any(pinkish(p) for p in patch(shot, put.to_page(x, y), 3)) for x, y in samples]
    assert len(seen) >= 5 and sum(seen) >= 0.8 * len(seen), seen
    # a new goal starts the count again
    put.page.fill("#goal-x", "-5")
    put.page.fill("#goal-y", "12")
    put.page.click("#send-goal")
    put.wait_for("() => window.dronenav.view.replaced.length === 0", 10)
    assert put.page.locator("#st-replans").inner_text() == "0"
    assert put.problems == []


def test_the_save_button_writes_the_sensed_map_as_map_saver(fly_page: FlyPage) -> None:
    put = fly_page("bug_trap.yaml", map_source="sensed")
    maps_dir = put.stack.options.page.maps_dir  # type: ignore[union-attr]
    put.wait_for(
        "() => window.dronenav.view.frontiers && window.dronenav.view.frontiers.length", 20
    )
    put.page.fill("#goal-x", "-6")
    put.page.fill("#goal-y", "-6")
    put.page.click("#send-goal")
    put.wait_for("() => window.dronenav.planner.state === 'reached'", 60)
    # paused, slam_mapping publishes no new map: the one shown is the one saved
    put.page.click("#pause")
    put.wait_for("() => window.dronenav.state.sim && window.dronenav.state.sim.paused", 10)
    put.page.wait_for_timeout(1500)
    info, cells = page_map(put)
    sensed = put.stack.graph.latched_message("/map")
    assert isinstance(sensed, OccupancyGrid)
    assert np.array_equal(np.asarray(sensed.data), cells.ravel())  # slam_mapping's map
    asked: list[str] = []

    def answer(dialog: Any) -> None:
        asked.append(dialog.default_value)
        dialog.accept("trap_sensed")

    put.page.on("dialog", answer)
    put.page.click("#save-map")
    put.wait_for("() => document.getElementById('message').textContent.startsWith('saved')", 20)
    assert asked == ["bug_trap_sensed"]
    yaml_file, pgm_file = maps_dir / "trap_sensed.yaml", maps_dir / "trap_sensed.pgm"
    assert yaml_file.is_file() and pgm_file.is_file()
    from PIL import Image

    pixels = np.asarray(Image.open(pgm_file))
    # exactly what `dronenav map save` (save_map, trinary) writes for this map
    assert np.array_equal(pixels, map_image(grid_of(info, cells), "trinary"))
    unknown = int((pixels == 205).sum())
    assert unknown > 0 and set(np.unique(pixels).tolist()) <= {0, 205, 254}
    assert unknown == int(((cells < 0) | ((cells > 25) & (cells < 65))).sum())
    saved = load_map(yaml_file)
    saved_cells = np.asarray(saved.data).reshape(cells.shape)
    assert np.array_equal(saved_cells == -1, pixels[::-1] == 205)
    # the world file knows every cell; the saved map is the sensed one, not the world
    assert (np.asarray(load_map("bug_trap").data) >= 0).all()
    # listed in the maps folder, ready to fly
    assert any(m["id"] == "maps/trap_sensed.yaml" for m in put.js("() => window.dronenav.maps"))
    assert put.problems == []


def test_a_bug_navigators_mode_and_its_hit_and_leave_points(fly_page: FlyPage) -> None:
    put = fly_page("bug_trap.yaml", navigator="bug1", speed=10.0)
    put.wait_for("() => window.dronenav.state.state === 'HOVERING'", 30)
    put.page.fill("#goal-x", "0")
    put.page.fill("#goal-y", "10")
    put.page.click("#send-goal")
    text = "() => document.getElementById('st-planner').textContent"
    put.wait_for(f"() => ({text})().startsWith('bug1: motion-to-goal')", 20)
    # no planner runs: its settings are shown disabled, saying why
    for field in ("planner", "safe-distance", "apply-planning"):
        assert put.page.locator(f"#{field}").is_disabled(), field
    assert put.page.locator("#apply-planning").get_attribute("title") == (
        "bug1 flies in place of the planner"
    )
    put.wait_for(f"() => ({text})().startsWith('bug1: boundary-following')", 40)
    put.wait_for("() => window.dronenav.view.bug.hits.length >= 1", 10)
    # Bug 1 leaves the cup's boundary once it has gone round it, at the point nearest the goal
    put.wait_for("() => window.dronenav.view.bug.leaves.length >= 1", 100)
    shown = put.page.locator("#st-planner").inner_text()
    assert shown.startswith("bug1: ") and "hit points 1, leave points 1" in shown
    hit = put.js("() => window.dronenav.view.bug.hits[0]")
    leave = put.js("() => window.dronenav.view.bug.leaves[0]")
    # the cup's mouth faces away from the goal: the hit point is on its floor, below the goal
    assert hit["y"] < 10 and leave["y"] > hit["y"]
    put.page.uncheck("#show-beams")
    put.settle()
    shot = put.screenshot()
    drone = put.js("() => window.dronenav.view.drone")

    def red(rgb: np.ndarray) -> bool:
        r, g, b = (int(v) for v in rgb)
        return r > 180 and g < 80 and b < 80

    def green(rgb: np.ndarray) -> bool:
        r, g, b = (int(v) for v in rgb)
        return g > 120 and r < 80 and b < 100

    for point, colour in ((hit, red), (leave, green)):
        if math.dist((point["x"], point["y"]), (drone["x"], drone["y"])) > 1.5:
            assert any(colour(p) for p in patch(shot, put.to_page(point["x"], point["y"]), 2))
    assert put.problems == []
