"""What the tests share: where the shared fixtures live, skip-or-fail for external parts, free
ports, and reading a child process's output with a deadline."""

from __future__ import annotations

import os
import queue
import socket
import subprocess
import threading
import time
from collections.abc import Callable
from pathlib import Path
from typing import IO, Any, TypeVar

import pytest

ROOT = Path(__file__).resolve().parents[1]
SHARED = ROOT.parent / "shared"
LAB_MAPS = SHARED / "reference" / "lab7-maps"
MOVINGAI = SHARED / "benchmarks" / "movingai"

#: The ports a bare ``dronenav fly`` takes (rosbridge, page): no test may listen on them.
DEFAULT_PORTS = (9090, 8080)

T = TypeVar("T")


def require(condition: bool, reason: str) -> None:
    """Skip when ``condition`` is false, or fail in CI (CI=true), where everything is installed.

    The one way a test depends on a part from outside the project (a program, a package, the
    shared data beside the checkout), so that CI never passes by skipping.
    """
    if condition:
        return
    if os.environ.get("CI") == "true":
        pytest.fail(f"required in CI: {reason}")
    pytest.skip(reason)


def free_port() -> int:
    """A TCP port on 127.0.0.1 nothing listens on right now (never one of DEFAULT_PORTS)."""
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        return int(probe.getsockname()[1])


def can_listen(port: int) -> bool:
    """Whether a server could listen on 127.0.0.1:``port`` now (bound as the project's servers
    bind: with SO_REUSEADDR, so that a port in TIME_WAIT counts as free)."""
    with socket.socket() as probe:
        probe.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        try:
            probe.bind(("127.0.0.1", port))
        except OSError:
            return False
        return True


class Lines:
    """The lines of a child process's text stream, read by a thread as they come, so that a
    test waits for one with a deadline instead of blocking on the pipe (which also keeps the
    pipe drained: a child never stalls on a full one)."""

    def __init__(self, stream: IO[str] | None, name: str = "output") -> None:
        assert stream is not None, f"{name}: the child's stream is not a pipe"
        self.name = name
        self.seen: list[str] = []  # every line taken so far, newlines kept
        self._queue: queue.Queue[str | None] = queue.Queue()
        self._ended = False
        self._thread = threading.Thread(
            target=self._pump, args=(stream,), name=f"read-{name}", daemon=True
        )
        self._thread.start()

    def _pump(self, stream: IO[str]) -> None:
        try:
            for line in stream:
                self._queue.put(line)
        finally:
            stream.close()  # read to its end: the pipe is this reader's to close
            self._queue.put(None)

    def _take(self, timeout_s: float) -> str | None:
        """The next line; None at the end of the stream; queue.Empty after ``timeout_s``."""
        line = self._queue.get(timeout=max(timeout_s, 0.0))
        if line is None:
            self._ended = True
        else:
            self.seen.append(line)
        return line

    def wait_for(self, text: str, timeout_s: float = 60.0) -> str:
        """The next line holding ``text``; fails, with what was read so far, if the stream
        ends or ``timeout_s`` seconds pass first."""
        end = time.monotonic() + timeout_s
        while not self._ended:
            try:
                line = self._take(end - time.monotonic())
            except queue.Empty:
                break
            if line is not None and text in line:
                return line
        why = "ended" if self._ended else f"gave no such line within {timeout_s:g} s"
        pytest.fail(f"{self.name} {why} (waiting for {text!r}); read so far:\n{self.text}")

    def rest(self, timeout_s: float = 10.0) -> str:
        """Everything the stream held, once it ends (the child exited); fails, with what was
        read so far, if it is still open after ``timeout_s`` seconds."""
        end = time.monotonic() + timeout_s
        while not self._ended:
            try:
                self._take(end - time.monotonic())
            except queue.Empty:
                pytest.fail(f"{self.name} still open after {timeout_s:g} s; read:\n{self.text}")
        return self.text

    @property
    def text(self) -> str:
        """The lines taken so far, as one string."""
        return "".join(self.seen)


#: setns(2)'s flag for a network namespace.
CLONE_NEWNET = 0x40000000


class NetworkNamespace:
    """A network namespace of its own (loopback up), kept by a ``sleep`` child: its ports,
    8080 and 9090 among them, are private to the processes started in it, so that a test can
    run a bare ``dronenav fly`` that finds the default ports free, or held, without touching the
    machine's. Needs root and util-linux's ``unshare``/``nsenter`` (a skip, or a failure in CI,
    without them)."""

    def __init__(self) -> None:
        import shutil

        found = all(shutil.which(tool) for tool in ("unshare", "nsenter", "ip"))
        require(found and os.geteuid() == 0, "unshare, nsenter and ip, run as root")
        self._keeper = subprocess.Popen(
            ["unshare", "-n", "sh", "-c", "ip link set lo up && echo up && exec sleep 3600"],
            stdout=subprocess.PIPE,
            text=True,
        )
        assert self._keeper.stdout is not None
        if self._keeper.stdout.readline() != "up\n":
            self.close()
            pytest.fail("could not make a network namespace with loopback up")

    @property
    def path(self) -> str:
        return f"/proc/{self._keeper.pid}/ns/net"

    def command(self, *argv: str) -> list[str]:
        """``argv`` as a command run in this namespace."""
        return ["nsenter", f"--net={self.path}", *argv]

    def call(self, function: Callable[[], T]) -> T:
        """``function()`` run in a thread that joined this namespace (so its sockets are here)."""
        import ctypes

        libc = ctypes.CDLL(None, use_errno=True)
        outcome: list[Any] = []

        def joined() -> None:
            try:
                with open(self.path) as handle:
                    if libc.setns(handle.fileno(), CLONE_NEWNET) != 0:
                        raise OSError(ctypes.get_errno(), "setns into the test's namespace")
                outcome.append(("value", function()))
            except BaseException as exc:
                outcome.append(("error", exc))

        thread = threading.Thread(target=joined, name="in-namespace", daemon=True)
        thread.start()
        thread.join(timeout=120)
        assert outcome, "the call in the namespace did not end within 120 s"
        kind, value = outcome[0]
        if kind == "error":
            raise value
        return value  # type: ignore[no-any-return]

    def close(self) -> None:
        self._keeper.kill()
        self._keeper.wait(timeout=10)
        if self._keeper.stdout is not None:
            self._keeper.stdout.close()
