"""Parameters: a ROS-style parameter server, and typed dataclasses validated once at start."""

from __future__ import annotations

import dataclasses
import enum
import math
import threading
import types
import typing
from collections.abc import Mapping
from typing import Any, TypeVar

from dronenav.graph.errors import ParameterError
from dronenav.graph.names import normalize
from dronenav.inputs import quote

P = TypeVar("P")


class ParameterServer:
    """Global parameter names to values; a namespace reads as a dict of its children."""

    def __init__(self) -> None:
        self._values: dict[str, Any] = {}
        self._lock = threading.Lock()

    def set(self, name: str, value: Any) -> None:
        """Set ``name``; a mapping value sets each of its keys under ``name``."""
        name = normalize(name)
        with self._lock:
            for key in [k for k in self._values if k == name or k.startswith(name + "/")]:
                del self._values[key]
            self._set_locked(name, value)

    def _set_locked(self, name: str, value: Any) -> None:
        if isinstance(value, Mapping):
            for key, sub in value.items():
                self._set_locked(f"{name}/{key}", sub)
        else:
            self._values[name] = value

    def has(self, name: str) -> bool:
        name = normalize(name)
        with self._lock:
            return name in self._values or any(k.startswith(name + "/") for k in self._values)

    def get(self, name: str) -> Any:
        """The value of ``name``; raises KeyError when it is not set."""
        name = normalize(name)
        with self._lock:
            if name in self._values:
                return self._values[name]
            prefix = "/" if name == "/" else name + "/"
            children = {
                k[len(prefix) :]: v for k, v in self._values.items() if k.startswith(prefix)
            }
        if not children:
            raise KeyError(name)
        tree: dict[str, Any] = {}
        for key, value in children.items():
            *parents, leaf = key.split("/")
            node = tree
            for part in parents:
                node = node.setdefault(part, {})
            node[leaf] = value
        return tree

    def delete(self, name: str) -> None:
        name = normalize(name)
        with self._lock:
            keys = [k for k in self._values if k == name or k.startswith(name + "/")]
            if not keys:
                raise KeyError(name)
            for key in keys:
                del self._values[key]

    def names(self) -> list[str]:
        with self._lock:
            return sorted(self._values)


def param_name(field: dataclasses.Field[Any]) -> str:
    """The ROS name of a parameter field: ``metadata["ros_name"]`` or the field's own name."""
    return str(field.metadata.get("ros_name", field.name))


def _check_value(owner: str, name: str, hint: Any, value: Any) -> Any:
    origin = typing.get_origin(hint)
    if origin in (typing.Union, types.UnionType):
        args = typing.get_args(hint)
        if value is None and type(None) in args:
            return None
        errors = []
        for arg in args:
            if arg is type(None):
                continue
            try:
                return _check_value(owner, name, arg, value)
            except ParameterError as exc:
                errors.append(str(exc))
        raise ParameterError(errors[0] if errors else f"{owner}: bad value for {name}")
    where = f"{owner}: parameter {name}"
    if hint is bool:
        if isinstance(value, bool):
            return value
        raise ParameterError(f"{where} must be true or false, got {quote(value)}")
    if hint is int:
        if isinstance(value, int) and not isinstance(value, bool):
            return value
        raise ParameterError(f"{where} must be an integer, got {quote(value)}")
    if hint is float:
        if isinstance(value, int) and not isinstance(value, bool) and abs(value) < 2**1023:
            return float(value)  # (math.isfinite of a larger int would overflow)
        if isinstance(value, float) and math.isfinite(value):
            return value
        raise ParameterError(f"{where} must be a finite number, got {quote(value)}")
    if hint is str:
        if isinstance(value, str):
            return value
        raise ParameterError(f"{where} must be a string, got {quote(value)}")
    if isinstance(hint, type) and issubclass(hint, enum.Enum):
        try:
            return hint(value)
        except ValueError:
            choices = ", ".join(str(m.value) for m in hint)
            raise ParameterError(f"{where} must be one of {choices}, got {quote(value)}") from None
    if origin in (dict, Mapping) or hint in (dict, Mapping):
        if not isinstance(value, Mapping):
            raise ParameterError(
                f"{where} must be a mapping of names to values, got {quote(value)}"
            )
        return dict(value)
    if origin in (tuple, list):
        (item,) = typing.get_args(hint)[:1] or (Any,)
        if not isinstance(value, list | tuple):
            raise ParameterError(f"{where} must be a list, got {quote(value)}")
        items = [v if item is Any else _check_value(owner, name, item, v) for v in value]
        return tuple(items) if origin is tuple else items
    return value


def load_params(cls: type[P], lookup: Mapping[str, Any], owner: str) -> P:
    """Build the dataclass ``cls`` from ``lookup`` (parameter name -> value), validating types.

    Missing parameters take the field defaults; a field with no default is required. Errors from
    the dataclass's own ``__post_init__`` checks (ValueError) are re-raised naming ``owner``.
    """
    if not dataclasses.is_dataclass(cls):
        raise TypeError(f"{quote(cls)} is not a dataclass")
    hints = typing.get_type_hints(cls)
    kwargs: dict[str, Any] = {}
    for field in dataclasses.fields(cls):
        name = param_name(field)
        if name in lookup:
            kwargs[field.name] = _check_value(owner, name, hints[field.name], lookup[name])
        elif field.default is dataclasses.MISSING and field.default_factory is dataclasses.MISSING:
            raise ParameterError(f"{owner}: required parameter {name} is not set")
    try:
        return cls(**kwargs)
    except ParameterError:
        raise
    except (ValueError, TypeError) as exc:
        raise ParameterError(f"{owner}: {exc}") from None
