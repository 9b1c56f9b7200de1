"""Hypothesis strategies for hostile input: JSON-like values, extreme numbers, and messages of
any registered type with every field filled from its ROS type."""

from __future__ import annotations

from typing import Any

from hypothesis import strategies as st

from dronenav.msgs import Message
from dronenav.msgs._base import _INT_RANGES, FieldSpec

#: Numbers that break arithmetic: NaN, infinities, the extremes of float64, subnormals.
EXTREME_FLOATS = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True),
    st.sampled_from([0.0, -0.0, 1e-320, 5e-324, 1e308, -1e308, 1.7976931348623157e308]),
    st.floats(min_value=-100, max_value=100),
)

#: Text that trips parsers and quoting: control characters, brackets, substitutions, long runs.
NASTY_TEXT = st.one_of(
    st.text(max_size=40),
    st.sampled_from(["", "$(", "$(eval", "[[[[", "{{", "&a", "*a", "\x00", "..", "/", "~", "%s"]),
    st.builds(lambda c, n: c * n, st.sampled_from(["[", "{", "(", "x", "9"]), st.integers(0, 3000)),
)

#: Any JSON document (and the values YAML adds: none beyond these once parsed).
JSON_VALUES = st.recursive(
    st.none() | st.booleans() | st.integers() | EXTREME_FLOATS | NASTY_TEXT,
    lambda inner: st.lists(inner, max_size=4) | st.dictionaries(NASTY_TEXT, inner, max_size=4),
    max_leaves=20,
)


def _field_values(spec: FieldSpec, depth: int) -> st.SearchStrategy[Any]:
    base = spec.base_type
    if base == "bool":
        item: st.SearchStrategy[Any] = st.booleans()
    elif base in _INT_RANGES:
        lo, hi = _INT_RANGES[base]
        item = st.one_of(st.integers(lo, hi), st.sampled_from([lo, hi, 0, -1 if lo < 0 else 1]))
    elif base in ("float32", "float64"):
        item = EXTREME_FLOATS
        if base == "float32":
            item = st.floats(width=32, allow_nan=True, allow_infinity=True)
    elif base == "string":
        item = NASTY_TEXT
    elif base in ("time", "duration"):
        item = st.fixed_dictionaries(
            {"secs": st.integers(-(2**31), 2**31 - 1), "nsecs": st.integers(0, 999_999_999)}
        )
    else:
        from dronenav.msgs import get_message_class

        item = message_dicts(get_message_class(spec.type), depth + 1)
    if not spec.is_array:
        return item
    if spec.array_length is not None:
        return st.lists(item, min_size=spec.array_length, max_size=spec.array_length)
    return st.lists(item, max_size=6 if depth else 40)


def message_dicts(cls: type[Message], depth: int = 0) -> st.SearchStrategy[dict[str, Any]]:
    """The dict form of a ``cls`` message, every field given a value of its type (extreme ones
    often), so that ``cls.from_dict`` accepts it."""
    return st.fixed_dictionaries(
        {spec.name: _field_values(spec, depth) for spec in cls._spec.fields}
    )


def messages(cls: type[Message]) -> st.SearchStrategy[Message]:
    """``cls`` messages built from :func:`message_dicts`."""
    return message_dicts(cls).map(cls.from_dict)
