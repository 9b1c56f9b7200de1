"""YAML is read within alias and depth limits: no alias bomb hangs a command, no deep nesting
ends in a traceback, and no error copies a line of the file."""

from __future__ import annotations

import html
import subprocess
import sys
import time
from pathlib import Path

import pytest
import yaml

from dronenav.inputs import MAX_DEPTH, MAX_YAML_NODES, load_yaml, yaml_problem
from dronenav.launch import load_launch
from dronenav.launch.errors import LaunchError
from dronenav.maps import MapError, NotAMapFileError, load_map, read_metadata
from tests.bounds.attacks import ALIAS_BOMB, FLOW_BOMB, bomb_under, map_yaml
from tests.support import ROOT


def _dronenav(*argv: str, timeout: float = 60) -> tuple[subprocess.CompletedProcess[str], float]:
    start = time.monotonic()
    done = subprocess.run(
        [sys.executable, "-m", "dronenav", *argv],
        capture_output=True,
        text=True,
        timeout=timeout,
        cwd=ROOT,
        check=False,
    )
    return done, time.monotonic() - start


@pytest.mark.parametrize("key", ["image", "origin"])
def test_map_info_refuses_an_alias_bomb_at_once(tmp_path: Path, key: str) -> None:
    path = tmp_path / "bomb.yaml"
    path.write_text(bomb_under(key))
    assert len(path.read_bytes()) < 500
    done, seconds = _dronenav("map", "info", str(path))
    assert done.returncode == 2, done.stderr
    lines = done.stderr.splitlines()
    assert len(lines) == 1 and len(lines[0]) < 400, lines
    assert f"expands to more than {MAX_YAML_NODES} values" in lines[0]
    assert seconds < 20


def test_the_alias_bomb_is_refused_while_it_is_read() -> None:
    start = time.monotonic()
    with pytest.raises(yaml.YAMLError) as info:
        load_yaml(ALIAS_BOMB)
    assert time.monotonic() - start < 2
    assert yaml_problem(info.value) == (
        f"expands to more than {MAX_YAML_NODES} values (aliases of aliases) (line 7, column 4)"
    )


def test_aliases_within_the_bound_still_work() -> None:
    text = "base: &b {rate: 10, gain: 2}\ncopy: *b\nmerged: {<<: *b, gain: 3}\nlist: [*b, *b]\n"
    doc = load_yaml(text)
    assert doc["copy"] == {"rate": 10, "gain": 2}
    assert doc["merged"] == {"rate": 10, "gain": 3}
    assert doc["list"] == [doc["copy"], doc["copy"]]


@pytest.mark.parametrize("opener", ["[", "{a: ", "- "])
def test_deep_yaml_is_one_line_naming_the_depth(opener: str) -> None:
    deep = opener * 50_000 if opener != "- " else "".join(" " * i + "- " for i in range(2000))
    with pytest.raises(yaml.YAMLError) as info:
        load_yaml(deep)
    problem = yaml_problem(info.value)
    assert f"nested deeper than {MAX_DEPTH} levels" in problem
    assert "\n" not in problem


def test_deep_yaml_in_a_map_file(tmp_path: Path) -> None:
    path = map_yaml(tmp_path, origin="[" * 100_000 + "]" * 100_000)
    with pytest.raises(NotAMapFileError, match=f"nested deeper than {MAX_DEPTH} levels"):
        load_map(path)


def test_yaml_errors_do_not_copy_the_offending_line(tmp_path: Path) -> None:
    # a file that is not the user's to show: /change_map can be given any path
    secret = tmp_path / "credentials"
    secret.write_text("user: me\npassword: hunter2: [oops\n")
    with pytest.raises(MapError) as info:
        read_metadata(secret)
    text = str(info.value)
    assert "hunter2" not in text and "password" not in text
    assert "line 2, column" in text


def test_a_huge_yaml_value_is_quoted_short(tmp_path: Path) -> None:
    path = map_yaml(tmp_path, resolution='"' + "9" * 900_000 + 'x"')
    with pytest.raises(MapError) as info:
        load_map(path)
    assert "resolution must be a number, got '99999" in str(info.value)
    assert "... (900001 characters)" in str(info.value)
    assert len(str(info.value)) < 600


def test_a_map_yaml_file_of_megabytes_is_refused_unread(tmp_path: Path) -> None:
    path = map_yaml(tmp_path, image="ok.png\n" + "#" * 5_000_000)
    with pytest.raises(NotAMapFileError, match="larger than 1000000 bytes"):
        load_map(path)


def test_rosparam_with_deep_yaml_or_an_alias_bomb(tmp_path: Path) -> None:
    for body in ("[" * 100_000 + "]" * 100_000, ALIAS_BOMB):
        launch = tmp_path / "deep.launch"
        text = html.escape(body, quote=False)
        launch.write_text(f"<launch>\n<rosparam param='x'>{text}</rosparam>\n</launch>\n")
        start = time.monotonic()
        with pytest.raises(LaunchError) as info:
            load_launch(launch)
        assert time.monotonic() - start < 5
        message = str(info.value)
        assert message.startswith(f"{launch}:2: <rosparam>: invalid YAML: ")
        assert "deeper than" in message or "expands to more than" in message
        assert len(message) < 500


def test_rostopic_style_yaml_arguments_are_bounded() -> None:
    from dronenav.cli._graphtools import InputError, parse_yaml

    with pytest.raises(InputError) as info:
        parse_yaml(ALIAS_BOMB + "\n" + "#" * 1_000_000, "the message")
    assert len(str(info.value)) < 1000


def test_a_rosrun_private_param_alias_bomb_is_refused() -> None:
    from dronenav.launch.rosrun import rosrun_plan

    start = time.monotonic()
    with pytest.raises(LaunchError, match="expands to more than") as info:
        rosrun_plan("dronenav", "path_planner", [f"_x:={FLOW_BOMB}"], default_name="p")
    assert time.monotonic() - start < 5
    assert len(str(info.value)) < 600
