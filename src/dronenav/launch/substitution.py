"""roslaunch substitution args: ``$(arg x)``, ``$(find pkg)``, ``$(env VAR)``, ``$(optenv VAR d)``,
``$(dirname)``, ``$(anon name)`` and ``$(eval expr)``.

As in roslaunch, a substitution is ``$(`` command words ``)`` with no nesting, each is replaced
once, left to right, and the replacement is not scanned again (an arg whose value holds ``$(`` is
used as it is).
"""

from __future__ import annotations

import secrets
from collections.abc import Callable, Mapping, MutableMapping
from dataclasses import dataclass, field
from pathlib import Path

from dronenav.inputs import quote, shorten
from dronenav.launch.errors import LaunchError
from dronenav.launch.evaluate import EvalError, evaluate

COMMANDS = ("arg", "find", "env", "optenv", "dirname", "anon", "eval")


class SubstitutionError(LaunchError):
    """A ``$(...)`` that cannot be resolved; the loader adds the file, line and attribute."""


@dataclass
class SubstitutionContext:
    """What substitutions can see.

    ``args`` holds the declared args in scope (``None``: declared without a value, so required);
    ``packages`` maps package names to the folder ``$(find pkg)`` gives; ``file`` is the launch
    file being read (for ``$(dirname)``); ``anon`` remembers ``$(anon name)`` values so one name
    gives one value across a whole launch.
    """

    args: Mapping[str, str | None]
    env: Mapping[str, str]
    packages: Mapping[str, Path]
    file: Path
    anon: MutableMapping[str, str] = field(default_factory=dict)


def substitute(text: str, ctx: SubstitutionContext) -> str:
    """``text`` with every ``$(...)`` replaced; :class:`SubstitutionError` names the bad one.

    ``$(eval expr)`` must be the whole text (as roslaunch requires, since ``expr`` may hold
    parentheses); see :mod:`dronenav.launch.evaluate` for what an expression may use.
    """
    if text.startswith("$(eval ") and text.endswith(")"):
        return _eval(text[len("$(eval ") : -1], ctx)
    out: list[str] = []
    pos = 0
    while True:
        start = text.find("$(", pos)
        if start < 0:
            out.append(text[pos:])
            return "".join(out)
        end = text.find(")", start)
        if end < 0:
            raise SubstitutionError(f"unterminated substitution {quote(text[start:])}: missing ')'")
        out.append(text[pos:start])
        out.append(_one(text[start + 2 : end], ctx))
        pos = end + 1


def _one(body: str, ctx: SubstitutionContext) -> str:
    words = body.split()
    if not words:
        raise SubstitutionError("empty substitution $()")
    command, rest = words[0], words[1:]
    here = f"$({shorten(body)})"
    if command == "arg":
        (name,) = _exactly(here, rest, 1, "an arg name")
        if name not in ctx.args:
            declared = ", ".join(sorted(ctx.args)) or "none"
            raise SubstitutionError(
                f"{here}: arg '{name}' is not declared; declared args: {declared}"
            )
        value = ctx.args[name]
        if value is None:
            raise SubstitutionError(
                f"{here}: arg '{name}' is required but not set (pass {name}:=VALUE)"
            )
        return value
    if command == "find":
        (pkg,) = _exactly(here, rest, 1, "a package name")
        if pkg not in ctx.packages:
            known = ", ".join(sorted(ctx.packages)) or "none"
            raise SubstitutionError(f"{here}: unknown package '{pkg}'; known packages: {known}")
        return str(ctx.packages[pkg])
    if command == "env":
        (var,) = _exactly(here, rest, 1, "a variable name")
        if var not in ctx.env:
            raise SubstitutionError(
                f"{here}: environment variable {var} is not set (use $(optenv {var} DEFAULT) "
                "for a fallback)"
            )
        return ctx.env[var]
    if command == "optenv":
        if not rest:
            raise SubstitutionError(f"{here}: needs a variable name and an optional default")
        # As roslaunch: everything after the name, joined by single spaces, is the default.
        return ctx.env.get(rest[0], " ".join(rest[1:]))
    if command == "dirname":
        _exactly(here, rest, 0, "nothing")
        return str(ctx.file.resolve().parent)
    if command == "anon":
        (name,) = _exactly(here, rest, 1, "a base name")
        if name not in ctx.anon:
            ctx.anon[name] = f"{name}_{secrets.token_hex(4)}"
        return ctx.anon[name]
    if command == "eval":
        raise SubstitutionError(f"{here}: $(eval ...) must be the whole attribute value")
    raise SubstitutionError(
        f"{here}: unknown substitution '{command}'; known: {', '.join(COMMANDS)}"
    )


def _eval(expression: str, ctx: SubstitutionContext) -> str:
    def call(command: str) -> Callable[..., str]:
        def run(*words: object) -> str:
            return _one(" ".join([command, *(str(w) for w in words)]), ctx)

        return run

    functions = {name: call(name) for name in ("find", "env", "optenv", "anon", "dirname")}
    try:
        return evaluate(expression, dict(ctx.args), functions)
    except EvalError as exc:
        raise SubstitutionError(f"$(eval {shorten(expression.strip())}): {exc}") from None


def _exactly(here: str, words: list[str], n: int, what: str) -> list[str]:
    if len(words) != n:
        raise SubstitutionError(f"{here}: takes {what}, got {len(words)} word(s)")
    return words
