"""The page tells the truth about what runs, in a real Chromium against a real `dronenav fly`:
the map flown after a switch and a reload, the planner's state from the click on, the path
drawn from the drone and withdrawn once flown, a goal the drone stops short of, an empty field."""

from __future__ import annotations

import json
import math
import urllib.request
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from dronenav.msgs import LoadMap, LoadMapRequest, String
from dronenav.planning import DEFAULT_PLANNER
from tests.web.conftest import TEST_SPEED, VIEWPORT, PageUnderTest

pytestmark = [pytest.mark.browser, pytest.mark.slow]

FlyPage = Callable[..., PageUnderTest]


def config_json(put: PageUnderTest) -> dict[str, object]:
    with urllib.request.urlopen(put.stack.url.split("?")[0] + "config.json", timeout=10) as r:
        doc: dict[str, object] = json.load(r)
    return doc


def message(put: PageUnderTest) -> str:
    return str(put.page.locator("#message").inner_text())


def test_after_switching_maps_and_reloading_everything_names_the_map_flown(
    fly_page: FlyPage,
) -> None:
    put = fly_page("medium0.yaml")
    put.page.select_option("#map-select", "small0.yaml")
    put.wait_for("() => document.getElementById('message').textContent.includes('loaded')", 20)
    graph = put.stack.graph
    assert graph.get_param("/map_server/map_file") == "small0.yaml"
    assert config_json(put)["map_file"] == "small0.yaml"
    put.page.reload()
    put.wait_for("() => window.dronenav && window.dronenav.ros.connected")
    put.wait_for("() => window.dronenav.view.map !== null")
    assert put.page.locator("#map-select").input_value() == "small0.yaml"
    # a change made elsewhere (the ROS way, from a terminal) moves the list too
    graph.call_service("/change_map", LoadMap, LoadMapRequest(map_url="gap.yaml"))
    put.wait_for("() => document.getElementById('map-select').value === 'gap.yaml'", 20)
    assert put.problems == []


def test_an_empty_safe_distance_is_refused_with_a_word(fly_page: FlyPage) -> None:
    put = fly_page("gap.yaml")
    graph = put.stack.graph
    put.page.fill("#safe-distance", "")
    put.page.click("#apply-planning")
    put.wait_for("() => document.getElementById('message').classList.contains('error')", 10)
    assert message(put).startswith("safe distance is empty: give a whole number of cells")
    assert graph.get_param("/path_planner/safe_distance") == 1  # nothing was applied


def test_a_refused_reconfigure_leaves_the_value_in_use_on_the_server_and_the_page(
    fly_page: FlyPage,
) -> None:
    put = fly_page("gap.yaml")
    graph = put.stack.graph
    put.js("() => window.dronenav.settings")  # the page has read the parameters
    # what `dronenav param set /path_planner/planner teleport` does, then a reconfigure
    put.js(
        "() => window.dronenav.ros.callService('/rosapi/set_param', "
        "{name: '/path_planner/planner', value: JSON.stringify('teleport')})"
    )
    put.js("() => window.dronenav.ros.callService('/path_planner/reconfigure', {})")
    assert graph.get_param("/path_planner/planner") == DEFAULT_PLANNER
    put.page.fill("#safe-distance", "-1")
    put.page.click("#apply-planning")
    put.wait_for("() => document.getElementById('message').classList.contains('error')", 10)
    assert graph.get_param("/path_planner/safe_distance") == 1
    # what is applied is what /config.json says, for the next page to open
    put.page.fill("#safe-distance", "2")
    put.page.click("#apply-planning")
    put.wait_for("() => document.getElementById('message').textContent.startsWith('planner:')", 10)
    config = config_json(put)
    assert (config["safe_distance"], config["planner"]) == (2, DEFAULT_PLANNER)


def test_the_goal_and_the_planner_state_show_at_once_and_the_path_runs_from_the_drone(
    fly_page: FlyPage,
) -> None:
    put = fly_page("medium0.yaml")
    put.wait_for("() => window.dronenav.view.drone !== null")
    put.js(
        "() => { window.seen = []; new MutationObserver(() => window.seen.push("
        "document.getElementById('st-planner').textContent)).observe("
        "document.getElementById('st-planner'), {childList: true, characterData: true, "
        "subtree: true}); }"
    )
    target = (-3.5, 0.5)
    put.page.mouse.click(*put.to_page(*target))
    # in the same task as the click: no waiting for the bridge or the planner
    now = put.js("() => [window.dronenav.view.goal, window.dronenav.planner.state]")
    assert now[0] is not None and (now[0]["x"], now[0]["y"]) == pytest.approx(target)
    # the page's own "planning..." or the planner's; a compiled planner may even be following
    # already (its answer came between the click and this call): the observer's record below
    # shows that "planning..." was drawn first
    assert now[1] in ("planning", "following"), now
    if now[1] == "planning":
        assert message(put).endswith("planning...")
    put.wait_for("() => window.dronenav.view.path.length >= 2", 30)
    start = put.js("() => window.dronenav.view.path[0]")
    # the path starts where the drone stood (0, 0), not at its cell's centre (0.5, 0.5)
    assert math.hypot(start["x"], start["y"]) < 0.1
    put.wait_for("() => window.dronenav.planner.state === 'reached'", 60)
    seen = put.js("() => window.seen")
    assert "planning..." in seen and any(s.startswith("following waypoint 1 of ") for s in seen)
    # flown: the old path is no longer drawn, and the message says the goal was reached
    put.wait_for("() => window.dronenav.view.path.length === 0", 10)
    assert message(put) == "goal (-3.5, 0.5, 5) reached"
    assert put.problems == []


def test_a_goal_within_the_safe_distance_says_where_the_drone_stopped(
    fly_page: FlyPage,
) -> None:
    put = fly_page("gap.yaml")
    put.wait_for("() => window.dronenav.view.drone !== null")
    put.page.fill("#goal-x", "-5")
    put.page.fill("#goal-y", "5")  # just above the long wall, inside the safe distance
    put.page.click("#send-goal")
    put.wait_for("() => window.dronenav.planner.state === 'reached'", 60)
    latched = put.stack.graph.latched_message("/uav/planner/status")
    assert isinstance(latched, String)
    status = json.loads(latched.data)
    assert status["stop"] == [-4.5, 5.5, 5]
    assert message(put) == (
        "goal (-5, 5, 5) reached: stopped at (-4.50, 5.50, 5), 0.71 m from the goal (-5, 5, 5): "
        "the goal is within the safe distance (1 cell) of an obstacle, so the path ends at the "
        "centre of its cell"
    )
    assert put.problems == []


def test_the_labs_two_terminal_flow_with_the_page(chromium: Any, tmp_path: Path) -> None:
    # terminal 1: dronenav launch fly.launch map_file:=gap.yaml --page (as run_plan builds it)
    from dronenav.cli import build_parser, main
    from dronenav.cli.run import page_options, run_options
    from dronenav.launch import load_launch
    from dronenav.stack import Stack

    words = ["launch", "fly.launch", "map_file:=gap.yaml", "--page", "--port", "0"]
    args = build_parser("launch").parse_args(
        [*words, "--http-port", "0", "--maps-dir", str(tmp_path), "--speed", str(TEST_SPEED)]
    )
    plan = load_launch("fly.launch", {"map_file": "gap.yaml"})
    with Stack(plan, run_options(args, page_options(plan, args)).stack_options()) as stack:
        stack.start()
        context = chromium.new_context(viewport=VIEWPORT)
        try:
            page = context.new_page()
            put = PageUnderTest(page, stack)
            page.on("pageerror", lambda e: put.problems.append(f"page error: {e}"))
            page.goto(stack.url)
            put.wait_for("() => window.dronenav && window.dronenav.ros.connected")
            put.wait_for("() => window.dronenav.view.drone !== null")
            assert page.locator("#map-select").input_value() == "gap.yaml"
            put.js(
                "() => { window.seen = []; new MutationObserver(() => window.seen.push("
                "document.getElementById('st-planner').textContent)).observe("
                "document.getElementById('st-planner'), {childList: true, characterData: true,"
                " subtree: true}); }"
            )
            # terminal 2: rostopic pub, the lab's way
            port = str(stack.bridge.port) if stack.bridge is not None else ""
            goal = ["/uav/input/goal", "geometry_msgs/Vector3", "{x: 0, y: 7, z: 5}"]
            assert main(["topic", "pub", "-1", *goal, "--port", port]) == 0
            put.wait_for("() => window.dronenav.view.goal !== null", 20)
            assert put.js("() => window.dronenav.view.goal") == {"x": 0, "y": 7, "z": 5}
            put.wait_for("() => window.dronenav.planner.state === 'reached'", 60)
            assert message(put) == "goal (0, 7, 5) reached"
            # a goal from elsewhere is seen planning too: the planner says so before it plans
            seen = put.js("() => window.seen")
            assert seen[:2] == [f"planning with {DEFAULT_PLANNER}", "following waypoint 1 of 1"], (
                seen
            )
            # and the sim_control node is there for the page's Pause
            page.click("#pause")
            put.wait_for("() => window.dronenav.state.sim && window.dronenav.state.sim.paused", 10)
            assert put.problems == []
        finally:
            context.close()


def test_a_goal_on_an_obstacle_is_said_once_in_metres_and_map_cells(fly_page: FlyPage) -> None:
    from dronenav.maps import cell_to_world, load_map, load_map_array

    put = fly_page("medium0.yaml")
    cells = load_map_array("medium0").cells
    j, i = (int(v) for v in np.argwhere(cells == 100)[0])
    x, y = cell_to_world(load_map("medium0"), i, j)
    put.page.fill("#goal-x", f"{x:g}")
    put.page.fill("#goal-y", f"{y:g}")
    put.page.click("#send-goal")
    put.wait_for("() => window.dronenav.planner.state === 'failed'", 30)
    assert message(put) == (
        f"no plan to the goal ({x:g}, {y:g}, 5): the goal lies in map cell (x={i}, y={j}), "
        "which is occupied (100): no path can end there"
    )
    assert put.page.locator("#message").get_attribute("class") == "message error"


def test_a_page_opened_during_a_flight_knows_its_goal(fly_page: FlyPage, chromium: Any) -> None:
    # the goal came from a terminal before this page opened: /uav/input/goal is not latched,
    # the planner's latched status names it
    from dronenav.cli import main

    first = fly_page("medium0.yaml", speed=0.5)
    first.wait_for("() => window.dronenav.state.state === 'HOVERING'", 30)
    port = str(first.stack.bridge.port) if first.stack.bridge is not None else ""
    goal = ["/uav/input/goal", "geometry_msgs/Vector3", "{x: 8, y: -1, z: 5}"]
    assert main(["topic", "pub", "-1", *goal, "--port", port]) == 0
    first.wait_for("() => window.dronenav.planner.state === 'following'", 30)
    context = chromium.new_context(viewport=VIEWPORT)
    try:
        page = context.new_page()
        late = PageUnderTest(page, first.stack)
        page.on("pageerror", lambda e: late.problems.append(f"page error: {e}"))
        page.goto(first.stack.url)
        late.wait_for("() => window.dronenav && window.dronenav.ros.connected")
        late.wait_for("() => window.dronenav.view.goal !== null", 20)
        assert late.js("() => window.dronenav.view.goal") == {"x": 8, "y": -1, "z": 5}
        late.wait_for("() => window.dronenav.state.pos !== null", 20)
        shown = page.locator("#st-goal").inner_text()
        assert shown.endswith(" m") and float(shown[:-2]) > 0, shown
        assert late.problems == []
    finally:
        context.close()
