"""std_msgs: the header, and the plain value types the lab's topics use."""

from __future__ import annotations

from dataclasses import field
from typing import Any

import numpy as np

from dronenav.msgs._base import Message, Time, message


@message(
    "std_msgs/Header",
    """
uint32 seq
time stamp
string frame_id
""",
)
class Header(Message):
    seq: int = 0
    stamp: Time = field(default_factory=Time)
    frame_id: str = ""


@message("std_msgs/Bool", "bool data")
class Bool(Message):
    data: bool = False


@message("std_msgs/String", "string data")
class String(Message):
    data: str = ""


@message("std_msgs/Float64", "float64 data")
class Float64(Message):
    data: float = 0.0


@message("std_msgs/Int32", "int32 data")
class Int32(Message):
    data: int = 0


@message("std_msgs/Empty", "")
class Empty(Message):
    pass


@message(
    "std_msgs/MultiArrayDimension",
    """
string label   # label of given dimension
uint32 size    # size of given dimension (in type units)
uint32 stride  # stride of given dimension
""",
)
class MultiArrayDimension(Message):
    label: str = ""
    size: int = 0
    stride: int = 0


@message(
    "std_msgs/MultiArrayLayout",
    """
MultiArrayDimension[] dim # Array of dimension properties
uint32 data_offset        # padding elements at front of data
""",
)
class MultiArrayLayout(Message):
    dim: list[MultiArrayDimension] = field(default_factory=list)
    data_offset: int = 0


@message(
    "std_msgs/Int32MultiArray",
    """
MultiArrayLayout  layout        # specification of data layout
int32[]           data          # array of data
""",
)
class Int32MultiArray(Message):
    layout: MultiArrayLayout = field(default_factory=MultiArrayLayout)
    data: np.ndarray = field(default_factory=lambda: np.zeros(0, np.int32))


def stamp_left_out(cls: type[Message], data: Any) -> bool:
    """Whether ``data`` (a message of type ``cls`` in rosbridge dict form) leaves out its
    ``header`` or the header's ``stamp``: rosbridge stamps such a message when it publishes it."""
    if not isinstance(data, dict):
        return False
    if not any(s.name == "header" and s.type == "std_msgs/Header" for s in cls._spec.fields):
        return False
    header = data.get("header")
    return header is None or (isinstance(header, dict) and "stamp" not in header)


def fill_stamp(cls: type[Message], data: Any, seconds: float) -> Any:
    """``data`` with a left-out header or stamp (:func:`stamp_left_out`) set to ``seconds``
    (graph time); anything else as it is."""
    if not stamp_left_out(cls, data):
        return data
    header = data.get("header") or {}
    return {**data, "header": {**header, "stamp": Time.from_sec(seconds)}}
