"""``dronenav node``: rosnode against a running stack (list, info)."""

from __future__ import annotations

import argparse
import sys

from dronenav.cli._graphtools import InputError, add_bridge_options, open_transport
from dronenav.cli._util import add_command, add_command_group

SUMMARY = (
    "List the nodes of a running stack and what each publishes, subscribes and serves "
    "(like rosnode)."
)


def register(subparsers: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Add ``dronenav node`` and its sub-commands."""
    sub = add_command_group(
        subparsers,
        "node",
        SUMMARY,
        "dronenav node info /path_planner",
    )

    cmd = add_command(sub, "list", "Print the nodes of the stack.", "dronenav node list")
    cmd.set_defaults(func=run_list)

    cmd = add_command(
        sub,
        "info",
        "Print a node's publications, subscriptions (with types) and services.",
        "dronenav node info /quadrotor_sim",
    )
    cmd.add_argument("node", help="node name, e.g. /path_planner")
    cmd.set_defaults(func=run_info)

    for action in sub.choices.values():
        add_bridge_options(action)


def run_list(args: argparse.Namespace) -> int:
    with open_transport(args) as transport:
        sys.stdout.write("".join(f"{name}\n" for name in transport.node_names()))
    return 0


def run_info(args: argparse.Namespace) -> int:
    from dronenav.graph import resolve

    node = resolve(args.node, "/")
    with open_transport(args) as transport:
        nodes = transport.node_names()
        if node not in nodes:
            raise InputError(f"unknown node {node}; nodes: {', '.join(nodes) or 'none'}")
        info = transport.node_info(node)
        types = transport.topic_types()

    def topics(names: tuple[str, ...]) -> str:
        return "".join(f"\n * {n} [{types.get(n, '?')}]" for n in names) if names else " None"

    services = "".join(f"\n * {n}" for n in info.services) or " None"
    sys.stdout.write(
        "-" * 80
        + f"\nNode [{node}]"
        + f"\nPublications:{topics(info.publications)}\n"
        + f"\nSubscriptions:{topics(info.subscriptions)}\n"
        + f"\nServices:{services}\n\n"
    )
    return 0
