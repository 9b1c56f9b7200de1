"""One roscore for the ros1 tests of a session."""

from __future__ import annotations

from collections.abc import Iterator

import pytest

from tests.ros1.roscore import require_ros1, roscore


@pytest.fixture(scope="session")
def master_uri(tmp_path_factory: pytest.TempPathFactory) -> Iterator[str]:
    require_ros1()
    with roscore(tmp_path_factory.mktemp("roscore")) as uri:
        yield uri
