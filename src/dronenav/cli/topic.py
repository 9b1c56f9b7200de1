"""``dronenav topic``: rostopic against a running stack (list, info, type, echo, hz, pub)."""

from __future__ import annotations

import argparse
import math
import re
import sys
import time
from collections import deque
from typing import TYPE_CHECKING, Any, NoReturn

from dronenav.cli._graphtools import (
    Inbox,
    InputError,
    add_bridge_options,
    field_spec,
    fields_from_args,
    fill_now,
    format_field,
    join_graph,
    open_transport,
    parse_values,
    split_field_path,
    stamp,
    topic_type,
    uses_now,
)
from dronenav.cli._progress import ProgressLine, wants_progress
from dronenav.cli._util import add_command, add_command_group

if TYPE_CHECKING:
    from dronenav.graph import Transport
    from dronenav.msgs import Message


SUMMARY = "List, inspect, print and publish the topics of a running stack (like rostopic)."


def register(subparsers: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Add ``dronenav topic`` and its sub-commands."""
    sub = add_command_group(
        subparsers,
        "topic",
        SUMMARY,
        "dronenav topic pub /uav/input/goal geometry_msgs/Vector3 '{x: -2, y: -1, z: 5}'",
    )

    cmd = add_command(sub, "list", "Print the topics of the stack.", "dronenav topic list -v")
    cmd.add_argument(
        "-v", "--verbose", action="store_true", help="with types and publisher/subscriber counts"
    )
    cmd.set_defaults(func=run_list)

    cmd = add_command(
        sub,
        "info",
        "Print a topic's type, publishers and subscribers.",
        "dronenav topic info /uav/sensors/gps",
    )
    cmd.add_argument("topic", help="topic name")
    cmd.set_defaults(func=run_info)

    cmd = add_command(
        sub, "type", "Print a topic's message type.", "dronenav topic type /uav/input/goal"
    )
    cmd.add_argument("topic", help="topic name")
    cmd.set_defaults(func=run_type)

    cmd = add_command(
        sub,
        "find",
        "Print the topics that carry a message type.",
        "dronenav topic find geometry_msgs/Vector3",
    )
    cmd.add_argument("type", help="message type, e.g. nav_msgs/OccupancyGrid")
    cmd.set_defaults(func=run_find)

    cmd = add_command(
        sub,
        "echo",
        "Print a topic's messages (or one field: /topic/field/...) as YAML documents separated "
        "by '---'.",
        "dronenav topic echo /uav/sensors/gps/pose/position -n 1",
    )
    cmd.add_argument("topic", help="topic name, optionally followed by a field path")
    cmd.add_argument("-n", type=int, default=0, metavar="N", help="exit after N messages")
    cmd.add_argument(
        "--noarr", action="store_true", help="print arrays as their type and length only"
    )
    cmd.add_argument(
        "--throttle",
        type=float,
        default=0.0,
        metavar="SECONDS",
        help="at most one message per SECONDS (the ones between are dropped)",
    )
    cmd.set_defaults(func=run_echo)

    cmd = add_command(
        sub,
        "hz",
        "Print the rate at which a topic's messages arrive, every second.",
        "dronenav topic hz /uav/sensors/gps -w 50",
    )
    cmd.add_argument("topic", help="topic name")
    cmd.add_argument(
        "-w", "--window", type=int, default=0, help="rate over the last N messages (0: all)"
    )
    cmd.add_argument(
        "--duration",
        type=float,
        default=0.0,
        metavar="SECONDS",
        help="stop after SECONDS (default: until Ctrl-C)",
    )
    cmd.set_defaults(func=run_hz)

    cmd = add_command(
        sub,
        "pub",
        "Publish a message given as YAML: latched until Ctrl-C, once (-1) or at a rate (-r).",
        "dronenav topic pub -1 /uav/input/goal geometry_msgs/Vector3 '{x: -2, y: -1, z: 5}'",
    )
    cmd.add_argument("topic", help="topic name")
    cmd.add_argument("type", help="message type, e.g. geometry_msgs/Vector3")
    cmd.add_argument(
        "values",
        nargs="*",
        help="the message as YAML ('{x: 1, y: 2}'), or values for its fields in order "
        "(a negative one after '--', options first); a time may be 'now' and a header 'auto'",
    )
    mode = cmd.add_mutually_exclusive_group()
    mode.add_argument("-1", "--once", action="store_true", help="publish once, then exit")
    mode.add_argument("-r", "--rate", type=float, default=0.0, help="publish at RATE Hz")
    mode.add_argument(
        "-l", "--latch", action="store_true", help="publish once, latched, until Ctrl-C (default)"
    )
    cmd.set_defaults(func=run_pub)
    _hint_unquoted_yaml(cmd)

    for action in sub.choices.values():
        add_bridge_options(action)
    # echo's --timeout, given, bounds the whole wait; unset, each request waits 5 s
    echo = sub.choices["echo"]
    echo.set_defaults(timeout=None)
    for option in echo._actions:
        if option.dest == "timeout":
            option.help = (
                "stop after SECONDS in all, saying how many messages arrived (with -n N, "
                "fewer than N exit with status 1); default: wait until -n N came or Ctrl-C"
            )
            option.metavar = "SECONDS"


#: The one fix for every shape of unquoted YAML on the command line.
QUOTE_HINT = "quote the message as one word, a space after each colon: '{x: -2, y: -1, z: 5}'"
# A word of a mapping the shell split or brace-expanded: "{x:", "5}", "x:2", "y:"
_YAML_PIECE = re.compile(r"^\{|\}$|^\[|\]$|^[A-Za-z_][A-Za-z0-9_]*:(?!=)")


def unquoted_yaml(words: list[str]) -> bool:
    """Whether ``words`` look like a YAML mapping the shell took apart: ``{x: 2, y: 1, z: 5}``
    unquoted arrives as ``{x:`` ``2,`` ... ``5}``, and ``{x:2,y:1,z:5}`` (brace expansion) as
    ``x:2`` ``y:1`` ``z:5``; one word ``{x:2}`` is a mapping of a key ``x:2``."""
    if len(words) == 1:
        return bool(re.match(r"^\s*\{\s*[A-Za-z_]\w*:[^\s]", words[0]))
    return any(_YAML_PIECE.search(w) for w in words)


def _hint_unquoted_yaml(parser: argparse.ArgumentParser) -> None:
    """Unquoted YAML (``{x: -2, y: -1, z: 5}``) reaches argparse as words, ``-1,`` among them,
    which it takes for options: add the fix to its complaint."""
    complain = parser.error

    def error(message: str) -> NoReturn:
        if "explicit argument ','" in message or "{" in message or "}" in message:
            message += f"; {QUOTE_HINT}"
        complain(message)

    parser.error = error  # type: ignore[method-assign]


def _out(text: str) -> None:
    sys.stdout.write(text + "\n")
    sys.stdout.flush()


def run_list(args: argparse.Namespace) -> int:
    with open_transport(args) as transport:
        if not args.verbose:
            for name in transport.topic_types():
                _out(name)
            return 0
        published, subscribed = [], []
        for info in transport.topic_infos():
            pubs, subs = len(info.publishers), len(info.subscribers)
            if pubs:
                published.append(
                    f" * {info.name} [{info.type}] {pubs} publisher{'s' * (pubs != 1)}"
                )
            if subs:
                subscribed.append(
                    f" * {info.name} [{info.type}] {subs} subscriber{'s' * (subs != 1)}"
                )
    _out("\nPublished topics:\n" + "\n".join(published))
    _out("\nSubscribed topics:\n" + "\n".join(subscribed) + "\n")
    return 0


def run_info(args: argparse.Namespace) -> int:
    from dronenav.graph import resolve

    topic = resolve(args.topic, "/")
    with open_transport(args) as transport:
        type_name = topic_type(transport.topic_types(), topic)
        info = transport.topic_info(topic)

    def listing(names: tuple[str, ...]) -> str:
        return "".join(f"\n * {n}" for n in names) if names else " None"

    _out(
        f"Type: {type_name}\n\nPublishers:{listing(info.publishers)}\n\n"
        f"Subscribers:{listing(info.subscribers)}\n"
    )
    return 0


def run_type(args: argparse.Namespace) -> int:
    from dronenav.graph import resolve

    with open_transport(args) as transport:
        _out(topic_type(transport.topic_types(), resolve(args.topic, "/")))
    return 0


def run_find(args: argparse.Namespace) -> int:
    from dronenav.msgs import get_message_class

    get_message_class(args.type)  # an unknown type is an error, not an empty answer
    with open_transport(args) as transport:
        for name, type_name in transport.topic_types().items():
            if type_name == args.type:
                _out(name)
    return 0


_IDLE = 1.0  # seconds without a message after which a command checks that the stack is there


#: How long ``echo`` waits for each request's answer when no --timeout is given, seconds.
_REQUEST_TIMEOUT = 5.0


def _waiting(topic: str, count: int, n: int, waited: float, limit: float) -> str:
    """The progress line of a bounded ``echo``: messages so far, seconds of the limit."""
    got = f"{count} of {n}" if n else f"{count}"
    plural = "s" * ((n or count) != 1)
    return f"waiting on {topic}: {got} message{plural}, {waited:.0f} of {limit:g} s"


def run_echo(args: argparse.Namespace) -> int:
    """Print messages until ``-n`` came (or Ctrl-C); with ``--timeout T``, for at most T
    seconds in all (connecting included): then say how many arrived, and exit with 1 when
    fewer than ``-n``."""
    from dronenav.graph import resolve
    from dronenav.msgs import get_message_class

    topic = resolve(args.topic, "/")
    if args.n < 0:
        raise InputError(f"-n must be >= 0, got {args.n}")
    limit = args.timeout
    if limit is not None and not (math.isfinite(limit) and limit > 0):
        raise InputError(f"--timeout must be a positive number of seconds, got {limit}")
    began = time.monotonic()
    deadline = math.inf if limit is None else began + limit
    request = _REQUEST_TIMEOUT if limit is None else min(limit, _REQUEST_TIMEOUT)
    count = 0
    with open_transport(argparse.Namespace(**{**vars(args), "timeout": request})) as transport:
        types = transport.topic_types()
        topic, path = split_field_path(types, topic)
        cls = get_message_class(topic_type(types, topic))
        field_spec(cls, path)  # a field the type does not have fails before subscribing
        inbox = Inbox(transport, join_graph(transport, "topic"), topic, cls)
        shown_at = -math.inf
        # A bounded wait shows how far it is on a terminal (erased before each message).
        line = ProgressLine(enabled=limit is not None and wants_progress(sys.stderr))
        try:
            with line:
                while not args.n or count < args.n:
                    left = deadline - time.monotonic()
                    if left <= 0:
                        break
                    received = inbox.get(min(_IDLE, left))
                    if received is None:
                        transport.sync()  # raises when the stack has gone away
                        if line.enabled and limit is not None:
                            waited = time.monotonic() - began
                            line.show(_waiting(topic, count, args.n, waited, limit), force=True)
                        continue
                    msg, arrived = received
                    if arrived - shown_at < args.throttle:
                        continue
                    shown_at = arrived
                    line.clear()
                    _out(format_field(cls, msg.to_dict(), path, noarr=args.noarr) + "\n---")
                    count += 1
        except BrokenPipeError:  # piped into head: stop quietly
            return 0
    if limit is None:
        return 0
    waited = time.monotonic() - began
    plural = "s" * (count != 1)
    if args.n and count < args.n:
        print(
            f"dronenav topic echo: {count} of {args.n} message{'s' * (args.n != 1)} arrived "
            f"on {topic} within --timeout {limit:g} s",
            file=sys.stderr,
        )
        return 1
    if not args.n:
        print(
            f"dronenav topic echo: {count} message{plural} arrived on {topic} in {waited:.1f} s "
            f"(--timeout {limit:g})",
            file=sys.stderr,
        )
    return 0


def _rate_report(stamps: deque[float]) -> str | None:
    if len(stamps) < 2:
        return None
    gaps = [b - a for a, b in zip(stamps, list(stamps)[1:], strict=False)]
    mean = sum(gaps) / len(gaps)
    std = math.sqrt(sum((g - mean) ** 2 for g in gaps) / len(gaps))
    return (
        f"average rate: {1.0 / mean:.3f}\n"
        f"\tmin: {min(gaps):.3f}s max: {max(gaps):.3f}s std dev: {std:.5f}s "
        f"window: {len(stamps)}"
    )


def run_hz(args: argparse.Namespace) -> int:
    from dronenav.graph import resolve
    from dronenav.msgs import get_message_class

    topic = resolve(args.topic, "/")
    if args.window < 0:
        raise InputError(f"--window must be >= 0, got {args.window}")
    with open_transport(args) as transport:
        cls = get_message_class(topic_type(transport.topic_types(), topic))
        inbox = Inbox(transport, join_graph(transport, "topic"), topic, cls)
        _out(f"subscribed to [{topic}]")
        stamps: deque[float] = deque(maxlen=args.window or None)
        start = time.monotonic()
        end = start + args.duration if args.duration else math.inf
        next_report = start + 1.0
        while time.monotonic() < end:
            time.sleep(max(0.0, min(next_report, end) - time.monotonic()))
            stamps.extend(arrived for _, arrived in inbox.drain())
            if time.monotonic() >= next_report:
                next_report += 1.0
                transport.sync()  # raises when the stack has gone away
                _out(_rate_report(stamps) or "no new messages")
    return 0


def _message(transport: Transport, cls: type[Message], values: Any) -> Message:
    """The message to publish: as given, with a left-out header stamped with the stack's time
    now, as rosbridge stamps it."""
    from dronenav.msgs import fill_stamp, stamp_left_out

    if stamp_left_out(cls, values):
        values = fill_stamp(cls, values, transport.graph_time())
    return cls.from_dict(values)


def run_pub(args: argparse.Namespace) -> int:
    from dronenav.graph import resolve
    from dronenav.msgs import get_message_class

    topic = resolve(args.topic, "/")
    cls = get_message_class(args.type)
    if unquoted_yaml(args.values):
        shown = " ".join(args.values)
        raise InputError(f"the message {shown!r} is YAML the shell took apart: {QUOTE_HINT}")
    values = fields_from_args(cls, parse_values(args.values, "the message"), "the message")
    if args.rate < 0 or not math.isfinite(args.rate):
        raise InputError(f"-r must be a positive rate in Hz, got {args.rate}")
    with open_transport(args) as transport:
        if any(uses_now(text) for text in args.values):
            values = fill_now(cls, values, stamp(transport.graph_time()))
        cls.from_dict(values)  # a field the type does not have fails here, naming it
        known = transport.topic_types().get(topic)
        if known and known != cls._type:
            raise InputError(f"topic {topic} carries {known}, not {cls._type}")
        latch = not args.rate
        node = join_graph(transport, "topic")
        publisher = transport.advertise(node, topic, cls, latch=latch, queue_size=100)
        publisher.publish(_message(transport, cls, values))
        transport.sync()  # applied by the stack, or its error raised here
        if args.once:
            return 0
        if not args.rate:
            _out("publishing and latching message. Press ctrl-C to terminate")
            while True:
                time.sleep(_IDLE)
                transport.sync()  # raises when the stack has gone away
        period = 1.0 / args.rate
        due = time.monotonic() + period
        while True:
            time.sleep(max(0.0, due - time.monotonic()))
            publisher.publish(_message(transport, cls, values))
            due = max(due + period, time.monotonic())
