from __future__ import annotations

import json

import numpy as np
import pytest
import yaml

from dronenav.msgs import (
    Bool,
    Header,
    LoadMapResponse,
    Log,
    MessageError,
    OccupancyGrid,
    Path,
    PoseStamped,
    Quaternion,
    Time,
    Vector3,
    get_message_class,
    get_service_type,
    message_types,
)

# The MD5 sums ROS 1 computes for these types (rosmsg md5 TYPE).
ROS_MD5 = {
    "std_msgs/Header": "2176decaecbce78abc3b96ef049fabed",
    "std_msgs/Bool": "8b94c1b53db61fb6aed406028ad6332a",
    "std_msgs/String": "992ce8a1687cec8c8bd883ec73ca41d1",
    "std_msgs/Float64": "fdb28210bfa9d7c91146260178d9a584",
    "std_msgs/Empty": "d41d8cd98f00b204e9800998ecf8427e",
    "std_msgs/Int32MultiArray": "1d99f79f8b325b44fee908053e9c945b",
    "geometry_msgs/Vector3": "4a842b65f413084dc2b10fb484ea7f17",
    "geometry_msgs/Point": "4a842b65f413084dc2b10fb484ea7f17",
    "geometry_msgs/Quaternion": "a779879fadf0160734f906b8c19c7004",
    "geometry_msgs/Pose": "e45d45a5a1ce597b249e23fb30fc871f",
    "geometry_msgs/PoseStamped": "d3812c3cbc69362b77dc0b19b345f8f5",
    "geometry_msgs/Twist": "9f195f881246fdfa2798d1d3eebca84a",
    "nav_msgs/GridCells": "b9e4f5df6d28e272ebde00a3994830f5",
    "nav_msgs/MapMetaData": "10cfc8a2818024d3248802c00c95f11b",
    "nav_msgs/OccupancyGrid": "3381f2d731d4076ec5c71b0759edbe4e",
    "nav_msgs/Path": "6227e2b7e9cce15051f669a5e197bbf7",
    "rosgraph_msgs/Log": "acffd30cd6b6de30f120938c17c593fb",
    "sensor_msgs/LaserScan": "90c7ef2dc6895d81024acba2ac42f369",
}


@pytest.mark.parametrize("type_name", sorted(ROS_MD5))
def test_md5_matches_ros(type_name: str) -> None:
    assert get_message_class(type_name).md5sum() == ROS_MD5[type_name]


@pytest.mark.parametrize("type_name", message_types())
def test_every_type_round_trips_through_json(type_name: str) -> None:
    cls = get_message_class(type_name)
    msg = cls()
    plain = json.loads(json.dumps(msg.to_dict()))
    assert cls.from_dict(plain) == msg


def test_lab_goal_from_rostopic_yaml() -> None:
    goal = Vector3.from_dict(yaml.safe_load("{x: -2, y: -1, z: 5}"))
    assert (goal.x, goal.y, goal.z) == (-2.0, -1.0, 5.0)
    assert isinstance(goal.x, float)


def test_defaults_follow_ros() -> None:
    assert Quaternion().w == 1.0
    assert Header().stamp == Time(0, 0)
    assert Bool().data is False
    assert OccupancyGrid().data.dtype == np.int8


def test_unknown_field_is_named_with_the_fields_that_exist() -> None:
    with pytest.raises(MessageError, match=r"has no field 'w'.*fields: x, y, z"):
        Vector3.from_dict({"x": 1, "w": 2})


def test_nested_wrong_type_names_the_field() -> None:
    with pytest.raises(MessageError, match=r"position"):
        PoseStamped.from_dict({"pose": {"position": {"x": "far"}}})


def test_wrong_scalar_types_are_refused() -> None:
    with pytest.raises(MessageError, match="must be a number"):
        Vector3(x="1")  # type: ignore[arg-type]
    with pytest.raises(MessageError, match="must be a bool"):
        Bool.from_dict({"data": "yes"})
    with pytest.raises(MessageError, match=r"\[0, 4294967295\]"):
        Header(seq=-1)


def test_occupancy_data_range_is_checked() -> None:
    with pytest.raises(MessageError, match=r"\[-128, 127\]"):
        OccupancyGrid.from_dict({"data": [0, 300]})
    grid = OccupancyGrid.from_dict({"data": [-1, 0, 100]})
    assert grid.data.tolist() == [-1, 0, 100]


def test_path_holds_poses() -> None:
    path = Path.from_dict(
        {"header": {"frame_id": "map"}, "poses": [{"pose": {"position": {"x": 1}}}, {}]}
    )
    assert len(path.poses) == 2
    assert path.poses[0].pose.position.x == 1.0
    assert path.to_dict()["poses"][1]["pose"]["orientation"]["w"] == 1.0


def test_time_conversions() -> None:
    t = Time.from_sec(12.25)
    assert (t.secs, t.nsecs) == (12, 250_000_000)
    assert t.to_sec() == pytest.approx(12.25)
    assert Header.from_dict({"stamp": {"secs": 3, "nsecs": 5}}).stamp == Time(3, 5)


def test_quaternion_yaw_round_trip() -> None:
    for yaw in (-3.0, -1.0, 0.0, 0.5, 3.0):
        assert Quaternion.from_yaw(yaw).yaw() == pytest.approx(yaw)
    q = Quaternion.from_euler(0.1, -0.2, 0.3)
    assert q.to_euler() == pytest.approx((0.1, -0.2, 0.3))


def test_constants_from_definition() -> None:
    assert Log.ERROR == 8
    assert LoadMapResponse.RESULT_INVALID_MAP_DATA == 2


def test_full_definition_lists_dependencies() -> None:
    text = OccupancyGrid.full_definition()
    assert "MSG: std_msgs/Header" in text
    assert "MSG: geometry_msgs/Quaternion" in text


def test_service_types() -> None:
    srv = get_service_type("std_srvs/SetBool")
    assert srv.request.from_dict({"data": True}).data is True  # type: ignore[attr-defined]
    with pytest.raises(MessageError, match="unknown service type"):
        get_service_type("std_srvs/Nope")
    with pytest.raises(MessageError, match="unknown message type"):
        get_message_class("geometry_msgs/Nope")
