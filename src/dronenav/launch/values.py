"""Parameter values from launch-file text, typed the way roslaunch types them."""

from __future__ import annotations

from typing import Any

import yaml

from dronenav.inputs import load_yaml, quote, shorten, yaml_problem

TYPES = ("auto", "str", "string", "int", "double", "bool", "boolean", "yaml")


def convert_value(text: str, type_name: str = "auto") -> Any:
    """The value of ``<param value=text type=type_name>``; ValueError says why it does not fit.

    ``auto`` follows roslaunch exactly: text holding a ``.`` that parses as a float is a float,
    other text that parses as an int is an int, ``true``/``false`` (any case) is a bool, and
    anything else stays a string (so ``1e3`` is the string "1e3", as in ROS).
    """
    kind = type_name.strip().lower()
    if kind == "auto":
        try:
            return float(text) if "." in text else int(text)
        except ValueError:
            pass
        if text.strip().lower() in ("true", "false"):
            return convert_value(text, "bool")
        return text
    if kind in ("str", "string"):
        return text
    if kind in ("int", "double"):
        try:
            return int(text) if kind == "int" else float(text)
        except ValueError as exc:  # Python's words, which quote the whole text
            raise ValueError(shorten(str(exc))) from None
    if kind in ("bool", "boolean"):
        flag = text.strip().lower()
        if flag in ("true", "1"):
            return True
        if flag in ("false", "0"):
            return False
        raise ValueError(f"{quote(text)} is not a bool (true, false, 1 or 0)")
    if kind == "yaml":
        try:
            return load_yaml(text)
        except yaml.YAMLError as exc:
            raise ValueError(f"invalid YAML: {yaml_problem(exc)}") from None
    raise ValueError(f"unknown param type {quote(type_name)}; known: {', '.join(TYPES[1:])}")


def to_bool(text: str) -> bool:
    """An ``if``/``unless``/``respawn``-style flag: true/1 or false/0 (ValueError otherwise)."""
    return bool(convert_value(text, "bool"))
