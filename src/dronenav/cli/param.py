"""``dronenav param``: rosparam against a running stack (get, set, list, delete)."""

from __future__ import annotations

import argparse
import sys

from dronenav.cli._graphtools import (
    InputError,
    add_bridge_options,
    format_value,
    open_transport,
    parse_yaml,
)
from dronenav.cli._util import add_command, add_command_group

SUMMARY = "Read and change the parameters of a running stack (like rosparam)."


def register(subparsers: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Add ``dronenav param`` and its sub-commands."""
    sub = add_command_group(
        subparsers,
        "param",
        SUMMARY,
        "dronenav param set /path_planner/safe_distance 2",
    )

    cmd = add_command(
        sub,
        "get",
        "Print a parameter, or a namespace of them, as YAML.",
        "dronenav param get /path_planner",
    )
    cmd.add_argument("name", help="parameter name or namespace")
    cmd.set_defaults(func=run_get)

    cmd = add_command(
        sub,
        "set",
        "Set a parameter; the value is read as YAML (2 is an int, 2.0 a float, '[1, 2]' a list).",
        "dronenav param set /state_safety/virtual_cage/x 5.0",
    )
    cmd.add_argument("name", help="parameter name")
    cmd.add_argument("value", help="the value, as YAML")
    cmd.set_defaults(func=run_set)

    cmd = add_command(
        sub,
        "list",
        "Print the parameter names (those under NAMESPACE, if given).",
        "dronenav param list /path_planner",
    )
    cmd.add_argument("namespace", nargs="?", default="/", help="only names under this one")
    cmd.set_defaults(func=run_list)

    cmd = add_command(
        sub, "delete", "Delete a parameter or namespace.", "dronenav param delete /my_param"
    )
    cmd.add_argument("name", help="parameter name or namespace")
    cmd.set_defaults(func=run_delete)

    for action in sub.choices.values():
        add_bridge_options(action)


def _known(name: str, names: list[str]) -> str:
    near = [n for n in names if n.startswith(name.rsplit("/", 1)[0] + "/")] or names
    shown = ", ".join(near[:20]) + (" ..." if len(near) > 20 else "")
    return f"parameter {name} is not set; parameters: {shown or 'none'}"


def run_get(args: argparse.Namespace) -> int:
    from dronenav.graph import resolve

    name = resolve(args.name, "/")
    with open_transport(args) as transport:
        try:
            value = transport.get_param(name)
        except KeyError:
            raise InputError(_known(name, transport.param_names())) from None
    sys.stdout.write(format_value(value) + "\n")
    return 0


def run_set(args: argparse.Namespace) -> int:
    from dronenav.graph import resolve

    name = resolve(args.name, "/")
    value = parse_yaml(args.value, f"the value for {name}")
    with open_transport(args) as transport:
        transport.set_param(name, value)
    return 0


def run_list(args: argparse.Namespace) -> int:
    from dronenav.graph import resolve

    prefix = resolve(args.namespace, "/")
    with open_transport(args) as transport:
        names = transport.param_names()
    shown = [n for n in names if prefix == "/" or n == prefix or n.startswith(prefix + "/")]
    sys.stdout.write("".join(f"{n}\n" for n in shown))
    return 0


def run_delete(args: argparse.Namespace) -> int:
    from dronenav.graph import resolve

    name = resolve(args.name, "/")
    with open_transport(args) as transport:
        try:
            transport.delete_param(name)
        except KeyError:
            raise InputError(_known(name, transport.param_names())) from None
    return 0
