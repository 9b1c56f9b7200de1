"""Helpers shared by the sub-commands."""

from __future__ import annotations

import argparse
import os
import sys
from collections.abc import Sequence

from dronenav.errors import DronenavError


def add_command(
    subparsers: argparse._SubParsersAction[argparse.ArgumentParser],
    name: str,
    help_text: str,
    example: str,
) -> argparse.ArgumentParser:
    """Add a sub-command whose ``--help`` ends with a worked example."""
    return subparsers.add_parser(
        name,
        help=help_text,
        description=help_text,
        epilog=f"example:\n  {example}",
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )


def add_command_group(
    subparsers: argparse._SubParsersAction[argparse.ArgumentParser],
    name: str,
    help_text: str,
    example: str,
) -> argparse._SubParsersAction[argparse.ArgumentParser]:
    """Add a sub-command made of actions (``dronenav topic list``) and return the sub-parsers
    to add the actions to; without an action it prints its help and exits with 2."""
    parser = add_command(subparsers, name, help_text, example)
    actions = parser.add_subparsers(dest=f"{name}_command", metavar="ACTION")

    def print_help(args: argparse.Namespace) -> int:
        parser.print_help()
        return 2

    parser.set_defaults(func=print_help)
    return actions


class IntermixedParser(argparse.ArgumentParser):
    """Lets options sit between the ``NAME:=VALUE`` words (``fly --print map_file:=gap.yaml``).

    Plain argparse stops filling a ``nargs="*"`` positional at the first option, so words after
    it would be rejected; intermixed parsing (which itself calls ``parse_known_args``) collects
    them all. A sub-command's parser made by :func:`add_command` takes it by setting its
    ``__class__``.
    """

    _intermixing = False

    def parse_known_args(  # type: ignore[override]
        self, args: Sequence[str] | None = None, namespace: argparse.Namespace | None = None
    ) -> tuple[argparse.Namespace, list[str]]:
        if self._intermixing:
            return super().parse_known_args(args, namespace)
        self._intermixing = True
        try:
            return self.parse_known_intermixed_args(args, namespace)
        finally:
            self._intermixing = False


def parse_assignments(words: list[str]) -> dict[str, str]:
    """``["a:=1", "b:=x y"]`` -> ``{"a": "1", "b": "x y"}``; a later value for a name wins."""
    values: dict[str, str] = {}
    for word in words:
        name, sep, value = word.partition(":=")
        if not sep or not name:
            raise DronenavError(f"expected NAME:=VALUE for a launch arg, got {word!r}")
        values[name] = value
    return values


def has_display() -> bool:
    """Whether a browser window could appear: always on macOS and Windows, and on other
    systems when an X11 or Wayland display is set."""
    if sys.platform in ("darwin", "win32"):
        return True
    return bool(os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))
