"""Small real node classes and file helpers for the launcher tests."""

from __future__ import annotations

import dataclasses
import json
import signal
import subprocess
import sys
import textwrap
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import websockets.sync.client

from dronenav.graph import Node, ParameterError, Transport
from dronenav.msgs import Vector3
from tests.support import Lines

#: The nodes the packaged fly.launch starts, in launch order.
FLY_NODES = [
    "/map_server",
    "/path_planner",
    "/state_safety",
    "/position_controller",
    "/quadrotor_sim",
]


@dataclasses.dataclass(frozen=True)
class EchoParams:
    gain: int = 1
    label: str = "echo"


class Echo(Node):
    """Republishes ``input`` on ``output`` times ``~gain``; remembers its args."""

    def __init__(
        self,
        transport: Transport,
        *,
        name: str = "echo",
        namespace: str = "/",
        remaps: Mapping[str, str] | None = None,
        args: Sequence[str] = (),
    ) -> None:
        super().__init__(name, transport, namespace=namespace, remaps=remaps)
        self.args = tuple(args)
        self.params = self.load_params(EchoParams)
        self._pub = self.create_publisher("output", Vector3)
        self.create_subscription("input", Vector3, self._on_input)

    def _on_input(self, msg: Vector3) -> None:
        self._pub.publish(Vector3(x=msg.x * self.params.gain))


class Broken(Node):
    """Joins the graph, then refuses to start."""

    def __init__(
        self,
        transport: Transport,
        *,
        name: str = "broken",
        namespace: str = "/",
        remaps: Mapping[str, str] | None = None,
        args: Sequence[str] = (),
    ) -> None:
        super().__init__(name, transport, namespace=namespace, remaps=remaps)
        raise ParameterError(f"{self.name}: parameter ~needed is not set")


NODE_TYPES: dict[str, type] = {"echo": Echo, "broken": Broken}


def write(folder: Path, name: str, body: str) -> Path:
    """Write a launch file (``body`` dedented) and return its path."""
    path = folder / name
    path.write_text(textwrap.dedent(body).lstrip())
    return path


class Command:
    """A ``dronenav`` command running in its own process, its output read line by line."""

    def __init__(self, *words: str, cwd: Path | None = None) -> None:
        self.proc = subprocess.Popen(
            [sys.executable, "-m", "dronenav", *words],
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
            cwd=cwd,
        )
        self.out = Lines(self.proc.stdout, "stdout")
        self.err = Lines(self.proc.stderr, "stderr")

    def wait_for(self, text: str, deadline_s: float = 60.0) -> str:
        """The next stderr line holding ``text``; fails with everything seen if none comes."""
        try:
            return self.err.wait_for(text, deadline_s).rstrip("\n")
        except BaseException:
            self.stop()
            raise

    def interrupt(
        self, deadline_s: float = 10.0, sig: signal.Signals = signal.SIGINT
    ) -> tuple[int, str, str]:
        """Send ``sig``; the exit status, stdout and stderr once it exits."""
        self.proc.send_signal(sig)
        try:
            self.proc.wait(timeout=deadline_s)
        except subprocess.TimeoutExpired:
            self.stop()
            raise AssertionError(
                f"no exit within {deadline_s} s of {sig.name}; stderr so far:\n{self.err.text}"
            ) from None
        return self.proc.returncode, self.out.rest(), self.err.rest()

    def stop(self) -> None:
        if self.proc.poll() is None:
            self.proc.kill()
            self.proc.wait(timeout=10)


def call_rosapi(port: int, service: str, **args: Any) -> dict[str, Any]:
    """Call a rosapi service over the rosbridge v2 WebSocket and return its values."""
    request = {"op": "call_service", "service": service, "id": "launch-test", "args": args}
    with websockets.sync.client.connect(f"ws://127.0.0.1:{port}", open_timeout=10) as ws:
        ws.send(json.dumps(request))
        while True:
            reply = json.loads(ws.recv(timeout=10))
            if reply.get("op") == "service_response":
                assert reply["result"] is True, reply
                values: dict[str, Any] = reply["values"]
                return values
