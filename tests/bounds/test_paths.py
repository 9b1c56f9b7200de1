"""Paths: ``/change_map`` tells nothing about files that are no map, devices and fifos are
named as such (and never read), and map names with dots are their own."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

from dronenav.graph import LocalGraph
from dronenav.maps import MapError, NotAMapFileError, load_map, read_metadata, resolve_map
from dronenav.msgs import LoadMap, LoadMapRequest, LoadMapResponse
from dronenav.nodes.map_server import MapServer
from dronenav.web.maps_api import parse_upload, save_upload
from tests.bounds.attacks import map_yaml
from tests.nodes.helpers import Probe
from tests.support import ROOT
from tests.web.uploads import sample_cells, upload_body


@pytest.fixture
def fifo(tmp_path: Path) -> Path:
    path = tmp_path / "pipe.yaml"
    os.mkfifo(path)
    return path


def _change_map(graph: LocalGraph, probe: Probe, url: str) -> tuple[int, str]:
    before = len(probe.logs)
    response = graph.call_service("/change_map", LoadMap, LoadMapRequest(map_url=url))
    assert isinstance(response, LoadMapResponse)
    graph.spin(0.05)
    lines = [e.msg for e in probe.logs[before:] if e.name == "/map_server"]
    assert len(lines) == 1, lines
    return response.result, lines[0].replace(repr(url), "<url>")


def test_change_map_answers_alike_whatever_is_at_a_path(tmp_path: Path, fifo: Path) -> None:
    secret = tmp_path / "id_rsa"
    secret.write_text("-----BEGIN KEY-----\nhunter2: [x\n")
    mapping = tmp_path / "config.yaml"
    mapping.write_text("token: hunter2\n")
    folder = tmp_path / "folder"
    folder.mkdir()
    graph = LocalGraph()
    MapServer(graph, args=("small0",))
    probe = Probe(graph)
    urls = [
        str(tmp_path / "nothing-here"),
        str(tmp_path / "nothing" / "deeper.yaml"),
        str(secret),
        str(folder),
        str(fifo),
        "/dev/zero",
        str(secret / "below-a-file"),
        "x" * 300,  # a name too long for the file system
        str(mapping),  # a YAML mapping with none of a map's keys
    ]
    answers = {_change_map(graph, probe, url) for url in urls}
    assert answers == {
        (
            LoadMapResponse.RESULT_MAP_DOES_NOT_EXIST,
            "change_map: cannot load <url>, keeping the map: no map file there "
            "(a map YAML file or a packaged map's name)",
        )
    }
    assert "hunter2" not in probe.log_text()


def test_change_map_still_names_a_map_files_own_error(tmp_path: Path) -> None:
    path = map_yaml(tmp_path, resolution="1e-320")
    graph = LocalGraph()
    MapServer(graph, args=("small0",))
    probe = Probe(graph)
    result, line = _change_map(graph, probe, str(path))
    assert result == LoadMapResponse.RESULT_INVALID_MAP_METADATA
    assert "resolution must lie in [0.001, 1000] metres per cell, got 1e-320" in line


def test_devices_and_fifos_are_not_regular_files(tmp_path: Path, fifo: Path) -> None:
    with pytest.raises(NotAMapFileError, match="/dev/zero: map file is not a regular file"):
        resolve_map("/dev/zero")
    with pytest.raises(NotAMapFileError, match=r"is not a regular file \(a character device\)"):
        read_metadata("/dev/zero")
    with pytest.raises(
        NotAMapFileError, match=r"pipe.yaml: map file is not a regular file \(a fifo\)"
    ):
        read_metadata(fifo)
    for image in ("/dev/zero", str(fifo)):
        path = map_yaml(tmp_path, image=image)
        with pytest.raises(MapError, match=f"{image}: image file is not a regular file"):
            load_map(path)


def test_map_info_on_a_fifo_returns_at_once(fifo: Path) -> None:
    done = subprocess.run(
        [sys.executable, "-m", "dronenav", "map", "info", str(fifo)],
        capture_output=True,
        text=True,
        timeout=60,  # reading the fifo would block for ever
        cwd=ROOT,
        check=False,
    )
    assert done.returncode == 2
    assert done.stderr.strip().endswith("map file is not a regular file (a fifo)")


def test_a_name_with_a_dot_is_its_own_map(tmp_path: Path) -> None:
    cells = sample_cells()
    save_upload(parse_upload(upload_body(cells, name="medium0")), tmp_path)
    entry = save_upload(parse_upload(upload_body(cells, name="medium0.x")), tmp_path)
    assert entry["yaml"] == str(tmp_path / "medium0.x.yaml")
    assert (tmp_path / "medium0.x.png").is_file() and (tmp_path / "medium0.png").is_file()
