"""The rosbridge endpoint driven by the real roslibpy client."""

from __future__ import annotations

import queue
from collections.abc import Iterator

import pytest
import roslibpy

from dronenav.graph import ServiceError
from dronenav.msgs import SetBool, SetBoolRequest, SetBoolResponse, Vector3
from tests.web.bridge_stack import Stack, running_stack, wait_for

pytestmark = pytest.mark.bridge


@pytest.fixture(scope="module")
def stack() -> Iterator[Stack]:
    with running_stack() as s:
        yield s


@pytest.fixture
def ros(stack: Stack) -> Iterator[roslibpy.Ros]:
    client = roslibpy.Ros("127.0.0.1", stack.port)
    client.run(timeout=10)
    yield client
    client.close()


def test_topics_and_types(ros: roslibpy.Ros) -> None:
    topics = ros.get_topics()
    assert {"/uav/sensors/gps", "/uav/input/goal", "/rosout"} <= set(topics)
    assert ros.get_topic_type("/uav/sensors/gps") == "geometry_msgs/PoseStamped"
    assert ros.get_topic_type("/no/such/topic") == ""  # as rosapi answers
    assert ros.get_topics_for_type("geometry_msgs/Vector3") == ["/uav/input/goal"]


def test_nodes_and_details(ros: roslibpy.Ros) -> None:
    assert {"/fake_gps", "/rosapi", "/rosbridge_websocket"} <= set(ros.get_nodes())
    details = ros.get_node_details("/fake_gps")
    assert details == {
        "services": ["/fake_gps/enable"],
        "subscribing": ["/uav/input/goal"],
        "publishing": ["/rosout", "/uav/sensors/gps"],
    }


def test_services_and_their_types(ros: roslibpy.Ros) -> None:
    services = ros.get_services()
    assert "/fake_gps/enable" in services and "/rosapi/topics" in services
    assert ros.get_service_type("/fake_gps/enable") == "std_srvs/SetBool"
    assert ros.get_service_request_details("std_srvs/SetBool")["typedefs"][0]["fieldnames"] == [
        "data"
    ]


def test_params_travel_as_json(ros: roslibpy.Ros, stack: Stack) -> None:
    ros.set_param("/fake_gps/gain", 2.5)
    ros.set_param("/fake_gps/cage", {"x": 5, "y": [1, 2]})
    assert stack.graph.get_param("/fake_gps/gain") == 2.5
    assert stack.graph.get_param("/fake_gps/cage/y") == [1, 2]
    assert ros.get_param("/fake_gps") == {"gain": 2.5, "cage": {"x": 5, "y": [1, 2]}}
    assert {"/fake_gps/gain", "/fake_gps/cage/x", "/fake_gps/cage/y"} <= set(ros.get_params())
    assert ros.get_param("/not/set") is None
    ros.delete_param("/fake_gps/cage")
    assert not stack.graph.has_param("/fake_gps/cage")
    has = roslibpy.Service(ros, "/rosapi/has_param", "rosapi/HasParam")
    assert (
        has.call(roslibpy.ServiceRequest({"name": "/fake_gps/gain"}), timeout=5)["exists"] is True
    )


def test_subscribe_receives_gps_messages(ros: roslibpy.Ros) -> None:
    got: queue.Queue[dict] = queue.Queue()
    topic = roslibpy.Topic(ros, "/uav/sensors/gps", "geometry_msgs/PoseStamped")
    topic.subscribe(got.put)
    first, second = got.get(timeout=5), got.get(timeout=5)
    topic.unsubscribe()
    assert list(first) == ["header", "pose"]  # rosbridge's field order
    assert list(first["header"]) == ["seq", "stamp", "frame_id"]
    assert first["header"]["frame_id"] == "map"
    assert set(first["header"]["stamp"]) == {"secs", "nsecs"}
    assert first["pose"]["position"]["y"] == -1.5
    assert first["pose"]["orientation"] == {"x": 0.0, "y": 0.0, "z": 0.0, "w": 1.0}
    assert second["pose"]["position"]["x"] > first["pose"]["position"]["x"]


def test_published_goal_reaches_the_node(ros: roslibpy.Ros, stack: Stack) -> None:
    goal = roslibpy.Topic(ros, "/uav/input/goal", "geometry_msgs/Vector3")
    goal.publish(roslibpy.Message({"x": -2, "y": -1, "z": 5}))
    assert stack.gps.goals.get(timeout=5) == Vector3(x=-2.0, y=-1.0, z=5.0)
    goal.unadvertise()


def test_call_a_node_service(ros: roslibpy.Ros, stack: Stack) -> None:
    service = roslibpy.Service(ros, "/fake_gps/enable", "std_srvs/SetBool")
    assert service.call(roslibpy.ServiceRequest({"data": False}), timeout=5) == {
        "success": True,
        "message": "was on",
    }
    assert stack.gps.enabled is False
    assert service.call(roslibpy.ServiceRequest({"data": True}), timeout=5)["message"] == (
        "was off"
    )


def test_failing_service_call_raises(ros: roslibpy.Ros) -> None:
    service = roslibpy.Service(ros, "/fake_gps/enable", "std_srvs/SetBool")
    with pytest.raises(roslibpy.core.ServiceException, match="has no field 'bogus'"):
        service.call(roslibpy.ServiceRequest({"bogus": 1}), timeout=5)


def test_service_advertised_by_a_client(ros: roslibpy.Ros, stack: Stack) -> None:
    def handler(request: dict, response: dict) -> bool:
        response["success"] = request["data"]
        response["message"] = "from the client"
        return True

    service = roslibpy.Service(ros, "/client/toggle", "std_srvs/SetBool")
    service.advertise(handler)
    assert wait_for(lambda: "/client/toggle" in stack.graph.service_types())
    assert stack.graph.service_info("/client/toggle").provider == "/rosbridge_websocket"
    # a graph caller (any node) ...
    answer = stack.graph.call_service("/client/toggle", SetBool, SetBoolRequest(data=True))
    assert answer == SetBoolResponse(success=True, message="from the client")
    # ... and another rosbridge client
    other = roslibpy.Ros("127.0.0.1", stack.port)
    other.run(timeout=10)
    try:
        remote = roslibpy.Service(other, "/client/toggle", "std_srvs/SetBool")
        assert remote.call(roslibpy.ServiceRequest({"data": False}), timeout=5) == {
            "success": False,
            "message": "from the client",
        }
    finally:
        other.close()
    service.unadvertise()
    assert wait_for(lambda: "/client/toggle" not in stack.graph.service_types())
    with pytest.raises(ServiceError, match="no service /client/toggle"):
        stack.graph.call_service("/client/toggle", SetBool, SetBoolRequest(data=True))


def test_message_details_for_type_definitions(ros: roslibpy.Ros) -> None:
    typedefs = ros.get_message_details("geometry_msgs/PoseStamped")["typedefs"]
    by_type = {t["type"]: t for t in typedefs}
    assert typedefs[0]["type"] == "geometry_msgs/PoseStamped"
    assert set(by_type) == {
        "geometry_msgs/PoseStamped",
        "std_msgs/Header",
        "geometry_msgs/Pose",
        "geometry_msgs/Point",
        "geometry_msgs/Quaternion",
    }
    header = by_type["std_msgs/Header"]
    assert header["fieldnames"] == ["seq", "stamp", "frame_id"]
    assert header["fieldtypes"] == ["uint32", "time", "string"]
    assert header["fieldarraylen"] == [-1, -1, -1]
    assert header["examples"] == ["0", "{}", ""]


def test_get_time_follows_the_graph_clock(ros: roslibpy.Ros, stack: Stack) -> None:
    before = stack.graph.now()
    t = ros.get_time()
    after = stack.graph.now()
    assert before - 1e-6 <= t["secs"] + t["nsecs"] * 1e-9 <= after + 1e-6
