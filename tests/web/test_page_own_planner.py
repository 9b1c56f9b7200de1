"""The page with the user's own planner: listed, its failure on the message line and in the
log with their file and line, and an edited file flown on the next goal."""

from __future__ import annotations

import os
import time
from collections.abc import Callable
from pathlib import Path

import pytest

from tests.planning.user_planners import RAISING, TEXTBOOK_ASTAR, write_planner
from tests.web.conftest import PageUnderTest

pytestmark = [pytest.mark.browser, pytest.mark.slow]

FlyPage = Callable[..., PageUnderTest]


def send_goal(put: PageUnderTest, x: float, y: float) -> None:
    put.page.fill("#goal-x", str(x))
    put.page.fill("#goal-y", str(y))
    put.page.click("#send-goal")


def test_the_users_planner_fails_on_the_page_with_their_line_then_an_edit_flies(
    fly_page: FlyPage, tmp_path: Path
) -> None:
    path = write_planner(tmp_path, RAISING)
    spec = f"{path}:AStarPlanner"
    put = fly_page("medium0.yaml", planner=spec)
    assert put.page.input_value("#planner") == spec  # listed and chosen
    send_goal(put, -2, -1)
    put.wait_for("() => document.getElementById('message').textContent.startsWith('no plan')", 60)
    message = put.page.locator("#message").inner_text()
    assert "my_astar.py:AStarPlanner raised ZeroDivisionError: division by zero" in message
    assert "(my_astar.py, line 10, in search)" in message
    log = put.page.locator("#log-table").inner_text()
    assert f'File "{path}", line 10, in search' in log
    # Fixed on disk, flown on the next goal, and the page's log says the file was reloaded.
    path.write_text(TEXTBOOK_ASTAR)
    stamp = time.time_ns() + 2_000_000_000
    os.utime(path, ns=(stamp, stamp))
    send_goal(put, -2, -1)
    put.wait_for(
        "() => document.getElementById('log-table').textContent.includes('reloaded my_astar.py')",
        60,
    )
    put.wait_for(
        "() => document.getElementById('st-log').textContent.includes('reloaded my_astar.py')",
        60,
    )
    assert put.problems == []
