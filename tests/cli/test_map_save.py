"""``dronenav map save``: the map a running stack publishes, written like map_saver."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from dronenav.graph import Node
from dronenav.maps import grid_to_array, load_map, make_grid
from dronenav.msgs import OccupancyGrid
from tests.cli.bridge_cli import run_cli
from tests.web.bridge_stack import running_stack

pytestmark = pytest.mark.bridge


def test_saves_the_published_map_and_says_when_none_comes(
    capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    cells = np.full((4, 6), -1, dtype=np.int8)
    cells[1, :4] = 0
    cells[2, 3] = 100
    with running_stack() as stack:
        node = Node("sensed_map", stack.graph)
        pub = node.create_publisher("/map", OccupancyGrid, latch=True)
        pub.publish(make_grid(cells, 0.5, (-1.0, -1.0, 0.0)))
        port = str(stack.port)
        out = tmp_path / "sensed.yaml"
        done = run_cli(capsys, "map", "save", str(out), "--port", port)
        assert done.status == 0, done.err
        assert "wrote" in done.out
        saved = load_map(out)
        assert (saved.info.width, saved.info.height, saved.info.resolution) == (6, 4, 0.5)
        assert (grid_to_array(saved) == np.where(cells > 50, 100, cells)).all()
        again = run_cli(capsys, "map", "save", str(out), "--port", port)
        assert again.status != 0 and "--force" in again.err
        none = run_cli(
            capsys,
            "map",
            "save",
            str(tmp_path / "x"),
            "--port",
            port,
            "--topic",
            "/nomap",
            "--timeout",
            "0.5",
        )
        assert none.status != 0 and "no map arrived on /nomap" in none.err
        node.close()
