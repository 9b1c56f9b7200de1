"""Fuzzing the launch loader: launch files drawn from the tags, attributes and substitutions
roslaunch knows (and raw text); a plan or one LaunchError line, never another exception."""

from __future__ import annotations

import tempfile
from pathlib import Path
from xml.sax.saxutils import escape, quoteattr

from hypothesis import given
from hypothesis import strategies as st

from dronenav.inputs import LINE_CHARS
from dronenav.launch import LaunchError, load_launch
from dronenav.launch.rosrun import rosrun_plan
from dronenav.launch.substitution import SubstitutionContext, SubstitutionError, substitute
from dronenav.launch.values import TYPES, convert_value
from tests.fuzz.strategies import NASTY_TEXT

TAGS = ("group", "arg", "param", "rosparam", "node", "remap", "include", "env", "test", "machine")
ATTRIBUTES = (
    "name",
    "value",
    "default",
    "type",
    "if",
    "unless",
    "ns",
    "pkg",
    "args",
    "file",
    "command",
    "param",
    "subst_value",
    "output",
    "respawn",
    "textfile",
    "binfile",
    "clear_params",
    "from",
    "to",
    "pass_all_args",
    "doc",
    "launch-prefix",
    "required",
)
VALUES = st.one_of(
    NASTY_TEXT,
    st.sampled_from(
        [
            "a",
            "b",
            "x",
            "true",
            "false",
            "1",
            "0",
            "yaml",
            "str",
            "double",
            "int",
            "load",
            "dronenav",
            "path_planner",
            "map_server",
            "quadrotor_sim",
            "fly.launch",
            "$(arg a)",
            "$(arg b)",
            "$(eval 1+1)",
            "$(eval arg('a') + 'x')",
            "$(find dronenav)",
            "$(env HOME)",
            "$(optenv NOPE fallback)",
            "$(anon n)",
            "$(dirname)/self.launch",
            "$(dirname)",
            "/dev/zero",
            "/",
            "~private",
            "/global",
            "$(eval " + "(" * 300 + ")",
            "$(eval " + "not " * 2000 + "1)",
            "[" * 500,
            "&a [1]",
            "*a",
        ]
    ),
)


def _element(children: st.SearchStrategy[str]) -> st.SearchStrategy[str]:
    return st.builds(
        lambda tag, attrs, inner, text: (
            f"<{tag}"
            + "".join(f" {k}={quoteattr(v)}" for k, v in attrs.items())
            + f">{escape(text)}{''.join(inner)}</{tag}>"
        ),
        st.sampled_from(TAGS),
        st.dictionaries(st.sampled_from(ATTRIBUTES), VALUES, max_size=5),
        st.lists(children, max_size=3),
        st.one_of(st.just(""), VALUES),
    )


ELEMENTS = st.recursive(st.just(""), _element, max_leaves=12)
LAUNCH_FILES = st.lists(ELEMENTS, max_size=6).map(
    lambda parts: f"<launch>{''.join(parts)}</launch>"
)


def _check(text: str, args: dict[str, str]) -> None:
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / "self.launch"
        path.write_text(text, encoding="utf-8", errors="surrogatepass")
        try:
            load_launch(path, args, env={"HOME": "/home/fuzz"})
        except LaunchError as exc:
            message = str(exc)
            assert "\n" not in message.strip(), message[:300]
            assert len(message) <= LINE_CHARS + 50, message[:300]


@given(LAUNCH_FILES, st.dictionaries(st.sampled_from(["a", "b", "c"]), VALUES, max_size=2))
def test_launch_files(text: str, args: dict[str, str]) -> None:
    _check(text, args)


@given(st.text(max_size=500))
def test_launch_text(text: str) -> None:
    _check(text, {})


@given(VALUES, st.sampled_from(TYPES))
def test_param_values(text: str, type_name: str) -> None:
    try:
        convert_value(text, type_name)
    except ValueError as exc:
        assert len(str(exc)) <= LINE_CHARS


@given(st.lists(VALUES, max_size=4).map(" ".join))
def test_substitutions(text: str) -> None:
    ctx = SubstitutionContext(
        args={"a": "1", "b": None}, env={}, packages={"dronenav": Path("/x")}, file=Path("/f")
    )
    try:
        substitute(text, ctx)
    except SubstitutionError as exc:
        assert len(str(exc)) <= LINE_CHARS


@given(st.lists(st.one_of(VALUES, st.builds("{}:={}".format, VALUES, VALUES)), max_size=5))
def test_rosrun_words(words: list[str]) -> None:
    try:
        rosrun_plan("dronenav", "path_planner", words, default_name="path_planner")
    except LaunchError as exc:
        assert len(str(exc)) <= LINE_CHARS + 50
