"""The ROS master for a launch: the one at ``ROS_MASTER_URI`` when it answers, else a roscore
started here (and stopped again by whoever started it). Needs no rospy: the master is asked
over XML-RPC."""

from __future__ import annotations

import os
import shutil
import signal
import socket
import subprocess
import tempfile
import time
import urllib.parse
from collections.abc import Callable, Mapping
from pathlib import Path
from types import TracebackType
from typing import Any

from dronenav.graph import GraphError, TransportError
from dronenav.ros1._master import Master
from dronenav.ros1.setup_venv import install_hint

#: Where rospy and the ROS tools look for the master when ``ROS_MASTER_URI`` is not set.
DEFAULT_MASTER_URI = "http://localhost:11311"
_LOCAL_HOSTS = ("localhost", "127.0.0.1", "::1")


def master_answers(uri: str, timeout: float = 2.0) -> bool:
    """Whether a ROS master answers ``getPid`` at ``uri`` within ``timeout`` seconds."""
    try:
        Master(uri, "/dronenav_launch", timeout).call("getPid")
    except GraphError:
        return False
    return True


def node_registered(uri: str, name: str, timeout: float = 2.0) -> bool:
    """Whether the master at ``uri`` knows the node ``name`` (global) now."""
    try:
        Master(uri, "/dronenav_launch", timeout).call("lookupNode", name)
    except GraphError:
        return False
    return True


def set_master_params(uri: str, params: Mapping[str, Any], timeout: float = 10.0) -> None:
    """Set each global parameter of ``params`` on the master's parameter server, in order (as
    roslaunch does before it starts the nodes)."""
    master = Master(uri, "/dronenav_launch", timeout)
    for name, value in params.items():
        try:
            master.call("setParam", name, value)
        except (TypeError, OverflowError) as exc:
            raise GraphError(
                f"parameter {name}: a ROS parameter cannot hold {value!r} ({exc})"
            ) from None


def _free_port() -> int:
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        return int(probe.getsockname()[1])


class Roscore:
    """A ``roscore -p PORT`` of this process's own, in its own process group, its output in
    ``log`` (a file in a new temporary folder unless given). :meth:`stop` (or leaving the
    ``with``) stops it and its children (rosmaster, rosout)."""

    def __init__(self, port: int, *, log: Path | None = None, timeout: float = 30.0) -> None:
        self.port = port
        self.uri = f"http://127.0.0.1:{port}"
        self.log = log or Path(tempfile.mkdtemp(prefix="dronenav-roscore-")) / "roscore.log"
        self._timeout = timeout
        self._child: subprocess.Popen[bytes] | None = None

    def start(self) -> Roscore:
        """Start roscore and wait (at most ``timeout`` s) until its master answers;
        :class:`TransportError` (one line, with roscore's last words) when it does not."""
        if shutil.which("roscore") is None:
            raise TransportError(f"roscore is not installed: {install_hint()}")
        env = dict(os.environ, ROS_MASTER_URI=self.uri)
        with self.log.open("wb") as out:
            self._child = subprocess.Popen(
                ["roscore", "-p", str(self.port)],
                env=env,
                stdin=subprocess.DEVNULL,
                stdout=out,
                stderr=subprocess.STDOUT,
                start_new_session=True,  # a Ctrl-C meant for the nodes leaves the master up
            )
        deadline = time.monotonic() + self._timeout
        while not master_answers(self.uri, timeout=1.0):
            if self._child.poll() is not None or time.monotonic() > deadline:
                self.stop()
                tail = " ".join(self.log.read_text(errors="replace").split()[-40:])
                raise TransportError(
                    f"roscore -p {self.port} did not answer within {self._timeout:g} s "
                    f"(its log {self.log}: {tail})"
                )
            time.sleep(0.1)
        return self

    @property
    def running(self) -> bool:
        return self._child is not None and self._child.poll() is None

    def stop(self, timeout: float = 10.0) -> None:
        """SIGINT to roscore's process group, SIGKILL after ``timeout`` s (idempotent)."""
        child, self._child = self._child, None
        if child is None:
            return
        for sig, wait in ((signal.SIGINT, timeout), (signal.SIGKILL, 5.0)):
            if child.poll() is not None:
                break
            try:
                os.killpg(child.pid, sig)
            except ProcessLookupError:
                break
            try:
                child.wait(timeout=wait)
            except subprocess.TimeoutExpired:
                continue

    def __enter__(self) -> Roscore:
        return self.start()

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        self.stop()


def _can_listen(port: int) -> bool:
    with socket.socket() as probe:
        probe.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        try:
            probe.bind(("127.0.0.1", port))
        except OSError:
            return False
        return True


def roscore_port_for(uri: str, is_free: Callable[[int], bool] = _can_listen) -> int:
    """The port to start a roscore on when nothing answers at ``uri``: the URI's own port
    (11311 for ROS's default URI) when it names this machine and ``is_free`` says it is free, so
    that the ROS tools pointed at it find the new master; else a free one."""
    parts = urllib.parse.urlsplit(uri)
    if parts.hostname in _LOCAL_HOSTS and parts.port and is_free(parts.port):
        return parts.port
    return _free_port()


def roscore_started_line(asked: str, started: Roscore) -> str:
    """What to say on starting ``started`` because nothing answered at ``asked``: where it
    runs, and, when that is not where the ROS tools look, the line to export for them."""
    line = f"no ROS master answered at {asked}; started roscore at {started.uri}"
    parts = urllib.parse.urlsplit(asked)
    if parts.hostname in _LOCAL_HOSTS and parts.port == started.port:
        return line
    return f"{line}; for the ROS tools in other terminals: export ROS_MASTER_URI={started.uri}"
