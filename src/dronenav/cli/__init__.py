"""The ``dronenav`` command.

Every sub-command lives in its own module of this package and exposes
``register(subparsers)``, which adds its parser and sets ``func`` (a callable taking the parsed
arguments and returning an exit status), and ``SUMMARY``, its line in ``dronenav --help``.
Modules are discovered, so adding a command never means editing this file.

A command pays for its own imports and nobody else's: a command module imports little at its
top (argparse, the standard library), and what its work needs (numpy, the stack, the planners)
where ``register`` or its ``func`` runs. The top-level help reads each module's ``SUMMARY``
without registering it; only the command named is registered.
"""

from __future__ import annotations

import argparse
import contextlib
import importlib
import os
import pkgutil
import sys
from collections.abc import Sequence

from dronenav import __version__
from dronenav.errors import DronenavError

EXIT_USAGE = 2


def command_modules() -> list[str]:
    """The sub-command modules of this package; each module is named after its command."""
    return sorted(m.name for m in pkgutil.iter_modules(__path__) if not m.name.startswith("_"))


def build_parser(
    only: str | tuple[()] | None = None, *, listing: bool = False
) -> argparse.ArgumentParser:
    """The top-level parser with the discovered sub-commands registered.

    With ``only``, just that command's module is imported (with ``()``, none). With
    ``listing``, a command that declares its ``SUMMARY`` is listed with it and not registered
    (its parser takes no arguments): enough to print the top-level help, or to refuse a name
    that is no command, in a few milliseconds.
    """
    parser = argparse.ArgumentParser(
        prog="dronenav",
        description="dronenav: fly a simulated drone over ROS map files, plan paths, "
        "and talk to it the ROS way.",
        epilog="Run 'dronenav COMMAND --help' for a command's options and an example.",
    )
    parser.add_argument("--version", action="version", version=f"dronenav {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    names: list[str] = (
        command_modules() if only is None else [only] if isinstance(only, str) else []
    )
    for name in names:
        module = importlib.import_module(f"{__name__}.{name}")
        summary = getattr(module, "SUMMARY", None)
        if listing and isinstance(summary, str):
            sub.add_parser(name, help=summary)
            continue
        register = getattr(module, "register", None)
        if register is not None:
            register(sub)
    return parser


def _requested_command(argv: Sequence[str]) -> str | tuple[()] | None:
    """Which command modules ``argv`` needs: the one it names, none for ``--version``, or all
    (``None``) for help and for anything unknown, so that argparse lists the choices."""
    for word in argv:
        if word in ("-h", "--help"):
            return None
        if word == "--version":
            return ()
        if not word.startswith("-"):
            return word if word in command_modules() else None
    return None


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point: parse, dispatch, and turn expected errors into one line and status 2."""
    words = list(sys.argv[1:] if argv is None else argv)
    requested = _requested_command(words)
    try:
        # a command's imports take a moment (numpy, the stack): Ctrl-C then is no traceback either
        parser = build_parser(requested, listing=requested is None)
    except KeyboardInterrupt:
        name = f"dronenav {requested}" if isinstance(requested, str) else "dronenav"
        print(f"{name}: interrupted", file=sys.stderr)
        return 130
    args = parser.parse_args(words)
    func = getattr(args, "func", None)
    if func is None:
        parser.print_help()
        return EXIT_USAGE
    try:
        status = func(args)
    except DronenavError as exc:
        from dronenav.inputs import clip_line  # PyYAML: only when there is an error to show

        print(f"dronenav {args.command}: error: {clip_line(str(exc))}", file=sys.stderr)
        return EXIT_USAGE
    except KeyboardInterrupt:
        print(f"dronenav {args.command}: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:
        # the reader went away (`dronenav topic echo /map | head`): say nothing more, like cat
        with contextlib.suppress(OSError, ValueError):  # no real stdout: nothing to quiet
            os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 141
    return int(status or 0)
