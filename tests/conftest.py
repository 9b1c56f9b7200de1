"""Shared fixtures."""

from __future__ import annotations

import errno
import socket
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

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


def refuse_default_ports(bind: Callable[..., None]) -> Callable[..., None]:
    """``socket.socket.bind`` that fails at once, as for a port in use, on a default port."""

    def guarded_bind(sock: socket.socket, address: Any) -> None:
        inet = sock.family in (socket.AF_INET, socket.AF_INET6)
        if inet and isinstance(address, tuple) and address[1:2] and address[1] in DEFAULT_PORTS:
            raise OSError(
                errno.EADDRINUSE,
                f"port {address[1]} is a default port of dronenav fly: no test binds it",
            )
        bind(sock, address)

    return guarded_bind


@pytest.fixture(scope="session", autouse=True)
def default_ports_refused() -> Iterator[None]:
    """For the whole run, a bind of 9090 or 8080 in this process fails at once (EADDRINUSE), so
    that a test listening on a default port fails and an in-process server asked for none moves
    to free ports, while the machine's default ports stay free for the user's own ``dronenav
    fly``: the suite never listens on them. A child process gives its servers free ports, or
    runs in a network namespace of its own (tests/cli/test_fly.py)."""
    with pytest.MonkeyPatch.context() as patch:
        patch.setattr(socket.socket, "bind", refuse_default_ports(socket.socket.bind))
        yield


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
