from __future__ import annotations

import dataclasses
import threading
import time

import pytest

from dronenav.graph import (
    Clock,
    ClockMode,
    GraphError,
    LocalGraph,
    Node,
    ParameterError,
    ServiceError,
    TopicTypeError,
)
from dronenav.msgs import Bool, Log, SetBool, SetBoolRequest, SetBoolResponse, Vector3


@pytest.fixture
def graph() -> LocalGraph:
    return LocalGraph()


def test_publish_reaches_subscriber_in_order(graph: LocalGraph) -> None:
    talker, listener = Node("talker", graph), Node("listener", graph)
    got: list[float] = []
    listener.create_subscription("/chatter", Vector3, lambda m: got.append(m.x))
    pub = talker.create_publisher("/chatter", Vector3)
    for x in (1.0, 2.0, 3.0):
        pub.publish(Vector3(x=x))
    assert got == []  # delivery happens on the executor, not inside publish
    graph.spin()
    assert got == [1.0, 2.0, 3.0]


def test_type_mismatch_is_an_error(graph: LocalGraph) -> None:
    node = Node("n", graph)
    pub = node.create_publisher("/goal", Vector3)
    with pytest.raises(
        TopicTypeError, match=r"/goal carries geometry_msgs/Vector3, not std_msgs/Bool"
    ):
        node.create_subscription("/goal", Bool, lambda m: None)
    with pytest.raises(TopicTypeError, match="/goal"):
        pub.publish(Bool(data=True))  # type: ignore[arg-type]


def test_latched_topic_reaches_late_subscriber(graph: LocalGraph) -> None:
    node = Node("map_server", graph)
    node.create_publisher("/flag", Bool, latch=True).publish(Bool(data=True))
    graph.spin()
    got: list[bool] = []
    Node("late", graph).create_subscription("/flag", Bool, lambda m: got.append(m.data))
    graph.spin()
    assert got == [True]


def test_full_queue_drops_the_oldest(graph: LocalGraph) -> None:
    node = Node("n", graph)
    got: list[float] = []
    node.create_subscription("/v", Vector3, lambda m: got.append(m.x), queue_size=2)
    pub = node.create_publisher("/v", Vector3)
    for x in range(5):
        pub.publish(Vector3(x=x))
    graph.spin()
    assert got == [3.0, 4.0]


def test_raising_callback_is_logged_and_others_carry_on(graph: LocalGraph) -> None:
    bad, good, watcher = Node("bad", graph), Node("good", graph), Node("watcher", graph)
    logs: list[Log] = []
    watcher.create_subscription("/rosout", Log, logs.append, queue_size=0)

    def explode(msg: Vector3) -> None:
        raise RuntimeError("boom")

    got: list[float] = []
    bad.create_subscription("/v", Vector3, explode)
    good.create_subscription("/v", Vector3, lambda m: got.append(m.x))
    good.create_publisher("/v", Vector3).publish(Vector3(x=7))
    graph.spin()
    assert got == [7.0]
    errors = [entry for entry in logs if entry.level == Log.ERROR]
    assert len(errors) == 1
    assert errors[0].name == "/bad"
    assert "/v" in errors[0].msg and "boom" in errors[0].msg


def test_sim_timers_run_in_time_order_without_waiting(graph: LocalGraph) -> None:
    node = Node("n", graph)
    ticks: list[tuple[str, float]] = []
    node.create_rate(10, lambda: ticks.append(("fast", round(node.now(), 6))))
    node.create_timer(0.25, lambda: ticks.append(("slow", round(node.now(), 6))))
    graph.spin(0.5)
    assert ticks == [
        ("fast", 0.1),
        ("fast", 0.2),
        ("slow", 0.25),
        ("fast", 0.3),
        ("fast", 0.4),
        ("slow", 0.5),
        ("fast", 0.5),
    ] or ticks == [
        ("fast", 0.1),
        ("fast", 0.2),
        ("slow", 0.25),
        ("fast", 0.3),
        ("fast", 0.4),
        ("fast", 0.5),
        ("slow", 0.5),
    ]
    assert graph.now() == pytest.approx(0.5)


@pytest.mark.slow
def test_an_hour_of_sim_time_is_fast(graph: LocalGraph) -> None:
    node = Node("n", graph)
    count = [0]
    node.create_rate(50, lambda: count.__setitem__(0, count[0] + 1))
    graph.spin(3600.0)
    assert count[0] == pytest.approx(180_000, abs=1)


def test_spin_until(graph: LocalGraph) -> None:
    node = Node("n", graph)
    node.create_rate(10, lambda: None)
    graph.spin(100, until=lambda: graph.now() >= 2.0)
    assert graph.now() == pytest.approx(2.0)


def test_oneshot_timer(graph: LocalGraph) -> None:
    node = Node("n", graph)
    hits: list[float] = []
    node.create_timer(1.5, lambda: hits.append(node.now()), oneshot=True)
    graph.spin(10)
    assert hits == [pytest.approx(1.5)]


def test_services(graph: LocalGraph) -> None:
    server, client = Node("server", graph), Node("client", graph)
    server.create_service(
        "~toggle", SetBool, lambda req: SetBoolResponse(success=True, message=f"now {req.data}")
    )
    reply = client.call_service("/server/toggle", SetBoolRequest(data=True), SetBool)
    assert isinstance(reply, SetBoolResponse)
    assert reply.message == "now True"
    with pytest.raises(ServiceError, match=r"no service /nope; services: /server/toggle"):
        client.call_service("/nope", SetBoolRequest())


def test_failing_service_is_an_error_for_the_caller(graph: LocalGraph) -> None:
    server = Node("server", graph)

    def fail(req: SetBoolRequest) -> SetBoolResponse:
        raise ValueError("cannot")

    server.create_service("/s", SetBool, fail)
    with pytest.raises(ServiceError, match="service /s failed: cannot"):
        graph.call_service("/s", SetBool, SetBoolRequest())


def test_names_namespaces_and_remaps(graph: LocalGraph) -> None:
    node = Node("planner", graph, namespace="/uav", remaps={"goal": "/other/goal"})
    assert node.name == "/uav/planner"
    assert node.resolve("~safe_distance") == "/uav/planner/safe_distance"
    assert node.resolve("input/goal") == "/uav/input/goal"
    assert node.resolve("goal") == "/other/goal"
    assert node.resolve("/abs") == "/abs"
    with pytest.raises(GraphError, match="invalid graph name"):
        node.resolve("bad name")


def test_duplicate_node_name_is_refused(graph: LocalGraph) -> None:
    Node("twin", graph)
    with pytest.raises(GraphError, match="already running"):
        Node("twin", graph)


@dataclasses.dataclass(frozen=True)
class _CageParams:
    safe_distance: int = 1
    cage_x: float = dataclasses.field(default=10.0, metadata={"ros_name": "virtual_cage/x"})
    planner: str = "astar"

    def __post_init__(self) -> None:
        if self.safe_distance < 0:
            raise ValueError(f"safe_distance must be >= 0, got {self.safe_distance}")


def test_typed_parameters(graph: LocalGraph) -> None:
    graph.set_param("/n/safe_distance", 2)
    graph.set_param("/n/virtual_cage", {"x": 4})
    params = Node("n", graph).load_params(_CageParams)
    assert params == _CageParams(safe_distance=2, cage_x=4.0, planner="astar")
    assert graph.get_param("/n") == {"safe_distance": 2, "virtual_cage": {"x": 4}}


def test_bad_parameters_name_node_and_parameter(graph: LocalGraph) -> None:
    graph.set_param("/n/safe_distance", "two")
    with pytest.raises(ParameterError, match=r"/n: parameter safe_distance must be an integer"):
        Node("n", graph).load_params(_CageParams)
    graph.set_param("/m/safe_distance", -1)
    with pytest.raises(ParameterError, match=r"/m: safe_distance must be >= 0"):
        Node("m", graph).load_params(_CageParams)


def test_unknown_private_parameter_is_warned(graph: LocalGraph) -> None:
    graph.set_param("/n/safe_distnce", 3)
    node = Node("n", graph)
    logs: list[Log] = []
    Node("w", graph).create_subscription("/rosout", Log, logs.append)
    node.load_params(_CageParams)
    graph.spin()
    assert any("safe_distnce" in entry.msg and entry.level == Log.WARN for entry in logs)


def test_introspection(graph: LocalGraph) -> None:
    a, b = Node("a", graph), Node("b", graph)
    a.create_publisher("/x", Vector3, latch=True)
    b.create_subscription("/x", Vector3, lambda m: None)
    info = graph.topic_info("/x")
    assert (info.type, info.publishers, info.subscribers, info.latched) == (
        "geometry_msgs/Vector3",
        ("/a",),
        ("/b",),
        True,
    )
    assert graph.node_info("/a").publications == ("/rosout", "/x")
    assert graph.node_names() == ["/a", "/b"]
    b.close()
    assert graph.node_names() == ["/a"]
    assert graph.topic_info("/x").subscribers == ()
    with pytest.raises(GraphError, match="unknown topic /y"):
        graph.topic_info("/y")


def test_wall_clock_pause_and_speed() -> None:
    def read(clock: Clock) -> tuple[float, float, float]:
        """(wall before, clock, wall after): the clock was read between the two wall times."""
        before = time.monotonic()
        now = clock.now()
        return before, now, time.monotonic()

    def ran_at(clock: Clock, speed: float, wall_s: float) -> None:
        """Over a real sleep of ``wall_s``, the clock advances ``speed`` times the wall time
        between the readings (bounded by the earliest and latest wall times they could have)."""
        b0, t0, a0 = read(clock)
        time.sleep(wall_s)
        b1, t1, a1 = read(clock)
        assert speed * (b1 - a0) - 1e-6 <= t1 - t0 <= speed * (a1 - b0) + 1e-6

    began = time.monotonic()
    clock = Clock(ClockMode.WALL, start=100.0)
    _, first, after = read(clock)
    assert 100.0 <= first <= 100.0 + (after - began) + 1e-6  # starts at ``start``
    ran_at(clock, 1.0, 0.1)
    clock.pause()
    frozen = clock.now()
    time.sleep(0.1)
    assert clock.now() == frozen and clock.paused  # stood still over a real sleep
    assert clock.wall_seconds_until(frozen + 1.0) is None
    resumed = time.monotonic()
    clock.resume()
    _, now, after = read(clock)
    assert frozen <= now <= frozen + (after - resumed) + 1e-6  # goes on from where it stood
    clock.set_speed(2.0)
    assert clock.speed == 2.0
    ran_at(clock, 2.0, 0.15)
    before, now, _ = read(clock)
    wait = clock.wall_seconds_until(now + 1.0)  # one clock second is half a wall second
    assert wait is not None and 0.5 - (time.monotonic() - before) <= wait <= 0.5 + 1e-6
    with pytest.raises(GraphError, match="positive"):
        clock.set_speed(0)
    assert clock.speed == 2.0  # a refused speed changes nothing


def test_wall_graph_runs_in_a_thread_and_takes_foreign_publishes() -> None:
    graph = LocalGraph(Clock(ClockMode.WALL, speed=50.0))
    node = Node("n", graph)
    arrived = threading.Event()
    node.create_subscription("/ping", Bool, lambda m: arrived.set())
    ticks = [0]
    node.create_rate(100, lambda: ticks.__setitem__(0, ticks[0] + 1))
    graph.start()
    try:
        Node("outside", graph).create_publisher("/ping", Bool).publish(Bool(data=True))
        assert arrived.wait(timeout=5)
    finally:
        graph.shutdown()
    assert ticks[0] >= 1
