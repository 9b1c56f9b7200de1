"""The page's HTTP server: static files, config, map list, map files (no escape), saving maps."""

from __future__ import annotations

import base64
import http.client
import json
import os
import socket
import sys
import threading
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from dronenav.maps import load_map_array, packaged_maps
from dronenav.web.server import WebConfig, WebServer, port_is_free
from tests.support import free_port
from tests.web.uploads import sample_cells, upload_body


@pytest.fixture
def maps_dir(tmp_path: Path) -> Path:
    return tmp_path / "my-maps"


@pytest.fixture
def server(maps_dir: Path) -> Iterator[WebServer]:
    web = WebServer(
        WebConfig(bridge_port=9191, maps_dir=maps_dir, port=0, planners=("astar", "dijkstra"))
    )
    web.start()
    yield web
    web.stop()


def request(
    web: WebServer,
    method: str,
    path: str,
    body: Any = None,
    raw: bytes | None = None,
    headers: dict[str, str] | None = None,
) -> tuple[int, dict[str, str], bytes]:
    conn = http.client.HTTPConnection("127.0.0.1", web.port, timeout=10)
    data = raw if raw is not None else (None if body is None else json.dumps(body).encode())
    if headers is None:
        headers = {"Content-Type": "application/json"} if data is not None else {}
    conn.request(method, path, body=data, headers=headers)
    resp = conn.getresponse()
    payload = resp.read()
    conn.close()
    return resp.status, {k.lower(): v for k, v in resp.getheaders()}, payload


def get_json(web: WebServer, path: str) -> tuple[int, Any]:
    status, _, payload = request(web, "GET", path)
    return status, json.loads(payload)


def test_page_and_modules_are_served_with_their_types(server: WebServer) -> None:
    status, headers, body = request(server, "GET", "/")
    assert status == 200
    assert headers["content-type"].startswith("text/html")
    assert b'<script type="module" src="/static/main.js">' in body
    for module in ("main.js", "ros.js", "view.js", "editor.js", "graph.js", "log.js"):
        status, headers, body = request(server, "GET", f"/static/{module}")
        assert status == 200, module
        # browsers refuse ES modules served with another type
        assert headers["content-type"].startswith("text/javascript"), module
        assert len(body) > 500


def test_config_tells_the_page_where_the_bridge_is(server: WebServer, maps_dir: Path) -> None:
    status, config = get_json(server, "/config.json")
    assert status == 200
    assert config["bridge_port"] == 9191
    assert config["planners"] == ["astar", "dijkstra"]
    assert config["maps_dir"] == str(maps_dir)
    assert config["altitude"] == 5.0


def test_map_list_has_the_packaged_maps_and_the_maps_folder(
    server: WebServer, maps_dir: Path
) -> None:
    maps_dir.mkdir()
    (maps_dir / "sub").mkdir()
    (maps_dir / "mine.yaml").write_text("image: mine.png\n")
    (maps_dir / "sub" / "deep.yaml").write_text("image: deep.png\n")
    (maps_dir / "notes.txt").write_text("not a map")
    status, maps = get_json(server, "/api/maps")
    assert status == 200
    packaged = [m for m in maps if m["root"] == "packaged"]
    assert sorted(m["name"] for m in packaged) == packaged_maps()
    gap = next(m for m in packaged if m["name"] == "gap")
    assert gap["map_url"] == "gap.yaml"  # /change_map takes packaged maps by name
    assert gap["file_url"] == "/maps/packaged/gap.yaml"
    mine = [m for m in maps if m["root"] == "maps"]
    assert [m["path"] for m in mine] == ["mine.yaml", "sub/deep.yaml"]
    assert mine[0]["map_url"] == str((maps_dir / "mine.yaml").resolve())


def test_map_files_are_served(server: WebServer) -> None:
    status, headers, body = request(server, "GET", "/maps/packaged/gap.yaml")
    assert headers["content-type"].startswith("text/plain")
    assert status == 200
    assert b"resolution" in body
    status, maps = get_json(server, "/api/map?id=packaged/gap.yaml")
    assert status == 200
    loaded = load_map_array("gap")
    assert (maps["width"], maps["height"]) == (loaded.width, loaded.height)
    cells = np.frombuffer(base64.b64decode(maps["cells"]), dtype=np.int8)
    assert np.array_equal(cells, loaded.cells.ravel())


@pytest.mark.parametrize(
    "path",
    [
        "/maps/maps/../secret.yaml",
        "/maps/maps/%2e%2e/secret.yaml",
        "/maps/maps/sub/../../secret.yaml",
        "/maps/packaged/..%2f..%2f..%2fsecret.yaml",
        "/maps/maps//etc/passwd",
        "/maps/maps/link/secret.yaml",
        "/maps/maps/%5c..%5csecret.yaml",
        "/api/map?id=maps/../secret.yaml",
        "/static/../server.py",
        "/static/%2e%2e/server.py",
    ],
)
def test_paths_leaving_the_folders_are_refused(
    server: WebServer, maps_dir: Path, tmp_path: Path, path: str
) -> None:
    maps_dir.mkdir()
    (maps_dir / "sub").mkdir()
    secret = tmp_path / "secret.yaml"
    secret.write_text("image: secret.png  # outside the maps folder\n")
    os.symlink(tmp_path, maps_dir / "link")  # a link out of the folder
    status, _, body = request(server, "GET", path)
    assert status == 403, (path, body)
    assert b"secret.png" not in body
    assert "refused" in json.loads(body)["error"]


def test_unknown_root_and_non_map_files(server: WebServer, maps_dir: Path) -> None:
    maps_dir.mkdir()
    (maps_dir / "notes.txt").write_text("x")
    assert request(server, "GET", "/maps/home/x.yaml")[0] == 404
    assert request(server, "GET", "/maps/maps/notes.txt")[0] == 403
    assert request(server, "GET", "/maps/maps/missing.yaml")[0] == 404
    assert request(server, "GET", "/nothing")[0] == 404


def test_save_writes_a_map_that_loads_back(server: WebServer, maps_dir: Path) -> None:
    cells = sample_cells()
    status, _, body = request(server, "POST", "/api/maps", upload_body(cells))
    assert status == 201, body
    entry = json.loads(body)
    assert entry["id"] == "maps/walls.yaml"
    assert Path(entry["yaml"]) == maps_dir / "walls.yaml"
    assert (maps_dir / "walls.png").is_file()
    loaded = load_map_array(maps_dir / "walls.yaml")
    assert np.array_equal(loaded.cells, cells)
    assert loaded.metadata.resolution == 0.5
    assert loaded.metadata.origin == (-2.0, -1.5, 0.0)
    # it is now in the list, with the path /change_map takes
    _, maps = get_json(server, "/api/maps")
    assert {m["map_url"] for m in maps if m["root"] == "maps"} == {entry["map_url"]}


def test_save_never_overwrites_without_being_told(server: WebServer, maps_dir: Path) -> None:
    first = sample_cells()
    assert request(server, "POST", "/api/maps", upload_body(first))[0] == 201
    second = np.full_like(first, 100)
    status, _, body = request(server, "POST", "/api/maps", upload_body(second))
    assert status == 409
    assert "already exists" in json.loads(body)["error"]
    assert np.array_equal(load_map_array(maps_dir / "walls.yaml").cells, first)
    status, _, _ = request(server, "POST", "/api/maps", upload_body(second, overwrite=True))
    assert status == 201
    assert np.array_equal(load_map_array(maps_dir / "walls.yaml").cells, second)


def test_bad_posts_answer_400_and_write_nothing(server: WebServer, maps_dir: Path) -> None:
    status, _, body = request(server, "POST", "/api/maps", raw=b"{not json")
    assert status == 400
    assert "not JSON" in json.loads(body)["error"]
    status, _, _ = request(server, "POST", "/api/maps", upload_body(sample_cells(), name="../x"))
    assert status == 400
    assert not maps_dir.exists() or not any(maps_dir.iterdir())
    assert request(server, "POST", "/api/other", {"a": 1})[0] == 404


def test_a_taken_port_is_a_clear_error(server: WebServer, maps_dir: Path) -> None:
    other = WebServer(WebConfig(bridge_port=9090, maps_dir=maps_dir, port=server.port))
    with pytest.raises(Exception, match=f"cannot listen on 127.0.0.1:{server.port}"):
        other.start()


def test_a_thread_that_cannot_start_leaves_no_socket_and_stop_returns(
    maps_dir: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    port = free_port()
    web = WebServer(WebConfig(bridge_port=9090, maps_dir=maps_dir, port=port))

    def no_thread(self: threading.Thread) -> None:
        raise RuntimeError("can't start new thread")

    with monkeypatch.context() as patched:
        patched.setattr(threading.Thread, "start", no_thread)
        with pytest.raises(RuntimeError, match="can't start new thread"):
            web.start()
    assert port_is_free("127.0.0.1", port)
    stopping = threading.Thread(target=web.stop, daemon=True)
    stopping.start()
    stopping.join(timeout=5)
    assert not stopping.is_alive(), "stop() waited for a server loop that never ran"


def port_left_in_time_wait() -> int:
    """A port whose server just stopped after one connection, so that a socket of it waits in
    TIME_WAIT (the server closed first), as after stopping ``dronenav fly``."""
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as listener:
        # as http.server and asyncio's servers do
        listener.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        listener.bind(("127.0.0.1", 0))
        listener.listen()
        port = int(listener.getsockname()[1])
        with socket.create_connection(("127.0.0.1", port)) as client:
            accepted, _ = listener.accept()
            accepted.close()
            assert client.recv(1) == b""  # the server's FIN has arrived
    return port


@pytest.mark.skipif(sys.platform == "win32", reason="TIME_WAIT binding rules are POSIX ones")
def test_a_port_left_in_time_wait_is_free(maps_dir: Path) -> None:
    port = port_left_in_time_wait()
    assert port_is_free("127.0.0.1", port)
    # and a server really starts there, which is what the answer promises
    web = WebServer(WebConfig(bridge_port=9090, maps_dir=maps_dir, port=port))
    web.start()
    try:
        assert not port_is_free("127.0.0.1", port)
    finally:
        web.stop()


def test_posts_from_other_sites_are_refused(server: WebServer, maps_dir: Path) -> None:
    body = json.dumps(upload_body(sample_cells())).encode()
    # what a form on another site can send without asking first
    status, _, _ = request(
        server, "POST", "/api/maps", raw=body, headers={"Content-Type": "text/plain"}
    )
    assert status == 415
    status, _, reply = request(
        server,
        "POST",
        "/api/maps",
        raw=body,
        headers={"Content-Type": "application/json", "Origin": "http://evil.example"},
    )
    assert status == 403
    assert "another site" in json.loads(reply)["error"]
    assert not maps_dir.exists() or not any(maps_dir.iterdir())
    own = f"http://127.0.0.1:{server.port}"
    status, _, _ = request(
        server, "POST", "/api/maps", raw=body,
        headers={"Content-Type": "application/json", "Origin": own},
    )  # fmt: skip
    assert status == 201
