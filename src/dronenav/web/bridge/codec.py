"""Messages to rosbridge JSON text, fast enough for a 1000 x 1000 occupancy grid.

The text is what ``json.dumps(msg.to_dict())`` gives (rosbridge_server's form: fields in
definition order, ``time`` as ``{"secs", "nsecs"}``, ``uint8[]`` as base64, NaN and infinities as
``null``), but numeric arrays are written straight from numpy: a 1M-cell ``int8[]`` grid through
a lookup table of its 256 possible spellings instead of a million Python ints through ``json``.
"""

from __future__ import annotations

import base64
import json
import math
from typing import Any

import numpy as np

from dronenav.msgs import Message, Time

# The JSON spelling of every int8 / uint8 value, indexed by value + 128.
_SMALL_INTS = np.array([str(i) for i in range(-128, 256)], dtype=object)


def _array_json(values: np.ndarray) -> str:
    if values.size == 0:
        return "[]"
    if values.dtype in (np.int8, np.uint8):
        return "[" + ", ".join(_SMALL_INTS[values.astype(np.int16) + 128].tolist()) + "]"
    if values.dtype.kind == "f" and not np.isfinite(values).all():
        return json.dumps([v if math.isfinite(v) else None for v in values.tolist()])
    return json.dumps(values.tolist())


def _value_json(value: Any) -> str:
    if isinstance(value, Message):
        return message_json(value)
    if isinstance(value, np.ndarray):
        return _array_json(value)
    if isinstance(value, Time):
        return f'{{"secs": {value.secs}, "nsecs": {value.nsecs}}}'
    if isinstance(value, bytes):
        return json.dumps(base64.b64encode(value).decode("ascii"))
    if isinstance(value, list):
        return "[" + ", ".join(_value_json(v) for v in value) + "]"
    if isinstance(value, float) and not math.isfinite(value):
        return "null"  # JSON has no NaN; rosbridge_server sends null too
    return json.dumps(value)


def message_json(msg: Message) -> str:
    """``msg`` as rosbridge JSON text (the ``"msg"`` of a ``publish`` operation)."""
    parts = [
        f"{json.dumps(spec.name)}: {_value_json(getattr(msg, spec.name))}"
        for spec in msg._spec.fields
    ]
    return "{" + ", ".join(parts) + "}"


def publish_json(topic: str, msg: Message) -> str:
    """The whole ``publish`` operation for ``msg`` on ``topic``, as rosbridge_server sends it."""
    return f'{{"op": "publish", "topic": {json.dumps(topic)}, "msg": {message_json(msg)}}}'
