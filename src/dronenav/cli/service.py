"""``dronenav service``: rosservice against a running stack (list, type, call)."""

from __future__ import annotations

import argparse
import sys
from typing import TYPE_CHECKING

from dronenav.cli._graphtools import (
    InputError,
    add_bridge_options,
    fields_from_args,
    format_message,
    open_transport,
    parse_values,
)
from dronenav.cli._util import add_command, add_command_group

if TYPE_CHECKING:
    from dronenav.graph import Transport

SUMMARY = "List and call the services of a running stack (like rosservice)."


def register(subparsers: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Add ``dronenav service`` and its sub-commands."""
    sub = add_command_group(
        subparsers,
        "service",
        SUMMARY,
        "dronenav service call /state_safety/toggle_cage '{data: false}'",
    )

    cmd = add_command(sub, "list", "Print the services of the stack.", "dronenav service list")
    cmd.set_defaults(func=run_list)

    cmd = add_command(
        sub, "type", "Print a service's type.", "dronenav service type /path_planner/reconfigure"
    )
    cmd.add_argument("service", help="service name")
    cmd.set_defaults(func=run_type)

    cmd = add_command(
        sub,
        "call",
        "Call a service with its request as YAML (or its fields' values in order); print the "
        "response.",
        "dronenav service call /change_map '{map_url: large0.yaml}'",
    )
    cmd.add_argument("service", help="service name")
    cmd.add_argument(
        "request",
        nargs="*",
        help="the request as YAML, or values for its fields in order (a negative one after "
        "'--', options first)",
    )
    cmd.set_defaults(func=run_call)

    for name, action in sub.choices.items():
        # a service may take a while to answer (loading a map, planning)
        add_bridge_options(action, timeout=30.0 if name == "call" else 5.0)


def run_list(args: argparse.Namespace) -> int:
    with open_transport(args) as transport:
        sys.stdout.write("".join(f"{name}\n" for name in transport.service_names()))
    return 0


def _service_type(transport: Transport, name: str) -> str:
    services = transport.service_names()
    if name not in services:
        shown = [s for s in services if not s.startswith("/rosapi/")]
        hidden = len(services) - len(shown)
        listing = ", ".join(shown) or "none"
        if hidden:
            listing += f" (and {hidden} /rosapi/ services)"
        raise InputError(f"unknown service {name}; services: {listing}")
    return transport.service_info(name).type


def run_type(args: argparse.Namespace) -> int:
    from dronenav.graph import resolve

    with open_transport(args) as transport:
        sys.stdout.write(_service_type(transport, resolve(args.service, "/")) + "\n")
    return 0


def run_call(args: argparse.Namespace) -> int:
    from dronenav.graph import resolve
    from dronenav.msgs import get_service_type

    name = resolve(args.service, "/")
    raw = parse_values(args.request, "the request")
    with open_transport(args) as transport:
        srv = get_service_type(_service_type(transport, name))
        fields = fields_from_args(srv.request, raw, "the request")
        request = srv.request.from_dict(fields)  # a field the request does not have fails here
        response = transport.call_service(name, srv, request)
    text = format_message(srv.response, response.to_dict())
    sys.stdout.write(text + "\n" if text else "")
    return 0
