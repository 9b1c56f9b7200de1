"""A launch plan on a real ROS 1 graph: one process per node, as roslaunch runs ROS nodes.

:class:`Ros1Launch` finds the master (``ROS_MASTER_URI``; when none answers there it starts a
roscore, and stops it again at the end), sets the plan's parameters on the master's parameter
server, starts each node as ``python -m dronenav.stack.ros1.node TYPE __name:=... __ns:=...
from:=to ... ARGS`` (and, as asked, dronenav's rosbridge endpoint and the page as the ROS node
``/rosbridge_websocket``; a node of another ROS package as roslaunch starts it: its
executable found on ``ROS_PACKAGE_PATH``), waits until every node is up, and watches them: a node
process that ends (crashed, ``rosnode kill``, killed) is one line, and the others keep running.
:meth:`Ros1Launch.close` stops the nodes (SIGINT, then SIGTERM, then SIGKILL, as roslaunch
does), then the roscore it started.
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import tempfile
import threading
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path
from types import FrameType, TracebackType
from typing import Any

from dronenav.errors import DronenavError
from dronenav.graph.names import join
from dronenav.launch import LaunchPlan, NodeSpec
from dronenav.ros1 import (
    DEFAULT_MASTER_URI,
    Roscore,
    find_executable,
    master_answers,
    node_registered,
    ros_packages,
    roscore_port_for,
    roscore_started_line,
    set_master_params,
)
from dronenav.stack.assembly import pick_port
from dronenav.stack.options import DEFAULT_BRIDGE_PORT, HOST, PageOptions
from dronenav.stack.ros1.node import BRIDGE_TYPE, READY_ENV, node_class
from dronenav.web.access import TOKEN_ENV, Access
from dronenav.web.server import DEFAULT_HTTP_PORT

__all__ = ["NodeProcess", "Ros1Launch", "Ros1LaunchOptions"]

#: The package whose node types run as ``python -m dronenav.stack.ros1.node TYPE``.
PACKAGE = "dronenav"
#: How often the launcher looks at its node processes, wall seconds.
_POLL_S = 0.05


@dataclass(frozen=True)
class Ros1LaunchOptions:
    """How :class:`Ros1Launch` runs a plan on ROS 1.

    Attributes:
        master_uri: the master; "" : ``ROS_MASTER_URI``, else http://localhost:11311.
        start_master: start a roscore when no master answers (on the URI's port when it names
            this machine, else on a free one); False: no master is an error.
        bridge: also run dronenav's rosbridge endpoint as the ROS node /rosbridge_websocket.
        bridge_port: its port; None: 9090, or a free one when 9090 is taken; 0: any free one.
        page: also serve the browser view from the bridge's process (needs ``bridge``).
        host: the address the bridge and the page listen on (beyond loopback: a token).
        token: the secret the bridge's clients give; None: none on loopback, else a new one.
        allow_hosts: more names accepted in ``Host``.
        allow_origins: more web origins accepted.
        start_timeout: seconds every node has to come up (each imports numpy, numba ...).
        stop_timeout: seconds a node has to stop after SIGINT, and again after SIGTERM.
    """

    master_uri: str = ""
    start_master: bool = True
    bridge: bool = False
    bridge_port: int | None = DEFAULT_BRIDGE_PORT
    page: PageOptions | None = None
    host: str = HOST
    token: str | None = field(default=None, repr=False)
    allow_hosts: tuple[str, ...] = ()
    allow_origins: tuple[str, ...] = ()
    start_timeout: float = 120.0
    stop_timeout: float = 10.0

    def __post_init__(self) -> None:
        if self.master_uri and not self.master_uri.startswith("http://"):
            raise DronenavError(f"ROS master URI must be http://HOST:PORT, got {self.master_uri!r}")
        if self.page is not None and not self.bridge:
            raise DronenavError("the page talks to the nodes through the bridge: give bridge=True")
        for name in ("start_timeout", "stop_timeout"):
            value = getattr(self, name)
            if not (value > 0 and value < float("inf")):
                raise DronenavError(f"{name} must be positive seconds, got {value!r}")


@dataclass
class NodeProcess:
    """One node's process. ``info`` is what it said once up (None before); ``reported`` is
    set once its end was told. A node of another package says nothing: it is up once the
    master knows it (``registered``)."""

    spec: NodeSpec
    child: subprocess.Popen[bytes]
    ready_file: Path
    registered: Callable[[], bool] | None = None
    info: dict[str, Any] | None = None
    reported: bool = False

    @property
    def name(self) -> str:
        return self.spec.full_name

    def up(self) -> bool:
        """Whether the node said it is up (reads its ready file once it is there)."""
        if self.info is None and self.registered is not None and self.registered():
            self.info = {"node": self.name, "pid": self.child.pid}
        if self.info is None and self.ready_file.is_file():
            text = self.ready_file.read_text()
            if text.endswith("\n"):  # written whole
                self.info = json.loads(text)
        return self.info is not None

    def ended(self) -> str | None:
        """How the process ended (one phrase), or None while it runs."""
        code = self.child.poll()
        if code is None:
            return None
        if code == 0:
            return "exited cleanly"
        if code < 0:
            return f"was killed by {signal.Signals(-code).name}"
        return f"died (exit code {code})"


class Ros1Launch:
    """``plan``'s nodes as processes on a ROS master (see the module). ``say`` gets each line
    the launcher tells (default: stderr, prefixed with ``what``). Usable as a context manager.

    Attributes:
        master_uri: the master the nodes run on (known after :meth:`start`).
        roscore: the roscore this launch started, or None.
        processes: the node processes, in start order (the bridge last).
        access: who may connect to the bridge and the page (with the token).
    """

    def __init__(
        self,
        plan: LaunchPlan,
        options: Ros1LaunchOptions | None = None,
        *,
        what: str = "dronenav launch",
        say: Callable[[str], None] | None = None,
    ) -> None:
        self.plan = plan
        self.options = options or Ros1LaunchOptions()
        self.what = what
        self._say = say or (lambda line: print(line, file=sys.stderr, flush=True))
        o = self.options
        self.access = Access.serving(
            o.host, token=o.token, allow_hosts=o.allow_hosts, allow_origins=o.allow_origins
        )
        self.master_uri = o.master_uri or os.environ.get("ROS_MASTER_URI") or DEFAULT_MASTER_URI
        self.roscore: Roscore | None = None
        self.processes: list[NodeProcess] = []
        self._executables: dict[str, Path] = {}  # another package's node -> its executable
        self._folder = Path(tempfile.mkdtemp(prefix="dronenav-ros1-launch-"))
        self._closed = False

    def say(self, text: str) -> None:
        self._say(f"{self.what}: {text}")

    # --- start --------------------------------------------------------------------------------

    def start(self, stop: threading.Event | None = None) -> Ros1Launch:
        """Find or start the master, set the parameters, start the nodes and wait until each
        is up or has ended (each end told in one line), or ``stop`` is set.
        :class:`DronenavError` when the master cannot be had, or the nodes are not up within
        ``start_timeout``; what started is stopped again."""
        for spec in self.plan.nodes:  # an unknown type starts nothing
            try:
                if spec.pkg == PACKAGE:
                    node_class(spec.type)
                else:
                    self._executables[spec.full_name] = _executable(spec.pkg, spec.type)
            except DronenavError as exc:
                where = f"{spec.file}:{spec.line}: " if spec.file is not None else ""
                raise DronenavError(f'{where}<node name="{spec.name}">: {exc}') from None
        try:
            self._find_master()
            specs, params = self._with_bridge()
            set_master_params(self.master_uri, params)
            for spec in specs:
                self.processes.append(self._spawn(spec))
            self._wait_until_up(stop or threading.Event())
        except BaseException:
            self.close()
            raise
        return self

    def _find_master(self) -> None:
        if master_answers(self.master_uri):
            return
        if not self.options.start_master:
            raise DronenavError(f"no ROS master answers at {self.master_uri}")
        self.roscore = Roscore(roscore_port_for(self.master_uri), log=self._folder / "roscore.log")
        self.roscore.start()
        self.say(roscore_started_line(self.master_uri, self.roscore))
        self.master_uri = self.roscore.uri

    def _with_bridge(self) -> tuple[list[NodeSpec], dict[str, Any]]:
        """The node specs to start and the parameters to set: the plan's, and the bridge's."""
        specs, params = list(self.plan.nodes), dict(self.plan.params)
        o = self.options
        if not o.bridge:
            return specs, params
        bridge = NodeSpec(name=BRIDGE_TYPE, namespace="/", pkg="dronenav", type=BRIDGE_TYPE)
        specs.append(bridge)
        mine: dict[str, Any] = {
            "port": pick_port(o.bridge_port, DEFAULT_BRIDGE_PORT, o.host),
            "address": o.host,
            "allow_hosts": list(o.allow_hosts),
            "allow_origins": list(o.allow_origins),
            "page": o.page is not None,
        }
        if o.page is not None:
            mine |= {
                "http_port": pick_port(o.page.http_port, DEFAULT_HTTP_PORT, o.host),
                "maps_dir": str(o.page.maps_dir.expanduser()),
                "planners": list(o.page.planners),
                "safe_distance": o.page.safe_distance,
                "planner": o.page.planner,
                "map_file": o.page.map_file,
            }
        params |= {join(bridge.full_name, key): value for key, value in mine.items()}
        return specs, params

    def _spawn(self, spec: NodeSpec) -> NodeProcess:
        ready = self._folder / f"{len(self.processes)}.ready"
        env = dict(os.environ, ROS_MASTER_URI=self.master_uri, PYTHONUNBUFFERED="1")
        env[READY_ENV] = str(ready)
        env.pop("ROS_NAMESPACE", None)
        if spec.type == BRIDGE_TYPE and self.access.token is not None:
            env[TOKEN_ENV] = self.access.token
        remaps = [f"{source}:={target}" for source, target in spec.remaps]
        executable = self._executables.get(spec.full_name)
        if executable is not None:  # another package's node, started as roslaunch starts it
            if spec.namespace != "/":
                env["ROS_NAMESPACE"] = spec.namespace
            command = [str(executable), *spec.args, *remaps, f"__name:={spec.name}"]
            child = subprocess.Popen(command, env=env, stdin=subprocess.DEVNULL)
            uri, name = self.master_uri, spec.full_name
            return NodeProcess(spec, child, ready, registered=lambda: node_registered(uri, name))
        words = [f"__name:={spec.name}", f"__ns:={spec.namespace}", *remaps]
        command = [sys.executable, "-m", "dronenav.stack.ros1.node", spec.type, *words, *spec.args]
        child = subprocess.Popen(command, env=env, stdin=subprocess.DEVNULL)
        return NodeProcess(spec, child, ready)

    def _wait_until_up(self, stop: threading.Event) -> None:
        deadline = time.monotonic() + self.options.start_timeout
        while True:
            self.poll()
            waiting = [p for p in self.processes if not p.up() and p.ended() is None]
            if not waiting:
                break
            if stop.is_set():  # Ctrl-C while the nodes load: no wait for the rest
                return
            if time.monotonic() > deadline:
                names = ", ".join(p.name for p in waiting)
                raise DronenavError(
                    f"node(s) {names} did not come up within {self.options.start_timeout:g} s"
                )
            time.sleep(_POLL_S)
        bridge = self.bridge_info()
        if self.options.bridge and bridge is None:
            raise DronenavError("the rosbridge endpoint did not start (its error is above)")

    # --- while running ------------------------------------------------------------------------

    def running(self) -> list[NodeProcess]:
        return [p for p in self.processes if p.ended() is None]

    def bridge_info(self) -> dict[str, Any] | None:
        """What the bridge's process said once up (``bridge`` and ``page`` URLs), or None."""
        for process in self.processes:
            if process.spec.type == BRIDGE_TYPE and process.up():
                return process.info
        return None

    def poll(self) -> list[NodeProcess]:
        """Tell, one line each, the node processes that ended since the last poll; them."""
        ended = []
        for process in self.processes:
            how = process.ended()
            if how is None or process.reported:
                continue
            process.reported = True
            ended.append(process)
            before = "" if process.info is not None else " before it was up"
            left = len(self.running())
            self.say(f"node {process.name} {how}{before}; {left} node(s) still running")
        return ended

    def wait(self, stop: threading.Event) -> None:
        """Watch the nodes until ``stop`` is set or none is left running."""
        while not stop.wait(_POLL_S * 4):
            self.poll()
            if not self.running():
                self.say("no node is left running")
                return

    # --- stop ---------------------------------------------------------------------------------

    def close(self) -> None:
        """Stop every node process still running (SIGINT; SIGTERM and then SIGKILL for one
        that takes over ``stop_timeout``), then the roscore this launch started. Idempotent."""
        if self._closed:
            return
        self._closed = True
        living = [p for p in reversed(self.processes) if p.child.poll() is None]
        for sig, wait in (
            (signal.SIGINT, self.options.stop_timeout),
            (signal.SIGTERM, self.options.stop_timeout),
            (signal.SIGKILL, 5.0),
        ):
            living = [p for p in living if p.child.poll() is None]
            for process in living:
                process.child.send_signal(sig)
            deadline = time.monotonic() + wait
            for process in living:
                try:
                    process.child.wait(timeout=max(deadline - time.monotonic(), 0.0))
                except subprocess.TimeoutExpired:
                    if sig is not signal.SIGKILL:
                        self.say(f"node {process.name} did not stop on {sig.name}")
        for process in self.processes:
            process.reported = True  # their ends were asked for
        if self.roscore is not None:
            self.roscore.stop()
            self.say(f"stopped the roscore at {self.roscore.uri}")

    def __enter__(self) -> Ros1Launch:
        return self.start()

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        self.close()


def _executable(pkg: str, type_name: str) -> Path:
    """The executable of node type ``type_name`` in ROS package ``pkg`` (on
    ``ROS_PACKAGE_PATH``), as roslaunch finds it."""
    found = ros_packages()
    if pkg not in found:
        known = ", ".join(sorted(found)) or "none"
        raise DronenavError(
            f"package '{pkg}' is not on ROS_PACKAGE_PATH "
            f"({os.environ.get('ROS_PACKAGE_PATH') or 'unset'}; packages there: {known})"
        )
    executable = find_executable(found[pkg], type_name)
    if executable is None:
        raise DronenavError(f"no executable file {type_name!r} in package {pkg} ({found[pkg]})")
    return executable


@contextmanager
def _stop_on_signals(stop: threading.Event) -> Iterator[list[str]]:
    """SIGINT and SIGTERM set ``stop`` while inside (from the main thread only; a further
    SIGINT while stopping does nothing, so nothing is left half-stopped); yields the list the
    signal's name is put in."""
    reasons: list[str] = []
    if threading.current_thread() is not threading.main_thread():
        yield reasons
        return

    def handler(signum: int, frame: FrameType | None) -> None:
        if not reasons:
            reasons.append(signal.Signals(signum).name)
        stop.set()

    saved = {sig: signal.signal(sig, handler) for sig in (signal.SIGINT, signal.SIGTERM)}
    try:
        yield reasons
    finally:
        for sig, old in saved.items():
            signal.signal(sig, old)


def run_until_stopped(
    launch: Ros1Launch,
    *,
    ready: Callable[[Ros1Launch], None] | None = None,
    stop: threading.Event | None = None,
) -> str:
    """Start ``launch``, call ``ready``, watch it until SIGINT, SIGTERM or ``stop`` (or until
    no node is left), close it; what stopped it."""
    stop = stop if stop is not None else threading.Event()
    with _stop_on_signals(stop) as reasons:
        try:
            launch.start(stop)
            if ready is not None and not stop.is_set():
                ready(launch)
            launch.wait(stop)
        finally:
            launch.close()
    return reasons[0] if reasons else ("stop" if stop.is_set() else "no node left")
