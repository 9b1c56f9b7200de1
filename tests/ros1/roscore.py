"""A real roscore on a free port for the ros1 tests, and what they require of the machine."""

from __future__ import annotations

import importlib.util
import os
import shutil
import signal
import subprocess
import time
import xmlrpc.client
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

import pytest

from tests.support import free_port, require

#: What to install when Debian's ROS 1 is missing.
APT_ROS1 = (
    "apt-get install ros-core python3-std-msgs python3-geometry-msgs python3-nav-msgs "
    "python3-rosgraph-msgs python3-std-srvs python3-sensor-msgs"
)


def ros1_missing(roscore: str | None, rospy_found: bool) -> str | None:
    """Why the ros1 tests cannot run, given where ``roscore`` is (None: not on PATH) and whether
    this Python imports rospy: the one step still to take; None when nothing is missing."""
    if roscore is not None and rospy_found:
        return None
    if roscore is not None:  # installed, not yet exposed to this environment
        return (
            "ROS 1 is installed but this venv cannot import rospy: run once, in the venv, "
            "python -m dronenav.ros1.setup_venv"
        )
    return f"Debian's ROS 1 ({APT_ROS1}; then python -m dronenav.ros1.setup_venv)"


def require_ros1() -> None:
    """Debian's roscore and a rospy this Python can import (``.ci/run`` installs both)."""
    reason = ros1_missing(shutil.which("roscore"), importlib.util.find_spec("rospy") is not None)
    require(reason is None, reason or "")


def _answers(uri: str) -> bool:
    with xmlrpc.client.ServerProxy(uri) as proxy:
        try:
            code, _, _ = proxy.getPid("/dronenav_test")
            return bool(code == 1)
        except OSError:
            return False


@contextmanager
def roscore(home: Path, timeout: float = 30.0) -> Iterator[str]:
    """``roscore -p PORT`` on a free port, with its logs in ``home``; its master URI. Stopped
    (its whole process group) on leaving, also when the test failed."""
    port = free_port()
    uri = f"http://127.0.0.1:{port}"
    env = dict(os.environ, ROS_MASTER_URI=uri, ROS_HOME=str(home), ROS_LOG_DIR=str(home / "log"))
    log = (home / "roscore.log").open("w")
    child = subprocess.Popen(
        ["roscore", "-p", str(port)],
        env=env,
        stdin=subprocess.DEVNULL,
        stdout=log,
        stderr=subprocess.STDOUT,
        start_new_session=True,
    )
    try:
        deadline = time.monotonic() + timeout
        while not _answers(uri):
            if child.poll() is not None or time.monotonic() > deadline:
                pytest.fail(
                    f"roscore -p {port} did not answer within {timeout:g} s:\n"
                    + (home / "roscore.log").read_text()
                )
            time.sleep(0.1)
        yield uri
    finally:
        for sig, wait in ((signal.SIGINT, 10.0), (signal.SIGKILL, 5.0)):
            if child.poll() is not None:
                break
            os.killpg(child.pid, sig)
            try:
                child.wait(timeout=wait)
            except subprocess.TimeoutExpired:
                continue
        log.close()
