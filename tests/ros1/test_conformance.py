"""The transport conformance suite over ros1, in a pytest process of its own.

rospy allows one node per process and changes process-wide state when it starts (the
environment's ROS_MASTER_URI, its threads, its node on the master), so the suite's ros1 cases run in a
child pytest process against this session's roscore; this process does not collect them.
"""

from __future__ import annotations

import os
import re
import subprocess
import sys

import pytest

from tests.graph.transports import ROS1_MASTER_ENV
from tests.support import ROOT

pytestmark = [pytest.mark.slow, pytest.mark.timeout(300)]


def test_conformance_suite_over_ros1(master_uri: str) -> None:
    env = dict(os.environ, **{ROS1_MASTER_ENV: master_uri})
    command = [
        sys.executable,
        "-m",
        "pytest",
        "tests/graph/test_transport_conformance.py",
        "-k",
        "ros1",
        "-q",
        "-p",
        "no:cacheprovider",
        "-W",
        "ignore::DeprecationWarning",  # rospy's notifyAll()
    ]
    try:
        run = subprocess.run(
            command, cwd=ROOT, env=env, capture_output=True, text=True, timeout=280
        )
    except subprocess.TimeoutExpired as exc:
        pytest.fail(f"the ros1 conformance run took over 280 s:\n{exc.stdout}\n{exc.stderr}")
    out = run.stdout + run.stderr
    assert run.returncode == 0, f"the conformance suite failed over ros1:\n{out}"
    summary = re.search(r"(\d+) passed", out)
    assert summary and int(summary[1]) >= 25, f"too few conformance checks ran over ros1:\n{out}"
    assert "skipped" not in out and "failed" not in out, out
