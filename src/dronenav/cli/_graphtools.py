"""What the ROS-style tools (topic, node, param, service, graph) share: the connection to a
running stack as a :class:`~dronenav.graph.Transport`, YAML input, and rostopic's way of
printing a message.

The tools see the stack only through the Transport interface, so they run over any transport
that reaches a graph; today that is the ``rosbridge`` one, at ``--host``/``--port``.
"""

from __future__ import annotations

import argparse
import base64
import json
import logging
import math
import os
import queue
import time
from typing import TYPE_CHECKING, Any

from dronenav.errors import DronenavError

if TYPE_CHECKING:
    from dronenav.graph import Transport
    from dronenav.msgs import Message
    from dronenav.msgs._base import FieldSpec

TRANSPORT = "rosbridge"
"""The registered transport the tools reach a running stack through."""


class InputError(DronenavError):
    """A command-line value that is not what the command needs."""


def add_bridge_options(parser: argparse.ArgumentParser, *, timeout: float = 5.0) -> None:
    """``--host``, ``--port``, ``--token`` and ``--timeout`` (seconds): where the running
    stack's rosbridge listens, its token, and how long to wait for its answers."""
    from dronenav.web.access import TOKEN_ENV
    from dronenav.web.bridge import DEFAULT_HOST, DEFAULT_PORT

    group = parser.add_argument_group("connection to a running stack (its rosbridge endpoint)")
    group.add_argument(
        "--host", default=DEFAULT_HOST, help=f"address of the stack (default {DEFAULT_HOST})"
    )
    group.add_argument(
        "--port", type=int, default=DEFAULT_PORT, help=f"rosbridge port (default {DEFAULT_PORT})"
    )
    group.add_argument(
        "--timeout",
        type=float,
        default=timeout,
        help=f"seconds to wait for the stack to answer a request (default {timeout:g})",
    )
    group.add_argument(
        "--token",
        default=None,
        help=f"the stack's token, when it has one (default ${TOKEN_ENV})",
    )


def open_transport(args: argparse.Namespace) -> Transport:
    """The graph of the stack named by the ``--host``/``--port`` options (with ``--token``),
    through the registered :data:`TRANSPORT`; ``--timeout`` bounds connecting and each
    answer."""
    from dronenav.graph import open_transport as open_named_transport
    from dronenav.web.access import given_token

    # What goes wrong reaches the user as the one error line the transport raises; its log
    # records would say it again through logging's last-resort handler (an application that
    # configured logging still gets them).
    package_log = logging.getLogger("dronenav")
    if not any(isinstance(h, logging.NullHandler) for h in package_log.handlers):
        package_log.addHandler(logging.NullHandler())
    return open_named_transport(
        TRANSPORT,
        host=args.host,
        port=args.port,
        timeout=args.timeout,
        token=given_token(args.token),
    )


def join_graph(transport: Transport, tool: str) -> str:
    """Register this process on the graph as an anonymous node, as rostopic does
    (``/dronenav_topic_<pid>_<ms>``), and return its name."""
    name = f"/dronenav_{tool}_{os.getpid()}_{int(time.time() * 1000)}"
    transport.register_node(name)
    return name


class Inbox:
    """The messages of one subscription, handed from the transport's thread to the command's,
    each with when it arrived (``time.monotonic()`` seconds). None is lost: the subscription
    queues every message."""

    def __init__(
        self, transport: Transport, node: str, topic: str, msg_type: type[Message]
    ) -> None:
        self._arrived: queue.SimpleQueue[tuple[Message, float]] = queue.SimpleQueue()
        transport.subscribe(node, topic, msg_type, self._put, queue_size=0)

    def _put(self, msg: Message) -> None:
        self._arrived.put((msg, time.monotonic()))

    def get(self, timeout: float) -> tuple[Message, float] | None:
        """The next message, waiting up to ``timeout`` seconds for one (None: none came)."""
        try:
            return self._arrived.get(timeout=max(timeout, 0.0))
        except queue.Empty:
            return None

    def drain(self) -> list[tuple[Message, float]]:
        """Every message that has arrived and was not taken yet."""
        out: list[tuple[Message, float]] = []
        while (item := self.get(0.0)) is not None:
            out.append(item)
        return out


def stamp(seconds: float) -> dict[str, int]:
    """A time in seconds as ``{"secs", "nsecs"}``."""
    secs, nsecs = divmod(round(seconds * 1e9), 1_000_000_000)
    return {"secs": secs, "nsecs": nsecs}


def parse_yaml(text: str, what: str) -> Any:
    """``text`` parsed as YAML (as rostopic pub and rosparam set read their arguments)."""
    import yaml

    from dronenav.inputs import load_yaml, quote, yaml_problem

    try:
        return load_yaml(text)
    except yaml.YAMLError as exc:
        raise InputError(f"{what} is not valid YAML: {yaml_problem(exc)}: {quote(text)}") from None


def parse_values(texts: list[str], what: str) -> Any:
    """Command-line values as rostopic pub reads them: one argument is YAML (a mapping, or a
    single value); several are YAML values for the fields in order. None when there are none."""
    if not texts:
        return None
    if len(texts) == 1:
        return parse_yaml(texts[0], what)
    return [parse_yaml(text, f"{what} value {i + 1}") for i, text in enumerate(texts)]


def fields_from_args(cls: type[Message], value: Any, what: str) -> dict[str, Any]:
    """The field mapping for ``cls`` from a parsed argument: a mapping as it is; a list or a
    single value fills the fields in order, as ``rostopic pub /t std_msgs/String hello`` does."""
    if value is None:
        return {}
    if isinstance(value, dict):
        return value
    items = value if isinstance(value, list) else [value]
    names = [s.name for s in cls._spec.fields]
    if len(items) > len(names):
        raise InputError(
            f"{what}: {cls._type} has {len(names)} field(s) ({', '.join(names) or 'none'}), "
            f"got {len(items)} value(s)"
        )
    return dict(zip(names, items, strict=False))


def fill_now(cls: type[Message], data: Any, now: dict[str, int]) -> Any:
    """rostopic pub's shorthands: a time field given as ``now`` is the stack's time now, a
    header given as ``auto`` is stamped now (``now`` is ``{"secs", "nsecs"}``)."""
    from dronenav.msgs import get_message_class

    if not isinstance(data, dict):
        return data
    out = dict(data)
    for spec in cls._spec.fields:
        value = out.get(spec.name)
        if spec.type in ("time", "duration") and value == "now":
            out[spec.name] = now
        elif spec.type == "std_msgs/Header" and value == "auto":
            out[spec.name] = {"stamp": now}
        elif not spec.is_builtin and isinstance(value, dict):
            out[spec.name] = fill_now(get_message_class(spec.type), value, now)
        elif not spec.is_builtin and isinstance(value, list):
            item_cls = get_message_class(spec.type)
            out[spec.name] = [fill_now(item_cls, v, now) for v in value]
    return out


def uses_now(text: str | None) -> bool:
    """Whether a YAML argument may use the ``now`` / ``auto`` shorthands."""
    return text is not None and ("now" in text or "auto" in text)


def topic_type(types: dict[str, str], topic: str) -> str:
    """The type of a topic the stack knows (``types``: topic -> type, as
    :meth:`~dronenav.graph.Transport.topic_types` gives), or an error listing the topics."""
    if topic not in types:
        raise InputError(f"unknown topic {topic}; topics: {', '.join(types) or 'none'}")
    if not types[topic]:
        raise InputError(f"topic {topic} has no type yet")
    return types[topic]


# --- rostopic's message text --------------------------------------------------------------


def _scalar(value: Any) -> str:
    if isinstance(value, bool):
        return "True" if value else "False"
    if value is None:
        return "nan"  # rosbridge sends NaN as null
    if isinstance(value, float):
        return repr(value) if math.isfinite(value) else str(value)
    if isinstance(value, str):
        return json.dumps(value) if value else "''"
    return str(value)


def _inline_list(values: list[Any]) -> str:
    if values and all(type(v) is int for v in values):
        return "[" + ", ".join(map(str, values)) + "]"  # fast for a million map cells
    return "[" + ", ".join(_scalar(v) for v in values) + "]"


def format_message(
    cls: type[Message], data: dict[str, Any], *, noarr: bool = False, indent: str = ""
) -> str:
    """``data`` (a message of type ``cls`` in rosbridge form) as rostopic echo prints it:
    nested fields indented, numeric arrays in full on one line (``noarr``: just their length),
    strings quoted; the text is YAML."""
    lines: list[str] = []
    for spec in cls._spec.fields:
        lines.extend(_field_lines(spec, data.get(spec.name), noarr, indent))
    return "\n".join(line for line in lines if line)


def _field_lines(spec: FieldSpec, value: Any, noarr: bool, indent: str) -> list[str]:
    head = f"{indent}{spec.name}:"
    if spec.is_array and spec.base_type == "uint8" and isinstance(value, str):
        value = list(base64.b64decode(value))  # rosbridge's uint8[] is base64
    if spec.is_array and noarr:
        return [f"{head} <array type: {spec.type}, length: {len(value or [])}>"]
    if spec.is_array and spec.is_builtin and spec.type not in ("time", "duration"):
        return [f"{head} {_inline_list(list(value or []))}"]
    if spec.is_array:
        if not value:
            return [f"{head} []"]
        lines = [head]
        for item in value:
            lines.append(f"{indent}  -")
            lines.append(_nested(spec.type, item, noarr, indent + "    "))
        return lines
    if spec.is_builtin and spec.type not in ("time", "duration"):
        return [f"{head} {_scalar(value)}"]
    return [head, _nested(spec.type, value or {}, noarr, indent + "  ")]


def split_field_path(topics: dict[str, str], name: str) -> tuple[str, list[str]]:
    """A topic and a field path in it, as rostopic echo takes them:
    ``/uav/sensors/gps/pose/position`` is field ``pose.position`` of ``/uav/sensors/gps``."""
    if name in topics:
        return name, []
    parts = name.strip("/").split("/")
    for cut in range(len(parts) - 1, 0, -1):
        base = "/" + "/".join(parts[:cut])
        if base in topics:
            return base, parts[cut:]
    raise InputError(f"unknown topic {name}; topics: {', '.join(topics) or 'none'}")


def field_spec(cls: type[Message], path: list[str]) -> FieldSpec | None:
    """The field at ``path`` in ``cls`` (None for the whole message), or an error naming the
    part that the type does not have."""
    from dronenav.inputs import quote
    from dronenav.msgs import get_message_class

    spec: FieldSpec | None = None
    current: type[Message] | None = cls
    for part in path:
        if current is None:
            raise InputError(f"{'/'.join(path)}: {spec.name if spec else ''} has no fields")
        fields = {f.name: f for f in current._spec.fields}
        if part not in fields:
            raise InputError(
                f"{current._type} has no field {quote(part)}; its fields: {', '.join(fields)}"
            )
        spec = fields[part]
        nested = not spec.is_builtin and not spec.is_array
        current = get_message_class(spec.type) if nested else None
    return spec


def format_field(
    cls: type[Message], data: dict[str, Any], path: list[str], *, noarr: bool = False
) -> str:
    """Field ``path`` of ``data`` as rostopic echo prints ``/topic/field``: a message as its
    fields, a value alone."""
    from dronenav.msgs import get_message_class

    spec = field_spec(cls, path)
    if spec is None:
        return format_message(cls, data, noarr=noarr)
    value: Any = data
    for part in path:
        value = value.get(part) if isinstance(value, dict) else None
    if not spec.is_builtin and not spec.is_array:
        return format_message(get_message_class(spec.type), value or {}, noarr=noarr)
    lines = "\n".join(_field_lines(spec, value, noarr, "")).splitlines()
    first = lines[0][len(spec.name) + 1 :].lstrip()
    rest = [line[2:] if line.startswith("  ") else line for line in lines[1:]]
    return "\n".join(line for line in [first, *rest] if line)


def _nested(type_name: str, value: Any, noarr: bool, indent: str) -> str:
    from dronenav.msgs import get_message_class

    if type_name in ("time", "duration"):
        value = value or {}
        return f"{indent}secs: {value.get('secs', 0)}\n{indent}nsecs: {value.get('nsecs', 0)}"
    return format_message(get_message_class(type_name), value or {}, noarr=noarr, indent=indent)


def format_value(value: Any) -> str:
    """A parameter value as rosparam prints it (YAML)."""
    import yaml

    text = yaml.safe_dump(value, default_flow_style=False, sort_keys=True)
    return text.removesuffix("\n...\n").rstrip("\n")  # a lone scalar ends YAML's document
