"""Messages in the ROS 1 wire format: the bytes of TCPROS, of bag files and of MCAP's ``ros1``
encoding (little-endian; strings and variable arrays prefixed by their uint32 length).

:func:`serialize` and :func:`deserialize` are exact inverses for every dronenav message, and
give the bytes genpy gives for the same values (the MD5 sums agree: ``Message.md5sum``).
"""

from __future__ import annotations

import struct
from typing import Any, TypeVar

import numpy as np

from dronenav.msgs._base import FieldSpec, Message, MessageError, Time, get_message_class

M = TypeVar("M", bound=Message)

_SCALARS = {
    "bool": "<B",
    "int8": "<b",
    "uint8": "<B",
    "int16": "<h",
    "uint16": "<H",
    "int32": "<i",
    "uint32": "<I",
    "int64": "<q",
    "uint64": "<Q",
    "float32": "<f",
    "float64": "<d",
}
_DTYPES = {name: np.dtype(fmt) for name, fmt in _SCALARS.items() if name != "bool"}
_U32 = struct.Struct("<I")
_TIME = struct.Struct("<Ii")
_DURATION = struct.Struct("<ii")


def _scalar(type_name: str, value: Any, out: list[bytes]) -> None:
    if type_name in _SCALARS:
        out.append(struct.pack(_SCALARS[type_name], value))
    elif type_name == "string":
        data = value.encode()
        out.append(_U32.pack(len(data)) + data)
    elif type_name == "time":
        out.append(_TIME.pack(value.secs, value.nsecs))
    elif type_name == "duration":
        out.append(_DURATION.pack(value.secs, value.nsecs))
    else:
        _fields(value, out)


def _fields(msg: Message, out: list[bytes]) -> None:
    for spec in msg._spec.fields:
        value = getattr(msg, spec.name)
        base = spec.base_type
        if not spec.is_array:
            _scalar(base, value, out)
            continue
        if spec.array_length is None:
            out.append(_U32.pack(len(value)))
        if isinstance(value, bytes):
            out.append(value)
        elif isinstance(value, np.ndarray):
            out.append(value.astype(value.dtype.newbyteorder("<"), copy=False).tobytes())
        else:
            for item in value:
                _scalar(base, item, out)


def serialize(msg: Message) -> bytes:
    """``msg`` in the ROS 1 wire format."""
    out: list[bytes] = []
    _fields(msg, out)
    return b"".join(out)


class _Cursor:
    """Reads the wire format of ``owner`` from ``data``; running short is a MessageError."""

    def __init__(self, data: bytes | memoryview, owner: str) -> None:
        self.data = memoryview(data)
        self.pos = 0
        self.owner = owner

    def take(self, size: int, what: str) -> memoryview:
        end = self.pos + size
        if size < 0 or end > len(self.data):
            raise MessageError(
                f"{self.owner}: {len(self.data)} bytes end inside {what} "
                f"(needs {size} at byte {self.pos})"
            )
        chunk = self.data[self.pos : end]
        self.pos = end
        return chunk

    def unpack(self, fmt: struct.Struct, what: str) -> tuple[Any, ...]:
        return fmt.unpack(self.take(fmt.size, what))


def _read_scalar(cur: _Cursor, spec: FieldSpec, base: str) -> Any:
    if base in _SCALARS:
        fmt = struct.Struct(_SCALARS[base])
        (value,) = cur.unpack(fmt, spec.name)
        return bool(value) if base == "bool" else value
    if base == "string":
        (size,) = cur.unpack(_U32, spec.name)
        raw = cur.take(size, spec.name)
        try:
            return bytes(raw).decode()
        except UnicodeDecodeError as exc:
            raise MessageError(f"{cur.owner}.{spec.name}: not UTF-8 text: {exc}") from None
    if base == "time":
        return Time(*cur.unpack(_TIME, spec.name))
    if base == "duration":
        return Time(*cur.unpack(_DURATION, spec.name))
    return _read_fields(cur, get_message_class(spec.type))


def _read_fields(cur: _Cursor, cls: type[M]) -> M:
    values: dict[str, Any] = {}
    for spec in cls._spec.fields:
        base = spec.base_type
        if not spec.is_array:
            values[spec.name] = _read_scalar(cur, spec, base)
            continue
        if spec.array_length is None:
            (count,) = cur.unpack(_U32, spec.name)
        else:
            count = spec.array_length
        if base == "uint8":
            values[spec.name] = bytes(cur.take(count, spec.name))
        elif base in _DTYPES:
            dtype = _DTYPES[base]
            raw = cur.take(count * dtype.itemsize, spec.name)
            values[spec.name] = np.frombuffer(raw, dtype=dtype).astype(dtype.newbyteorder("="))
        else:
            values[spec.name] = [_read_scalar(cur, spec, base) for _ in range(count)]
    return cls(**values)


def deserialize(cls: type[M], data: bytes | memoryview) -> M:
    """The ``cls`` message whose ROS 1 wire format is ``data``; :class:`MessageError` naming
    the type and field when the bytes run short, run over, or do not fit a field."""
    cur = _Cursor(data, cls._type)
    msg = _read_fields(cur, cls)
    if cur.pos != len(cur.data):
        raise MessageError(
            f"{cls._type}: {len(cur.data) - cur.pos} bytes left over after the message "
            f"({cur.pos} of {len(cur.data)} read)"
        )
    return msg
