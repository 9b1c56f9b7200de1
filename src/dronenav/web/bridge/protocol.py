"""The fields of a client's rosbridge operation, checked, and what rosbridge fills in for a
client that leaves something out.

Pure functions of the decoded JSON object (``msg``, whose ``"op"`` is a string): each refusal is
a :class:`ProtocolError` whose one line names the operation and the field.
"""

from __future__ import annotations

from collections.abc import Mapping
from types import MappingProxyType
from typing import Any

from dronenav.graph import resolve
from dronenav.inputs import quote
from dronenav.msgs import Message, MessageError
from dronenav.web.bridge.defaults import DEFAULT_HOST, DEFAULT_PORT
from dronenav.web.bridge.errors import ProtocolError

#: Status levels, least to most severe; a client hears those at or above its ``set_level``.
LEVELS: Mapping[str, int] = MappingProxyType({"info": 0, "warning": 1, "error": 2, "none": 3})
#: The ``compression`` a subscription may ask for: JSON text, or binary CBOR frames.
COMPRESSIONS = ("none", "cbor", "cbor-raw")


def text_field(msg: dict[str, Any], key: str, *, required: bool = True) -> str:
    """``msg[key]``, a string (non-empty when ``required``; ``""`` when optional and absent)."""
    value = msg.get(key)
    if value is None and not required:
        return ""
    if not isinstance(value, str) or (required and not value):
        raise ProtocolError(f'"{msg["op"]}" needs a "{key}" string, got {quote(value)}')
    return value


def count_field(msg: dict[str, Any], key: str) -> int:
    """``msg[key]``, a number >= 0 (absent or ``null``: 0), as an int."""
    value = msg.get(key, 0)
    if value is None:
        return 0
    if isinstance(value, bool) or not isinstance(value, int | float) or value < 0:
        raise ProtocolError(f'"{msg["op"]}": "{key}" must be a number >= 0, got {quote(value)}')
    return int(value)


def graph_name(msg: dict[str, Any], key: str) -> str:
    """The global graph name in ``msg[key]`` (relative names resolve against ``/``)."""
    return resolve(text_field(msg, key), "/")


def level_field(msg: dict[str, Any]) -> str:
    """The status level a ``set_level`` asks for."""
    level = msg.get("level")
    if level not in LEVELS:
        raise ProtocolError(f"level must be one of {', '.join(LEVELS)}, got {quote(level)}")
    return str(level)


def compression_field(msg: dict[str, Any]) -> str:
    """The ``compression`` a ``subscribe`` asks for (absent or ``null``: ``"none"``)."""
    compression = msg.get("compression") or "none"
    if compression not in COMPRESSIONS:
        raise ProtocolError(
            f"compression {quote(compression)} is not supported by this server; "
            f"use one of {', '.join(COMPRESSIONS)}"
        )
    return str(compression)


def request_fields(cls: type[Message], args: Any) -> Any:
    """rosbridge allows a service call's args as a list, filled into the request's fields in
    order; any other args are the request's fields already."""
    if not isinstance(args, list):
        return args
    names = [s.name for s in cls._spec.fields]
    if len(args) > len(names):
        raise MessageError(
            f"{cls._type} takes {len(names)} args ({', '.join(names)}), got {len(args)}"
        )
    return dict(zip(names, args, strict=False))


__all__ = [
    "COMPRESSIONS",
    "DEFAULT_HOST",
    "DEFAULT_PORT",
    "LEVELS",
    "compression_field",
    "count_field",
    "graph_name",
    "level_field",
    "request_fields",
    "text_field",
]
