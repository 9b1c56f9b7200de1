"""Fixtures for the browser tests: the whole `dronenav fly` stack and a headless Chromium page.

The page is checked the way a person sees it: through screenshots (pixels), not only the DOM.
"""

from __future__ import annotations

import io
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from dronenav.stack import FlyOptions, Stack, fly_stack
from tests.support import require
from tests.web.headless import CHROMIUM, launch_chromium

VIEWPORT = {"width": 1280, "height": 800}
#: Simulated seconds per wall second in the browser tests, so that a flight takes seconds.
TEST_SPEED = 4.0


@pytest.fixture(scope="module")
def chromium() -> Iterator[Any]:
    require(CHROMIUM.exists(), f"Chromium not found at {CHROMIUM} (apt-get install chromium)")
    try:
        from playwright.sync_api import sync_playwright
    except ImportError:
        require(False, "the playwright package is not installed (pip install playwright)")
        raise
    with sync_playwright() as pw:
        browser = launch_chromium(pw)
        yield browser
        browser.close()


@dataclass
class PageUnderTest:
    """A page of a running `dronenav fly`, and what its console said."""

    page: Any
    stack: Stack
    problems: list[str] = field(default_factory=list)

    def js(self, expression: str, arg: Any = None) -> Any:
        return self.page.evaluate(expression, arg)

    def wait_for(self, expression: str, timeout_s: float = 20.0, arg: Any = None) -> Any:
        return self.page.wait_for_function(expression, arg=arg, timeout=timeout_s * 1000)

    def canvas_origin(self, canvas_id: str = "view") -> tuple[float, float]:
        box = self.page.locator(f"#{canvas_id}").bounding_box()
        assert box is not None, f"#{canvas_id} is not on the page"
        return box["x"], box["y"]

    def to_page(self, x: float, y: float) -> tuple[float, float]:
        """Page pixel of world point (x, y) metres in the fly view."""
        sx, sy = self.js("([x, y]) => window.dronenav.view.toScreen(x, y)", [x, y])
        ox, oy = self.canvas_origin()
        return ox + sx, oy + sy

    def screenshot(self) -> np.ndarray:
        """The page as an (height, width, 3) uint8 RGB array."""
        from PIL import Image

        png = self.page.screenshot()
        return np.asarray(Image.open(io.BytesIO(png)).convert("RGB"))

    def settle(self) -> None:
        """Wait for two animation frames, so that what changed is on the canvas."""
        self.js("() => new Promise((r) => requestAnimationFrame(() => requestAnimationFrame(r)))")


@pytest.fixture
def fly_page(chromium: Any, tmp_path: Path) -> Iterator[Callable[..., PageUnderTest]]:
    """``fly_page(map_file=..., **options)``: start `dronenav fly`'s stack and open its page."""
    opened: list[tuple[Stack, Any, PageUnderTest]] = []

    def open_page(map_file: str = "medium0.yaml", **options: Any) -> PageUnderTest:
        settings = {
            "map_file": map_file,
            "bridge_port": 0,
            "http_port": 0,
            "maps_dir": tmp_path / "maps",
            "speed": TEST_SPEED,
            "open_browser": False,
        } | options
        stack = fly_stack(FlyOptions(**settings)).start()
        context = chromium.new_context(viewport=VIEWPORT, device_scale_factor=1)
        page = context.new_page()
        put = PageUnderTest(page, stack)
        page.on(
            "console",
            lambda m: (
                put.problems.append(f"console {m.type}: {m.text}")
                if m.type in ("error", "warning")
                else None
            ),
        )
        page.on("pageerror", lambda e: put.problems.append(f"page error: {e}"))
        opened.append((stack, context, put))
        page.goto(stack.url)
        put.wait_for("() => window.dronenav && window.dronenav.ros.connected")
        put.wait_for("() => window.dronenav.view.map !== null")
        return put

    yield open_page
    for stack, context, _ in opened:
        context.close()
        stack.close()
