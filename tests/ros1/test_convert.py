"""dronenav messages through genpy's classes and its wire format, and back."""

from __future__ import annotations

import importlib
import io
import time
from types import SimpleNamespace
from typing import Any

import numpy as np
import pytest

from dronenav.msgs import (
    Header,
    OccupancyGrid,
    Path,
    PoseStamped,
    Time,
    get_message_class,
    get_service_type,
    message_types,
    service_types,
)
from tests.ros1.roscore import require_ros1


@pytest.fixture(scope="module")
def convert() -> Any:
    require_ros1()
    from dronenav.ros1._convert import Converter

    names = {
        "genpy": "genpy",
        "genpy_dynamic": "genpy.dynamic",
        "genmsg": "genmsg",
        "roslib_message": "roslib.message",
    }
    return Converter(SimpleNamespace(**{k: importlib.import_module(v) for k, v in names.items()}))


def _wire(convert: Any, msg: Any) -> Any:
    """``msg`` serialized by genpy as rospy sends it, and read back into a fresh genpy one."""
    ros = convert.to_ros(msg)
    buffer = io.BytesIO()
    ros.serialize(buffer)
    back = type(ros)()
    back.deserialize(buffer.getvalue())
    return back


def test_every_message_type_round_trips_through_the_wire(convert: Any) -> None:
    for name in message_types():
        cls = get_message_class(name)
        ros_class = convert.ros_class(cls)
        assert ros_class._type == name and ros_class._md5sum == cls.md5sum(), name
        msg = cls()
        assert convert.from_ros(cls, _wire(convert, msg)) == msg, name


def test_debian_classes_are_used_where_installed(convert: Any) -> None:
    import nav_msgs.msg
    import std_srvs.srv

    assert convert.ros_class(OccupancyGrid) is nav_msgs.msg.OccupancyGrid
    assert convert.ros_service_class(get_service_type("std_srvs/SetBool")) is std_srvs.srv.SetBool


def test_every_service_type_has_a_rospy_class(convert: Any) -> None:
    for name in service_types():
        srv = get_service_type(name)
        ros_class = convert.ros_service_class(srv)
        assert ros_class._type == name and len(ros_class._md5sum) == 32, name
        assert ros_class._request_class._md5sum == srv.request.md5sum(), name
        # the MD5 sum computed where Debian has no class agrees with Debian's where it has one
        assert convert._service_md5(srv) == ros_class._md5sum, name


def test_nested_values_survive(convert: Any) -> None:
    stamp = Time(1_700_000_000, 123_456_789)
    path = Path(
        header=Header(seq=7, stamp=stamp, frame_id="map"),
        poses=[PoseStamped(header=Header(frame_id="map"))] * 3,
    )
    path.poses[1].pose.position.x = -2.5
    back = convert.from_ros(Path, _wire(convert, path))
    assert back == path and back.header.stamp == stamp and back.poses[1].pose.position.x == -2.5


def test_a_1000_by_1000_grid_converts_fast_each_way(convert: Any) -> None:
    rng = np.random.default_rng(7)
    grid = OccupancyGrid(data=rng.integers(-1, 101, size=1_000_000).astype(np.int8))
    grid.info.width = grid.info.height = 1000
    t0 = time.perf_counter()
    ros = convert.to_ros(grid)
    t1 = time.perf_counter()
    back = convert.from_ros(OccupancyGrid, ros)
    t2 = time.perf_counter()
    assert back == grid and back.data.dtype == np.int8
    # measured here: about 0.012 s to genpy and 0.022 s back; generous bounds for a loaded CI
    assert t1 - t0 < 0.5 and t2 - t1 < 0.5, f"to genpy {t1 - t0:.3f} s, back {t2 - t1:.3f} s"
    wire = _wire(convert, grid)
    assert wire.data[:5] == tuple(int(v) for v in grid.data[:5])


def test_classes_generated_from_dronenav_definitions_match_debian(convert: Any) -> None:
    # what a type Debian does not ship gets: genpy's class built from dronenav's definition
    for name in message_types():
        cls = get_message_class(name)
        generated, debian = convert._generate(cls), convert.ros_class(cls)
        assert generated is not debian and generated._md5sum == debian._md5sum, name
        buffer = io.BytesIO()
        convert.to_ros(cls()).serialize(buffer)
        back = generated()
        back.deserialize(buffer.getvalue())
        assert convert.from_ros(cls, back) == cls(), name
