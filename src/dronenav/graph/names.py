"""ROS graph names: namespaces, private ``~names``, and remapping (as in ROS 1 ``rosgraph.names``)."""

from __future__ import annotations

import re
from collections.abc import Mapping

from dronenav.graph.errors import GraphError
from dronenav.inputs import quote

_VALID = re.compile(r"^[~/]?([A-Za-z][\w]*)?(/[A-Za-z][\w]*)*/?$")


def normalize(name: str) -> str:
    """Collapse repeated slashes and drop a trailing one (``//a//b/`` is ``/a/b``)."""
    parts = [p for p in name.split("/") if p]
    return "/" + "/".join(parts)


def check_name(name: str) -> None:
    """Raise :class:`GraphError` unless ``name`` is a legal ROS graph name."""
    if not name or not _VALID.match(name):
        raise GraphError(
            f"invalid graph name {quote(name)}: names are letters, digits and '_' separated by '/', "
            "each part starting with a letter"
        )


def join(namespace: str, name: str) -> str:
    return normalize(f"{namespace}/{name}")


def resolve(
    name: str,
    namespace: str = "/",
    node_name: str | None = None,
    remaps: Mapping[str, str] | None = None,
) -> str:
    """The global name for ``name`` as seen by a node.

    ``/a`` is global; ``~a`` is private (``<node>/a``, needing ``node_name``, itself a global
    name); anything else is relative to ``namespace``. ``remaps`` map resolved names to resolved
    names and are applied last, as ROS applies ``<remap>``.
    """
    check_name(name)
    if name.startswith("/"):
        resolved = normalize(name)
    elif name.startswith("~"):
        if node_name is None:
            raise GraphError(f"private name {quote(name)} needs a node")
        resolved = join(node_name, name[1:])
    else:
        resolved = join(namespace, name)
    if remaps:
        resolved = remaps.get(resolved, resolved)
    return resolved


def namespace_of(name: str) -> str:
    """The namespace holding a global name (``/a/b`` is in ``/a``)."""
    head = normalize(name).rsplit("/", 1)[0]
    return head or "/"
