"""Service calls on the in-process graph: a handler that never answers fails its call within
``service_timeout`` and stops neither the clock nor the other nodes."""

from __future__ import annotations

import threading
import time

import pytest

from dronenav.graph import Clock, ClockMode, LocalGraph, Node, ParameterError, ServiceError
from dronenav.graph.local import LocalOptions
from dronenav.msgs import SetBool, SetBoolRequest, SetBoolResponse


def _ticking(graph: LocalGraph) -> list[float]:
    ticks: list[float] = []
    Node("ticker", graph).create_timer(0.01, lambda: ticks.append(graph.now()))
    return ticks


def test_a_handler_that_never_answers_fails_its_call_and_the_clock_runs_on() -> None:
    graph = LocalGraph(Clock(ClockMode.WALL), service_timeout=0.5)
    never = threading.Event()
    provider = Node("provider", graph)
    provider.create_service(
        "/hung",
        SetBool,
        lambda request: never.wait(10) and SetBoolResponse(),  # type: ignore[return-value]
        concurrent=True,
    )
    ticks = _ticking(graph)
    graph.start()
    try:
        for _ in range(3):  # repeatably: each call costs its caller the timeout, no one else
            before, started = len(ticks), time.monotonic()
            with pytest.raises(ServiceError, match=r"/hung did not answer within 0\.5 s"):
                graph.call_service("/hung", SetBool, SetBoolRequest())
            assert 0.45 < time.monotonic() - started < 3
            assert len(ticks) - before >= 10, "the executor stood still during the call"
    finally:
        never.set()
        graph.shutdown()


def test_a_serialized_handler_that_outlasts_its_caller_is_abandoned() -> None:
    graph = LocalGraph(Clock(ClockMode.WALL), service_timeout=0.3)
    calls: list[bool] = []
    busy = threading.Event()

    def stall() -> None:  # a callback that holds the executor longer than the timeout
        busy.set()
        time.sleep(0.6)

    node = Node("node", graph)
    node.create_service(
        "/quick", SetBool, lambda r: calls.append(r.data) or SetBoolResponse(success=True)
    )
    node.create_timer(0.05, stall, oneshot=True)
    graph.start()
    try:
        assert busy.wait(5)
        with pytest.raises(ServiceError, match=r"did not answer within 0\.3 s"):
            graph.call_service("/quick", SetBool, SetBoolRequest(data=True))
        time.sleep(0.5)
        assert calls == []  # its caller gave up before the executor was free: not run late
        answer = graph.call_service("/quick", SetBool, SetBoolRequest(data=False))
        assert isinstance(answer, SetBoolResponse) and answer.success and calls == [False]
    finally:
        graph.shutdown()


def test_a_call_from_a_callback_or_a_handler_runs_at_once() -> None:
    graph = LocalGraph(service_timeout=0.5)
    node = Node("node", graph)
    node.create_service("/inner", SetBool, lambda r: SetBoolResponse(message="inner"))
    node.create_service(
        "/outer",
        SetBool,
        lambda r: SetBoolResponse(message="outer+" + graph.call_service("/inner", SetBool).message),
    )
    heard: list[str] = []
    node.create_timer(
        0.1, lambda: heard.append(graph.call_service("/outer", SetBool).message), oneshot=True
    )
    graph.spin(0.2)
    assert heard == ["outer+inner"]
    assert graph.call_service("/outer", SetBool).message == "outer+inner"  # type: ignore[attr-defined]


def test_a_failing_handler_is_the_callers_error() -> None:
    graph = LocalGraph()
    Node("node", graph).create_service("/bad", SetBool, lambda r: 1 / 0)
    with pytest.raises(ServiceError, match="service /bad failed: division by zero"):
        graph.call_service("/bad", SetBool, SetBoolRequest())


@pytest.mark.parametrize("seconds", [0, -1, float("inf"), float("nan")])
def test_the_service_timeout_is_positive_finite_seconds(seconds: float) -> None:
    with pytest.raises(ParameterError, match="service_timeout must be positive finite seconds"):
        LocalGraph(service_timeout=seconds)
    with pytest.raises(ValueError, match="service_timeout"):
        LocalOptions(service_timeout=seconds)


def test_a_serialized_handler_that_hangs_is_named_in_the_log(
    caplog: pytest.LogCaptureFixture,
) -> None:
    # Python cannot stop the thread: its node waits for the handler, and the log says which.
    graph = LocalGraph(Clock(ClockMode.WALL), service_timeout=0.3)
    release = threading.Event()
    Node("provider", graph).create_service(
        "/stuck",
        SetBool,
        lambda request: release.wait(10) and SetBoolResponse(),  # type: ignore[return-value]
    )
    graph.start()
    try:
        with caplog.at_level("WARNING", logger="dronenav.graph"):
            with pytest.raises(ServiceError, match=r"/stuck did not answer within 0\.3 s"):
                graph.call_service("/stuck", SetBool, SetBoolRequest())
            held = [r.getMessage() for r in caplog.records if r.levelname == "ERROR"]
            assert len(held) == 1, held
            assert "/stuck's handler has run for 0.3 s" in held[0]
            assert "holds its node: /provider's callbacks and timers wait" in held[0]
            assert "the other nodes run on" in held[0] and "concurrent" in held[0]
            release.set()
            deadline = time.monotonic() + 5
            while time.monotonic() < deadline and not any(
                "ended after its caller gave up" in r.getMessage() for r in caplog.records
            ):
                time.sleep(0.02)
        assert any("ended after its caller gave up" in r.getMessage() for r in caplog.records)
    finally:
        release.set()
        graph.shutdown()
