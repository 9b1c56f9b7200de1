"""The progress line of long work (a mission, a bounded ``topic echo``): on a terminal only,
rewritten in place, never in a pipe or with --json (a real pseudo-terminal through the pty
module, and a real pipe)."""

from __future__ import annotations

import io
import json
import logging
import os
import pty
import re
import select
import subprocess
import sys
import threading
import time
from collections.abc import Iterator
from pathlib import Path

import pytest

from dronenav.cli._progress import MIN_INTERVAL_S, ProgressLine, wants_progress
from dronenav.graph import Node
from dronenav.msgs import String
from tests.cli.bridge_cli import run_cli
from tests.labkit import planners
from tests.web.bridge_stack import Stack, running_stack

ERASE = "\r\x1b[K"
MISSION = [
    "mission",
    "--map",
    "small0",
    "--goal",
    "-4",
    "0",
    "--goal",
    "-2",
    "2",
    "--goal",
    "4",
    "-2",
]


class Terminal(io.StringIO):
    def isatty(self) -> bool:
        return True


class Clock:
    def __init__(self) -> None:
        self.now = 100.0

    def __call__(self) -> float:
        return self.now


def test_the_line_is_rewritten_in_place_throttled_and_cleared(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    monkeypatch.setenv("COLUMNS", "20")
    monkeypatch.delenv("TERM", raising=False)
    out, clock = Terminal(), Clock()
    with ProgressLine(out, clock=clock) as line:
        assert line.enabled
        line.show("goal 1 of 3")
        line.show("goal 1 of 3 again")  # too soon: not drawn
        clock.now += 1.5 * MIN_INTERVAL_S
        line.show("goal 1 of 3: a very long line that the terminal would wrap")
        line.show("goal 2 of 3", force=True)
    assert out.getvalue() == (
        f"{ERASE}goal 1 of 3{ERASE}goal 1 of 3: a very{ERASE}goal 2 of 3{ERASE}"
    )


def test_a_log_record_erases_the_line_first() -> None:
    out = Terminal()
    handler = logging.StreamHandler(out)
    root = logging.getLogger()
    root.addHandler(handler)
    try:
        line = ProgressLine(out, enabled=True)
        with line.around_logging():
            line.show("goal 1 of 1")
            logging.getLogger("dronenav.test").warning("refused")
        assert out.getvalue() == f"{ERASE}goal 1 of 1{ERASE}refused\n"
        assert handler.filters == []
    finally:
        root.removeHandler(handler)


def test_no_line_off_a_terminal_or_with_json(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.delenv("TERM", raising=False)
    assert not wants_progress(io.StringIO())
    assert wants_progress(Terminal())
    assert not wants_progress(Terminal(), json_output=True)
    monkeypatch.setenv("TERM", "dumb")
    assert not wants_progress(Terminal())
    out = io.StringIO()
    with ProgressLine(out) as line:
        line.show("goal 1 of 1", force=True)
    assert out.getvalue() == ""


def _command(*args: str) -> list[str]:
    return [sys.executable, "-m", "dronenav", *args]


def _env() -> dict[str, str]:
    env = {k: v for k, v in os.environ.items() if k not in ("TERM", "COLUMNS")}
    return {**env, "TERM": "xterm", "COLUMNS": "200"}


def run_on_a_terminal(
    *args: str, timeout_s: float = 90, cwd: Path | None = None
) -> tuple[int, str]:
    """Run dronenav with stdin, stdout and stderr on a new pseudo-terminal; all it wrote."""
    master, slave = pty.openpty()
    proc = subprocess.Popen(
        _command(*args), stdin=slave, stdout=slave, stderr=slave, env=_env(), cwd=cwd
    )
    os.close(slave)
    chunks: list[bytes] = []
    deadline = time.monotonic() + timeout_s
    try:
        while time.monotonic() < deadline:
            ready, _, _ = select.select([master], [], [], 0.5)
            if not ready:
                if proc.poll() is not None:
                    break
                continue
            try:
                data = os.read(master, 65536)
            except OSError:  # the child closed its side
                break
            if not data:
                break
            chunks.append(data)
        else:
            pytest.fail(f"dronenav {' '.join(args)} did not end within {timeout_s} s")
        return proc.wait(timeout=10), b"".join(chunks).decode()
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
        os.close(master)


def test_a_mission_on_a_terminal_shows_each_goal_then_erases_the_line() -> None:
    status, text = run_on_a_terminal(*MISSION)
    assert status == 0, text
    for k in (1, 2, 3):
        assert f"{ERASE}goal {k} of 3: " in text, text
    assert " s simulated), planner " in text
    # the report comes after the line is erased, in full, unchanged
    last_erase = text.rindex(ERASE)
    report = text[last_erase + len(ERASE) :].replace("\r\n", "\n")
    assert report.startswith("goal 1 (-4, 0, 5): reached\n"), text
    assert report.rstrip().endswith("mission succeeded")
    assert "\x1b" not in report


def test_drawing_an_animation_on_a_terminal_says_which_frame(tmp_path: Path) -> None:
    gif = tmp_path / "flight.gif"
    status, text = run_on_a_terminal(*MISSION[:6], "--gif", str(gif), "--frames", "5")
    assert status == 0, text
    # the line is redrawn at most every 0.1 s, so which frames show depends on the machine's speed
    assert re.search(rf"{re.escape(ERASE)}drawing {re.escape(str(gif))}: frame [1-5] of 5", text)
    assert f"{ERASE}writing {gif}" in text
    assert text.endswith(f"{ERASE}wrote {gif} (5 frames)\r\n"), text
    assert gif.is_file()


def test_a_mission_with_json_on_a_terminal_prints_no_line() -> None:
    status, text = run_on_a_terminal(*MISSION, "--json")
    assert status == 0, text
    assert "\x1b" not in text and "\r\n" in text
    assert json.loads(text.replace("\r\n", "\n"))["success"] is True


def test_a_mission_in_a_pipe_prints_no_line() -> None:
    done = subprocess.run(
        _command(*MISSION), capture_output=True, text=True, timeout=90, env=_env(), check=False
    )
    assert done.returncode == 0, done.stderr
    assert done.stderr == ""
    assert "\r" not in done.stdout and "\x1b" not in done.stdout
    assert done.stdout.startswith("goal 1 (-4, 0, 5): reached\n")


@pytest.fixture(scope="module")
def few() -> Iterator[Stack]:
    """A stack whose /cli/few has one latched message."""
    with running_stack() as stack:
        node = Node("progress_probe", stack.graph)
        node.create_publisher("/cli/few", String, latch=True).publish(String(data="only one"))
        yield stack
        node.close()


def test_a_bounded_echo_on_a_terminal_says_how_long_it_has_waited(few: Stack) -> None:
    args = ("topic", "echo", "-n", "3", "/cli/few", "--timeout", "2.5", "--port", str(few.port))
    status, text = run_on_a_terminal(*args)
    assert status == 1, text
    assert f"{ERASE}waiting on /cli/few: 1 of 3 messages, 1 of 2.5 s" in text, text
    # the message and the closing line are printed whole, the progress erased before them
    assert 'data: "only one"\r\n---\r\n' in text
    assert text.endswith(
        f"{ERASE}dronenav topic echo: 1 of 3 messages arrived on /cli/few within --timeout 2.5 s\r\n"
    )


def test_a_bounded_echo_in_a_pipe_prints_no_line(few: Stack) -> None:
    done = subprocess.run(
        _command(
            "topic", "echo", "-n", "3", "/cli/few", "--timeout", "1.5", "--port", str(few.port)
        ),
        capture_output=True,
        text=True,
        timeout=60,
        env=_env(),
        check=False,
    )
    assert done.returncode == 1
    assert done.stdout == 'data: "only one"\n---\n'
    assert done.stderr == (
        "dronenav topic echo: 1 of 3 messages arrived on /cli/few within --timeout 1.5 s\n"
    )


LAB_TEST = ("lab", "test", "my_astar.py", "-k", "published", "--random", "0")


def test_lab_test_on_a_terminal_names_the_case_running(tmp_path: Path) -> None:
    planners.write(tmp_path, planners.source())
    status, text = run_on_a_terminal(*LAB_TEST, cwd=tmp_path)
    assert status == 0, text
    assert f"{ERASE}case 1 of 4 running: " in text and f"{ERASE}case 4 of 4 running: " in text
    # every row is whole: the line is erased before it, and gone before the verdict
    lines = [r.removeprefix(ERASE) for r in text.split("\r\n")]
    row = next(r for r in lines if r.lstrip().startswith("pass") and "straight_x" in r)
    assert row.endswith("5 cells, length 4.000") and "\x1b" not in row
    assert text.rstrip().split("\r\n")[-1].startswith("PASSED: 4 passed, 0 failed of 4 cases")


def test_lab_test_in_a_pipe_prints_no_line(tmp_path: Path) -> None:
    planners.write(tmp_path, planners.source())
    done = subprocess.run(
        _command(*LAB_TEST), capture_output=True, text=True, timeout=90, env=_env(), cwd=tmp_path
    )
    assert done.returncode == 0, done.stdout + done.stderr
    assert "\x1b" not in done.stdout + done.stderr and "running:" not in done.stdout
    assert done.stdout.startswith("dronenav lab test my_astar.py\n")


def test_an_unbounded_echo_idle_for_seconds_shows_no_line(
    few: Stack, capsys: pytest.CaptureFixture[str]
) -> None:
    # no --timeout: idle seconds pass (the stack is checked each one), then the message comes
    node = Node("late_probe", few.graph)
    pub = node.create_publisher("/cli/late", String, latch=True)
    later = threading.Timer(2.5, lambda: pub.publish(String(data="late")))
    later.start()
    try:
        result = run_cli(capsys, "topic", "echo", "-n", "1", "/cli/late", "--port", str(few.port))
    finally:
        later.cancel()
        node.close()
    assert (result.status, result.out, result.err) == (0, 'data: "late"\n---\n', "")
