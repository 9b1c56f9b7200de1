"""One conformance suite for every registered transport.

Each test runs over every harness in ``tests/graph/transports.py`` (at least one per name in
``transport_names()``), through the :class:`Transport` interface only: topics, latching, queues,
services, parameters, timers, the clock, introspection and error reporting. Checks that wait
for something absent send a later message on the same path and wait for that one instead, so
no check depends on how long a transport takes.
"""

from __future__ import annotations

import math
import re
from collections.abc import Callable, Iterator
from typing import Any

import pytest

from dronenav.graph import (
    GraphError,
    NodeInfo,
    ServiceError,
    ServiceInfo,
    TopicInfo,
    TopicTypeError,
    Transport,
    transport_names,
)
from dronenav.msgs import (
    Bool,
    SetBool,
    SetBoolRequest,
    SetBoolResponse,
    String,
    Trigger,
    TriggerRequest,
    Vector3,
)
from tests.graph.transports import HARNESSES, Harness

#: Every check a harness may declare it cannot run (``Harness.limits``).
LIMITABLE = frozenset({"exact_queue_drop", "node_attribution"})

CASES = [
    pytest.param(cls, id=cls.id, marks=cls.marks)
    for name in sorted(HARNESSES)
    for cls in HARNESSES[name]
]


@pytest.fixture(params=CASES)
def harness(request: pytest.FixtureRequest) -> Harness:
    cls: type[Harness] = request.param
    return cls()


@pytest.fixture
def t(harness: Harness) -> Iterator[Transport]:
    with harness.open() as transport:
        yield transport


def able(check: str) -> pytest.MarkDecorator:
    """Run the test over only the harnesses that can check ``check``: a harness that declared
    it cannot (``Harness.limits``, with the reason) is left out at collection, visibly, not
    skipped at run time; ``test_declared_limits_are_known`` keeps the list honest."""
    assert check in LIMITABLE, f"unknown check {check}"
    cases = [
        pytest.param(cls, id=cls.id, marks=cls.marks)
        for name in sorted(HARNESSES)
        for cls in HARNESSES[name]
        if check not in cls.limits
    ]
    return pytest.mark.parametrize("harness", cases, indirect=True)


def test_declared_limits_are_known() -> None:
    for name in sorted(HARNESSES):
        for cls in HARNESSES[name]:
            unknown = sorted(set(cls.limits) - LIMITABLE)
            assert not unknown, f"{cls.id} declares limits no check knows: {unknown}"
            for check, reason in cls.limits.items():
                assert reason.strip(), f"{cls.id} gives no reason why it cannot check {check}"
    # the in-process graph is the reference: it runs every check
    assert all(not cls.limits for cls in HARNESSES["local"])


def join(t: Transport, name: str) -> list[str]:
    """Register node ``name``; the list collects what its error reporter hears."""
    errors: list[str] = []
    t.register_node(name, errors.append)
    return errors


def xs(msgs: list[Any]) -> list[float]:
    return [m.x for m in msgs]


def expect(harness: Harness, until: Callable[[], bool], what: Callable[[], str]) -> None:
    """Settle until ``until()`` holds, failing with ``what()`` when it never does."""
    assert harness.settle(until), what()


# --- the registry ---------------------------------------------------------------------------


def test_every_registered_transport_has_a_harness() -> None:
    names = transport_names()
    assert "local" in names
    missing = sorted(set(names) - set(HARNESSES))
    assert not missing, (
        f"registered transports without a harness in tests/graph/transports.py: {missing}"
    )
    stale = sorted(set(HARNESSES) - set(names))
    assert not stale, (
        f"harnesses for transports nobody registered: {stale} (dronenav's own entry points "
        "come from its installed metadata: reinstall with pip install -e .)"
    )
    for cls in (c for group in HARNESSES.values() for c in group):
        assert set(cls.limits) <= LIMITABLE, f"{cls.id} limits unknown checks"


# --- topics ---------------------------------------------------------------------------------


def test_publish_reaches_every_subscriber_in_order(harness: Harness, t: Transport) -> None:
    join(t, "/talker")
    join(t, "/listener")
    join(t, "/logger")
    got: list[Vector3] = []
    logged: list[Vector3] = []
    t.subscribe("/listener", "/chatter", Vector3, got.append, queue_size=10)
    t.subscribe("/logger", "/chatter", Vector3, logged.append, queue_size=10)
    pub = t.advertise("/talker", "/chatter", Vector3, latch=False, queue_size=10)
    assert pub.subscriber_count() == 2
    sent = [Vector3(x=float(i), y=-1.5, z=0.25) for i in range(1, 6)]
    for msg in sent:
        pub.publish(msg)
    expect(harness, lambda: len(got) == 5 and len(logged) == 5, lambda: f"got {got}, {logged}")
    assert got == sent, f"expected {sent} in publishing order, got {got}"
    assert logged == sent


def test_nan_crosses_the_transport(harness: Harness, t: Transport) -> None:
    join(t, "/a")
    got: list[Vector3] = []
    t.subscribe("/a", "/nan", Vector3, got.append, queue_size=0)
    t.advertise("/a", "/nan", Vector3, latch=False, queue_size=1).publish(
        Vector3(x=math.nan, y=1.5)
    )
    expect(harness, lambda: len(got) == 1, lambda: f"got {got}")
    assert math.isnan(got[0].x) and got[0].y == 1.5


def test_topic_types_must_agree(harness: Harness, t: Transport) -> None:
    join(t, "/n")
    pub = t.advertise("/n", "/goal", Vector3, latch=False, queue_size=10)
    both = (
        r"/goal.*geometry_msgs/Vector3.*std_msgs/Bool|/goal.*std_msgs/Bool.*geometry_msgs/Vector3"
    )
    with pytest.raises(TopicTypeError, match=both):
        t.subscribe("/n", "/goal", Bool, lambda m: None, queue_size=10)
    with pytest.raises(TopicTypeError, match=both):
        t.advertise("/n", "/goal", Bool, latch=False, queue_size=10)
    with pytest.raises(TopicTypeError, match="/goal"):
        pub.publish(Bool(data=True))  # type: ignore[arg-type]
    # The refusals changed nothing: the topic still carries Vector3 to a matching subscriber.
    assert t.topic_info("/goal").type == "geometry_msgs/Vector3"
    got: list[Vector3] = []
    t.subscribe("/n", "/goal", Vector3, got.append, queue_size=10)
    pub.publish(Vector3(x=4.0))
    expect(harness, lambda: xs(got) == [4.0], lambda: f"expected [4.0] on /goal, got {got}")


def test_bad_topic_names_are_refused(t: Transport) -> None:
    join(t, "/n")
    for bad in ("bad name", "/1st", "/a//b c", ""):
        with pytest.raises(GraphError, match="invalid graph name"):
            t.advertise("/n", bad, Vector3, latch=False, queue_size=10)
        with pytest.raises(GraphError, match="invalid graph name"):
            t.subscribe("/n", bad, Vector3, lambda m: None, queue_size=10)
    assert t.node_info("/n").publications == () and t.node_info("/n").subscriptions == ()


def test_latched_message_reaches_a_late_subscriber(harness: Harness, t: Transport) -> None:
    join(t, "/map_server")
    join(t, "/late")
    pub = t.advertise("/map_server", "/map", Vector3, latch=True, queue_size=1)
    pub.publish(Vector3(x=1.0))
    pub.publish(Vector3(x=2.0))
    assert t.latched_message("/map") == Vector3(x=2.0)
    got: list[Vector3] = []
    t.subscribe("/late", "/map", Vector3, got.append, queue_size=10)
    expect(harness, lambda: len(got) >= 1, lambda: "a late subscriber got no latched message")
    pub.publish(Vector3(x=3.0))
    expect(harness, lambda: len(got) >= 2, lambda: f"expected the latched 2.0, then 3.0: {got}")
    assert xs(got) == [2.0, 3.0], f"a late subscriber gets the last latched message only: {got}"
    assert t.latched_message("/map") == Vector3(x=3.0)


def test_unlatched_message_does_not_reach_a_late_subscriber(harness: Harness, t: Transport) -> None:
    join(t, "/talker")
    join(t, "/late")
    pub = t.advertise("/talker", "/chatter", Vector3, latch=False, queue_size=10)
    pub.publish(Vector3(x=1.0))
    assert t.latched_message("/chatter") is None
    got: list[Vector3] = []
    t.subscribe("/late", "/chatter", Vector3, got.append, queue_size=10)
    pub.publish(Vector3(x=2.0))
    expect(harness, lambda: 2.0 in xs(got), lambda: f"the message after subscribing: {got}")
    assert xs(got) == [2.0], f"an unlatched message sent before subscribing arrived: {got}"


def burst_on_a_timer(
    t: Transport, queue_size: int, count: int, publisher_queue: int = 20
) -> tuple[list[Vector3], list[bool]]:
    """``/talker`` publishes ``x = 0 .. count - 1`` on ``/v`` from one timer callback (with
    ``publisher_queue``), to a subscription of ``/listener`` with ``queue_size``: what arrives,
    and whether the burst ran. On the executor, nothing is delivered while the callback
    publishes."""
    join(t, "/talker")
    join(t, "/listener")
    got: list[Vector3] = []
    t.subscribe("/listener", "/v", Vector3, got.append, queue_size=queue_size)
    pub = t.advertise("/talker", "/v", Vector3, latch=False, queue_size=publisher_queue)
    done: list[bool] = []

    def burst() -> None:
        for i in range(count):
            pub.publish(Vector3(x=float(i)))
        done.append(True)

    t.create_timer("/talker", 0.01, burst, oneshot=True)
    return got, done


@able("exact_queue_drop")
def test_full_queue_drops_the_oldest(harness: Harness, t: Transport) -> None:
    got, burst_done = burst_on_a_timer(t, queue_size=3, count=10)
    # Messages arrive in order, so once the burst's last one is in, no other can follow.
    expect(harness, lambda: 9.0 in xs(got), lambda: f"the burst's last message: {xs(got)}")
    assert burst_done
    assert xs(got) == [7.0, 8.0, 9.0], (
        f"a queue of 3 keeps the newest 3 of a burst of 10, in order: got {xs(got)}"
    )


def test_a_burst_arrives_in_order_ending_with_the_newest(harness: Harness, t: Transport) -> None:
    # What holds wherever a full queue drops its oldest, however the burst is spread in time.
    got, _ = burst_on_a_timer(t, queue_size=3, count=10)
    expect(harness, lambda: 9.0 in xs(got), lambda: f"the burst's last message: {xs(got)}")
    received = xs(got)
    assert received == sorted(set(received)), f"out of order or repeated: {received}"
    assert len(received) >= 3, f"a queue of 3 kept fewer than 3 of a burst: {received}"


def test_queue_size_zero_keeps_every_message(harness: Harness, t: Transport) -> None:
    got, _ = burst_on_a_timer(t, queue_size=0, count=50, publisher_queue=0)
    expect(harness, lambda: len(got) == 50, lambda: f"expected 50 messages, got {len(got)}")
    assert xs(got) == [float(i) for i in range(50)]


def test_closed_subscription_and_publisher(harness: Harness, t: Transport) -> None:
    join(t, "/talker")
    join(t, "/a")
    join(t, "/b")
    got_a: list[Vector3] = []
    got_b: list[Vector3] = []
    sub_a = t.subscribe("/a", "/v", Vector3, got_a.append, queue_size=10)
    sub_b = t.subscribe("/b", "/v", Vector3, got_b.append, queue_size=10)
    pub = t.advertise("/talker", "/v", Vector3, latch=False, queue_size=10)
    pub.publish(Vector3(x=1.0))
    expect(harness, lambda: len(got_a) == len(got_b) == 1, lambda: f"{got_a}, {got_b}")
    sub_a.close()
    sub_a.close()  # closing twice is harmless
    assert pub.subscriber_count() == 1
    pub.publish(Vector3(x=2.0))
    expect(harness, lambda: len(got_b) == 2, lambda: f"/b still subscribed: {got_b}")
    assert xs(got_a) == [1.0], f"a closed subscription still received: {got_a}"
    pub.close()
    with pytest.raises(GraphError, match="/v"):
        pub.publish(Vector3(x=3.0))
    assert t.topic_info("/v").publishers == ()
    sub_b.close()
    names = [i.name for i in t.topic_infos()]
    assert "/v" not in names, f"a topic nobody uses is still listed: {names}"


def test_raising_subscriber_is_reported_and_others_carry_on(harness: Harness, t: Transport) -> None:
    bad_errors = join(t, "/bad")
    good_errors = join(t, "/good")
    seen_by_bad: list[Vector3] = []

    def explode_once(msg: Vector3) -> None:
        seen_by_bad.append(msg)
        if len(seen_by_bad) == 1:
            raise RuntimeError("boom")

    good: list[Vector3] = []
    t.subscribe("/bad", "/v", Vector3, explode_once, queue_size=10)
    t.subscribe("/good", "/v", Vector3, good.append, queue_size=10)
    pub = t.advertise("/good", "/v", Vector3, latch=False, queue_size=10)
    pub.publish(Vector3(x=7.0))
    expect(harness, lambda: bool(good) and bool(bad_errors), lambda: f"{good}, {bad_errors}")
    assert len(bad_errors) == 1, f"one failure, one report: {bad_errors}"
    assert "/v" in bad_errors[0] and "boom" in bad_errors[0], (
        f"the report names the topic and the error: {bad_errors[0]!r}"
    )
    assert good_errors == []
    pub.publish(Vector3(x=8.0))
    expect(harness, lambda: len(seen_by_bad) == 2, lambda: f"later messages: {seen_by_bad}")
    expect(harness, lambda: xs(good) == [7.0, 8.0], lambda: f"/good got {good}")
    assert len(bad_errors) == 1


# --- services -------------------------------------------------------------------------------


def _toggle(req: SetBoolRequest) -> SetBoolResponse:
    return SetBoolResponse(success=req.data, message=f"now {req.data}")


def test_service_call(t: Transport) -> None:
    join(t, "/server")
    t.advertise_service("/server", "/server/toggle", SetBool, _toggle)
    reply = t.call_service("/server/toggle", SetBool, SetBoolRequest(data=True))
    assert reply == SetBoolResponse(success=True, message="now True")
    reply = t.call_service("/server/toggle", None, SetBoolRequest(data=False))
    assert reply == SetBoolResponse(success=False, message="now False")


def test_unknown_service_names_the_known_ones(t: Transport) -> None:
    join(t, "/server")
    t.advertise_service("/server", "/server/toggle", SetBool, _toggle)
    t.advertise_service("/server", "/server/reset", Trigger, lambda r: Trigger.response())
    with pytest.raises(ServiceError, match=r"/nope.*/server/reset, /server/toggle"):
        t.call_service("/nope", SetBool, SetBoolRequest())
    with pytest.raises(ServiceError, match=r"/nope.*/server/reset, /server/toggle"):
        t.service_info("/nope")


def test_service_of_the_wrong_type_is_an_error(t: Transport) -> None:
    join(t, "/server")
    t.advertise_service("/server", "/toggle", SetBool, _toggle)
    with pytest.raises(ServiceError, match=r"/toggle.*std_srvs/SetBool.*std_srvs/Trigger"):
        t.call_service("/toggle", Trigger, TriggerRequest())
    with pytest.raises(ServiceError, match="/toggle"):
        t.call_service("/toggle", None, TriggerRequest())
    assert t.call_service("/toggle", SetBool, SetBoolRequest(data=True)).success is True


def test_service_answering_the_wrong_type_is_an_error(t: Transport) -> None:
    join(t, "/server")
    t.advertise_service("/server", "/odd", SetBool, lambda req: TriggerRequest())
    with pytest.raises(ServiceError, match=r"/odd.*std_srvs/SetBoolResponse"):
        t.call_service("/odd", SetBool, SetBoolRequest())


def test_a_second_provider_is_refused(t: Transport) -> None:
    join(t, "/one")
    join(t, "/two")
    t.advertise_service("/one", "/toggle", SetBool, _toggle)
    with pytest.raises(GraphError, match=r"/toggle.*/one"):
        t.advertise_service("/two", "/toggle", SetBool, _toggle)
    assert t.service_info("/toggle").provider == "/one"


def test_failing_service_is_an_error_for_the_caller_and_reported(
    harness: Harness, t: Transport
) -> None:
    server_errors = join(t, "/server")
    calls: list[bool] = []

    def fail_once(req: SetBoolRequest) -> SetBoolResponse:
        calls.append(req.data)
        if len(calls) == 1:
            raise ValueError("cannot")
        return _toggle(req)

    t.advertise_service("/server", "/s", SetBool, fail_once)
    with pytest.raises(ServiceError, match=r"/s.*cannot"):
        t.call_service("/s", SetBool, SetBoolRequest(data=True))
    expect(harness, lambda: bool(server_errors), lambda: "the provider heard of no failure")
    assert len(server_errors) == 1 and "/s" in server_errors[0] and "cannot" in server_errors[0], (
        f"the provider's report names the service and the error: {server_errors}"
    )
    # The transport keeps working: the same service answers, topics still flow.
    assert t.call_service("/s", SetBool, SetBoolRequest(data=True)).success is True
    got: list[Bool] = []
    t.subscribe("/server", "/ok", Bool, got.append, queue_size=10)
    t.advertise("/server", "/ok", Bool, latch=False, queue_size=10).publish(Bool(data=True))
    expect(harness, lambda: len(got) == 1, lambda: f"topics after a failed service: {got}")


def test_closed_service_is_gone(t: Transport) -> None:
    join(t, "/server")
    handle = t.advertise_service("/server", "/toggle", SetBool, _toggle)
    handle.close()
    handle.close()
    assert "/toggle" not in t.service_types()
    with pytest.raises(ServiceError, match="/toggle"):
        t.call_service("/toggle", SetBool, SetBoolRequest())
    t.advertise_service("/server", "/toggle", SetBool, _toggle)  # the name is free again
    assert t.call_service("/toggle", SetBool, SetBoolRequest(data=True)).success is True


# --- parameters -----------------------------------------------------------------------------


def test_parameters(t: Transport) -> None:
    t.set_param("/conf/rate", 10)
    t.set_param("/conf/gain", 0.5)
    t.set_param("/conf/name", "astar")
    t.set_param("/conf/flag", True)
    t.set_param("/conf/cage", {"x": 4.0, "y": [1, 2, 3], "inner": {"z": "deep"}})
    assert t.get_param("/conf/rate") == 10
    assert t.get_param("/conf/gain") == 0.5
    assert t.get_param("/conf/name") == "astar"
    assert t.get_param("/conf/flag") is True
    assert t.get_param("/conf/cage/y") == [1, 2, 3]
    assert t.get_param("/conf/cage") == {"x": 4.0, "y": [1, 2, 3], "inner": {"z": "deep"}}
    assert t.has_param("/conf/cage/inner") and t.has_param("/conf")
    assert not t.has_param("/conf/nope") and not t.has_param("/elsewhere")
    names = [n for n in t.param_names() if n.startswith("/conf/")]
    assert names == [
        "/conf/cage/inner/z",
        "/conf/cage/x",
        "/conf/cage/y",
        "/conf/flag",
        "/conf/gain",
        "/conf/name",
        "/conf/rate",
    ], f"param_names lists every leaf, sorted: {names}"
    t.set_param("/conf/rate", 20)
    assert t.get_param("/conf/rate") == 20
    t.delete_param("/conf/cage")
    assert not t.has_param("/conf/cage/x") and not t.has_param("/conf/cage")
    assert t.get_param("/conf") == {"flag": True, "gain": 0.5, "name": "astar", "rate": 20}
    with pytest.raises(KeyError):
        t.get_param("/conf/cage/x")
    with pytest.raises(KeyError):
        t.delete_param("/conf/cage")
    t.delete_param("/conf")
    assert not any(n.startswith("/conf/") for n in t.param_names())


# --- timers and the clock -------------------------------------------------------------------


def test_periodic_timer_ticks_once_per_period(harness: Harness, t: Transport) -> None:
    join(t, "/n")
    period, span = 0.0625, 1.0
    stamps: list[float] = []
    start = t.now()
    handle = t.create_timer("/n", period, lambda: stamps.append(t.now()))
    harness.let_time_pass(span)
    handle.close()
    within = [s for s in stamps if s <= start + span + 1e-9]
    expected = round(span / period)
    assert len(within) <= expected, f"more than one tick per {period} s: {within}"
    fewest = math.floor(expected * (1 - harness.missed_ticks))
    assert len(within) >= fewest, f"expected {expected} ticks in {span} s, got {len(within)}"
    assert stamps == sorted(stamps)
    assert all(s >= start + period - 1e-9 for s in stamps), "a tick came before its period"


def test_oneshot_timer_fires_once(harness: Harness, t: Transport) -> None:
    join(t, "/n")
    stamps: list[float] = []
    start = t.now()
    t.create_timer("/n", 0.05, lambda: stamps.append(t.now()), oneshot=True)
    harness.let_time_pass(0.4)
    assert len(stamps) == 1, f"a oneshot timer fired {len(stamps)} times"
    assert stamps[0] >= start + 0.05 - 1e-9


def test_cancelled_timer_stops(harness: Harness, t: Transport) -> None:
    join(t, "/n")
    ticks: list[float] = []
    handle = t.create_timer("/n", 0.02, lambda: ticks.append(t.now()))
    expect(harness, lambda: len(ticks) >= 2, lambda: f"the timer ticked {len(ticks)} times")
    handle.close()
    count = len(ticks)
    harness.let_time_pass(0.2)
    assert len(ticks) == count, f"a cancelled timer ticked {len(ticks) - count} more times"
    handle.close()


def test_timers_fire_in_time_order(harness: Harness, t: Transport) -> None:
    join(t, "/n")
    fired: list[tuple[str, float]] = []
    start = t.now()
    for name, delay in (("third", 0.3), ("first", 0.1), ("second", 0.2)):
        t.create_timer("/n", delay, lambda n=name: fired.append((n, t.now())), oneshot=True)
    expect(harness, lambda: len(fired) == 3, lambda: f"fired: {fired}")
    assert [n for n, _ in fired] == ["first", "second", "third"], f"fired out of order: {fired}"
    for (name, stamp), delay in zip(fired, (0.1, 0.2, 0.3), strict=True):
        assert stamp >= start + delay - 1e-9, f"{name} fired at {stamp - start} s, before {delay}"


def test_raising_timer_is_reported(harness: Harness, t: Transport) -> None:
    errors = join(t, "/n")

    def fail() -> None:
        raise RuntimeError("tick failed")

    t.create_timer("/n", 0.02, fail, oneshot=True)
    expect(harness, lambda: bool(errors), lambda: "a failing timer was not reported")
    assert "tick failed" in errors[0], errors


def test_bad_timer_periods_are_refused(t: Transport) -> None:
    join(t, "/n")
    for period in (0.0, -1.0, math.inf, math.nan):
        with pytest.raises(GraphError, match="period"):
            t.create_timer("/n", period, lambda: None)


def test_clock_is_monotone_and_runs(harness: Harness, t: Transport) -> None:
    readings = [t.now() for _ in range(200)]
    assert readings == sorted(readings), "now() went backwards"
    before = t.now()
    harness.let_time_pass(0.2)
    after = t.now()
    assert after >= before + 0.2 - 1e-9, f"0.2 s passed but now() moved {after - before} s"


def test_graph_time_reads_the_graph_clock(harness: Harness, t: Transport) -> None:
    before = t.graph_time()
    harness.let_time_pass(0.2)
    after = t.graph_time()
    assert after >= before + 0.2 - 1e-6, f"0.2 s passed but graph_time() moved {after - before} s"
    assert math.isfinite(after) and after >= 0.0


# --- sync -----------------------------------------------------------------------------------


def test_sync_returns_once_what_was_sent_is_applied(t: Transport) -> None:
    join(t, "/a")
    pub = t.advertise("/a", "/synced", Vector3, latch=True, queue_size=1)
    pub.publish(Vector3(x=1.0))
    t.set_param("/synced/p", 3)
    t.advertise_service("/a", "/a/synced", SetBool, _toggle)
    t.sync()
    assert t.topic_types()["/synced"] == "geometry_msgs/Vector3"
    assert t.get_param("/synced/p") == 3
    assert "/a/synced" in t.service_names()
    t.sync()  # nothing failed since the last sync: nothing to raise
    t.delete_param("/synced")


# --- nodes and introspection ----------------------------------------------------------------


def test_node_names_are_unique(t: Transport) -> None:
    join(t, "/twin")
    with pytest.raises(GraphError, match="/twin"):
        t.register_node("/twin")
    assert t.node_names().count("/twin") == 1


def test_introspection(harness: Harness, t: Transport) -> None:
    join(t, "/b")
    join(t, "/a")
    assert [n for n in t.node_names() if n in ("/a", "/b")] == ["/a", "/b"]
    pub = t.advertise("/a", "/x", Vector3, latch=True, queue_size=1)
    t.advertise("/a", "/plain", String, latch=False, queue_size=1)
    sub = t.subscribe("/b", "/x", Vector3, lambda m: None, queue_size=1)
    t.subscribe("/b", "/heard", Bool, lambda m: None, queue_size=1)
    t.advertise_service("/a", "/a/toggle", SetBool, _toggle)
    pub.publish(Vector3(x=5.0))
    assert t.node_info("/a") == NodeInfo("/a", ("/plain", "/x"), (), ("/a/toggle",))
    assert t.node_info("/b") == NodeInfo("/b", (), ("/heard", "/x"), ())
    infos = {i.name: i for i in t.topic_infos()}
    kinds = {n: (infos[n].type, infos[n].latched) for n in ("/heard", "/plain", "/x") if n in infos}
    assert kinds == {
        "/heard": ("std_msgs/Bool", False),
        "/plain": ("std_msgs/String", False),
        "/x": ("geometry_msgs/Vector3", True),
    }, f"topic types and latching: {kinds}"
    assert t.topic_info("/x").latched is True
    assert [s for s in t.service_infos() if s.name == "/a/toggle"] == [
        ServiceInfo("/a/toggle", "std_srvs/SetBool", "/a")
    ]
    assert t.service_info("/a/toggle") == ServiceInfo("/a/toggle", "std_srvs/SetBool", "/a")
    assert t.service_types()["/a/toggle"] == "std_srvs/SetBool"
    types = t.topic_types()
    assert types == {i.name: i.type for i in t.topic_infos()}, f"topic_types: {types}"
    assert list(types) == sorted(types)
    names = t.service_names()
    assert names == [s.name for s in t.service_infos()] and "/a/toggle" in names
    assert names == sorted(names)
    assert t.latched_message("/x") == Vector3(x=5.0)
    assert t.latched_message("/plain") is None
    with pytest.raises(GraphError, match=r"unknown topic /nothing.*/x"):
        t.topic_info("/nothing")
    with pytest.raises(GraphError, match=r"/nobody.*/a, /b"):
        t.node_info("/nobody")

    sub.close()
    assert t.node_info("/b").subscriptions == ("/heard",)
    t.unregister_node("/a")
    assert "/a" not in t.node_names() and "/b" in t.node_names()
    names = {i.name for i in t.topic_infos()}
    assert "/x" not in names and "/plain" not in names, f"/a's topics outlived it: {names}"
    assert t.latched_message("/x") is None
    assert "/a/toggle" not in t.service_types()
    with pytest.raises(ServiceError, match="/a/toggle"):
        t.call_service("/a/toggle", SetBool, SetBoolRequest())


@able("node_attribution")
def test_topic_infos_name_publishing_and_subscribing_nodes(harness: Harness, t: Transport) -> None:
    join(t, "/a")
    join(t, "/b")
    t.advertise("/a", "/x", Vector3, latch=True, queue_size=1)
    t.advertise("/a", "/plain", String, latch=False, queue_size=1)
    sub = t.subscribe("/b", "/x", Vector3, lambda m: None, queue_size=1)
    t.subscribe("/b", "/heard", Bool, lambda m: None, queue_size=1)
    infos = [i for i in t.topic_infos() if i.name in ("/heard", "/plain", "/x")]
    assert infos == [
        TopicInfo("/heard", "std_msgs/Bool", (), ("/b",), False),
        TopicInfo("/plain", "std_msgs/String", ("/a",), (), False),
        TopicInfo("/x", "geometry_msgs/Vector3", ("/a",), ("/b",), True),
    ], f"topic_infos: {infos}"
    assert t.topic_info("/x") == infos[2]
    sub.close()
    assert t.topic_info("/x").subscribers == ()


def test_unregistered_node_leaves_nothing_running(harness: Harness, t: Transport) -> None:
    join(t, "/gone")
    join(t, "/stays")
    ticks: list[float] = []
    got: list[Vector3] = []
    t.create_timer("/gone", 0.02, lambda: ticks.append(t.now()))
    t.subscribe("/gone", "/v", Vector3, got.append, queue_size=10)
    kept: list[Vector3] = []
    t.subscribe("/stays", "/v", Vector3, kept.append, queue_size=10)
    expect(harness, lambda: len(ticks) >= 1, lambda: "the timer never ticked")
    t.unregister_node("/gone")
    count = len(ticks)
    t.advertise("/stays", "/v", Vector3, latch=False, queue_size=10).publish(Vector3(x=1.0))
    expect(harness, lambda: len(kept) == 1, lambda: f"/stays got {kept}")
    harness.let_time_pass(0.1)
    assert len(ticks) == count, "a timer of an unregistered node still ticks"
    assert got == [], f"an unregistered node's subscription still received: {got}"
    assert "/gone" not in t.node_names()
    with pytest.raises(GraphError, match=re.escape("/gone")):
        t.node_info("/gone")


@able("node_attribution")
def test_node_names_are_normalised_everywhere(harness: Harness, t: Transport) -> None:
    join(t, "/ns/cam/")
    t.advertise("ns/cam", "/img", String, latch=False, queue_size=1)
    t.subscribe("/ns/cam", "/cmd", Bool, lambda m: None, queue_size=1)
    assert "/ns/cam" in t.node_names()
    assert t.node_info("/ns/cam/") == NodeInfo("/ns/cam", ("/img",), ("/cmd",), ())
    assert t.topic_info("/img").publishers == ("/ns/cam",)
    t.unregister_node("ns/cam/")
    names = {i.name for i in t.topic_infos()}
    assert not names & {"/img", "/cmd"}, f"the node's topics outlived it: {names}"
