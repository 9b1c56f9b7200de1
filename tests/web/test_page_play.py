"""``dronenav play``: a mission's recording played into the page, which shows the drone fly."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pytest

from dronenav.stack import MissionConfig, PlayOptions, play_stack, run_mission
from tests.web.conftest import VIEWPORT, PageUnderTest

pytestmark = [pytest.mark.browser, pytest.mark.slow]


@pytest.mark.parametrize("suffix", [".bag", ".mcap"])
def test_a_played_recording_moves_the_drone_on_the_page(
    chromium: Any, tmp_path: Path, suffix: str
) -> None:
    recording = tmp_path / f"flight{suffix}"
    goal = (-4.0, 0.0, 5.0)
    assert run_mission(MissionConfig(map_file="small0", goals=[goal], record=recording)).success
    options = PlayOptions(
        recording=recording, speed=2.0, loop=True, bridge_port=0, http_port=0, maps_dir=tmp_path
    )
    with play_stack(options).start() as stack:
        context = chromium.new_context(viewport=VIEWPORT, device_scale_factor=1)
        try:
            put = PageUnderTest(context.new_page(), stack)
            put.page.on("pageerror", lambda e: put.problems.append(f"page error: {e}"))
            put.page.goto(stack.url)
            put.wait_for("() => window.dronenav && window.dronenav.ros.connected")
            # the recorded, latched /map is drawn
            put.wait_for("() => window.dronenav.view.map !== null")
            # looped, so the page (opened while it plays) sees the flight from its start
            put.wait_for("() => (window.dronenav.view.drone || {x: -9}).x > -1", timeout_s=30)
            seen = [put.js("() => window.dronenav.view.drone")]
            # the drone flies the recorded leg toward (-4, 0) on the page
            put.wait_for("() => window.dronenav.view.drone.x < -3", timeout_s=30)
            seen.append(put.js("() => window.dronenav.view.drone"))
            assert seen[0]["x"] > seen[1]["x"]
            assert put.page.locator("#st-pos").inner_text().endswith(" m")
            assert put.problems == []
        finally:
            context.close()
