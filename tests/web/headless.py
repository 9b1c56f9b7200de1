"""Headless Chromium for programs that look at the web page: the browser tests, the
documentation's screenshots and the frame-time benchmark.

The options keep the browser quiet and comparable between runs: no sandbox (it runs in
containers), software rendering (no GPU), and no background network traffic, updates, sync or
first-run pages.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

#: Where the Debian package puts Chromium.
CHROMIUM = Path("/usr/bin/chromium")
CHROMIUM_ARGS = (
    "--headless=new",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--no-first-run",
)


def launch_chromium(playwright: Any, executable: Path = CHROMIUM) -> Any:
    """Start headless Chromium through ``playwright`` (the handle of ``sync_playwright()``)
    and return its browser."""
    return playwright.chromium.launch(executable_path=str(executable), args=list(CHROMIUM_ARGS))
