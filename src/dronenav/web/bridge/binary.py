"""The binary subscriptions of rosbridge: ``compression: "cbor"`` and ``"cbor-raw"``.

``cbor``: the ``publish`` operation as CBOR (RFC 8949) instead of JSON, numeric arrays as
RFC 8746 little-endian typed arrays (as rosbridge_server packs them; roslibjs decodes them).
``cbor-raw``: the message in ROS 1 wire format, ``{"secs", "nsecs", "bytes"}`` (the time it was
sent), which Foxglove reads with the definitions from ``/rosapi/topics_and_raw_types``.
"""

from __future__ import annotations

import struct
from typing import Any

import numpy as np

from dronenav.msgs import Message, Time
from dronenav.msgs.wire import serialize

# RFC 8746 tags for little-endian typed arrays, by numpy dtype.
_TYPED_ARRAY_TAGS = {
    np.dtype(np.uint8): 64,
    np.dtype(np.uint16): 69,
    np.dtype(np.uint32): 70,
    np.dtype(np.uint64): 71,
    np.dtype(np.int8): 72,
    np.dtype(np.int16): 77,
    np.dtype(np.int32): 78,
    np.dtype(np.int64): 79,
    np.dtype(np.float32): 85,
    np.dtype(np.float64): 86,
}

# --- CBOR ---------------------------------------------------------------------------------


def _head(major: int, value: int) -> bytes:
    if value < 24:
        return bytes([major << 5 | value])
    for extra, fmt in ((24, ">B"), (25, ">H"), (26, ">I"), (27, ">Q")):
        if value < 1 << (8 * struct.calcsize(fmt)):
            return bytes([major << 5 | extra]) + struct.pack(fmt, value)
    raise ValueError(f"integer {value} does not fit CBOR's 64 bits")


def _cbor(value: Any, out: list[bytes]) -> None:
    if value is None:
        out.append(b"\xf6")
    elif value is True:
        out.append(b"\xf5")
    elif value is False:
        out.append(b"\xf4")
    elif isinstance(value, int | np.integer):
        v = int(value)
        out.append(_head(0, v) if v >= 0 else _head(1, -1 - v))
    elif isinstance(value, float | np.floating):
        out.append(b"\xfb" + struct.pack(">d", float(value)))
    elif isinstance(value, str):
        data = value.encode()
        out.append(_head(3, len(data)) + data)
    elif isinstance(value, bytes | bytearray):
        out.append(_head(2, len(value)) + bytes(value))
    elif isinstance(value, np.ndarray):
        tag = _TYPED_ARRAY_TAGS[value.dtype]
        data = value.astype(value.dtype.newbyteorder("<"), copy=False).tobytes()
        out.append(_head(6, tag) + _head(2, len(data)) + data)
    elif isinstance(value, list | tuple):
        out.append(_head(4, len(value)))
        for item in value:
            _cbor(item, out)
    elif isinstance(value, dict):
        out.append(_head(5, len(value)))
        for key, item in value.items():
            _cbor(str(key), out)
            _cbor(item, out)
    else:
        raise TypeError(f"cannot write {type(value).__name__} as CBOR")


def cbor_dumps(value: Any) -> bytes:
    """``value`` (dicts, lists, str, bytes, numbers, numpy arrays) as CBOR bytes."""
    out: list[bytes] = []
    _cbor(value, out)
    return b"".join(out)


def _cbor_form(value: Any) -> Any:
    """A field value for CBOR: like the JSON dict form, but arrays stay numpy and bytes stay
    bytes (rosbridge's cbor sends uint8[] as a typed array, not base64)."""
    if isinstance(value, Message):
        return {s.name: _cbor_form(getattr(value, s.name)) for s in value._spec.fields}
    if isinstance(value, Time):
        return {"secs": value.secs, "nsecs": value.nsecs}
    if isinstance(value, bytes):
        return np.frombuffer(value, np.uint8)
    if isinstance(value, list):
        return [_cbor_form(v) for v in value]
    return value


def publish_cbor(topic: str, msg: Message) -> bytes:
    """The ``publish`` operation for ``msg`` as rosbridge's ``cbor`` compression sends it."""
    return cbor_dumps({"op": "publish", "topic": topic, "msg": _cbor_form(msg)})


# --- ROS 1 wire format: dronenav.msgs.wire ------------------------------------------------

ros1_serialize = serialize


def publish_cbor_raw(topic: str, msg: Message, stamp: Time) -> bytes:
    """The ``publish`` operation as rosbridge's ``cbor-raw`` compression sends it."""
    raw = {"secs": stamp.secs, "nsecs": stamp.nsecs, "bytes": ros1_serialize(msg)}
    return cbor_dumps({"op": "publish", "topic": topic, "msg": raw})
