"""The machinery behind every message: ROS ``.msg`` definitions, validation, and the dict form.

Each message class is a dataclass whose fields are written out for readers and type checkers,
and whose ROS definition (the ``.msg`` text) is kept beside it. :func:`message` checks at import
time that the two agree, so a class can never drift from the ROS type it claims to be. The
definition also gives what real ROS needs on the wire: the type's MD5 sum and full text.

The dict form is the one rostopic (YAML) and rosbridge (JSON) use: nested mappings keyed by field
name, ``time`` as ``{"secs": s, "nsecs": ns}``, ``uint8[]`` as base64 text, other arrays as lists.
"""

from __future__ import annotations

import base64
import dataclasses
import hashlib
import math
import re
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any, ClassVar, TypeVar, dataclass_transform

import numpy as np

from dronenav.errors import DronenavError
from dronenav.inputs import quote


class MessageError(DronenavError, ValueError):
    """A message field or value that does not fit the message type."""


# ROS builtin type -> (python kind, numpy dtype for arrays, integer range or None)
_INT_RANGES: dict[str, tuple[int, int]] = {
    "int8": (-(2**7), 2**7 - 1),
    "uint8": (0, 2**8 - 1),
    "int16": (-(2**15), 2**15 - 1),
    "uint16": (0, 2**16 - 1),
    "int32": (-(2**31), 2**31 - 1),
    "uint32": (0, 2**32 - 1),
    "int64": (-(2**63), 2**63 - 1),
    "uint64": (0, 2**64 - 1),
}
_ALIASES = {"byte": "int8", "char": "uint8"}
_FLOATS = {"float32": np.float32, "float64": np.float64}
BUILTIN_TYPES = frozenset({*_INT_RANGES, *_ALIASES, *_FLOATS, "bool", "string", "time", "duration"})


@dataclass(frozen=True)
class FieldSpec:
    """One field of a ROS definition: ``int8[] data`` is type ``int8``, array, name ``data``."""

    name: str
    type: str
    is_array: bool = False
    array_length: int | None = None

    @property
    def is_builtin(self) -> bool:
        return self.type in BUILTIN_TYPES

    @property
    def base_type(self) -> str:
        """The builtin type with ``byte``/``char`` resolved."""
        return _ALIASES.get(self.type, self.type)


@dataclass(frozen=True)
class ConstantSpec:
    name: str
    type: str
    value: int | float | str


@dataclass(frozen=True)
class MessageSpec:
    type_name: str
    fields: tuple[FieldSpec, ...]
    constants: tuple[ConstantSpec, ...]
    text: str


_CONST_RE = re.compile(r"^(?P<type>\w+)\s+(?P<name>\w+)\s*=\s*(?P<value>.*)$")
_FIELD_RE = re.compile(r"^(?P<type>[A-Za-z][\w/]*)(?P<array>\[(?P<len>\d*)\])?\s+(?P<name>\w+)$")


def _qualify(type_name: str, package: str) -> str:
    """Resolve a field type as genmsg does: ``Header`` is std_msgs', bare names are local."""
    if type_name in BUILTIN_TYPES or "/" in type_name:
        return type_name
    if type_name == "Header":
        return "std_msgs/Header"
    return f"{package}/{type_name}"


def parse_definition(type_name: str, text: str) -> MessageSpec:
    """Parse ``.msg`` text into field and constant specs (comments and blank lines ignored)."""
    package = type_name.split("/")[0]
    fields: list[FieldSpec] = []
    constants: list[ConstantSpec] = []
    for raw in text.splitlines():
        line = raw.strip()
        if not line or line.startswith("#"):
            continue
        const = _CONST_RE.match(line)
        if const is not None:
            ctype, cname, value = const["type"], const["name"], const["value"]
            if ctype != "string":
                value = value.split("#", 1)[0].strip()
            parsed: int | float | str
            if ctype in _FLOATS:
                parsed = float(value)
            elif ctype == "string":
                parsed = value
            else:
                parsed = int(value)
            constants.append(ConstantSpec(cname, ctype, parsed))
            continue
        line = line.split("#", 1)[0].strip()
        match = _FIELD_RE.match(line)
        if match is None:
            raise MessageError(f"{type_name}: cannot parse definition line {quote(raw)}")
        length = match["len"]
        fields.append(
            FieldSpec(
                name=match["name"],
                type=_qualify(match["type"], package),
                is_array=match["array"] is not None,
                array_length=int(length) if length else None,
            )
        )
    return MessageSpec(type_name, tuple(fields), tuple(constants), text)


class Time:
    """ROS ``time`` / ``duration``: whole seconds and nanoseconds."""

    __slots__ = ("nsecs", "secs")

    def __init__(self, secs: int = 0, nsecs: int = 0) -> None:
        self.secs = int(secs)
        self.nsecs = int(nsecs)

    @classmethod
    def from_sec(cls, seconds: float) -> Time:
        """A time from seconds (float); nanoseconds are rounded."""
        total = round(seconds * 1e9)
        return cls(total // 1_000_000_000, total % 1_000_000_000)

    def to_sec(self) -> float:
        return self.secs + self.nsecs * 1e-9

    def __eq__(self, other: object) -> bool:
        return isinstance(other, Time) and (self.secs, self.nsecs) == (other.secs, other.nsecs)

    def __hash__(self) -> int:
        return hash((self.secs, self.nsecs))

    def __repr__(self) -> str:
        return f"Time(secs={self.secs}, nsecs={self.nsecs})"


Duration = Time

M = TypeVar("M", bound="Message")
_REGISTRY: dict[str, type[Message]] = {}


class Message:
    """Base of all message classes; see :func:`message`."""

    _type: ClassVar[str]
    _spec: ClassVar[MessageSpec]

    def __post_init__(self) -> None:
        for spec in self._spec.fields:
            value = getattr(self, spec.name)
            object.__setattr__(self, spec.name, _coerce(self._type, spec, value))

    def __eq__(self, other: object) -> bool:
        if type(other) is not type(self):
            return NotImplemented
        for spec in self._spec.fields:
            a, b = getattr(self, spec.name), getattr(other, spec.name)
            if isinstance(a, np.ndarray):
                if not np.array_equal(a, b):
                    return False
            elif a != b:
                return False
        return True

    __hash__ = None  # type: ignore[assignment]

    def to_dict(self) -> dict[str, Any]:
        """The rosbridge / rostopic form of this message."""
        return {spec.name: _to_plain(spec, getattr(self, spec.name)) for spec in self._spec.fields}

    @classmethod
    def from_dict(cls: type[M], data: Mapping[str, Any] | None) -> M:
        """Build a message from its dict form; missing fields take their defaults."""
        return _from_plain(cls, data, cls._type)

    @classmethod
    def md5sum(cls) -> str:
        """The type's MD5 sum, as ROS 1 computes it for connection headers."""
        return _md5(cls)

    @classmethod
    def full_definition(cls) -> str:
        """The definition with every nested type's text appended, as ROS 1 sends it."""
        seen: list[str] = []
        _collect_dependencies(cls, seen)
        parts = [cls._spec.text.strip()]
        for name in seen:
            parts.append("=" * 80 + f"\nMSG: {name}\n" + _REGISTRY[name]._spec.text.strip())
        return "\n".join(parts) + "\n"


@dataclass_transform(eq_default=False, field_specifiers=(dataclasses.field,))
def message(type_name: str, definition: str) -> Callable[[type[M]], type[M]]:
    """Class decorator: make ``cls`` a dataclass for the ROS type ``type_name``.

    The class's annotated fields must match the definition's fields, in order.
    """

    def wrap(cls: type[M]) -> type[M]:
        cls = dataclass(eq=False)(cls)
        spec = parse_definition(type_name, definition)
        declared = [f.name for f in dataclasses.fields(cls)]  # type: ignore[arg-type]
        expected = [f.name for f in spec.fields]
        if declared != expected:
            raise TypeError(f"{cls.__name__} declares {declared}, {type_name} defines {expected}")
        cls._type = type_name
        cls._spec = spec
        for const in spec.constants:
            setattr(cls, const.name, const.value)
        _REGISTRY[type_name] = cls
        return cls

    return wrap


def get_message_class(type_name: str) -> type[Message]:
    """The message class for a ROS type name such as ``geometry_msgs/Vector3``."""
    cls = _REGISTRY.get(type_name)
    if cls is None:
        known = ", ".join(sorted(_REGISTRY))
        raise MessageError(f"unknown message type {quote(type_name)}; known types: {known}")
    return cls


def message_types() -> list[str]:
    """Every registered message type name, sorted."""
    return sorted(_REGISTRY)


# --- validation and conversion ----------------------------------------------------------------


def _where(owner: str, spec: FieldSpec) -> str:
    return f"{owner}.{spec.name} ({spec.type}{'[]' if spec.is_array else ''})"


def _coerce_scalar(owner: str, spec: FieldSpec, value: Any) -> Any:
    base = spec.base_type
    if base == "bool":
        if isinstance(value, bool | np.bool_):
            return bool(value)
        if isinstance(value, int) and value in (0, 1):
            return bool(value)
        raise MessageError(f"{_where(owner, spec)} must be a bool, got {quote(value)}")
    if base in _INT_RANGES:
        if isinstance(value, bool) or not isinstance(value, int | np.integer):
            raise MessageError(f"{_where(owner, spec)} must be an integer, got {quote(value)}")
        lo, hi = _INT_RANGES[base]
        if not lo <= int(value) <= hi:
            raise MessageError(f"{_where(owner, spec)} must be in [{lo}, {hi}], got {quote(value)}")
        return int(value)
    if base in _FLOATS:
        if isinstance(value, bool) or not isinstance(value, int | float | np.integer | np.floating):
            raise MessageError(f"{_where(owner, spec)} must be a number, got {quote(value)}")
        try:
            return float(value)
        except OverflowError:  # an integer beyond float64
            raise MessageError(
                f"{_where(owner, spec)} must be a number within float64, got {quote(value)}"
            ) from None
    if base == "string":
        if not isinstance(value, str):
            raise MessageError(f"{_where(owner, spec)} must be a string, got {quote(value)}")
        return value
    if base in ("time", "duration"):
        if isinstance(value, Time):
            return value
        if isinstance(value, Mapping):
            return _time_from_plain(owner, spec, value)
        if isinstance(value, int | float) and not isinstance(value, bool):
            return Time.from_sec(float(value))
        raise MessageError(
            f"{_where(owner, spec)} must be a time {{secs, nsecs}}, got {quote(value)}"
        )
    cls = get_message_class(spec.type)
    if isinstance(value, cls):
        return value
    if isinstance(value, Mapping):
        return _from_plain(cls, value, f"{owner}.{spec.name}")
    raise MessageError(f"{_where(owner, spec)} must be a {spec.type}, got {quote(value)}")


def _coerce(owner: str, spec: FieldSpec, value: Any) -> Any:
    if not spec.is_array:
        return _coerce_scalar(owner, spec, value)
    base = spec.base_type
    out: bytes | np.ndarray | list[Any]
    if base == "uint8":
        if isinstance(value, bytes | bytearray):
            out = bytes(value)
        elif isinstance(value, str):
            try:
                out = base64.b64decode(value, validate=True)
            except ValueError as exc:
                raise MessageError(f"{_where(owner, spec)}: not base64 text: {exc}") from None
        else:
            arr = _numeric_array(owner, spec, value, np.uint8)
            out = arr.tobytes()
    elif base in _INT_RANGES or base in _FLOATS:
        dtype = _FLOATS.get(base) or np.dtype(base)
        out = _numeric_array(owner, spec, value, dtype)
    else:
        if isinstance(value, str | bytes | Mapping) or not hasattr(value, "__iter__"):
            raise MessageError(f"{_where(owner, spec)} must be a list, got {quote(value)}")
        item = dataclasses.replace(spec, is_array=False, array_length=None)
        out = [_coerce_scalar(owner, item, v) for v in value]
    if spec.array_length is not None and len(out) != spec.array_length:
        raise MessageError(
            f"{_where(owner, spec)} must have {spec.array_length} items, got {len(out)}"
        )
    return out


def _numeric_array(owner: str, spec: FieldSpec, value: Any, dtype: Any) -> np.ndarray:
    dtype = np.dtype(dtype)
    if isinstance(value, np.ndarray):
        if value.ndim != 1:
            raise MessageError(f"{_where(owner, spec)} must be 1-D, got shape {value.shape}")
        if value.dtype == dtype:
            return value
        source = value
    else:
        if isinstance(value, str | bytes | Mapping):
            raise MessageError(
                f"{_where(owner, spec)} must be a list of numbers, got {quote(value)}"
            )
        try:
            source = np.asarray(list(value))
        except TypeError:
            raise MessageError(
                f"{_where(owner, spec)} must be a list, got {quote(value)}"
            ) from None
        if source.size == 0:
            return np.zeros(0, dtype)
    if dtype.kind in "iu":
        if source.dtype.kind not in "iub":
            if source.dtype.kind == "f" and np.all(np.isfinite(source)) and np.all(source % 1 == 0):
                source = source.astype(np.int64)
            else:
                raise MessageError(f"{_where(owner, spec)} must hold integers")
        info = np.iinfo(dtype)
        if source.size and (source.min() < info.min or source.max() > info.max):
            raise MessageError(
                f"{_where(owner, spec)} values must be in [{info.min}, {info.max}], "
                f"got [{source.min()}, {source.max()}]"
            )
    elif source.dtype.kind not in "iuf":
        raise MessageError(f"{_where(owner, spec)} must hold numbers")
    return np.ascontiguousarray(source, dtype=dtype)


def _time_from_plain(owner: str, spec: FieldSpec, value: Mapping[str, Any]) -> Time:
    unknown = set(value) - {"secs", "nsecs"}
    if unknown:
        raise MessageError(f"{_where(owner, spec)} has no field(s) {sorted(unknown)}")
    secs, nsecs = value.get("secs", 0), value.get("nsecs", 0)
    for part in (secs, nsecs):
        if isinstance(part, bool) or not isinstance(part, int):
            raise MessageError(f"{_where(owner, spec)}: secs and nsecs must be integers")
    return Time(secs, nsecs)


def _from_plain(cls: type[M], data: Mapping[str, Any] | None, owner: str) -> M:
    if data is None:
        data = {}
    if not isinstance(data, Mapping):
        raise MessageError(f"{owner} must be a mapping of fields, got {quote(data)}")
    names = {f.name for f in cls._spec.fields}
    unknown = [k for k in data if k not in names]
    if unknown:
        fields_list = ", ".join(f.name for f in cls._spec.fields) or "(none)"
        raise MessageError(
            f"{cls._type} has no field {quote(unknown[0])} (at {owner}); its fields: {fields_list}"
        )
    kwargs: dict[str, Any] = {}
    for spec in cls._spec.fields:
        if spec.name in data:
            kwargs[spec.name] = _coerce(f"{owner}", spec, data[spec.name])
    return cls(**kwargs)


def _to_plain(spec: FieldSpec, value: Any) -> Any:
    if isinstance(value, Message):
        return value.to_dict()
    if isinstance(value, Time):
        return {"secs": value.secs, "nsecs": value.nsecs}
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, bytes):
        return base64.b64encode(value).decode("ascii")
    if isinstance(value, list):
        return [_to_plain(spec, v) for v in value]
    if isinstance(value, float) and not math.isfinite(value):
        return None  # JSON has no NaN/Inf; rosbridge sends null too
    return value


def _md5(cls: type[Message]) -> str:
    lines = [f"{c.type} {c.name}={c.value}" for c in cls._spec.constants]
    for spec in cls._spec.fields:
        if spec.is_builtin:
            suffix = ""
            if spec.is_array:
                suffix = f"[{spec.array_length}]" if spec.array_length is not None else "[]"
            lines.append(f"{spec.type}{suffix} {spec.name}")
        else:
            lines.append(f"{_md5(get_message_class(spec.type))} {spec.name}")
    return hashlib.md5("\n".join(lines).encode()).hexdigest()


def _collect_dependencies(cls: type[Message], seen: list[str]) -> None:
    for spec in cls._spec.fields:
        if not spec.is_builtin and spec.type not in seen:
            seen.append(spec.type)
            _collect_dependencies(get_message_class(spec.type), seen)
