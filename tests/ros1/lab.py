"""What the ROS 1 launch tests share: dronenav processes on a test's own roscore, Debian's
ROS tools against it, and Debian's own rospy scripts beside them."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
from collections.abc import Iterator
from contextlib import contextmanager, suppress
from pathlib import Path

from tests.support import ROOT, Lines

HERE = Path(__file__).parent
DEBIAN_PYTHON = "/usr/bin/python3"  # Debian's own Python, with Debian's rospy
DRONENAV = [sys.executable, "-m", "dronenav"]
#: The lab's nodes, as ``rosnode list`` names them.
LAB_NODES = {"/map_server", "/path_planner", "/state_safety", "/position_controller",
             "/quadrotor_sim"}  # fmt: skip


def ros_env(master_uri: str, home: Path, **more: str) -> dict[str, str]:
    """The environment of a process on ``master_uri``, its ROS logs under ``home``."""
    env = dict(os.environ, ROS_MASTER_URI=master_uri, ROS_HOME=str(home), PYTHONUNBUFFERED="1")
    env.pop("ROS_NAMESPACE", None)
    return env | more


def ros_tool(env: dict[str, str], *argv: str, timeout: float = 60.0, check: bool = True) -> str:
    """Run one of Debian's ROS tools, as a user types it; its output (stdout and stderr)."""
    run = subprocess.run(
        argv, env=env, capture_output=True, text=True, timeout=timeout, stdin=subprocess.DEVNULL
    )
    out = run.stdout + run.stderr
    if check:
        assert run.returncode == 0, f"{' '.join(argv)} failed ({run.returncode}):\n{out}"
    return out


class Child:
    """A process started in a session of its own (its output in :attr:`out`), so that it and
    every process it starts are stopped together."""

    def __init__(self, argv: list[str], env: dict[str, str], name: str, cwd: Path = ROOT) -> None:
        self.name = name
        self.process = subprocess.Popen(
            argv,
            cwd=cwd,
            env=env,
            stdin=subprocess.DEVNULL,
            stdout=subprocess.PIPE,
            stderr=subprocess.STDOUT,
            text=True,
            start_new_session=True,
        )
        self.out = Lines(self.process.stdout, name)

    def interrupt(self, timeout: float = 60.0) -> int:
        """SIGINT (Ctrl-C) to the process alone; its exit status (SIGKILL to its whole session
        after ``timeout`` s, and then the test fails)."""
        if self.process.poll() is None:
            self.process.send_signal(signal.SIGINT)
        try:
            return self.process.wait(timeout=timeout)
        except subprocess.TimeoutExpired:
            self.kill()
            raise AssertionError(
                f"{self.name} did not stop within {timeout:g} s of SIGINT"
            ) from None

    def kill(self) -> None:
        """SIGKILL to the process's whole session (what is left of it)."""
        with suppress(ProcessLookupError):
            os.killpg(self.process.pid, signal.SIGKILL)
        self.process.wait(timeout=10)


@contextmanager
def child(argv: list[str], env: dict[str, str], name: str) -> Iterator[Child]:
    """A :class:`Child`, stopped (and its session killed) on leaving, also on failure."""
    started = Child(argv, env, name)
    try:
        yield started
    finally:
        if started.process.poll() is None:
            with suppress(AssertionError):
                started.interrupt(timeout=30)
        started.kill()


def rospy_script(name: str, *argv: str) -> list[str]:
    """The command running ``tests/ros1/NAME`` on Debian's Python (a plain rospy node)."""
    return [DEBIAN_PYTHON, str(HERE / name), *argv]


def node_names(env: dict[str, str]) -> set[str]:
    return set(ros_tool(env, "rosnode", "list").split())
