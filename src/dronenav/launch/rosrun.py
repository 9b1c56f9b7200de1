"""``rosrun``-style command lines: one node, its args, ``_param:=value`` and ``from:=to``."""

from __future__ import annotations

import inspect
from collections.abc import Sequence
from typing import Any

import yaml

from dronenav.graph.errors import GraphError
from dronenav.graph.names import check_name, join, normalize
from dronenav.inputs import load_yaml, shorten, yaml_problem
from dronenav.launch.errors import LaunchError
from dronenav.launch.plan import LaunchPlan, NodeSpec

_SPECIAL = ("__name", "__ns")


def default_node_name(cls: type[Any], type_name: str) -> str:
    """The name a node class takes when none is given: its ``DEFAULT_NAME``, else the default
    of its ``name`` keyword, else the type name."""
    default = getattr(cls, "DEFAULT_NAME", None)
    if isinstance(default, str) and default:
        return default
    try:
        parameter = inspect.signature(cls).parameters.get("name")
    except (TypeError, ValueError):
        parameter = None
    if parameter is not None and isinstance(parameter.default, str) and parameter.default:
        return parameter.default
    return type_name


def rosrun_plan(pkg: str, type_name: str, words: Sequence[str], *, default_name: str) -> LaunchPlan:
    """The plan for ``rosrun pkg type words...``.

    As rospy reads its command line: ``_name:=value`` is the private parameter ``~name`` with
    ``value`` read as YAML (``2`` an int, ``true`` a bool, ``astar`` a string);
    ``__name:=n`` and ``__ns:=ns`` rename and place the node; other ``from:=to`` words are
    remaps; every other word is passed to the node as an arg.
    """
    name, namespace = default_name, "/"
    private: dict[str, Any] = {}
    remaps: list[tuple[str, str]] = []
    args: list[str] = []
    for word in words:
        if ":=" not in word:
            args.append(word)
            continue
        key, value = word.split(":=", 1)
        if key.startswith("__"):
            if key == "__name":
                name = value
            elif key == "__ns":
                namespace = value
            else:
                raise LaunchError(
                    f"{word}: unknown special key {key}; known: {', '.join(_SPECIAL)}"
                )
        elif key.startswith("_"):
            _check(word, "~" + key[1:])
            try:
                private[key[1:]] = load_yaml(value) if value else ""
            except yaml.YAMLError as exc:
                raise LaunchError(
                    f"{shorten(word)}: the value is not valid YAML: {yaml_problem(exc)}"
                ) from None
        else:
            _check(word, key)
            _check(word, value)
            remaps.append((key, value))
    if not name or "/" in name:
        raise LaunchError(f"__name:={name}: a node name is a base name (no /)")
    _check(f"__name:={name}", name)
    _check(f"__ns:={namespace}", namespace)
    spec = NodeSpec(
        name=name,
        namespace=normalize(namespace),
        pkg=pkg,
        type=type_name,
        args=tuple(args),
        remaps=tuple(remaps),
    )
    params = {join(spec.full_name, key): value for key, value in private.items()}
    return LaunchPlan(file=None, args={}, params=params, nodes=(spec,))


def _check(word: str, name: str) -> None:
    try:
        check_name(name)
    except GraphError as exc:
        raise LaunchError(f"{word}: {exc}") from None
