"""Stopping a stack while clients misbehave: one that never answers the closing handshake,
one whose service a call waits for. The stack (and ``dronenav fly`` on SIGTERM) stops within
a couple of seconds all the same."""

from __future__ import annotations

import signal
import threading
import time
from collections.abc import Callable
from contextlib import ExitStack
from pathlib import Path

import pytest

from dronenav.graph import ClockMode, Node, ServiceError, Transport
from dronenav.msgs import SetBool, SetBoolRequest, SetBoolResponse
from dronenav.stack import Stack, StackOptions, fly_plan
from tests.cli.test_fly import start_fly
from tests.support import free_port
from tests.web.bridge_stack import EMPTY_PLAN, RawClient, running_stack, wait_for
from tests.web.raw_socket import raw_socket


def test_a_stack_stops_in_a_couple_of_seconds_whatever_its_clients_do() -> None:
    with ExitStack() as exits:
        stack_cm = running_stack()
        stack = stack_cm.__enter__()
        closed = False
        try:
            exits.enter_context(raw_socket(stack.port))  # never answers the closing handshake
            provider = exits.enter_context(RawClient(stack.port))
            provider.send(
                {"op": "advertise_service", "service": "/mute", "type": "std_srvs/SetBool"}
            )
            assert wait_for(lambda: "/mute" in stack.graph.service_types())
            caller = exits.enter_context(RawClient(stack.port))
            caller.send({"op": "call_service", "id": "m", "service": "/mute", "args": {}})
            assert provider.recv("call_service")["service"] == "/mute"
            failed: list[BaseException] = []
            node = Node("mute_caller", stack.graph)

            def call() -> None:  # a call from the graph's side, waiting too
                try:
                    node.call_service("/mute", SetBoolRequest(), SetBool)
                except ServiceError as exc:
                    failed.append(exc)

            waiting = threading.Thread(target=call, daemon=True)
            waiting.start()
            assert provider.recv("call_service")["service"] == "/mute"
            began = time.monotonic()
            stack_cm.__exit__(None, None, None)
            closed = True
            assert time.monotonic() - began < 3  # it took 10 s: the closing handshake's wait
            waiting.join(timeout=3)
            assert failed and "disconnected" in str(failed[0])
        finally:
            if not closed:
                stack_cm.__exit__(None, None, None)


@pytest.mark.slow
def test_fly_stops_on_sigterm_in_a_couple_of_seconds_whatever_its_clients_do(
    tmp_path: Path,
) -> None:
    port = free_port()
    proc, out, err = start_fly(tmp_path, "--no-browser", "--port", str(port), "--http-port", "0")
    try:
        out.wait_for("rosbridge on ", timeout_s=60)
        with ExitStack() as exits:
            exits.enter_context(raw_socket(port))
            provider = exits.enter_context(RawClient(port))
            provider.send(
                {"op": "advertise_service", "service": "/mute", "type": "std_srvs/SetBool"}
            )
            caller = exits.enter_context(RawClient(port))
            deadline = time.monotonic() + 10
            while True:  # the advertise is applied before the call only on one connection
                caller.send({"op": "call_service", "id": "m", "service": "/mute", "args": {}})
                try:
                    provider.recv("call_service", timeout=0.5)
                    break
                except TimeoutError:
                    assert time.monotonic() < deadline, "the client's service never came up"
            began = time.monotonic()
            proc.send_signal(signal.SIGTERM)
            proc.wait(timeout=30)
            assert time.monotonic() - began < 3.5  # it took 10-15 s
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait(timeout=10)
    out.rest()
    assert proc.returncode == 0, err.rest()
    assert "Traceback" not in err.rest()


def _within(seconds: float, what: str, action: Callable[[], object]) -> float:
    """Run ``action`` on a thread of its own, waiting ``seconds`` for it: wall seconds it
    took. One that hangs fails the test instead of hanging it."""
    failed: list[BaseException] = []

    def run() -> None:
        try:
            action()
        except BaseException as exc:
            failed.append(exc)

    began = time.monotonic()
    running = threading.Thread(target=run, daemon=True)
    running.start()
    running.join(timeout=seconds)
    assert not running.is_alive(), f"{what} took longer than {seconds:g} s"
    assert not failed, failed
    return time.monotonic() - began


def test_a_stack_on_the_simulated_clock_with_the_bridge_starts_serves_and_stops() -> None:
    # The executor, spinning in the background on a simulated clock, never waits on the wall
    # clock: it used to keep the graph's lock all along, so the bridge's first node (and the
    # shutdown after it) waited for it forever.
    stack = Stack(fly_plan("small0", 1, "astar"), StackOptions(clock=ClockMode.SIM, bridge_port=0))
    started = False
    try:
        _within(30, "the start", stack.start)
        started = True
        assert stack.bridge is not None
        with RawClient(stack.bridge.port) as client:
            answer = client.call("/rosapi/nodes")
            assert answer["result"] and "/quadrotor_sim" in answer["values"]["nodes"]
        began = stack.graph.now()
        assert wait_for(lambda: stack.graph.now() > began + 1.0), "the simulated clock stood"
    finally:
        if started:  # a start that hangs holds what a close would wait for
            # (it waited forever before; 1-5 ms here when the machine is quiet)
            assert _within(10, "the close", stack.close) < 5.0


def test_a_stack_closes_around_a_hung_handler_and_names_it(
    caplog: pytest.LogCaptureFixture,
) -> None:
    release = threading.Event()

    def hanging(transport: Transport) -> Node:
        node = Node("stuck", transport)
        node.create_service(
            "~hang", SetBool, lambda r: release.wait(10) and SetBoolResponse(success=True)
        )
        return node

    options = StackOptions(bridge=False, service_timeout=0.3)
    stack = Stack(EMPTY_PLAN, options, extra_nodes=[hanging]).start()
    try:
        with pytest.raises(ServiceError, match=r"/stuck/hang did not answer within 0\.3 s"):
            stack.graph.call_service("/stuck/hang", SetBool, SetBoolRequest())
        closing = time.monotonic()
        with caplog.at_level("ERROR", logger="dronenav.stack"):
            stack.close()
        assert time.monotonic() - closing < 5.0  # not the handler's 10 s
        lines = [r.getMessage() for r in caplog.records if r.name.startswith("dronenav.stack")]
        assert any("/stuck is still in service /stuck/hang's handler" in line for line in lines)
    finally:
        release.set()
        stack.close()
