from __future__ import annotations

import argparse
import subprocess
import sys

import pytest

from dronenav import __version__
from dronenav.cli import main


def test_version(capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit) as exc:
        main(["--version"])
    assert exc.value.code == 0
    assert capsys.readouterr().out.strip() == f"dronenav {__version__}"


def test_help_lists_commands(capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit):
        main(["--help"])
    out = capsys.readouterr().out
    assert "usage: dronenav" in out


def test_no_command_prints_help_and_fails(capsys: pytest.CaptureFixture[str]) -> None:
    assert main([]) == 2
    assert "usage: dronenav" in capsys.readouterr().out


def test_installed_entry_point() -> None:
    result = subprocess.run(
        [sys.executable, "-m", "dronenav", "--version"],
        capture_output=True,
        text=True,
        check=False,
        timeout=60,
    )
    assert result.returncode == 0
    assert __version__ in result.stdout


def test_each_command_module_registers_its_own_name() -> None:
    # main() imports only the module named like the command, so the names must agree.
    from dronenav.cli import build_parser, command_modules

    for name in command_modules():
        parser = build_parser(name)
        subactions = [a for a in parser._actions if isinstance(a, argparse._SubParsersAction)]
        assert list(subactions[0].choices) == [name], name


def test_version_does_not_import_the_heavy_parts() -> None:
    code = (
        "import sys; from dronenav.cli import main\n"
        "try:\n    main(['--version'])\nexcept SystemExit:\n    pass\n"
        "print(sorted(m for m in ('numba', 'scipy') if m in sys.modules))"
    )
    result = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=True, timeout=60
    )
    assert result.stdout.strip().endswith("[]"), result.stdout


def test_a_closed_pipe_ends_quietly(monkeypatch: pytest.MonkeyPatch) -> None:
    # `dronenav topic echo /map | head`: the reader leaves early, the command stops quietly
    import dronenav.cli.map as map_command

    def reader_gone(args: argparse.Namespace) -> int:
        raise BrokenPipeError

    monkeypatch.setattr(map_command, "run_show", reader_gone)
    assert main(["map", "show", "medium0"]) == 141


def test_ctrl_c_says_interrupted(
    monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    import dronenav.cli.map as map_command

    def interrupted(args: argparse.Namespace) -> int:
        raise KeyboardInterrupt

    monkeypatch.setattr(map_command, "run_show", interrupted)
    assert main(["map", "show", "medium0"]) == 130
    assert capsys.readouterr().err.strip() == "dronenav map: interrupted"


def test_ctrl_c_while_the_command_loads_says_interrupted(
    monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    import dronenav.cli as cli

    def interrupted(name: str) -> object:
        raise KeyboardInterrupt

    monkeypatch.setattr(cli.importlib, "import_module", interrupted)
    assert main(["fly", "--no-browser"]) == 130
    assert capsys.readouterr().err.strip() == "dronenav fly: interrupted"
