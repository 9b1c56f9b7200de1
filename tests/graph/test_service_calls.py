"""Service calls on the in-process graph: a handler that never answers fails its call within
``service_timeout`` and stops neither the clock nor the other nodes."""

from __future__ import annotations

import itertools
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


def _hang_in_a_thread(graph: LocalGraph, service: str) -> tuple[threading.Thread, list[str]]:
    """Call ``service`` from a thread of its own (as the bridge does); its errors are kept."""
    failed: list[str] = []

    def call() -> None:
        try:
            graph.call_service(service, SetBool, SetBoolRequest())
        except ServiceError as exc:
            failed.append(str(exc))

    caller = threading.Thread(target=call, daemon=True)
    caller.start()
    return caller, failed


def test_a_hung_serialized_handler_stalls_only_its_own_node() -> None:
    # A handler that never answers holds its node, not the graph: a 20 Hz publisher and its
    # subscriber on other nodes keep their rate while it hangs for 3 s.
    graph = LocalGraph(Clock(ClockMode.WALL), service_timeout=0.5)
    release, entered = threading.Event(), threading.Event()

    def hang(request: SetBoolRequest) -> SetBoolResponse:
        entered.set()
        release.wait(10.0)  # hung until the test lets it go (well past its 3 s of checks)
        return SetBoolResponse(success=True)

    provider = Node("provider", graph)
    provider.create_service("/hang", SetBool, hang)
    own_ticks: list[float] = []
    provider.create_timer(0.05, lambda: own_ticks.append(time.monotonic()))
    talker, listener = Node("talker", graph), Node("listener", graph)
    pub = talker.create_publisher("/chatter", SetBoolRequest)
    talker.create_timer(0.05, lambda: pub.publish(SetBoolRequest(data=True)))
    heard: list[float] = []
    listener.create_subscription(
        "/chatter", SetBoolRequest, lambda m: heard.append(time.monotonic())
    )
    graph.start()
    try:
        caller, failed = _hang_in_a_thread(graph, "/hang")
        assert entered.wait(5), "the handler never ran"
        began = time.monotonic()
        caller.join(timeout=5)
        assert failed and "/hang did not answer within 0.5 s" in failed[0]
        time.sleep(max(0.0, 3.0 - (time.monotonic() - began)))
        ended = time.monotonic()
        during = [t for t in heard if began <= t <= ended]
        # (0 of 60 while the graph was held; on a loaded machine missed ticks are skipped)
        assert len(during) >= 0.7 * 3.0 * 20, f"{len(during)} of 60 messages in 3 s"
        # its own node waits: none of its ticks ran while its handler did
        assert not [t for t in own_ticks if began + 0.1 <= t <= ended - 0.2], own_ticks
        assert graph.hung_handlers() and graph.hung_handlers()[0][:2] == ("/provider", "/hang")
    finally:
        release.set()
    deadline = time.monotonic() + 5
    while graph.hung_handlers() and time.monotonic() < deadline:
        time.sleep(0.02)
    resumed = len(own_ticks)
    time.sleep(0.3)
    graph.shutdown()
    assert len(own_ticks) > resumed, "the node's timer did not come back once its handler ended"
    assert graph.hung_handlers() == []


def test_a_nodes_callbacks_and_its_handlers_never_run_at_once() -> None:
    graph = LocalGraph(Clock(ClockMode.WALL), service_timeout=2.0)
    node, other = Node("node", graph), Node("other", graph)
    inside: list[str] = []
    overlaps: list[str] = []
    counts = {"tick": 0, "handler": 0}

    def enter(what: str) -> None:
        if inside:
            overlaps.append(f"{what} inside {inside[0]}")
        inside.append(what)
        time.sleep(0.002)
        inside.pop()

    def tick() -> None:
        counts["tick"] += 1
        enter("tick")

    def handle(request: SetBoolRequest) -> SetBoolResponse:
        counts["handler"] += 1
        enter("handler")
        return SetBoolResponse(success=True)

    node.create_timer(0.005, tick)
    node.create_service("/serial", SetBool, handle)
    other_ticks: list[float] = []
    other.create_timer(0.005, lambda: other_ticks.append(graph.now()))
    graph.start()
    try:
        until = time.monotonic() + 0.6

        def call_for_a_while() -> None:
            while time.monotonic() < until:
                graph.call_service("/serial", SetBool)

        callers = [threading.Thread(target=call_for_a_while) for _ in range(3)]
        for caller in callers:
            caller.start()
        for caller in callers:
            caller.join(timeout=20)
        assert not any(c.is_alive() for c in callers)
    finally:
        graph.shutdown()
    # calls one after the other do not starve the node: its timer gets its turns between them
    assert counts["handler"] >= 10 and counts["tick"] >= 10 and other_ticks, counts
    assert overlaps == []


def test_on_a_simulated_clock_a_busy_node_misses_no_tick() -> None:
    # A handler runs at one instant of simulated time: the clock does not pass its node's
    # next tick until it returns (within service_timeout), so the node's ticks stay evenly
    # spaced, as on a run with no call at all.
    graph = LocalGraph(Clock(ClockMode.SIM), service_timeout=2.0)
    node = Node("node", graph)
    ticks: list[float] = []
    node.create_timer(0.01, lambda: ticks.append(graph.now()))
    node.create_service("/slow", SetBool, lambda r: time.sleep(0.3) or SetBoolResponse())
    graph.start()
    try:
        deadline = time.monotonic() + 5
        while len(ticks) < 5 and time.monotonic() < deadline:
            time.sleep(0.001)
        held_at = graph.now()
        began = time.monotonic()
        graph.call_service("/slow", SetBool)
        assert time.monotonic() - began >= 0.3
        while (
            len(ticks) < 5 + len([t for t in ticks if t <= held_at]) and time.monotonic() < deadline
        ):
            time.sleep(0.001)
    finally:
        graph.shutdown()
    gaps = {round(b - a, 9) for a, b in itertools.pairwise(ticks)}
    assert gaps == {0.01}, sorted(gaps)[:5]


def test_on_a_simulated_clock_time_goes_on_without_a_hung_node() -> None:
    graph = LocalGraph(Clock(ClockMode.SIM), service_timeout=0.3)
    release = threading.Event()
    hung, other = Node("hung", graph), Node("other", graph)
    hung_ticks: list[float] = []
    hung.create_timer(0.01, lambda: hung_ticks.append(graph.now()))
    hung.create_service(
        "/hang", SetBool, lambda r: release.wait(5) and SetBoolResponse(success=True)
    )
    other_ticks: list[float] = []
    other.create_timer(0.01, lambda: other_ticks.append(graph.now()))
    graph.start()
    try:
        caller, failed = _hang_in_a_thread(graph, "/hang")
        caller.join(timeout=5)
        assert failed and "did not answer within 0.3 s" in failed[0]
        given_up_at, hung_count = graph.now(), len(hung_ticks)
        time.sleep(0.2)
        assert graph.now() > given_up_at + 1.0, "the simulated clock stood still"
        assert len(hung_ticks) == hung_count, "the hung node ran while its handler hung"
        assert other_ticks[-1] > given_up_at + 1.0
    finally:
        release.set()
        deadline = time.monotonic() + 5
        while graph.hung_handlers() and time.monotonic() < deadline:
            time.sleep(0.01)
        came_back = len(hung_ticks)
        time.sleep(0.1)
        graph.shutdown()
    assert len(hung_ticks) > came_back, "the node's ticks did not resume"


def test_a_handler_learns_whether_its_caller_still_waits() -> None:
    graph = LocalGraph(service_timeout=0.3)
    node = Node("node", graph)
    heard: list[bool] = []

    def committing(request: SetBoolRequest) -> SetBoolResponse:
        heard.append(node.caller_waits(commit=True))
        # past the timeout, within one more: the caller was promised the answer
        time.sleep(0.45)
        return SetBoolResponse(success=True)

    def late(request: SetBoolRequest) -> SetBoolResponse:
        time.sleep(0.6)
        heard.append(node.caller_waits(commit=True))
        return SetBoolResponse(success=True)

    node.create_service("/committing", SetBool, committing)
    node.create_service("/late", SetBool, late, concurrent=True)
    answer = graph.call_service("/committing", SetBool)
    assert isinstance(answer, SetBoolResponse) and answer.success and heard == [True]
    with pytest.raises(ServiceError, match=r"/late did not answer within 0\.3 s"):
        graph.call_service("/late", SetBool)
    deadline = time.monotonic() + 5
    while len(heard) < 2 and time.monotonic() < deadline:
        time.sleep(0.01)
    assert heard == [True, False]  # told its caller had gone: it can leave undone what it does
    # a call from a callback has a caller that always waits
    node.create_service("/asks", SetBool, lambda r: SetBoolResponse(success=node.caller_waits()))
    node.create_timer(
        0.1, lambda: heard.append(graph.call_service("/asks", SetBool).success), oneshot=True
    )
    graph.spin(0.2)
    assert heard == [True, False, True]


def test_a_handler_called_from_a_handler_whose_caller_gave_up_is_still_waited_for() -> None:
    # The inner call is made on the outer handler's thread, which waits for its answer: its
    # handler must hear that, whatever became of the outer call's own caller.
    graph = LocalGraph(service_timeout=0.3)
    node = Node("node", graph)
    heard: list[bool] = []
    inner_done = threading.Event()

    def inner(request: SetBoolRequest) -> SetBoolResponse:
        heard.append(node.caller_waits())
        return SetBoolResponse(success=True)

    def outer(request: SetBoolRequest) -> SetBoolResponse:
        time.sleep(0.5)  # past the timeout: the outer caller has given up
        answer = graph.call_service("/inner", SetBool, SetBoolRequest(data=True))
        inner_done.set()
        return answer

    node.create_service("/inner", SetBool, inner, concurrent=True)
    node.create_service("/outer", SetBool, outer)  # serialized: it answers the inner call itself
    try:
        with pytest.raises(ServiceError, match=r"/outer did not answer within 0\.3 s"):
            graph.call_service("/outer", SetBool, SetBoolRequest(data=True))
        assert inner_done.wait(5), "the inner call never ended"
        assert heard == [True]
    finally:
        graph.shutdown()
