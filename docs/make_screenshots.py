"""Take the screenshots in docs/ from a real `dronenav fly` and headless Chromium.

    python docs/make_screenshots.py [--out docs]

Writes fly.png, search.png, editor.png, graph.png, log.png, bug_trap.png, gap_sd1.png and
gap_sd2.png. Needs /usr/bin/chromium and the playwright package. The clock runs four times
faster than real time so that the flights take seconds.
"""

from __future__ import annotations

import argparse
import sys
import tempfile
from pathlib import Path
from typing import Any

from playwright.sync_api import Page, sync_playwright

from dronenav.stack import FlyOptions, Stack, fly_stack

# The browser and its options are the browser tests' (tests/web/headless.py).
sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
from tests.web.headless import launch_chromium

SPEED = 4.0


def open_page(browser: Any, stack: Stack) -> Page:
    page: Page = browser.new_page(viewport={"width": 1280, "height": 800})
    page.goto(stack.url)
    page.wait_for_function("() => window.dronenav && window.dronenav.ros.connected")
    page.wait_for_function("() => window.dronenav.view.map && window.dronenav.view.drone")
    page.wait_for_timeout(500)
    return page


def click_world(page: Page, x: float, y: float) -> None:
    sx, sy = page.evaluate("([x, y]) => window.dronenav.view.toScreen(x, y)", [x, y])
    box = page.locator("#view").bounding_box()
    assert box is not None
    page.mouse.click(box["x"] + sx, box["y"] + sy)


def arrive(page: Page, x: float, y: float, timeout_s: float = 90) -> None:
    page.wait_for_function(
        "([x, y]) => { const s = window.dronenav.state; return s.state === 'HOVERING' && s.pos"
        " && Math.hypot(s.pos.x - x, s.pos.y - y) < 0.5; }",
        arg=[x, y],
        timeout=timeout_s * 1000,
    )
    page.wait_for_timeout(300)


def shoot_on_approach(page: Page, out: Path, name: str, x: float, y: float) -> None:
    """Shoot the flight just before it ends, the path still drawn (the planner withdraws it
    once the goal is reached), with the clock paused; then let it arrive."""
    page.wait_for_function(
        "([x, y]) => { const s = window.dronenav.state; return s.pos"
        " && Math.hypot(s.pos.x - x, s.pos.y - y) < 1.0; }",
        arg=[x, y],
        timeout=90_000,
    )
    page.click("#pause")
    page.wait_for_function("() => window.dronenav.state.sim.paused")
    shoot(page, out, name)
    page.click("#pause")
    arrive(page, x, y)


def started_stack(
    map_file: str, maps_dir: Path, safe_distance: int = 1, planner: str | None = None
) -> Stack:
    """``dronenav fly`` on ``map_file``, with ``planner`` (None: the default planner)."""
    return fly_stack(
        FlyOptions(
            map_file=map_file,
            safe_distance=safe_distance,
            **({} if planner is None else {"planner": planner}),
            bridge_port=0,
            http_port=0,
            maps_dir=maps_dir,
            speed=SPEED,
            open_browser=False,
        )
    ).start()


def shoot(page: Page, out: Path, name: str) -> None:
    page.evaluate("() => new Promise((r) => requestAnimationFrame(() => requestAnimationFrame(r)))")
    page.screenshot(path=str(out / name))
    print(f"wrote {out / name}")


def fly_and_search(browser: Any, out: Path, maps_dir: Path) -> None:
    with started_stack("medium0.yaml", maps_dir) as s:
        page = open_page(browser, s)
        page.uncheck("#show-search")
        click_world(page, 8.5, 3.5)
        # half way: the path, the current waypoint and the trail are all on screen
        page.wait_for_function(
            "() => { const s = window.dronenav.state; return s.state === 'MOVING' && s.pos"
            " && s.pos.x > 6.5; }",
            timeout=60_000,
        )
        page.click("#pause")
        page.wait_for_function("() => window.dronenav.state.sim.paused")
        shoot(page, out, "fly.png")
        page.click("#tabs button[data-tab=graph]")
        page.wait_for_function("() => document.querySelectorAll('#graph g.node').length >= 5")
        page.click("#graph g[data-id='n:/path_planner']")
        shoot(page, out, "graph.png")
        page.click("#tabs button[data-tab=fly]")
        page.click("#pause")
        arrive(page, 8.5, 3.5)
        click_world(page, -3.5, 0.5)
        arrive(page, -3.5, 0.5)
        page.click("#tabs button[data-tab=log]")
        shoot(page, out, "log.png")

    # the lab's A* flood, as the walkthrough's `dronenav fly --map bug_trap --planner astar`
    with started_stack("bug_trap.yaml", maps_dir, planner="astar") as s:
        page = open_page(browser, s)
        page.click("#pause")  # the drone waits while the search is looked at
        page.wait_for_function("() => window.dronenav.state.sim.paused")
        page.evaluate(
            "() => window.dronenav.ros.publish('/uav/input/goal', 'geometry_msgs/Vector3',"
            " {x: 0, y: 10, z: 5})"
        )
        page.wait_for_function(
            "() => window.dronenav.view.search && window.dronenav.view.search.done"
        )
        shoot(page, out, "search.png")
        page.uncheck("#show-search")
        page.click("#pause")
        shoot_on_approach(page, out, "bug_trap.png", 0, 10)


def gap(browser: Any, out: Path, maps_dir: Path) -> None:
    with started_stack("gap.yaml", maps_dir) as s:
        page = open_page(browser, s)
        page.uncheck("#show-search")
        click_world(page, 0, 7)
        shoot_on_approach(page, out, "gap_sd1.png", 0, 7)
        click_world(page, 0, 0)
        arrive(page, 0, 0)
        page.fill("#safe-distance", "2")
        page.click("#apply-planning")
        page.wait_for_function(
            "() => document.getElementById('message').textContent.startsWith('planner')"
        )
        page.evaluate("() => { window.dronenav.view.trail = []; }")
        click_world(page, 0, 7)
        shoot_on_approach(page, out, "gap_sd2.png", 0, 7)


def editor(browser: Any, out: Path, maps_dir: Path) -> None:
    with started_stack("small0.yaml", maps_dir) as s:
        page = open_page(browser, s)
        page.click("#tabs button[data-tab=editor]")
        page.fill("#ed-width", "30")
        page.fill("#ed-height", "30")
        page.fill("#ed-res", "1")
        page.click("#ed-new")

        def cell(i: int, j: int) -> tuple[float, float]:
            left, top, scale, height = page.evaluate(
                "() => { const e = window.dronenav.editor; return [e.left, e.top, e.scale, e.height]; }"
            )
            box = page.locator("#ed-canvas").bounding_box()
            assert box is not None
            return box["x"] + left + (i + 0.5) * scale, box["y"] + top + (height - j - 0.5) * scale

        def stroke(tool: str, a: tuple[int, int], b: tuple[int, int]) -> None:
            page.click(f"#ed-tools button[data-tool={tool}]")
            page.mouse.move(*cell(*a))
            page.mouse.down()
            page.mouse.move(*cell(*b), steps=6)
            page.mouse.up()

        # a cup open towards the start, the shape that defeats Bug 1
        stroke("line", (8, 22), (21, 22))
        stroke("line", (8, 22), (8, 12))
        stroke("line", (21, 22), (21, 12))
        page.uncheck("#ed-fill")
        stroke("rect", (3, 3), (6, 6))
        page.fill("#ed-name", "my_trap")
        page.click("#ed-save")
        page.wait_for_function(
            "() => document.getElementById('ed-message').textContent.startsWith('saved')"
        )
        page.mouse.move(*cell(15, 24))
        shoot(page, out, "editor.png")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=Path(__file__).resolve().parent)
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp, sync_playwright() as pw:
        browser = launch_chromium(pw)
        maps_dir = Path(tmp)
        fly_and_search(browser, args.out, maps_dir)
        gap(browser, args.out, maps_dir)
        editor(browser, args.out, maps_dir)
        browser.close()


if __name__ == "__main__":
    main()
