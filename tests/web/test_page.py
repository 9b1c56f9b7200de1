"""The page in a real Chromium against a real `dronenav fly`: drawing, goals, controls, panels."""

from __future__ import annotations

import json
import math
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest

from dronenav.graph import Node
from dronenav.maps import cell_to_world, load_map, load_map_array, make_grid, save_map
from dronenav.msgs import OccupancyGrid, Vector3
from tests.web.conftest import PageUnderTest

pytestmark = [pytest.mark.browser, pytest.mark.slow]

FlyPage = Callable[..., PageUnderTest]


def is_blue(rgb: np.ndarray) -> bool:
    r, g, b = (int(v) for v in rgb)
    return b > 150 and b > r + 80 and b > g + 50


def is_green(rgb: np.ndarray) -> bool:
    r, g, b = (int(v) for v in rgb)
    return g > 120 and g > r + 60 and g > b + 60


def pixel(shot: np.ndarray, xy: tuple[float, float]) -> np.ndarray:
    return shot[round(xy[1]), round(xy[0])]


def test_page_draws_the_map_and_the_drone_with_no_console_error(fly_page: FlyPage) -> None:
    put = fly_page("medium0.yaml")
    put.wait_for("() => window.dronenav.view.drone !== null")
    put.settle()
    shot = put.screenshot()
    grid = load_map("medium0")
    cells = load_map_array("medium0").cells
    obstacles = np.argwhere(cells == 100)
    free = np.argwhere(cells == 0)
    assert len(obstacles) > 20
    # Every obstacle cell's centre is blue on screen, free cells far from obstacles are not.
    blue = [is_blue(pixel(shot, put.to_page(*cell_to_world(grid, i, j)))) for j, i in obstacles]
    assert all(blue), f"{blue.count(False)} obstacle cells not drawn blue"
    not_blue = [
        not is_blue(pixel(shot, put.to_page(*cell_to_world(grid, i, j))))
        for j, i in free
        if cells[max(0, j - 2) : j + 3, max(0, i - 2) : i + 3].max() < 100
    ]
    assert not_blue and all(not_blue)
    # Inflated cells are shaded: darker than free cells, and not obstacle blue.
    put.wait_for("() => window.dronenav.view.layers.inflated !== null")
    put.settle()
    shot = put.screenshot()
    inflated = put.stack.graph.latched_message("/uav/planner/inflated")
    assert isinstance(inflated, OccupancyGrid)
    values = np.asarray(inflated.data).reshape(cells.shape)
    ring = np.argwhere((values > 0) & (values < 100))
    assert len(ring) > 20
    for j, i in ring:
        rgb = pixel(shot, put.to_page(*cell_to_world(grid, i, j)))
        assert int(rgb.sum()) < 3 * 235 and not is_blue(rgb), (i, j, rgb)
    # The drone is green where /uav/sensors/gps puts it.
    drone = put.js("() => window.dronenav.view.drone")
    dx, dy = put.to_page(drone["x"], drone["y"])
    patch = shot[int(dy) - 4 : int(dy) + 5, int(dx) - 4 : int(dx) + 5].reshape(-1, 3)
    assert sum(is_green(p) for p in patch) > 40
    # /uav/sensors/gps comes at 100 Hz; the page asks the bridge for at most 20 (throttle_rate)
    start = put.js("() => [window.dronenav.gpsCount(), performance.now()]")
    put.page.wait_for_timeout(2000)
    end = put.js("() => [window.dronenav.gpsCount(), performance.now()]")
    rate = (end[0] - start[0]) / ((end[1] - start[1]) / 1000)
    assert 0 < rate <= 22, f"{rate:.1f} position updates per second"
    # the status line says where it is
    assert put.page.locator("#st-state").inner_text() in ("HOVERING", "VERIFYING", "MOVING")
    assert put.page.locator("#st-pos").inner_text().endswith(" m")
    assert put.problems == []


def test_a_click_sends_a_goal_and_the_drone_is_seen_arriving(fly_page: FlyPage) -> None:
    put = fly_page("medium0.yaml")
    goals: list[Vector3] = []
    Node("goal_watcher", put.stack.graph).create_subscription(
        "/uav/input/goal", Vector3, goals.append
    )
    put.page.fill("#altitude", "4")
    target = (-3.5, 0.5)  # free on medium0, inside the box open at the bottom
    put.page.mouse.click(*put.to_page(*target))
    put.wait_for("() => window.dronenav.view.goal !== null", 10)
    # the page hears the goal back through the bridge; the watcher may be served just after
    deadline = time.monotonic() + 10
    while not goals and time.monotonic() < deadline:
        time.sleep(0.05)
    assert len(goals) == 1
    assert (goals[0].x, goals[0].y, goals[0].z) == pytest.approx((*target, 4.0), abs=0.06)
    # the planner answers with a path ending at the goal and the search it ran
    put.wait_for("() => window.dronenav.view.path.length >= 2", 20)
    end = put.js("() => window.dronenav.view.path.at(-1)")
    assert math.hypot(end["x"] - target[0], end["y"] - target[1]) < 0.75
    put.wait_for("() => window.dronenav.view.search && window.dronenav.view.search.done", 20)
    put.wait_for(
        "([x, y]) => { const s = window.dronenav.state; return s.state === 'HOVERING' && s.pos"
        " && Math.hypot(s.pos.x - x, s.pos.y - y) < 0.5 && Math.abs(s.pos.z - 4) < 0.5; }",
        60,
        list(target),
    )
    put.settle()
    shot = put.screenshot()
    # the drone is drawn where it arrived
    drone = put.js("() => window.dronenav.view.drone")
    dx, dy = put.to_page(drone["x"], drone["y"])
    around = shot[int(dy) - 3 : int(dy) + 4, int(dx) - 3 : int(dx) + 4].reshape(-1, 3)
    assert sum(is_green(p) for p in around) > 20
    assert float(put.page.locator("#st-goal").inner_text().split()[0]) < 0.6
    assert put.problems == []


def test_search_colours_near_and_far(fly_page: FlyPage) -> None:
    # the lab's A* flood, every expanded cell coloured (jps, the default, expands jump points)
    put = fly_page("medium0.yaml", planner="astar")
    put.page.mouse.click(*put.to_page(8.5, 3.5))  # behind the T's stem: the search spreads
    put.wait_for("() => window.dronenav.view.search && window.dronenav.view.search.done", 30)
    put.js(
        "() => { window.dronenav.view.showInflated = false; window.dronenav.view.dirty = true; }"
    )
    put.settle()
    search = put.js(
        "() => { const s = window.dronenav.view.search; const m = window.dronenav.view.map;"
        " return {expanded: s.expanded, frontier: s.frontier, width: m.width}; }"
    )
    grid = load_map("medium0")
    shot = put.screenshot()
    w = search["width"]
    expanded = search["expanded"]
    assert len(expanded) > 10
    goal = (8.5, 3.5)

    def colour(index: int) -> tuple[int, int, int]:
        # off the cell's centre: the path and the waypoints are drawn through centres
        x, y = cell_to_world(grid, index % w + 0.3, index // w + 0.3)
        r, g, b = (int(v) for v in pixel(shot, put.to_page(x, y)))
        return r, g, b

    def distance(index: int) -> float:
        x, y = cell_to_world(grid, index % w, index // w)
        return math.hypot(x - goal[0], y - goal[1])

    ranked = sorted(expanded, key=distance)
    tenth = max(3, len(ranked) // 10)
    near = [colour(i) for i in ranked[:tenth]]
    far = [colour(i) for i in ranked[-tenth:]]
    assert sum(g > r for r, g, _ in near) > 0.8 * len(near), f"near the goal not green: {near}"
    assert sum(r > g for r, g, _ in far) > 0.8 * len(far), f"far from the goal not red: {far}"
    if search["frontier"]:
        blue = [colour(f) for f in search["frontier"]]
        assert sum(b > r and b > g for r, g, b in blue) > 0.8 * len(blue), blue


def inflated_count(put: PageUnderTest) -> int:
    msg = put.stack.graph.latched_message("/uav/planner/inflated")
    assert isinstance(msg, OccupancyGrid)
    data = np.asarray(msg.data)
    return int(((data > 0) & (data < 100)).sum())


def test_safe_distance_and_planner_change_from_the_page(fly_page: FlyPage) -> None:
    put = fly_page("gap.yaml")
    put.wait_for("() => window.dronenav.view.layers.inflated !== null")
    before = inflated_count(put)
    put.page.fill("#safe-distance", "2")
    put.page.select_option("#planner", "dijkstra")
    put.page.click("#apply-planning")
    put.wait_for("() => document.getElementById('message').textContent.startsWith('planner')", 20)
    assert "refused" not in put.page.locator("#message").inner_text()
    graph = put.stack.graph
    assert graph.get_param("/path_planner/safe_distance") == 2
    assert graph.get_param("/path_planner/planner") == "dijkstra"
    assert inflated_count(put) > before
    # a bad value is refused by the planner and the page says so
    put.page.fill("#safe-distance", "-1")
    put.page.click("#apply-planning")
    put.wait_for("() => document.getElementById('message').classList.contains('error')", 20)
    assert put.problems == []


def test_pause_resume_and_speed(fly_page: FlyPage) -> None:
    put = fly_page("small0.yaml")
    clock = put.stack.graph.clock
    put.wait_for(
        "() => window.dronenav.state.sim !== null && window.dronenav.state.sim !== undefined"
    )
    put.page.click("#pause")
    put.wait_for("() => window.dronenav.state.sim && window.dronenav.state.sim.paused", 10)
    assert clock.paused
    assert put.page.locator("#pause").inner_text() == "Resume"
    assert "paused" in put.page.locator("#st-sim").inner_text()
    put.page.click("#pause")
    put.wait_for("() => !window.dronenav.state.sim.paused", 10)
    assert not clock.paused
    put.page.select_option("#speed", "2")
    put.wait_for("() => window.dronenav.state.sim.speed === 2", 10)
    assert clock.speed == 2.0


def test_a_turned_map_is_drawn_turned(fly_page: FlyPage, tmp_path: Path) -> None:
    # medium0 turned by 30 degrees about its centre, which stays at world (0, 0)
    cells = load_map_array("medium0").cells
    yaw = math.radians(30)
    half_w, half_h = cells.shape[1] / 2, cells.shape[0] / 2
    origin = (
        -(math.cos(yaw) * half_w - math.sin(yaw) * half_h),
        -(math.sin(yaw) * half_w + math.cos(yaw) * half_h),
        yaw,
    )
    yaml_path, _ = save_map(make_grid(cells, 1.0, origin), tmp_path / "turned")
    put = fly_page(str(yaml_path))
    put.wait_for("() => window.dronenav.view.drone !== null")
    put.settle()
    shot = put.screenshot()
    grid = load_map(yaml_path)
    obstacles = np.argwhere(cells == 100)
    blue = [is_blue(pixel(shot, put.to_page(*cell_to_world(grid, i, j)))) for j, i in obstacles]
    assert all(blue), f"{blue.count(False)} of {len(blue)} obstacle cells not drawn blue"
    free = [
        (j, i)
        for j, i in np.argwhere(cells == 0)
        if cells[max(0, j - 2) : j + 3, max(0, i - 2) : i + 3].max() < 100
    ]
    assert free
    assert not any(is_blue(pixel(shot, put.to_page(*cell_to_world(grid, i, j)))) for j, i in free)
    assert put.problems == []


def test_choosing_a_map_loads_it(fly_page: FlyPage) -> None:
    put = fly_page("medium0.yaml")
    assert put.page.locator("#map-select").input_value() == "medium0.yaml"
    put.page.select_option("#map-select", "gap.yaml")
    gap = load_map_array("gap")
    put.wait_for(
        "([w, h]) => window.dronenav.view.map.width === w && window.dronenav.view.map.height === h",
        20,
        [gap.width, gap.height],
    )
    # the new /map may reach the page before the service's answer does
    put.wait_for("() => document.getElementById('message').textContent.includes('loaded')", 20)
    msg = put.stack.graph.latched_message("/map")
    assert isinstance(msg, OccupancyGrid)
    assert np.array_equal(np.asarray(msg.data), gap.cells.ravel())


def test_graph_view_and_log_panel(fly_page: FlyPage) -> None:
    put = fly_page("medium0.yaml")
    put.page.click("#tabs button[data-tab=graph]")
    put.wait_for("() => document.querySelectorAll('#graph g.node').length >= 5", 20)
    nodes = put.js(
        "() => [...document.querySelectorAll('#graph g.node text')].map(t => t.textContent)"
    )
    topics = put.js(
        "() => [...document.querySelectorAll('#graph g.topic text')].map(t => t.textContent)"
    )
    for name in (
        "/map_server",
        "/path_planner",
        "/state_safety",
        "/position_controller",
        "/quadrotor_sim",
    ):
        assert name in nodes
    for topic in ("/map", "/uav/path", "/uav/sensors/gps", "/uav/input/goal"):
        assert topic in topics
    assert "/rosout" not in topics  # hidden by default, as rqt_graph hides it
    # an edge runs publisher -> topic -> subscriber
    edges = put.js(
        "() => [...document.querySelectorAll('#graph .edge')].map(e => [e.dataset.from, e.dataset.to])"
    )
    assert ["n:/map_server", "t:/map"] in edges
    assert ["t:/map", "n:/path_planner"] in edges
    put.page.click("#graph g[data-id='n:/path_planner']")
    assert "/uav/path" in put.page.locator("#node-details").inner_text()
    # /rosout is not latched: the log shows what happens once the page is open
    put.page.click("#tabs button[data-tab=fly]")
    put.page.select_option("#map-select", "gap.yaml")
    put.page.click("#tabs button[data-tab=log]")
    gap = load_map_array("gap")
    put.wait_for("() => document.querySelectorAll('#log-table tbody tr').length > 0", 20)
    put.wait_for("() => document.getElementById('log-table').innerText.includes('Read a')", 20)
    text = put.page.locator("#log-table").inner_text()
    assert "/map_server" in text and f"Read a {gap.width} X {gap.height} map" in text
    assert put.problems == []


def test_the_editor_saves_a_map_that_then_loads(fly_page: FlyPage) -> None:
    put = fly_page("small0.yaml")
    page = put.page
    page.click("#tabs button[data-tab=editor]")
    page.fill("#ed-width", "12")
    page.fill("#ed-height", "10")
    page.fill("#ed-res", "0.5")
    page.click("#ed-new")
    ed = put.js("() => { const e = window.dronenav.editor; return [e.left, e.top, e.scale]; }")
    ox, oy = put.canvas_origin("ed-canvas")
    # Set origin: a click near the corner between cells (1, 2) and (2, 3) puts world (0, 0) there
    page.click("#ed-tools button[data-tool=origin]")
    page.mouse.click(ox + ed[0] + 2 * ed[2] + 1, oy + ed[1] + (10 - 3) * ed[2] - 1)
    assert page.input_value("#ed-ox") == "-1"
    assert page.input_value("#ed-oy") == "-1.5"
    page.click("#ed-tools button[data-tool=rect]")

    def cell_px(i: int, j: int) -> tuple[float, float]:
        ed = put.js(
            "() => { const e = window.dronenav.editor; return [e.left, e.top, e.scale, e.height]; }"
        )
        left, top, scale, height = ed
        ox, oy = put.canvas_origin("ed-canvas")
        return ox + left + (i + 0.5) * scale, oy + top + (height - j - 0.5) * scale

    page.mouse.move(*cell_px(2, 3))
    page.mouse.down()
    page.mouse.move(*cell_px(5, 4), steps=4)
    page.mouse.up()
    page.click("#ed-tools button[data-tool=line]")
    page.mouse.move(*cell_px(8, 1))
    page.mouse.down()
    page.mouse.move(*cell_px(8, 8), steps=4)
    page.mouse.up()
    page.click("#ed-tools button[data-tool=unknown]")
    page.mouse.click(*cell_px(11, 9))
    page.fill("#ed-name", "editor_test")
    page.click("#ed-save")
    put.wait_for("() => document.getElementById('ed-message').textContent.startsWith('saved')", 10)
    maps_dir = put.stack.options.page.maps_dir
    saved = load_map_array(maps_dir / "editor_test.yaml")
    expected = np.zeros((10, 12), dtype=np.int8)
    expected[3:5, 2:6] = 100
    expected[1:9, 8] = 100
    expected[9, 11] = -1
    assert np.array_equal(saved.cells, expected)
    assert saved.metadata.resolution == 0.5
    assert saved.metadata.origin == (-1.0, -1.5, 0.0)

    # Saving again asks before overwriting: decline keeps the file, accept replaces it.
    page.click("#ed-tools button[data-tool=paint]")
    page.mouse.click(*cell_px(0, 0))
    answers = iter([False, True])
    page.on("dialog", lambda d: d.accept() if next(answers) else d.dismiss())
    page.click("#ed-save")
    put.wait_for(
        "() => document.getElementById('ed-message').textContent.startsWith('not saved')", 10
    )
    assert load_map_array(maps_dir / "editor_test.yaml").cells[0, 0] == 0
    page.click("#ed-save")
    put.wait_for("() => document.getElementById('ed-message').textContent.startsWith('saved')", 10)
    assert load_map_array(maps_dir / "editor_test.yaml").cells[0, 0] == 100

    # Fly it: the stack loads it and the fly view draws it.
    page.click("#ed-fly")
    put.wait_for(
        "() => window.dronenav.view.map.width === 12 && window.dronenav.view.map.height === 10", 20
    )
    msg = put.stack.graph.latched_message("/map")
    assert isinstance(msg, OccupancyGrid)
    assert (msg.info.width, msg.info.height) == (12, 10)
    put.settle()
    shot = put.screenshot()
    grid = load_map(maps_dir / "editor_test.yaml")
    assert is_blue(pixel(shot, put.to_page(*cell_to_world(grid, 3, 3))))
    assert is_blue(pixel(shot, put.to_page(*cell_to_world(grid, 8, 6))))
    assert not is_blue(pixel(shot, put.to_page(*cell_to_world(grid, 5, 7))))
    r, g, b = (int(v) for v in pixel(shot, put.to_page(*cell_to_world(grid, 11, 9))))
    assert 150 < r < 210 and abs(r - g) < 8 and abs(r - b) < 8, "unknown cells are grey"
    maps = json.loads(put.js("() => JSON.stringify(window.dronenav.maps)"))
    assert any(m["path"] == "editor_test.yaml" for m in maps)
    # Reloaded, the page names the map flown, as map_server's ~map_file does
    flown = str((maps_dir / "editor_test.yaml").resolve())
    assert put.stack.graph.get_param("/map_server/map_file") == flown
    page.reload()
    put.wait_for("() => window.dronenav && window.dronenav.ros.connected")
    assert page.locator("#map-select").input_value() == flown
    # Chromium reports each 409 answer as a failed resource load; that one is expected
    unexpected = [p for p in put.problems if "status of 409 (Conflict)" not in p]
    assert unexpected == []


def test_the_editor_opens_map_files_and_the_current_map(fly_page: FlyPage) -> None:
    put = fly_page("gap.yaml")
    page = put.page
    page.click("#tabs button[data-tab=editor]")
    gap = load_map_array("gap")
    page.select_option("#ed-open", "packaged/bug_trap.yaml")
    put.wait_for("() => document.getElementById('ed-message').textContent.startsWith('editing')")
    trap = load_map_array("bug_trap")
    cells = put.js("() => Array.from(window.dronenav.editor.cells)")
    assert np.array_equal(np.array(cells, dtype=np.int8), trap.cells.ravel())
    assert page.input_value("#ed-name") == "bug_trap"
    page.click("#ed-from-current")
    put.wait_for("() => window.dronenav.editor.width === 20")
    state = put.js(
        "() => { const e = window.dronenav.editor; return [e.width, e.height, e.ox, e.oy,"
        " Array.from(e.cells)]; }"
    )
    assert state[:4] == [gap.width, gap.height, -10, -10]
    assert np.array_equal(np.array(state[4], dtype=np.int8), gap.cells.ravel())
    assert put.problems == []


def test_a_goal_in_an_obstacle_is_refused_and_the_status_line_says_why(fly_page: FlyPage) -> None:
    put = fly_page("medium0.yaml")
    grid = load_map("medium0")
    cells = load_map_array("medium0").cells
    j, i = (int(v) for v in np.argwhere(cells == 100)[0])
    put.page.mouse.click(*put.to_page(*cell_to_world(grid, i, j)))
    put.wait_for("() => document.getElementById('st-log').textContent.startsWith('[ERROR]')", 20)
    line = put.page.locator("#st-log").inner_text()
    assert "/path_planner" in line and "cannot reach" in line
    assert put.problems == []


def test_a_goal_off_the_map_is_refused_on_the_message_line_in_full(fly_page: FlyPage) -> None:
    put = fly_page("medium0.yaml")
    put.page.fill("#goal-x", "100")
    put.page.fill("#goal-y", "0")
    put.page.click("#send-goal")
    put.wait_for("() => document.getElementById('message').textContent.startsWith('no plan')", 20)
    message = put.page.locator("#message")
    text = message.inner_text()
    assert text.startswith("no plan to the goal (100, 0, 5): the goal is off the map")
    assert "map spans x -10..10 m, y -10..10 m" in text  # the whole reason, not cut
    assert "error" in (message.get_attribute("class") or "")
    assert (
        put.page.locator("#st-log").get_attribute("title")
        == put.page.locator("#st-log").inner_text()
    )
    assert put.problems == []


def test_the_page_reconnects_when_the_bridge_comes_back(fly_page: FlyPage) -> None:
    from dronenav.web.bridge import RosbridgeServer

    put = fly_page("small0.yaml")
    stack = put.stack
    port = stack.bridge.port
    stack.bridge.stop()
    put.wait_for("() => !window.dronenav.ros.connected", 20)
    assert put.page.locator("#connection").inner_text() == "disconnected"
    stack.bridge = RosbridgeServer(stack.graph, "127.0.0.1", port)
    stack.bridge.start()
    put.wait_for("() => window.dronenav.ros.connected", 20)
    # the subscriptions are made again: a goal sent now is flown and seen
    put.page.mouse.click(*put.to_page(-3.5, -2.5))
    put.wait_for(
        "() => { const s = window.dronenav.state; return s.state === 'HOVERING' && s.pos"
        " && Math.hypot(s.pos.x + 3.5, s.pos.y + 2.5) < 0.5; }",
        60,
    )
    # while the bridge was away Chromium logged the refused connections; nothing else
    unexpected = [p for p in put.problems if "WebSocket connection to" not in p]
    assert unexpected == []


def test_a_typed_goal_is_flown_and_the_cage_can_be_switched(fly_page: FlyPage) -> None:
    put = fly_page("small0.yaml")
    page = put.page
    goals: list[Vector3] = []
    Node("goal_watcher", put.stack.graph).create_subscription(
        "/uav/input/goal", Vector3, goals.append
    )
    page.fill("#goal-x", "-3.25")
    page.fill("#goal-y", "-2.5")
    page.fill("#altitude", "3")
    page.click("#send-goal")
    put.wait_for(
        "() => { const s = window.dronenav.state; return s.state === 'HOVERING' && s.pos"
        " && Math.hypot(s.pos.x + 3.25, s.pos.y + 2.5) < 0.5 && Math.abs(s.pos.z - 3) < 0.5; }",
        60,
    )
    assert [(g.x, g.y, g.z) for g in goals] == [(-3.25, -2.5, 3.0)]
    page.fill("#goal-x", "")
    page.click("#send-goal")
    assert page.locator("#message").get_attribute("class") == "message error"
    assert len(goals) == 1
    page.uncheck("#cage-on")
    put.wait_for("() => document.getElementById('message').textContent === 'virtual cage off'", 10)
    assert put.js("() => window.dronenav.view.cageOn") is False
    page.check("#cage-on")
    put.wait_for("() => document.getElementById('message').textContent === 'virtual cage on'", 10)
    assert put.problems == []
