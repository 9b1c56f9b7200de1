"""The suite's own rules: a missing external part fails in CI, no test binds a default port,
a child's output is read with a deadline."""

from __future__ import annotations

import contextlib
import errno
import os
import re
import socket
import subprocess
import sys
from pathlib import Path

import pytest

from tests.support import DEFAULT_PORTS, ROOT, Lines, can_listen, free_port, require


def test_a_missing_part_skips_outside_ci(monkeypatch: pytest.MonkeyPatch) -> None:
    for value in (None, "", "false", "1"):
        if value is None:
            monkeypatch.delenv("CI", raising=False)
        else:
            monkeypatch.setenv("CI", value)
        with pytest.raises(pytest.skip.Exception, match="no frobnicator here"):
            require(False, "no frobnicator here")


def test_a_missing_part_fails_in_ci(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("CI", "true")
    with pytest.raises(pytest.fail.Exception, match="required in CI: no frobnicator here"):
        require(False, "no frobnicator here")


def test_a_present_part_neither_skips_nor_fails(monkeypatch: pytest.MonkeyPatch) -> None:
    for value in ("true", "false"):
        monkeypatch.setenv("CI", value)
        require(True, "never shown")


def test_no_test_skips_by_another_way() -> None:
    # everything that depends on an outside part goes through require(); only a platform a test
    # does not apply to may skip it directly
    other_ways = re.compile(r"pytest\.skip\(|importorskip\(|\.skipif\((?!sys\.platform)")
    found = [
        f"{path.relative_to(ROOT)}:{number}: {line.strip()}"
        for path in sorted((ROOT / "tests").rglob("*.py"))
        if path.name != "support.py" and path != ROOT / "tests" / "test_support.py"
        for number, line in enumerate(path.read_text().splitlines(), 1)
        if other_ways.search(line)
    ]
    assert found == []


@pytest.mark.parametrize("port", DEFAULT_PORTS)
def test_no_test_can_bind_a_default_port(port: int) -> None:
    for host in ("127.0.0.1", "0.0.0.0"):
        with socket.socket() as sock, pytest.raises(OSError) as info:
            sock.bind((host, port))
        assert info.value.errno == errno.EADDRINUSE
    with socket.socket() as sock:  # any other port binds as usual
        sock.bind(("127.0.0.1", 0))


def listening_ports_of_this_process() -> set[int]:
    """The TCP ports this process listens on (its socket inodes matched in /proc/net/tcp*)."""
    fds = Path("/proc/self/fd")
    inodes = set()
    for fd in fds.iterdir():
        with contextlib.suppress(OSError):
            target = os.readlink(fd)
            if target.startswith("socket:["):
                inodes.add(target[len("socket:[") : -1])
    ports = set()
    for table in ("/proc/net/tcp", "/proc/net/tcp6"):
        with contextlib.suppress(FileNotFoundError), open(table) as rows:
            for row in list(rows)[1:]:
                fields = row.split()
                if fields[3] == "0A" and fields[9] in inodes:  # 0A: LISTEN
                    ports.add(int(fields[1].rsplit(":", 1)[1], 16))
    return ports


def test_the_suite_leaves_the_default_ports_to_the_user() -> None:
    # a `dronenav fly` or `dronenav topic pub` of the user's, on the default ports, while the
    # suite runs, must never reach a socket of the tests
    with socket.socket() as mine:
        mine.bind(("127.0.0.1", 0))
        mine.listen()
        ports = listening_ports_of_this_process()
        assert mine.getsockname()[1] in ports  # the reading sees this process's listeners
    assert not ports & set(DEFAULT_PORTS)


def test_a_free_port_is_free_and_not_a_default() -> None:
    port = free_port()
    assert port not in DEFAULT_PORTS
    assert can_listen(port)


def _child(code: str) -> subprocess.Popen[str]:
    return subprocess.Popen(
        [sys.executable, "-u", "-c", code], stdout=subprocess.PIPE, text=True, cwd=ROOT
    )


def test_lines_come_as_printed_and_the_rest_at_exit() -> None:
    proc = _child("print('one'); print('two words'); print('three')")
    lines = Lines(proc.stdout)
    assert lines.wait_for("two", timeout_s=30) == "two words\n"
    assert proc.wait(timeout=30) == 0
    assert lines.rest(timeout_s=10) == "one\ntwo words\nthree\n"


def test_a_line_that_never_comes_fails_with_what_was_read() -> None:
    proc = _child("import time; print('ready', flush=True); time.sleep(60)")
    try:
        lines = Lines(proc.stdout, "stdout")
        with pytest.raises(pytest.fail.Exception) as info:
            lines.wait_for("done", timeout_s=0.2)
        assert "stdout gave no such line within 0.2 s (waiting for 'done')" in str(info.value)
        assert "read so far:\nready\n" in str(info.value)
        with pytest.raises(pytest.fail.Exception, match=r"still open after 0\.1 s"):
            lines.rest(timeout_s=0.1)
    finally:
        proc.kill()
        proc.wait(timeout=10)


def test_a_stream_that_ends_first_fails_at_once() -> None:
    proc = _child("print('bye')")
    lines = Lines(proc.stdout, "stdout")
    with pytest.raises(pytest.fail.Exception, match="stdout ended"):
        lines.wait_for("never", timeout_s=30)
    assert proc.wait(timeout=30) == 0
