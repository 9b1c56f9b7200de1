"""Starting launch files on a real LocalGraph and checking the graph they build."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Any

import pytest

from dronenav.graph import (
    Handle,
    LocalGraph,
    Node,
    NodeInfo,
    PublisherHandle,
    ServiceInfo,
    TopicInfo,
    Transport,
)
from dronenav.launch import Launched, LaunchError, launch, load_launch, start_plan
from dronenav.msgs import Message, ServiceType, Vector3
from tests.launch.helpers import NODE_TYPES, Echo, write


@pytest.fixture
def graph() -> LocalGraph:
    return LocalGraph()


GROUPED = """
<launch>
  <arg name="gain" default="2"/>
  <group ns="uav1">
    <remap from="input" to="/goal"/>
    <node name="echo" pkg="dronenav" type="echo" args="--fast 'a b'">
      <remap from="output" to="scaled"/>
      <param name="gain" value="$(arg gain)"/>
      <param name="label" value="first"/>
    </node>
  </group>
  <node name="echo" pkg="dronenav" type="echo" ns="uav2"/>
  <param name="fleet_size" value="2"/>
</launch>
"""


def start(graph: LocalGraph, folder: Path, body: str, **args: str) -> Launched:
    return launch(write(folder, "test.launch", body), args, graph, node_types=NODE_TYPES)


def test_group_ns_and_remaps_resolve_the_nodes_topics(graph: LocalGraph, tmp_path: Path) -> None:
    launched = start(graph, tmp_path, GROUPED)
    assert sorted(graph.node_names()) == ["/uav1/echo", "/uav2/echo"]
    first = graph.node_info("/uav1/echo")
    assert "/goal" in first.subscriptions  # group remap, from a relative name
    assert "/uav1/scaled" in first.publications  # node remap, resolved in the node's namespace
    second = graph.node_info("/uav2/echo")
    assert "/uav2/input" in second.subscriptions  # the group's remap does not reach it
    assert "/uav2/output" in second.publications
    assert graph.topic_info("/goal").subscribers == ("/uav1/echo",)
    launched.close()


def test_launched_nodes_talk_with_their_private_params(graph: LocalGraph, tmp_path: Path) -> None:
    launched = start(graph, tmp_path, GROUPED, gain="5")
    echo = launched.node("/uav1/echo")
    assert isinstance(echo, Echo)
    assert echo.params.gain == 5 and echo.params.label == "first"
    assert echo.args == ("--fast", "a b")
    other = launched.node("/uav2/echo")
    assert isinstance(other, Echo) and other.params.gain == 1  # private params stay private
    got: list[float] = []
    user = Node("user", graph)
    user.create_subscription("/uav1/scaled", Vector3, lambda m: got.append(m.x))
    user.create_publisher("/goal", Vector3).publish(Vector3(x=3.0))
    graph.spin()
    assert got == [15.0]
    launched.close()


def test_params_land_on_the_graph(graph: LocalGraph, tmp_path: Path) -> None:
    launched = start(graph, tmp_path, GROUPED)
    assert launched.params == {
        "/uav1/echo/gain": 2,
        "/uav1/echo/label": "first",
        "/fleet_size": 2,
    }
    assert graph.get_param("/uav1/echo/gain") == 2
    assert graph.get_param("/fleet_size") == 2
    assert not graph.has_param("/uav2/echo/gain")
    launched.close()


def test_close_stops_every_node_and_is_idempotent(graph: LocalGraph, tmp_path: Path) -> None:
    with start(graph, tmp_path, GROUPED) as launched:
        assert len(launched.nodes) == 2
    assert graph.node_names() == []
    assert all(not info.subscribers for info in graph.topic_infos() if info.name == "/goal")
    launched.close()  # a second close does nothing
    with pytest.raises(LaunchError, match=r"no launched node named /x; launched: /uav1/echo"):
        launched.node("/x")


class Interrupted(Echo):
    """An echo whose close is cut by a Ctrl-C (after it left the graph)."""

    def close(self) -> None:
        super().close()
        raise KeyboardInterrupt


class Stuck(Echo):
    """An echo that fails to close (and stays on the graph)."""

    def close(self) -> None:
        raise RuntimeError("stuck")


@pytest.mark.parametrize(("cls", "raised"), [(Interrupted, KeyboardInterrupt), (Stuck, None)])
def test_a_node_failing_or_interrupted_in_close_lets_the_others_close(
    cls: type[Echo], raised: type[BaseException] | None, graph: LocalGraph, tmp_path: Path
) -> None:
    body = """
    <launch>
      <node name="first" pkg="dronenav" type="echo"/>
      <node name="second" pkg="dronenav" type="echo"/>
      <node name="last" pkg="dronenav" type="odd"/>
    </launch>
    """
    plan = load_launch(write(tmp_path, "t.launch", body), {})
    launched = start_plan(plan, graph, node_types={**NODE_TYPES, "odd": cls})
    if raised is None:
        launched.close()
    else:
        with pytest.raises(raised):
            launched.close()  # raised once the others have closed
    # the last started closes first; the two before it close all the same
    assert "/first" not in graph.node_names() and "/second" not in graph.node_names()


def test_unknown_node_type_starts_nothing(graph: LocalGraph, tmp_path: Path) -> None:
    body = """
    <launch>
      <node name="ok" pkg="dronenav" type="echo"/>
      <node name="typo" pkg="dronenav" type="ecko"/>
    </launch>
    """
    with pytest.raises(LaunchError) as info:
        start(graph, tmp_path, body)
    assert info.value.line == 3
    assert "unknown node type 'ecko'; known types: broken, echo" in str(info.value)
    assert graph.node_names() == []


def test_a_node_failing_to_start_stops_the_started_ones(graph: LocalGraph, tmp_path: Path) -> None:
    body = """
    <launch>
      <node name="first" pkg="dronenav" type="echo"/>
      <node name="second" pkg="dronenav" type="broken"/>
    </launch>
    """
    with pytest.raises(LaunchError) as info:
        start(graph, tmp_path, body)
    message = str(info.value)
    assert info.value.line == 3
    assert "failed to start: /second: parameter ~needed is not set" in message
    assert "/first" not in graph.node_names()


def test_a_bad_param_type_is_the_nodes_error(graph: LocalGraph, tmp_path: Path) -> None:
    body = """
    <launch>
      <node name="echo" pkg="dronenav" type="echo"><param name="gain" value="1.5"/></node>
    </launch>
    """
    with pytest.raises(LaunchError, match=r"test.launch:2: .*gain must be an integer, got 1.5"):
        start(graph, tmp_path, body)


def test_node_types_as_a_lookup_function(graph: LocalGraph, tmp_path: Path) -> None:
    plan = load_launch(write(tmp_path, "t.launch", GROUPED), {})
    asked: list[str] = []

    def lookup(name: str) -> type:
        asked.append(name)
        return Echo

    launched = start_plan(plan, graph, node_types=lookup)
    assert asked == ["echo", "echo"]
    launched.close()


class ForwardingTransport(Transport):
    """A Transport that is not a LocalGraph: it forwards to one and records parameter writes,
    so the launcher is seen to use nothing but the Transport interface."""

    def __init__(self, inner: LocalGraph) -> None:
        self.inner = inner
        self.param_writes: list[tuple[str, object]] = []

    def now(self) -> float:
        return self.inner.now()

    def register_node(self, name: str, report_error: Callable[[str], None] | None = None) -> None:
        self.inner.register_node(name, report_error)

    def unregister_node(self, name: str) -> None:
        self.inner.unregister_node(name)

    def advertise(
        self, node: str, topic: str, msg_type: type[Message], *, latch: bool, queue_size: int
    ) -> PublisherHandle:
        return self.inner.advertise(node, topic, msg_type, latch=latch, queue_size=queue_size)

    def subscribe(
        self,
        node: str,
        topic: str,
        msg_type: type[Message],
        callback: Callable[[Any], None],
        *,
        queue_size: int,
    ) -> Handle:
        return self.inner.subscribe(node, topic, msg_type, callback, queue_size=queue_size)

    def advertise_service(
        self,
        node: str,
        name: str,
        srv_type: ServiceType,
        handler: Callable[[Any], Message],
        *,
        concurrent: bool = False,
    ) -> Handle:
        return self.inner.advertise_service(node, name, srv_type, handler, concurrent=concurrent)

    def call_service(self, name: str, srv_type: ServiceType | None, request: Message) -> Message:
        return self.inner.call_service(name, srv_type, request)

    def create_timer(
        self, node: str, period: float, callback: Callable[[], None], *, oneshot: bool = False
    ) -> Handle:
        return self.inner.create_timer(node, period, callback, oneshot=oneshot)

    def get_param(self, name: str) -> Any:
        return self.inner.get_param(name)

    def set_param(self, name: str, value: Any) -> None:
        self.param_writes.append((name, value))
        self.inner.set_param(name, value)

    def has_param(self, name: str) -> bool:
        return self.inner.has_param(name)

    def param_names(self) -> list[str]:
        return self.inner.param_names()

    def delete_param(self, name: str) -> None:
        self.inner.delete_param(name)

    def node_names(self) -> list[str]:
        return self.inner.node_names()

    def node_info(self, name: str) -> NodeInfo:
        return self.inner.node_info(name)

    def topic_infos(self) -> list[TopicInfo]:
        return self.inner.topic_infos()

    def service_infos(self) -> list[ServiceInfo]:
        return self.inner.service_infos()

    def latched_message(self, topic: str) -> Message | None:
        return self.inner.latched_message(topic)


def test_runs_on_any_transport(graph: LocalGraph, tmp_path: Path) -> None:
    transport = ForwardingTransport(graph)
    launched = launch(write(tmp_path, "t.launch", GROUPED), {}, transport, node_types=NODE_TYPES)
    # Parameters are written before the first node starts, in file order.
    assert transport.param_writes == [
        ("/uav1/echo/gain", 2),
        ("/uav1/echo/label", "first"),
        ("/fleet_size", 2),
    ]
    got: list[float] = []
    user = Node("user", graph)
    user.create_subscription("/uav1/scaled", Vector3, lambda m: got.append(m.x))
    user.create_publisher("/goal", Vector3).publish(Vector3(x=4.0))
    graph.spin()
    assert got == [8.0]
    launched.close()
    assert graph.node_names() == ["/user"]
