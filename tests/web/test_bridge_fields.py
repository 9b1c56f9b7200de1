"""The fields of a client's rosbridge operation, read without a server: each refusal is one line
naming the operation and the field, and what rosbridge fills in for a client that leaves it out."""

from __future__ import annotations

from typing import Any

import pytest

from dronenav.msgs import MessageError, Time, fill_stamp, get_message_class, get_service_type
from dronenav.web.bridge import ProtocolError
from dronenav.web.bridge.operations import ON_ARRIVAL, QUEUED, SUPPORTED
from dronenav.web.bridge.protocol import (
    compression_field,
    count_field,
    graph_name,
    level_field,
    request_fields,
    text_field,
)


def refusal(read: Any, msg: dict[str, Any], *args: Any) -> str:
    with pytest.raises(ProtocolError) as info:
        read(msg, *args)
    text = str(info.value)
    assert "\n" not in text
    return text


def test_text_fields() -> None:
    assert text_field({"op": "advertise", "topic": "/a"}, "topic") == "/a"
    assert text_field({"op": "subscribe"}, "type", required=False) == ""
    assert text_field({"op": "subscribe", "type": ""}, "type", required=False) == ""
    for value in (None, "", 3, ["/a"]):
        text = refusal(text_field, {"op": "advertise", "topic": value}, "topic")
        assert text == f'"advertise" needs a "topic" string, got {value!r}'
    assert '"type"' in refusal(
        lambda m, k: text_field(m, k, required=False), {"op": "subscribe", "type": 5}, "type"
    )


def test_counts() -> None:
    assert count_field({"op": "subscribe"}, "queue_length") == 0
    assert count_field({"op": "subscribe", "queue_length": None}, "queue_length") == 0
    assert count_field({"op": "subscribe", "throttle_rate": 49.9}, "throttle_rate") == 49
    for value in (-1, True, "10", [1]):
        text = refusal(count_field, {"op": "subscribe", "throttle_rate": value}, "throttle_rate")
        assert text == f'"subscribe": "throttle_rate" must be a number >= 0, got {value!r}'


def test_graph_names_are_global() -> None:
    assert graph_name({"op": "publish", "topic": "uav/input/goal"}, "topic") == "/uav/input/goal"
    assert graph_name({"op": "publish", "topic": "/map"}, "topic") == "/map"


def test_levels_and_compressions() -> None:
    assert level_field({"op": "set_level", "level": "warning"}) == "warning"
    text = refusal(level_field, {"op": "set_level", "level": "loud"})
    assert text == "level must be one of info, warning, error, none, got 'loud'"
    assert compression_field({"op": "subscribe"}) == "none"
    assert compression_field({"op": "subscribe", "compression": "cbor-raw"}) == "cbor-raw"
    text = refusal(compression_field, {"op": "subscribe", "compression": "png"})
    assert (
        text == "compression 'png' is not supported by this server; use one of none, cbor, cbor-raw"
    )


def test_a_header_left_out_is_stamped_now() -> None:
    pose = get_message_class("geometry_msgs/PoseStamped")
    now = Time.from_sec(12.5)
    assert fill_stamp(pose, {}, 12.5) == {"header": {"stamp": now}}
    assert fill_stamp(pose, {"header": {"frame_id": "map"}}, 12.5) == {
        "header": {"frame_id": "map", "stamp": now}
    }
    given = {"header": {"stamp": {"secs": 1, "nsecs": 0}}}
    assert fill_stamp(pose, given, 12.5) is given  # a stamp the client gave is kept
    vector = get_message_class("geometry_msgs/Vector3")
    assert fill_stamp(vector, {"x": 1}, 12.5) == {"x": 1}  # no header, nothing to fill
    assert fill_stamp(pose, [1, 2], 12.5) == [1, 2]  # not an object: from_dict says why


def test_service_args_may_be_a_list() -> None:
    request = get_service_type("std_srvs/SetBool").request
    assert request_fields(request, [True]) == {"data": True}
    assert request_fields(request, []) == {}
    assert request_fields(request, {"data": False}) == {"data": False}
    with pytest.raises(MessageError, match=r"std_srvs/SetBoolRequest takes 1 args \(data\), got 2"):
        request_fields(request, [True, False])


def test_every_operation_has_one_place() -> None:
    assert not set(QUEUED) & set(ON_ARRIVAL)
    assert SUPPORTED == (
        "advertise",
        "advertise_service",
        "call_service",
        "publish",
        "service_response",
        "set_level",
        "subscribe",
        "unadvertise",
        "unadvertise_service",
        "unsubscribe",
    )
