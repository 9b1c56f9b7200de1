"""A command imports only what it uses: what ``dronenav --help``, ``map info`` and ``mission``
leave unloaded (each in a fresh interpreter, which is what a user starts)."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest

PROBE = """
import json, sys
from dronenav.cli import main
try:
    status = main({words!r})
except SystemExit as e:
    status = e.code
print(json.dumps(sorted(sys.modules)), file=sys.stderr)
"""


def loaded(words: list[str]) -> set[str]:
    """The modules a fresh interpreter holds after ``dronenav WORDS`` (which must succeed)."""
    run = subprocess.run(
        [sys.executable, "-c", PROBE.format(words=words)],
        capture_output=True,
        text=True,
        timeout=120,
        check=False,
    )
    assert run.returncode == 0, run.stderr
    return set(json.loads(run.stderr.strip().splitlines()[-1]))


def roots(modules: set[str]) -> set[str]:
    return {m.split(".")[0] for m in modules}


def test_the_top_level_help_loads_no_command() -> None:
    modules = loaded(["--help"])
    assert not roots(modules) & {"numpy", "yaml", "scipy", "numba", "PIL", "websockets"}
    assert not {m for m in modules if m.startswith(("dronenav.stack", "dronenav.graph"))}


@pytest.mark.parametrize("words", [["fly", "--help"], ["launch", "--help"], ["topic", "--help"]])
def test_a_command_s_own_help_still_registers_it(
    words: list[str], capsys: pytest.CaptureFixture[str]
) -> None:
    from dronenav.cli import main

    with pytest.raises(SystemExit) as exc:
        main(words)
    assert exc.value.code == 0
    out = capsys.readouterr().out
    assert f"usage: dronenav {words[0]}" in out and "example:" in out


def test_map_info_loads_no_planner_and_no_server() -> None:
    modules = loaded(["map", "info", "medium0"])
    assert not roots(modules) & {"scipy", "numba", "websockets", "asyncio"}
    assert not {m for m in modules if m.startswith(("dronenav.planning", "dronenav.stack"))}
    # map save's options name the bridge's default port: its constants alone, no graph
    assert not {m for m in modules if m.startswith(("dronenav.graph", "importlib.metadata"))}


def test_the_stack_and_every_node_import_no_scipy() -> None:
    # scipy.ndimage alone takes about 0.3 s to import: what a mission or fly runs (the stack,
    # every node type, the planners, the maps' measures) leaves it for the functions that use it
    probe = (
        "import sys, dronenav.stack, dronenav.stack.mission, dronenav.nodes, dronenav.planning, "
        "dronenav.maps.exploration; print(sorted(m for m in sys.modules if m.startswith('scipy')))"
    )
    run = subprocess.run(
        [sys.executable, "-c", probe], capture_output=True, text=True, timeout=120, check=True
    )
    assert run.stdout.strip() == "[]"


@pytest.mark.slow
def test_a_mission_loads_neither_scipy_nor_the_servers() -> None:
    modules = loaded(["mission", "--map", "medium0", "--goal", "-2", "-1", "5", "--json"])
    # scipy.ndimage alone takes about 0.3 s to import: a plain mission has no use for it
    assert not roots(modules) & {"websockets", "asyncio", "scipy", "PIL"}  # a PGM map, no --png
    assert not modules & {"dronenav.stack.play", "dronenav.stack.picture"}
    assert not modules & {"dronenav.web.server", "dronenav.web.bridge.server", "http.server"}
