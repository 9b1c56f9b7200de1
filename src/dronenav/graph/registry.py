"""Transports by name: the ones dronenav ships and the ones other distributions declare.

A transport is opened by name with typed options (``open_transport("local", clock="wall")``).
Each name maps to a :class:`TransportFactory`: a frozen dataclass of options, validated once, and
a function from those options to an open :class:`~dronenav.graph.transport.Transport`.

Another distribution adds a transport by declaring a factory in the entry-point group
``dronenav.transports``, for instance in its ``pyproject.toml``::

    [project.entry-points."dronenav.transports"]
    shm = "dronenav_shm:SHM_TRANSPORT"

dronenav declares its own ``rosbridge`` transport that way (in its ``pyproject.toml``), since
the rosbridge client lives on a floor above the graph. Entry points are read anew whenever a
registry is built (nothing is cached at module level).
One that cannot be loaded is logged as one line naming it and its distribution; every other
transport keeps working, and opening the broken name raises that same line.
"""

from __future__ import annotations

import importlib.metadata
import logging
import re
from typing import Any, Final

from dronenav.graph.errors import TransportError, UnknownTransportError
from dronenav.graph.local import LOCAL_TRANSPORT
from dronenav.graph.transport import Transport, TransportFactory

_log = logging.getLogger("dronenav.graph")

ENTRY_POINT_GROUP: Final = "dronenav.transports"
"""The entry-point group other distributions declare their transports in."""

_NAME = re.compile(r"^[a-z][a-z0-9_-]*$")


class TransportRegistry:
    """Transport names to factories. :meth:`discover` builds the one dronenav uses."""

    def __init__(self) -> None:
        self._factories: dict[str, TransportFactory[Any]] = {}
        self._broken: dict[str, str] = {}

    @classmethod
    def discover(cls, only: str | None = None) -> TransportRegistry:
        """``local`` plus every transport declared in ``dronenav.transports`` (dronenav's own
        ``rosbridge`` among them: it lives on a floor above the graph). With ``only``, just the
        entry points of that name are loaded: opening one transport imports no other's code."""
        registry = cls()
        registry.register("local", LOCAL_TRANSPORT)
        for entry in importlib.metadata.entry_points(group=ENTRY_POINT_GROUP):
            if only is None or (entry.name == only and only != "local"):
                registry.load(entry)
        return registry

    def register(self, name: str, factory: TransportFactory[Any]) -> None:
        """Make ``factory`` available as ``name`` (lower-case letters, digits, '-' and '_')."""
        if not _NAME.match(name):
            raise TransportError(
                f"invalid transport name {name!r}: lower-case letters, digits, '-' and '_', "
                "starting with a letter"
            )
        if not isinstance(factory, TransportFactory):
            raise TransportError(
                f"transport {name} must be a TransportFactory, got {type(factory).__name__}"
            )
        if name in self._factories:
            raise TransportError(f"transport {name} is already registered")
        self._factories[name] = factory
        self._broken.pop(name, None)

    def load(self, entry: importlib.metadata.EntryPoint) -> None:
        """Register an entry point's factory; a broken one is logged and remembered instead."""
        where = f"transport entry point {entry.name} = {entry.value}"
        if entry.dist is not None:
            where += f" (from {entry.dist.name} {entry.dist.version})"
        if entry.name in self._factories:
            _log.warning("%s ignored: transport %s is already registered", where, entry.name)
            return
        try:
            factory = entry.load()
            self.register(entry.name, factory)
        except Exception as exc:  # a plug-in may fail in any way; the others must keep working
            line = f"{where} is broken: {type(exc).__name__}: {exc}"
            _log.warning("%s", line)
            self._broken[entry.name] = line

    def names(self) -> list[str]:
        """The names of the transports that can be opened, sorted."""
        return sorted(self._factories)

    def problems(self) -> list[str]:
        """One line for each entry point that could not be loaded."""
        return [self._broken[n] for n in sorted(self._broken)]

    def factory(self, name: str) -> TransportFactory[Any]:
        factory = self._factories.get(name)
        if factory is not None:
            return factory
        if name in self._broken:
            raise TransportError(self._broken[name])
        # Entry points are read from installed metadata: a checkout updated since its last
        # `pip install` does not have the ones declared since.
        raise UnknownTransportError(
            f"unknown transport {name!r}; transports: {', '.join(self.names()) or 'none'} "
            f"(the {ENTRY_POINT_GROUP} entry points of the installed packages; after pulling a "
            "change that declares one, pip install again)"
        )

    def open(self, name: str, **options: Any) -> Transport:
        """Open transport ``name`` with ``options`` validated against its option dataclass."""
        factory = self.factory(name)
        return factory.open(factory.parse(name, options))


def transport_names() -> list[str]:
    """The names of every transport that can be opened (built-in and discovered), sorted."""
    return TransportRegistry.discover().names()


def get_transport_factory(name: str) -> TransportFactory[Any]:
    """The factory registered as ``name``; :class:`UnknownTransportError` listing the names."""
    registry = TransportRegistry.discover(only=name)
    if name in registry.names() or registry.problems():
        return registry.factory(name)
    return TransportRegistry.discover().factory(name)  # unknown: the error lists every name


def open_transport(name: str, **options: Any) -> Transport:
    """Open the transport registered as ``name`` with typed, validated ``options``."""
    factory = get_transport_factory(name)
    return factory.open(factory.parse(name, options))
