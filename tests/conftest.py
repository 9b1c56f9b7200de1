"""Shared fixtures."""

from __future__ import annotations

import socket
import threading
from collections.abc import Iterator
from pathlib import Path

import pytest
from hypothesis import HealthCheck, settings

from tests.support import DEFAULT_PORTS, LAB_MAPS, MOVINGAI, require

# Property tests and the fuzz suite (tests/fuzz) run on a fixed budget with a fixed seed, the
# same examples on every run and machine ("ci", the default); ``--hypothesis-profile=long``
# spends a hundred times as many, freshly drawn, for a nightly-style search.
settings.register_profile(
    "ci",
    max_examples=100,  # Hypothesis's own default: the property tests keep their budget
    derandomize=True,
    deadline=None,
    database=None,
    print_blob=True,
    suppress_health_check=[HealthCheck.too_slow],
)
settings.register_profile(
    "long",
    max_examples=10_000,
    deadline=None,
    print_blob=True,
    suppress_health_check=[HealthCheck.too_slow],
)
settings.load_profile("ci")
#: Seconds a test may take under ``--hypothesis-profile=long`` (pyproject's 120 s is for "ci").
LONG_PROFILE_TIMEOUT = 3600


def pytest_collection_modifyitems(config: pytest.Config, items: list[pytest.Item]) -> None:
    if config.getoption("hypothesis_profile", None) == "long":
        for item in items:
            inner = "fuzz" in item.path.parts  # the fuzz tests' @given may sit inside them
            if inner or getattr(getattr(item, "obj", None), "is_hypothesis_test", False):
                item.add_marker(pytest.mark.timeout(LONG_PROFILE_TIMEOUT))


class DefaultPortGuard:
    """Listens on 127.0.0.1:9090 and :8080 while they are free, so that a test listening on a
    default port fails at once (and a bare ``dronenav fly`` under test moves to free ports); a
    client that connects there is hung up on at once. A port some other program (a ``dronenav
    fly`` of one's own) holds is left to it, and taken over as soon as it is free again; either
    way no test can have it."""

    def __init__(self) -> None:
        self._sockets: dict[int, socket.socket] = {}
        self._closing = threading.Event()

    @property
    def held(self) -> tuple[int, ...]:
        """The default ports held here (the others are some other program's)."""
        return tuple(sorted(self._sockets))

    def hold_free_ones(self) -> None:
        for port in DEFAULT_PORTS:
            if port in self._sockets:
                continue
            # listening, as the project's servers bind (SO_REUSEADDR, so that connections left
            # in TIME_WAIT do not keep it out): only a listening socket keeps them from binding
            sock = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
            sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
            try:
                sock.bind(("127.0.0.1", port))
                sock.listen()
            except OSError:
                sock.close()  # another program's for now
                continue
            sock.settimeout(0.2)
            self._sockets[port] = sock
            threading.Thread(
                target=self._hang_up, args=(sock,), name=f"guard-{port}", daemon=True
            ).start()

    def _hang_up(self, sock: socket.socket) -> None:
        while not self._closing.is_set():
            try:
                client, _ = sock.accept()
            except TimeoutError:
                continue
            except OSError:
                return  # closed
            client.close()

    def release(self) -> None:
        self._closing.set()
        for sock in self._sockets.values():
            sock.close()
        self._sockets.clear()


@pytest.fixture(scope="session")
def default_port_guard() -> Iterator[DefaultPortGuard]:
    guard = DefaultPortGuard()
    try:
        yield guard
    finally:
        guard.release()


@pytest.fixture(autouse=True)
def default_ports_held(default_port_guard: DefaultPortGuard) -> tuple[int, ...]:
    """Before every test, the default ports that are free are taken (see DefaultPortGuard);
    the ports held here."""
    default_port_guard.hold_free_ones()
    return default_port_guard.held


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
