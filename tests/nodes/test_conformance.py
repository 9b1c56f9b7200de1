"""One conformance suite for every registered node type.

Each type must construct on a fresh graph with its default parameters, register under its name,
leave nothing behind when closed, refuse a bad parameter with a ParameterError that names the
node and the parameter, and survive malformed messages on every topic it subscribes to.
"""

from __future__ import annotations

import math
import re
from collections.abc import Callable
from typing import Any

import numpy as np
import pytest

from dronenav.errors import DronenavError
from dronenav.graph import LocalGraph, Node, ParameterError
from dronenav.msgs import (
    Bool,
    Header,
    LaserScan,
    LoadMapRequest,
    Log,
    MapMetaData,
    Message,
    OccupancyGrid,
    Point,
    Pose,
    PoseStamped,
    Quaternion,
    SetBoolRequest,
    String,
    TriggerRequest,
    Twist,
    Vector3,
    get_message_class,
)
from dronenav.nodes import NODE_TYPES, get_node_type

TYPES = sorted(NODE_TYPES)

#: What a node needs to start on defaults (map_server needs a map).
ARGS: dict[str, tuple[str, ...]] = {"map_server": ("medium0",)}

#: For every node type: a private parameter and a value it must refuse.
BAD_PARAMS: dict[str, tuple[str, Any]] = {
    "bug_navigator": ("algorithm", "bug9"),
    "map_server": ("map_file", 42),
    "mission_observer": ("virtual_cage/x", -3.0),
    "path_planner": ("safe_distance", -1),
    "position_controller": ("p", "fast"),
    "quadrotor_sim": ("mass", 0.0),
    "range_sensor": ("range_max", -1.0),
    "slam_mapping": ("map_update_interval", 0.0),
    "state_safety": ("acceptance_range", 0.0),
}

NAN = math.nan


def _bad_pose() -> PoseStamped:
    return PoseStamped(
        header=Header(frame_id="map"),
        pose=Pose(position=Point(x=NAN, y=1.0, z=math.inf), orientation=Quaternion(w=NAN)),
    )


def _bad_grid() -> OccupancyGrid:
    grid = OccupancyGrid()
    grid.info.width, grid.info.height, grid.info.resolution = 4, 4, 1.0
    grid.data = np.zeros(3, dtype=np.int8)  # not width x height cells
    return grid


#: Malformed (or hostile) messages for each message type a node may subscribe to.
MALFORMED: dict[str, list[Message]] = {
    "geometry_msgs/Vector3": [
        Vector3(x=NAN, y=0.0, z=5.0),
        Vector3(x=1e9, y=-1e9, z=5.0),  # far off any map
        Vector3(x=0.0, y=0.0, z=-math.inf),
    ],
    "geometry_msgs/PoseStamped": [_bad_pose()],
    "geometry_msgs/Twist": [Twist(linear=Vector3(x=NAN, y=math.inf, z=0.0))],
    "nav_msgs/OccupancyGrid": [_bad_grid(), OccupancyGrid()],
    "nav_msgs/MapMetaData": [MapMetaData(), MapMetaData(resolution=NAN, width=3, height=3)],
    "std_msgs/Bool": [Bool(data=True), Bool(data=False)],
    "std_msgs/String": [String(data="{not json")],
    "sensor_msgs/LaserScan": [
        LaserScan(angle_increment=0.5, ranges=np.ones(7, dtype=np.float32)),
        LaserScan(range_max=NAN, ranges=np.array([NAN], dtype=np.float32)),
        LaserScan(range_max=5.0, ranges=np.array([-1.0], dtype=np.float32)),
    ],
}


#: Malformed requests for each service type a node may offer.
MALFORMED_REQUESTS: dict[str, list[Message]] = {
    "nav_msgs/LoadMap": [
        LoadMapRequest(map_url=""),
        LoadMapRequest(map_url="/"),
        LoadMapRequest(map_url="no/such/map.yaml"),
    ],
    "std_srvs/SetBool": [SetBoolRequest(data=True), SetBoolRequest(data=False)],
    "std_srvs/Trigger": [TriggerRequest()],
}


def make(type_name: str, graph: LocalGraph) -> Node:
    node = NODE_TYPES[type_name](graph, args=ARGS.get(type_name, ()))
    assert isinstance(node, Node)
    return node


@pytest.fixture
def graph() -> LocalGraph:
    return LocalGraph()


def test_every_node_type_has_a_bad_parameter_case() -> None:
    assert set(BAD_PARAMS) == set(NODE_TYPES)
    assert {"map_server", "path_planner", "state_safety", "position_controller"} <= set(TYPES)
    assert "quadrotor_sim" in TYPES


@pytest.mark.parametrize("type_name", TYPES)
def test_constructs_with_defaults_under_its_name(graph: LocalGraph, type_name: str) -> None:
    node = make(type_name, graph)
    assert node.name == f"/{type_name}"
    assert graph.node_names() == [f"/{type_name}"]
    assert get_node_type(type_name) is NODE_TYPES[type_name]
    graph.spin(1.0)
    assert f"/{type_name}" in graph.node_names()
    node.close()


@pytest.mark.parametrize("type_name", TYPES)
def test_takes_a_name_and_namespace(graph: LocalGraph, type_name: str) -> None:
    node = NODE_TYPES[type_name](
        graph, name="other", namespace="/uav2", args=ARGS.get(type_name, ())
    )
    assert node.name == "/uav2/other"
    node.close()


@pytest.mark.parametrize("type_name", TYPES)
def test_close_leaves_nothing_behind(graph: LocalGraph, type_name: str) -> None:
    node = make(type_name, graph)
    graph.spin(0.5)
    node.close()
    assert graph.node_names() == []
    assert graph.topic_infos() == []
    assert graph.service_types() == {}
    graph.spin(1.0)  # no timer of the closed node may fire into a closed publisher
    node.close()  # closing twice is harmless


@pytest.mark.parametrize("type_name", TYPES)
def test_bad_parameter_is_refused_naming_node_and_parameter(
    graph: LocalGraph, type_name: str
) -> None:
    param, value = BAD_PARAMS[type_name]
    graph.set_param(f"/{type_name}/{param}", value)
    with pytest.raises(ParameterError) as info:
        make(type_name, graph)
    text = str(info.value)
    assert f"/{type_name}" in text
    assert param in text
    # The half-built node left the graph again, so a corrected one can start.
    assert graph.node_names() == []
    graph.params.delete(f"/{type_name}/{param}")
    make(type_name, graph).close()


@pytest.mark.parametrize("type_name", TYPES)
def test_unexpected_args_are_refused(graph: LocalGraph, type_name: str) -> None:
    with pytest.raises(DronenavError, match=f"/{type_name}"):
        NODE_TYPES[type_name](graph, args=("a.yaml", "b.yaml"))
    assert graph.node_names() == []


class WatchedGraph(LocalGraph):
    """A graph that also keeps every callback failure it reports to a node, as (node, text)."""

    def __init__(self) -> None:
        super().__init__()
        self.failures: list[tuple[str, str]] = []

    def register_node(self, name: str, report_error: Callable[[str], None] | None = None) -> None:
        def report(text: str) -> None:
            self.failures.append((name, text))
            if report_error is not None:
                report_error(text)

        super().register_node(name, report)


_FREE = OccupancyGrid()
_FREE.info.width, _FREE.info.height, _FREE.info.resolution = 12, 12, 1.0
_FREE.info.origin.position.x = _FREE.info.origin.position.y = -6.0
_FREE.data = np.zeros(144, dtype=np.int8)

#: One well-formed message per subscribed type, in the order a stack sends them (map first).
WELL_FORMED: dict[str, Message] = {
    "nav_msgs/OccupancyGrid": _FREE,
    "nav_msgs/MapMetaData": _FREE.info,
    "geometry_msgs/PoseStamped": PoseStamped(
        header=Header(frame_id="map"), pose=Pose(position=Point(x=0.0, y=0.0, z=2.0))
    ),
    "geometry_msgs/Vector3": Vector3(x=2.0, y=1.0, z=2.0),
    "geometry_msgs/Twist": Twist(linear=Vector3(x=0.5)),
    "std_msgs/Bool": Bool(data=False),
    "sensor_msgs/LaserScan": LaserScan(
        angle_min=-math.pi,
        angle_max=math.pi / 2,
        angle_increment=math.pi / 2,
        range_max=10.0,
        ranges=np.array([1.0, 2.0, math.inf, 3.0], dtype=np.float32),
    ),
}

#: A well-formed request for each service type a node may offer.
WELL_FORMED_REQUESTS: dict[str, Message | None] = {
    "nav_msgs/GetMap": None,  # the type's default request
    "nav_msgs/LoadMap": LoadMapRequest(map_url="gap.yaml"),
    "std_srvs/SetBool": SetBoolRequest(data=True),
    "std_srvs/Trigger": TriggerRequest(),
}


def _reaction(graph: LocalGraph, node: Node) -> tuple[set[str], dict[str, Message]]:
    """What ``node`` does with well-formed input: the topics it publishes on (its log aside)
    and its services' answers."""
    info = graph.node_info(node.name)
    watcher = Node("watcher", graph)
    heard: set[str] = set()
    for topic in info.publications:
        if topic != "/rosout":
            msg_type = get_message_class(graph.topic_info(topic).type)
            watcher.create_subscription(topic, msg_type, lambda _, t=topic: heard.add(t))
    order = list(WELL_FORMED)
    for topic in sorted(info.subscriptions, key=lambda t: order.index(graph.topic_info(t).type)):
        msg_type = get_message_class(graph.topic_info(topic).type)
        pub = watcher.create_publisher(topic, msg_type)
        pub.publish(WELL_FORMED[msg_type._type])
        graph.spin(0.2)
        pub.close()
    services = graph.service_types()
    answers = {
        name: graph.call_service(name, None, WELL_FORMED_REQUESTS[services[name]])
        for name in info.services
    }
    graph.spin(1.0)
    watcher.close()
    return heard, answers


def _untimed(msg: Message) -> str:
    """``msg`` as text, its time stamps left out."""
    return re.sub(r"Time\(secs=\d+, nsecs=\d+\)", "Time()", repr(msg))


@pytest.mark.parametrize("type_name", TYPES)
def test_survives_malformed_input_on_every_subscribed_topic(type_name: str) -> None:
    graph = WatchedGraph()
    node = make(type_name, graph)
    graph.spin(0.5)
    tester = Node("tester", graph)
    logs: list[Log] = []
    tester.create_subscription("/rosout", Log, logs.append, queue_size=0)
    info = graph.node_info(node.name)
    subscribed = info.subscriptions
    sent = 0
    services = graph.service_types()
    for service in info.services:
        for request in MALFORMED_REQUESTS.get(services[service], []):
            response = graph.call_service(service, None, request)  # answers, never raises
            assert isinstance(response, Message)
            sent += 1
    for topic in subscribed:
        msg_type = get_message_class(graph.topic_info(topic).type)
        for msg in MALFORMED.get(msg_type._type, []):
            pub = tester.create_publisher(topic, msg_type)
            pub.publish(msg)
            graph.spin(0.2)
            pub.close()
            sent += 1
    graph.spin(1.0)
    assert sent > 0
    # no callback, timer or service handler of the node raised (the graph reports each one)
    assert graph.failures == []
    # Bad input never passes silently: the node said what it ignored.
    complaints = [e.msg for e in logs if e.name == node.name and e.level >= Log.WARN]
    assert complaints, f"{type_name} logged nothing about the malformed input"
    # and it still works: well-formed input gets the answer a fresh node gives
    assert graph.node_info(node.name) == info
    heard, answers = _reaction(graph, node)
    twin_graph = WatchedGraph()
    twin = make(type_name, twin_graph)
    twin_graph.spin(0.5)
    twin_heard, twin_answers = _reaction(twin_graph, twin)
    assert graph.failures == twin_graph.failures == []
    assert heard == twin_heard
    assert heard or answers or type_name == "mission_observer", f"{type_name} did nothing"
    assert answers.keys() == twin_answers.keys()
    for name, answer in answers.items():  # the same answer, whatever the clock read
        assert _untimed(answer) == _untimed(twin_answers[name]), name
    if type_name == "mission_observer":  # it publishes nothing but its log: ask it
        assert node.snapshot().position == twin.snapshot().position == (0.0, 0.0, 2.0)
    node.close()
    twin.close()
    tester.close()


def test_unknown_node_type_lists_the_known_ones() -> None:
    with pytest.raises(DronenavError, match="path_planner") as info:
        get_node_type("teleporter")
    assert "teleporter" in str(info.value)
    assert get_node_type("path_planner.py") is NODE_TYPES["path_planner"]
