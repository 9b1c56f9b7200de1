"""How the transport conformance suite drives each registered transport.

For every name in :func:`dronenav.graph.transport_names` there are one or more harnesses: how
to open one (and close it), how to let it deliver pending work (``settle``) and how to let its
clock run (``let_time_pass``). ``limits`` names the checks that cannot hold over a transport,
each with the reason; the suite skips exactly those, saying why.
"""

from __future__ import annotations

import abc
import os
import time
from collections.abc import Callable, Iterator, Mapping
from contextlib import contextmanager
from types import MappingProxyType
from typing import ClassVar

import pytest

from dronenav.graph import LocalGraph, Transport, open_transport
from dronenav.web.bridge import RosbridgeServer


class Harness(abc.ABC):
    """One way of running a transport under the conformance suite."""

    #: The registered transport name this harness opens.
    transport: ClassVar[str]
    #: The test id of this harness.
    id: ClassVar[str]
    #: Check name -> why it cannot hold over this transport.
    limits: ClassVar[Mapping[str, str]] = MappingProxyType({})
    #: How many periodic ticks a timer may miss over a span (a wall clock on a loaded machine
    #: stalls; a stalled timer skips missed ticks rather than bursting, as rospy's does).
    missed_ticks: ClassVar[float] = 0.0
    #: pytest marks for every test run over this harness.
    marks: ClassVar[tuple[pytest.MarkDecorator, ...]] = ()

    @abc.abstractmethod
    @contextmanager
    def open(self) -> Iterator[Transport]:
        """A fresh, running transport, closed again on leaving."""

    @abc.abstractmethod
    def settle(self, until: Callable[[], bool], timeout: float = 5.0) -> bool:
        """Deliver pending messages and fire due timers until ``until()`` holds (True) or
        ``timeout`` seconds of the transport's clock have passed (False)."""

    @abc.abstractmethod
    def let_time_pass(self, seconds: float) -> None:
        """Let ``seconds`` pass on the transport's clock, firing timers and delivering."""


class LocalSim(Harness):
    """LocalGraph on a simulated clock: nothing happens until the test spins it."""

    transport = "local"
    id = "local-sim"

    def __init__(self) -> None:
        self.graph: LocalGraph | None = None

    @contextmanager
    def open(self) -> Iterator[Transport]:
        graph = open_transport("local", clock="sim")
        assert isinstance(graph, LocalGraph)
        self.graph = graph
        try:
            yield graph
        finally:
            graph.close()

    def settle(self, until: Callable[[], bool], timeout: float = 5.0) -> bool:
        assert self.graph is not None
        self.graph.spin(timeout, until=until)
        return until()

    def let_time_pass(self, seconds: float) -> None:
        assert self.graph is not None
        self.graph.spin(seconds)


class LocalWall(Harness):
    """LocalGraph on a wall clock, spinning in its own thread while the test thread talks to
    it, as a bridge or a command-line tool does."""

    transport = "local"
    id = "local-wall"
    missed_ticks = 0.5  # of the expected count

    def __init__(self) -> None:
        self.graph: LocalGraph | None = None

    @contextmanager
    def open(self) -> Iterator[Transport]:
        graph = open_transport("local", clock="wall")
        assert isinstance(graph, LocalGraph)
        self.graph = graph
        graph.start()
        try:
            yield graph
        finally:
            graph.close()

    def settle(self, until: Callable[[], bool], timeout: float = 5.0) -> bool:
        return wait_for(until, timeout)

    def let_time_pass(self, seconds: float) -> None:
        assert self.graph is not None
        graph = self.graph
        end = graph.now() + seconds
        assert wait_for(lambda: graph.now() >= end, seconds + 5.0), "the wall clock stood still"


class Rosbridge(Harness):
    """The rosbridge client transport, against a LocalGraph on a wall clock (spinning in its
    thread) served by a RosbridgeServer on a free loopback port."""

    transport = "rosbridge"
    id = "rosbridge"
    marks = (pytest.mark.bridge,)
    missed_ticks = 0.5  # timers run on this process's wall clock, as LocalWall's
    limits = MappingProxyType(
        {
            "exact_queue_drop": (
                "a burst published in one callback reaches the subscriber as the messages "
                "come back over the WebSocket, so which ones a full queue drops depends on "
                "timing, not on the burst"
            ),
            "node_attribution": (
                "the server joins the graph as one node for all its clients, so a topic's "
                "publishers and subscribers name /rosbridge_websocket beside the client's nodes"
            ),
        }
    )

    def __init__(self) -> None:
        self.bridge: Transport | None = None

    @contextmanager
    def open(self) -> Iterator[Transport]:
        graph = open_transport("local", clock="wall")
        assert isinstance(graph, LocalGraph)
        graph.start()
        server = RosbridgeServer(graph, "127.0.0.1", 0)
        try:
            server.start()
            with open_transport("rosbridge", port=server.port, timeout=5.0) as bridge:
                self.bridge = bridge
                yield bridge
        finally:
            server.stop()
            graph.close()

    def settle(self, until: Callable[[], bool], timeout: float = 5.0) -> bool:
        return wait_for(until, timeout)

    def let_time_pass(self, seconds: float) -> None:
        assert self.bridge is not None
        bridge = self.bridge
        end = bridge.now() + seconds
        assert wait_for(lambda: bridge.now() >= end, seconds + 5.0), "the clock stood still"


#: The master the ros1 harness runs against. rospy allows one node per process and changes
#: process-wide state when it starts (ROS_MASTER_URI, its threads), so this suite runs over ros1
#: in a pytest process of its own: tests/ros1/test_conformance.py starts a roscore and runs the
#: suite's ros1 cases in a child process with this set (and fails when they fail). Elsewhere the
#: ros1 harness is not listed, so its cases are not collected.
ROS1_MASTER_ENV = "DRONENAV_TEST_ROS1_MASTER"


class Ros1(Harness):
    """The ros1 transport over Debian's rospy, against the roscore that
    tests/ros1/test_conformance.py starts for the child pytest process it runs this suite in."""

    transport = "ros1"
    id = "ros1"
    missed_ticks = 0.5  # timers run on this process's wall clock, as LocalWall's
    limits = MappingProxyType(
        {
            "exact_queue_drop": (
                "a burst published in one callback reaches the subscriber as rospy reads it "
                "from the TCPROS connection, so which ones a full queue drops depends on "
                "timing, not on the burst"
            ),
        }
    )

    def __init__(self) -> None:
        self.transport_: Transport | None = None

    @contextmanager
    def open(self) -> Iterator[Transport]:
        master = os.environ[ROS1_MASTER_ENV]
        with open_transport(
            "ros1", master_uri=master, timeout=10.0, use_sim_time=False
        ) as transport:
            self.transport_ = transport
            yield transport

    def settle(self, until: Callable[[], bool], timeout: float = 5.0) -> bool:
        return wait_for(until, timeout)

    def let_time_pass(self, seconds: float) -> None:
        assert self.transport_ is not None
        transport = self.transport_
        end = transport.now() + seconds
        assert wait_for(lambda: transport.now() >= end, seconds + 5.0), "the clock stood still"


def wait_for(until: Callable[[], bool], timeout: float) -> bool:
    """Poll ``until`` on the monotonic clock for at most ``timeout`` seconds."""
    deadline = time.monotonic() + timeout
    while not until():
        if time.monotonic() >= deadline:
            return until()
        time.sleep(0.002)
    return True


#: Transport name -> the harnesses that run it.
HARNESSES: Mapping[str, tuple[type[Harness], ...]] = MappingProxyType(
    {
        "local": (LocalSim, LocalWall),
        "rosbridge": (Rosbridge,),
        "ros1": (Ros1,) if os.environ.get(ROS1_MASTER_ENV) else (),
    }
)
