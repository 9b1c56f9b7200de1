"""``dronenav graph``: the rqt_graph view of a running stack, as text, DOT, SVG or PNG.

Nodes are ellipses and topics boxes; an arrow runs from each publisher to its topic and from the
topic to each subscriber. The bridge's own nodes and ``/rosout`` are left out unless ``--all``,
as rqt_graph hides its debug nodes. SVG and PNG are drawn by Graphviz's ``dot``.
"""

from __future__ import annotations

import argparse
import shutil
import subprocess
import sys
from dataclasses import dataclass, field
from pathlib import Path

from dronenav.cli._graphtools import InputError, add_bridge_options, open_transport
from dronenav.cli._util import add_command
from dronenav.errors import DronenavError

FORMATS = ("text", "dot", "svg", "png")
_HIDDEN_NODES = ("/rosapi", "/rosbridge_websocket")
_HIDDEN_TOPICS = ("/rosout",)


class RenderError(DronenavError):
    """The graph could not be drawn as an image."""


@dataclass
class RosGraph:
    """Nodes, topics (name -> type) and who publishes and subscribes each topic."""

    nodes: list[str] = field(default_factory=list)
    topics: dict[str, str] = field(default_factory=dict)
    publishers: dict[str, list[str]] = field(default_factory=dict)
    subscribers: dict[str, list[str]] = field(default_factory=dict)

    def without(self, nodes: tuple[str, ...], topics: tuple[str, ...]) -> RosGraph:
        """This graph less ``nodes`` and ``topics`` (and topics nothing else uses)."""
        keep_nodes = [n for n in self.nodes if n not in nodes]
        out = RosGraph(nodes=keep_nodes)
        for topic, type_name in self.topics.items():
            pubs = [n for n in self.publishers.get(topic, []) if n in keep_nodes]
            subs = [n for n in self.subscribers.get(topic, []) if n in keep_nodes]
            if topic in topics or not (pubs or subs):
                continue
            out.topics[topic], out.publishers[topic], out.subscribers[topic] = type_name, pubs, subs
        return out


def _quote(text: str) -> str:
    return '"' + text.replace("\\", "\\\\").replace('"', '\\"') + '"'


def to_dot(graph: RosGraph) -> str:
    """The graph as Graphviz DOT text (left to right, as rqt_graph lays it out)."""
    lines = [
        "digraph rosgraph {",
        "  graph [rankdir=LR];",
        '  node [fontname="Helvetica", fontsize=11];',
    ]
    for node in graph.nodes:
        lines.append(f"  {_quote('n:' + node)} [label={_quote(node)}, shape=ellipse];")
    for topic, type_name in graph.topics.items():
        label = _quote(f"{topic}\n[{type_name}]").replace("\n", "\\n")  # DOT's line break
        lines.append(f"  {_quote('t:' + topic)} [label={label}, shape=box];")
    for topic in graph.topics:
        for node in graph.publishers.get(topic, []):
            lines.append(f"  {_quote('n:' + node)} -> {_quote('t:' + topic)};")
        for node in graph.subscribers.get(topic, []):
            lines.append(f"  {_quote('t:' + topic)} -> {_quote('n:' + node)};")
    lines.append("}")
    return "\n".join(lines) + "\n"


def to_text(graph: RosGraph) -> str:
    """One line per node and per topic: ``/topic [type]: publishers -> subscribers``."""
    lines = ["nodes:"]
    lines += [f"  {n}" for n in graph.nodes] or ["  (none)"]
    lines.append("topics (publishers -> subscribers):")
    for topic, type_name in graph.topics.items():
        pubs = ", ".join(graph.publishers.get(topic, [])) or "(none)"
        subs = ", ".join(graph.subscribers.get(topic, [])) or "(none)"
        lines.append(f"  {topic} [{type_name}]: {pubs} -> {subs}")
    if not graph.topics:
        lines.append("  (none)")
    return "\n".join(lines) + "\n"


def render(dot_text: str, fmt: str) -> bytes:
    """DOT text drawn as ``svg`` or ``png`` by Graphviz."""
    exe = shutil.which("dot")
    if exe is None:
        raise RenderError(
            f"drawing {fmt.upper()} needs Graphviz's 'dot' on PATH (Debian: apt-get install "
            "graphviz); '--format dot' writes the graph as DOT text instead"
        )
    done = subprocess.run(
        [exe, f"-T{fmt}"], input=dot_text.encode(), capture_output=True, check=False, timeout=60
    )
    if done.returncode != 0:
        raise RenderError(f"dot -T{fmt} failed: {done.stderr.decode(errors='replace').strip()}")
    return done.stdout


SUMMARY = (
    "Show which node publishes and subscribes which topic (the rqt_graph view), as text, "
    "DOT, SVG or PNG."
)


def register(subparsers: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Add ``dronenav graph``."""
    parser = add_command(
        subparsers,
        "graph",
        SUMMARY,
        "dronenav graph -o stack.svg",
    )
    parser.add_argument(
        "-f",
        "--format",
        choices=FORMATS,
        default=None,
        help="output format (default: from the -o file's suffix, else text)",
    )
    parser.add_argument("-o", "--output", type=Path, default=None, help="write to this file")
    parser.add_argument(
        "--all", action="store_true", help="also show /rosout and the bridge's own nodes"
    )
    add_bridge_options(parser)
    parser.set_defaults(func=run)


def _format(args: argparse.Namespace) -> str:
    if args.format:
        return str(args.format)
    if args.output is None:
        return "text"
    suffix = args.output.suffix.lower().lstrip(".")
    by_suffix = {"dot": "dot", "gv": "dot", "svg": "svg", "png": "png", "txt": "text"}
    if suffix not in by_suffix:
        raise InputError(
            f"cannot tell the format of {args.output} from its suffix; "
            f"pass --format ({', '.join(FORMATS)})"
        )
    return by_suffix[suffix]


def fetch(args: argparse.Namespace) -> RosGraph:
    """The graph of the stack at ``--host``/``--port``."""
    with open_transport(args) as transport:
        graph = RosGraph(nodes=transport.node_names(), topics=transport.topic_types())
        for node in graph.nodes:
            info = transport.node_info(node)
            for topic in info.publications:
                graph.publishers.setdefault(topic, []).append(node)
            for topic in info.subscriptions:
                graph.subscribers.setdefault(topic, []).append(node)
    return graph


def run(args: argparse.Namespace) -> int:
    fmt = _format(args)
    if fmt == "png" and args.output is None:
        raise InputError("a PNG goes to a file: pass -o FILE.png")
    graph = fetch(args)
    if not args.all:
        graph = graph.without(_HIDDEN_NODES, _HIDDEN_TOPICS)
    text = to_text(graph) if fmt == "text" else to_dot(graph)
    data = text.encode() if fmt in ("text", "dot") else render(text, fmt)
    if args.output is None:
        sys.stdout.write(data.decode())
    else:
        try:
            args.output.write_bytes(data)
        except OSError as exc:
            raise InputError(f"cannot write {args.output}: {exc.strerror}") from None
        print(f"wrote {args.output}")
    return 0
