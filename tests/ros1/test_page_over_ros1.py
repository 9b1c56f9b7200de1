"""The browser view of ``dronenav fly --ros1``, unchanged, over a real ROS 1 graph: a click
flies the drone, the graph view shows the ROS nodes (from rosapi, asking the master), the log
shows /rosout, and choosing a map reaches map_server's /change_map."""

from __future__ import annotations

import math
import re
from pathlib import Path
from typing import Any

import pytest

from dronenav.maps import load_map_array
from tests.ros1.lab import DRONENAV, LAB_NODES, child, node_names, ros_env
from tests.ros1.roscore import require_ros1, roscore
from tests.web.conftest import VIEWPORT, chromium  # noqa: F401  (the browser fixture)

pytestmark = [pytest.mark.slow, pytest.mark.browser, pytest.mark.timeout(400)]


def test_the_page_works_over_real_ros(chromium: Any, tmp_path: Path) -> None:  # noqa: F811
    require_ros1()
    with roscore(tmp_path) as uri:
        env = ros_env(uri, tmp_path)
        fly = [*DRONENAV, "fly", "--ros1", "--map", "medium0", "--port", "0", "--http-port",
               "0", "--no-browser", "--maps-dir", str(tmp_path / "maps")]  # fmt: skip
        with child(fly, env, "dronenav fly --ros1") as flying:
            url = flying.out.wait_for("open http://", timeout_s=240).split()[1]
            assert node_names(env) == LAB_NODES | {"/rosout", "/rosbridge_websocket"}
            context = chromium.new_context(viewport=VIEWPORT, device_scale_factor=1)
            try:
                page = context.new_page()
                errors: list[str] = []
                page.on("pageerror", lambda e: errors.append(str(e)))
                page.goto(url)

                def wait(expression: str, timeout_s: float, arg: Any = None) -> Any:
                    return page.wait_for_function(expression, arg=arg, timeout=timeout_s * 1000)

                wait("() => window.dronenav && window.dronenav.ros.connected", 30)
                wait("() => window.dronenav.view.map !== null", 30)
                # a click on the map is a goal: the planner's path comes back, the drone flies
                page.fill("#altitude", "4")
                target = (-3.5, 0.5)  # free on medium0
                sx, sy = page.evaluate(
                    "([x, y]) => window.dronenav.view.toScreen(x, y)", list(target)
                )
                box = page.locator("#view").bounding_box()
                page.mouse.click(box["x"] + sx, box["y"] + sy)
                wait("() => window.dronenav.view.path.length >= 2", 60)
                end = page.evaluate("() => window.dronenav.view.path.at(-1)")
                assert math.hypot(end["x"] - target[0], end["y"] - target[1]) < 0.75
                wait(
                    "([x, y]) => { const s = window.dronenav.state; return s.pos && "
                    "Math.hypot(s.pos.x - x, s.pos.y - y) < 0.5 && Math.abs(s.pos.z - 4) < 0.5; }",
                    120,
                    list(target),
                )
                # the graph view: the ROS nodes, from rosapi asking the master
                page.click("#tabs button[data-tab=graph]")
                wait("() => document.querySelectorAll('#graph g.node').length >= 5", 30)
                shown = page.evaluate(
                    "() => [...document.querySelectorAll('#graph g.node text')]"
                    ".map(t => t.textContent)"
                )
                assert set(shown) >= LAB_NODES, shown
                # choosing a map calls /change_map on the real map_server; the log shows it
                page.click("#tabs button[data-tab=fly]")
                page.select_option("#map-select", "gap.yaml")
                page.click("#tabs button[data-tab=log]")
                gap = load_map_array("gap")
                wait("() => document.getElementById('log-table').innerText.includes('Read a')", 60)
                text = page.locator("#log-table").inner_text()
                assert f"Read a {gap.width} X {gap.height} map" in text and "/map_server" in text
                assert errors == [], errors
            finally:
                context.close()
            assert flying.interrupt() == 0
            assert re.search(r"SIGINT: stopped", flying.out.rest())
