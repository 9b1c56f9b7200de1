"""Shared fixtures."""

from __future__ import annotations

import socket
from collections.abc import Iterator
from contextlib import ExitStack
from pathlib import Path

import pytest

from tests.support import DEFAULT_PORTS, LAB_MAPS, MOVINGAI, require


@pytest.fixture(scope="session", autouse=True)
def default_ports_held() -> Iterator[tuple[int, ...]]:
    """Holds 127.0.0.1:9090 and :8080 for the whole run, so that a test listening on a default
    port fails at once (and a bare ``dronenav fly`` under test moves to free ports). A port some
    other program (a ``dronenav fly`` of one's own) already holds is left to it; either way the
    suite never takes it. Yields the ports held here."""
    held = []
    with ExitStack() as stack:
        for port in DEFAULT_PORTS:
            # bound, not listening: a bind elsewhere fails (SO_REUSEADDR or not), a connect is
            # refused rather than left hanging in a backlog nobody accepts from
            sock = stack.enter_context(socket.socket(socket.AF_INET, socket.SOCK_STREAM))
            try:
                sock.bind(("127.0.0.1", port))
            except OSError:
                continue  # taken already, by a program of one's own
            held.append(port)
        yield tuple(held)


@pytest.fixture
def lab_maps() -> Path:
    """The original lab's map folder beside the project (a skip when absent; a failure in CI)."""
    require(LAB_MAPS.is_dir(), f"reference maps not found at {LAB_MAPS}")
    return LAB_MAPS


@pytest.fixture
def movingai() -> Path:
    """The MovingAI benchmark folder beside the project (a skip when absent; a failure in CI)."""
    require(MOVINGAI.is_dir(), f"MovingAI benchmarks not found at {MOVINGAI}")
    return MOVINGAI
