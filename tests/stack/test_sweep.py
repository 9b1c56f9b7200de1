"""bench/sweep.py: random missions over packaged and random maps hit nothing and keep the cage."""

from __future__ import annotations

import re
import subprocess
import sys

from tests.support import ROOT


def test_twenty_random_missions_collide_with_nothing_and_keep_the_cage() -> None:
    done = subprocess.run(
        [sys.executable, "bench/sweep.py", "--missions", "20", "--seed", "3", "--random-maps", "5"],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=240,
    )
    assert done.returncode == 0, done.stdout + done.stderr
    out = done.stdout
    assert "missions: 20 of 20" in out
    assert "collisions: 0\n" in out
    assert "cage violations: 0\n" in out
    goals = re.search(r"goals: (\d+): reached (\d+), refused (\d+), unreachable (\d+)", out)
    assert goals is not None, out
    total, reached, refused, unreachable = (int(g) for g in goals.groups())
    assert 20 <= total <= 60
    assert reached > 0 and refused > 0  # the draws cover both: the figures mean something
    assert reached + refused + unreachable <= total
    assert "Traceback" not in done.stderr
