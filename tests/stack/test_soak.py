"""bench/soak.py runs: a short soak drives the fly stack and reports its samples."""

from __future__ import annotations

import subprocess
import sys

import pytest

from tests.support import ROOT


@pytest.mark.slow
def test_a_short_soak_runs_and_reports() -> None:
    done = subprocess.run(
        [sys.executable, "bench/soak.py", "--sim-seconds", "60", "--speed", "20", "--sample", "1"],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert done.returncode == 0, done.stderr
    out = done.stdout
    for line in ("actions (count, median / max wall ms):", "rss_mb: start ", "verdict: "):
        assert line in out
    assert "Traceback" not in done.stderr
