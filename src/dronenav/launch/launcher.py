"""Start what a launch file describes on any :class:`~dronenav.graph.Transport`."""

from __future__ import annotations

import importlib.resources
import logging
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from types import TracebackType
from typing import Any, Protocol

from dronenav.errors import DronenavError
from dronenav.graph.transport import Transport
from dronenav.inputs import quote
from dronenav.launch.errors import LaunchError
from dronenav.launch.loader import load_plan
from dronenav.launch.plan import LaunchPlan, NodeSpec

_log = logging.getLogger(__name__)

PACKAGE = "dronenav"

NodeTypes = Mapping[str, type[Any]] | Callable[[str], type[Any]]
"""Where node classes come from: a mapping of type names to classes, or a lookup function
that raises a :class:`DronenavError` naming the known types (as
``dronenav.nodes.get_node_type`` does)."""


class RunningNode(Protocol):
    """What the launcher needs of a started node."""

    name: str

    def close(self) -> None: ...


def files_dir() -> Path:
    """The folder of the packaged launch files; ``$(find dronenav)`` resolves to it, so a
    launch file includes a packaged one as ``$(find dronenav)/fly.launch``."""
    return Path(str(importlib.resources.files("dronenav.launch").joinpath("files")))


def packages() -> dict[str, Path]:
    """The packages ``$(find pkg)`` and ``<node pkg=...>`` know: only dronenav."""
    return {PACKAGE: files_dir()}


def packaged_launch_files() -> list[str]:
    """Names of the launch files shipped with dronenav (``fly.launch``, ...)."""
    return sorted(p.name for p in files_dir().glob("*.launch"))


def find_launch_file(file_or_name: str | Path) -> Path:
    """An existing path, else a packaged launch file by name (``fly.launch`` or ``fly``)."""
    path = Path(file_or_name).expanduser()
    if path.is_file():
        return path
    text = str(file_or_name)
    if path.parent == Path(".") and text:
        for candidate in (text, text + ".launch"):
            packaged = files_dir() / candidate
            if packaged.is_file():
                return packaged
    if path.is_dir():
        raise LaunchError(f"{path} is a folder, not a launch file")
    known = ", ".join(packaged_launch_files()) or "none"
    raise LaunchError(
        f"no launch file {quote(text)}: no such file, and no packaged launch file of that name "
        f"(packaged: {known})"
    )


def load_launch(
    file_or_name: str | Path,
    args: Mapping[str, str] | None = None,
    *,
    env: Mapping[str, str] | None = None,
) -> LaunchPlan:
    """Read and resolve a launch file (path or packaged name) without starting anything.

    ``args`` are the ``name:=value`` pairs of the command line; ``env`` (default
    ``os.environ``) is what ``$(env)``/``$(optenv)`` read.
    """
    return load_plan(find_launch_file(file_or_name), args or {}, packages=packages(), env=env)


@dataclass
class Launched:
    """Nodes started from a launch plan. ``params`` are the parameters it set (global names);
    :meth:`close` stops the nodes, last started first (see :func:`close_nodes`). Usable as a
    context manager."""

    plan: LaunchPlan
    nodes: list[RunningNode]
    params: dict[str, Any]
    _closed: bool = field(default=False, repr=False)

    def node(self, full_name: str) -> RunningNode:
        """The started node called ``full_name`` (``/path_planner``)."""
        for node in self.nodes:
            if node.name == full_name:
                return node
        names = ", ".join(n.name for n in self.nodes)
        raise LaunchError(f"no launched node named {full_name}; launched: {names}")

    def close(self) -> None:
        if self._closed:
            return
        self._closed = True
        close_nodes(self.nodes)

    def __enter__(self) -> Launched:
        return self

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        self.close()


def close_each(
    steps: Iterable[tuple[str, Callable[[], None]]], log: logging.Logger, owner: str
) -> None:
    """Run every ``(what, close)`` step in order, so that nothing is left half-closed.

    A step that fails is logged on ``log`` (``OWNER: stopping WHAT failed``, with the
    traceback) and the next ones still run; one that is interrupted (Ctrl-C, or any other
    BaseException) is raised once every step has run. A step that succeeds is logged at debug
    level (``OWNER: stopped WHAT``).
    """
    interrupted: BaseException | None = None
    for what, close in steps:
        try:
            close()
        except Exception:  # the remaining steps must still run
            log.exception("%s: stopping %s failed", owner, what)
        except BaseException as exc:  # Ctrl-C mid-shutdown: finish closing, then re-raise
            interrupted = interrupted or exc
        else:
            log.debug("%s: stopped %s", owner, what)
    if interrupted is not None:
        raise interrupted


def close_nodes(
    nodes: Sequence[RunningNode], log: logging.Logger = _log, owner: str = "launch"
) -> None:
    """Close ``nodes`` last started first, each on its own step of :func:`close_each`."""
    close_each(((f"node {_node_name(n)}", n.close) for n in reversed(nodes)), log, owner)


def _node_name(node: object) -> str:
    return str(getattr(node, "name", node))


def node_type_lookup(node_types: NodeTypes) -> Callable[[str], type[Any]]:
    """A function from type name to node class, from a mapping or a lookup function.

    The launcher knows no node classes of its own: whoever starts a plan says where they come
    from (the running stack passes ``dronenav.nodes.get_node_type``).
    """
    if isinstance(node_types, Mapping):
        table = node_types

        def get_from(name: str) -> type[Any]:
            if name not in table:
                known = ", ".join(sorted(table)) or "none"
                raise LaunchError(f"unknown node type '{name}'; known types: {known}")
            return table[name]

        return get_from
    return node_types


def _where(spec: NodeSpec) -> str:
    return f'<node name="{spec.name}" type="{spec.type}">'


def start_plan(plan: LaunchPlan, transport: Transport, *, node_types: NodeTypes) -> Launched:
    """Set the plan's parameters on ``transport``, then start its nodes in order, taking
    each node's class from ``node_types`` (see :data:`NodeTypes`).

    Every node type is looked up before anything starts, so an unknown type starts nothing.
    A node that fails to start stops the ones already started and raises a
    :class:`LaunchError` naming its file and line.
    """
    get = node_type_lookup(node_types)
    classes: list[type[Any]] = []
    for spec in plan.nodes:
        try:
            classes.append(get(spec.type))
        except DronenavError as exc:
            reason = exc.reason if isinstance(exc, LaunchError) else str(exc)
            raise LaunchError(f"{_where(spec)}: {reason}", spec.file, spec.line) from None
    # Parameters first, as roslaunch does: nodes read their ~params once, at start.
    for name, value in plan.params.items():
        transport.set_param(name, value)
    started: list[RunningNode] = []
    for spec, cls in zip(plan.nodes, classes, strict=True):
        try:
            node = cls(
                transport,
                name=spec.name,
                namespace=spec.namespace,
                remaps=dict(spec.remaps),
                args=spec.args,
            )
        except DronenavError as exc:
            close_nodes(started)
            raise LaunchError(
                f"{_where(spec)}: failed to start: {exc}", spec.file, spec.line
            ) from None
        except BaseException:
            close_nodes(started)
            raise
        started.append(node)
    return Launched(plan, started, dict(plan.params))


def launch(
    file_or_name: str | Path,
    args: Mapping[str, str],
    transport: Transport,
    *,
    node_types: NodeTypes,
    env: Mapping[str, str] | None = None,
) -> Launched:
    """Load a launch file (a path, or a packaged name like ``fly.launch`` / ``fly``) with
    ``args`` (``{"map_file": "gap.yaml"}``) and start its nodes on ``transport``.

    ``node_types`` says which class each ``type=`` names (see :data:`NodeTypes`); ``env``
    defaults to ``os.environ``.
    """
    plan = load_launch(file_or_name, args, env=env)
    return start_plan(plan, transport, node_types=node_types)
