"""The binary subscriptions (cbor, cbor-raw): CBOR checked by the cbor2 library, ROS 1 wire
bytes against hand-packed golden values."""

from __future__ import annotations

import importlib.util
import math
import struct
from collections.abc import Iterator
from dataclasses import field
from typing import Any

import numpy as np
import pytest

from dronenav.msgs import (
    Header,
    MapMetaData,
    Message,
    OccupancyGrid,
    Path,
    PoseStamped,
    String,
    Time,
    Vector3,
    message,
)
from dronenav.web.bridge.binary import cbor_dumps, publish_cbor, ros1_serialize
from tests.support import require
from tests.web.bridge_stack import RawClient, Stack, running_stack

pytestmark = pytest.mark.bridge


@message("dronenav_test/Packed", "bool flag\nint16[] shorts\nuint8[2] pair\nduration wait")
class Packed(Message):
    flag: bool = False
    shorts: np.ndarray = field(default_factory=lambda: np.zeros(0, np.int16))
    pair: bytes = b"\x00\x00"
    wait: Time = field(default_factory=Time)


def cbor2() -> Any:
    require(importlib.util.find_spec("cbor2") is not None, "cbor2 (installed with autobahn)")
    import cbor2 as module

    return module


# --- ROS 1 wire format --------------------------------------------------------------------


def test_ros1_vector3() -> None:
    assert ros1_serialize(Vector3(x=1, y=-2, z=3.5)) == struct.pack("<3d", 1, -2, 3.5)


def test_ros1_header_and_strings() -> None:
    header = Header(seq=7, stamp=Time(2, 3), frame_id="map")
    assert ros1_serialize(header) == struct.pack("<3I", 7, 2, 3) + struct.pack("<I", 3) + b"map"
    assert ros1_serialize(String(data="é")) == struct.pack("<I", 2) + "é".encode()


def test_ros1_arrays_fixed_and_variable() -> None:
    packed = Packed(flag=True, shorts=[-1, 2], pair=b"\x05\x06", wait=Time(-1, 5))
    assert ros1_serialize(packed) == (
        b"\x01" + struct.pack("<I2h", 2, -1, 2) + b"\x05\x06" + struct.pack("<ii", -1, 5)
    )


def test_ros1_message_arrays() -> None:
    path = Path(header=Header(frame_id="m"), poses=[PoseStamped(), PoseStamped()])
    pose = ros1_serialize(PoseStamped())
    assert len(pose) == 12 + 4 + 7 * 8  # header (empty frame) + pose
    assert ros1_serialize(path) == ros1_serialize(path.header) + struct.pack("<I", 2) + pose * 2


def test_ros1_occupancy_grid() -> None:
    grid = OccupancyGrid(
        header=Header(frame_id="map"),
        info=MapMetaData(resolution=0.5, width=2, height=1),
        data=np.array([-1, 100], np.int8),
    )
    info = struct.pack("<IifII", 0, 0, 0.5, 2, 1) + struct.pack("<7d", 0, 0, 0, 0, 0, 0, 1)
    assert ros1_serialize(grid) == (
        ros1_serialize(grid.header) + info + struct.pack("<I", 2) + b"\xff\x64"
    )


# --- CBOR ---------------------------------------------------------------------------------


@pytest.mark.parametrize(
    "value",
    [
        0,
        23,
        24,
        255,
        256,
        65536,
        2**32,
        2**64 - 1,
        -1,
        -25,
        -(2**40),
        1.5,
        -0.0,
        "",
        "Read a 20 X 20 map",
        b"\x00\x01",
        True,
        False,
        None,
        [1, [2, "x"], {}],
        {"op": "publish", "msg": {"x": 1.0, "list": [None, True]}},
    ],
)
def test_cbor_matches_the_cbor2_library(value: object) -> None:
    assert cbor2().loads(cbor_dumps(value)) == value


def test_cbor_nan_stays_nan() -> None:
    assert math.isnan(cbor2().loads(cbor_dumps(math.nan)))


def test_cbor_publish_uses_typed_arrays() -> None:
    cells = np.arange(-50, 50, dtype=np.int8)
    grid = OccupancyGrid(info=MapMetaData(width=10, height=10), data=cells)
    op = cbor2().loads(publish_cbor("/map", grid))
    assert op["op"] == "publish" and op["topic"] == "/map"
    data = op["msg"]["data"]
    assert data.tag == 72  # RFC 8746 sint8 array
    assert np.array_equal(np.frombuffer(data.value, np.int8), cells)
    assert op["msg"]["info"]["width"] == 10
    assert op["msg"]["header"]["stamp"] == {"secs": 0, "nsecs": 0}


# --- through the server -------------------------------------------------------------------


@pytest.fixture(scope="module")
def stack() -> Iterator[Stack]:
    with running_stack() as s:
        yield s


def test_cbor_raw_subscription(stack: Stack) -> None:
    decode = cbor2().loads
    with RawClient(stack.port) as raw:
        raw.send({"op": "subscribe", "topic": "/uav/sensors/gps", "compression": "cbor-raw"})
        frame = raw.ws.recv(timeout=5)
        assert isinstance(frame, bytes)  # a binary frame
        op = decode(frame)
        assert op["op"] == "publish" and op["topic"] == "/uav/sensors/gps"
        assert set(op["msg"]) == {"secs", "nsecs", "bytes"}
        body: bytes = op["msg"]["bytes"]
        _seq, secs, nsecs, length = struct.unpack_from("<4I", body)
        assert abs(secs + nsecs * 1e-9 - stack.graph.now()) < 5  # the header's stamp
        assert body[16 : 16 + length] == b"map"
        x, y, z = struct.unpack_from("<3d", body, 16 + length)
        assert (y, z) == (-1.5, 2.0) and x >= 1
        assert len(body) == 16 + length + 7 * 8
        assert abs(op["msg"]["secs"] + op["msg"]["nsecs"] * 1e-9 - stack.graph.now()) < 5


def test_cbor_subscription(stack: Stack) -> None:
    decode = cbor2().loads
    with RawClient(stack.port) as raw:
        raw.send({"op": "subscribe", "topic": "/uav/sensors/gps", "compression": "cbor"})
        op = decode(raw.ws.recv(timeout=5))
        assert PoseStamped.from_dict(op["msg"]).pose.position.y == -1.5
