"""Who may connect to the bridge and the page: another site's page, a DNS-rebinding page and a
client without the token are refused; this machine's clients, the page and what the options
allow get in.

Each refusal reproduces an attack on loopback: a web page open in the user's browser that opens
ws://127.0.0.1:PORT (its Origin is its own site, or ``null`` from a sandboxed frame), or a page
whose own name resolves to 127.0.0.1 (then it picks Host and Origin both).
"""

from __future__ import annotations

import http.client
import json
import logging
import re
import socket
import threading
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import pytest
import roslibpy
import websockets.sync.client
from websockets.exceptions import InvalidStatus

from dronenav.errors import DronenavError
from dronenav.graph import open_transport
from dronenav.stack import PageOptions, Stack, StackOptions
from dronenav.web.access import Access, Offered, is_loopback, token_cookie_name
from dronenav.web.bridge import BridgeError, RosbridgeServer
from dronenav.web.server import WebConfig, WebServer
from tests.web.bridge_stack import EMPTY_PLAN, FakeGps
from tests.web.uploads import sample_cells, upload_body

pytestmark = pytest.mark.bridge

EVIL = "http://evil.example"


@contextmanager
def stack_with_page(tmp_path: Path, **options: Any) -> Iterator[Stack]:
    """The bridge and the page on free ports, with a node serving ``/fake_gps/enable``."""
    page = PageOptions(maps_dir=tmp_path / "maps", http_port=0)
    settings = {"bridge_port": 0, "page": page} | options
    stack = Stack(EMPTY_PLAN, StackOptions(**settings), extra_nodes=[FakeGps])
    with stack.start():
        yield stack


def untouched(stack: Stack) -> bool:
    """Whether no client has called ``/fake_gps/enable`` (which turns it off)."""
    gps = stack.extra_nodes[0]
    assert isinstance(gps, FakeGps)
    return gps.enabled


def bridge_port(stack: Stack) -> int:
    assert stack.bridge is not None
    return stack.bridge.port


def page_port(stack: Stack) -> int:
    assert stack.web is not None
    return stack.web.port


def handshake(
    port: int,
    *,
    origin: str | None = None,
    host: str | None = None,
    path: str = "/",
    headers: dict[str, str] | None = None,
) -> tuple[int, str]:
    """Open the WebSocket as a browser would (``host``: the name in the URL, so the Host
    header; the TCP connection always goes to 127.0.0.1) and turn ``/fake_gps`` off through
    it: (101, the service's answer) when let in, else (status, the refusal's body)."""
    sock = socket.create_connection(("127.0.0.1", port), timeout=10)
    url = f"ws://{host or f'127.0.0.1:{port}'}{path}"
    try:
        with websockets.sync.client.connect(
            url,
            sock=sock,
            origin=origin,  # type: ignore[arg-type]
            additional_headers=headers,
            open_timeout=10,
            proxy=None,
        ) as ws:
            call = {"service": "/fake_gps/enable", "args": {"data": False}}
            ws.send(json.dumps({"op": "call_service", "id": "1", **call}))
            return 101, str(ws.recv(timeout=10))
    except InvalidStatus as exc:
        return exc.response.status_code, bytes(exc.response.body or b"").decode()
    finally:
        sock.close()


def http_request(
    port: int,
    method: str,
    path: str,
    *,
    host: str | None = None,
    origin: str | None = None,
    body: Any = None,
    headers: dict[str, str] | None = None,
) -> tuple[int, dict[str, str], bytes]:
    conn = http.client.HTTPConnection("127.0.0.1", port, timeout=10)
    sent = dict(headers or {})
    if origin is not None:
        sent["Origin"] = origin
    data = None
    if body is not None:
        data = json.dumps(body).encode()
        sent["Content-Type"] = "application/json"
    conn.putrequest(method, path, skip_host=True)
    conn.putheader("Host", host or f"127.0.0.1:{port}")
    for name, value in sent.items():
        conn.putheader(name, value)
    if data is not None:
        conn.putheader("Content-Length", str(len(data)))
    conn.endheaders(data)
    resp = conn.getresponse()
    payload = resp.read()
    conn.close()
    return resp.status, {k.lower(): v for k, v in resp.getheaders()}, payload


def saved(maps_dir: Path) -> list[str]:
    return sorted(p.name for p in maps_dir.iterdir()) if maps_dir.exists() else []


# --- the bridge: attacks -----------------------------------------------------------------------


def test_a_page_of_another_site_cannot_open_the_bridge(
    tmp_path: Path, caplog: pytest.LogCaptureFixture
) -> None:
    with stack_with_page(tmp_path) as stack, caplog.at_level(logging.WARNING):
        status, body = handshake(bridge_port(stack), origin=EVIL)
        assert untouched(stack)
    assert status == 403
    assert body.strip() == (
        "refused: Origin 'http://evil.example' is another site, not the stack's page "
        "(allow a site with --allow-origin)"
    )
    assert "\n" not in body.strip()
    logged = [r.getMessage() for r in caplog.records if r.name == "dronenav.web.bridge"]
    assert len(logged) == 1 and "Origin 'http://evil.example'" in logged[0], logged


def test_origin_null_is_refused(tmp_path: Path) -> None:
    with stack_with_page(tmp_path) as stack:
        status, body = handshake(bridge_port(stack), origin="null")
        assert untouched(stack)
    assert status == 403
    assert "Origin 'null' (a sandboxed frame or a local file)" in body


def test_a_page_on_another_port_of_this_machine_is_another_site(tmp_path: Path) -> None:
    with stack_with_page(tmp_path) as stack:
        status, body = handshake(
            bridge_port(stack), origin=f"http://127.0.0.1:{page_port(stack) + 1}"
        )
    assert status == 403 and "another site" in body


def test_a_rebinding_host_is_refused(tmp_path: Path, caplog: pytest.LogCaptureFixture) -> None:
    with stack_with_page(tmp_path) as stack, caplog.at_level(logging.WARNING):
        port = bridge_port(stack)
        # the attacker's name resolves to 127.0.0.1, and its page's origin matches its Host
        status, body = handshake(
            port, host=f"evil.example:{port}", origin=f"http://evil.example:{page_port(stack)}"
        )
        status_alone, _ = handshake(port, host=f"evil.example:{port}")
        assert untouched(stack)
    assert (status, status_alone) == (403, 403)
    assert body.strip() == (
        f"refused: Host 'evil.example:{port}' is not this server's name "
        "(127.0.0.1, localhost, [::1]; add one with --allow-host)"
    )
    logged = [r.getMessage() for r in caplog.records if r.name == "dronenav.web.bridge"]
    assert any(f"Host 'evil.example:{port}'" in line for line in logged), logged


def test_a_long_header_is_cut_short_in_the_log(
    tmp_path: Path, caplog: pytest.LogCaptureFixture
) -> None:
    with stack_with_page(tmp_path) as stack, caplog.at_level(logging.WARNING):
        status, body = handshake(bridge_port(stack), origin="http://" + "x" * 5000 + ".example")
    assert status == 403
    line = next(r.getMessage() for r in caplog.records if r.name == "dronenav.web.bridge")
    assert len(line) < 400 and "xxx...'" in line
    assert len(body) < 300


# --- the bridge: who gets in -------------------------------------------------------------------


def test_this_machines_clients_and_the_page_get_in(tmp_path: Path) -> None:
    with stack_with_page(tmp_path) as stack:
        port, page = bridge_port(stack), page_port(stack)
        for origin in (
            None,
            f"http://127.0.0.1:{page}",
            f"http://localhost:{page}",
            f"http://[::1]:{page}",
        ):
            status, answer = handshake(port, origin=origin)
            assert status == 101, (origin, answer)
            assert json.loads(answer)["result"] is True
        for host in (
            f"127.0.0.1:{port}",
            "127.0.0.1",
            f"localhost:{port}",
            "localhost",
            f"[::1]:{port}",
            "[::1]",
        ):
            assert handshake(port, host=host)[0] == 101, host
        # what `dronenav topic list` does (no Origin)
        with open_transport("rosbridge", port=port) as transport:
            assert "/uav/sensors/gps" in transport.topic_types()
        # roslibpy: no Origin either
        ros = roslibpy.Ros("127.0.0.1", port)
        try:
            ros.run(timeout=10)
            assert ros.is_connected
            assert "/uav/sensors/gps" in ros.get_topics()
        finally:
            ros.close()


def test_allowed_origins_and_hosts_get_in(tmp_path: Path) -> None:
    options = {
        "allow_origins": ("https://app.foxglove.dev",),
        "allow_hosts": ("drone.lan", "tunnel:19999"),
    }
    with stack_with_page(tmp_path, **options) as stack:
        port, page = bridge_port(stack), page_port(stack)
        assert handshake(port, origin="https://app.foxglove.dev")[0] == 101
        assert handshake(port, origin="https://app.foxglove.dev:443")[0] == 101
        assert handshake(port, origin="http://app.foxglove.dev")[0] == 403  # another scheme
        assert handshake(port, host=f"drone.lan:{port}")[0] == 101
        assert handshake(port, host="drone.lan", origin=f"http://drone.lan:{page}")[0] == 101
        assert handshake(port, host="tunnel:19999")[0] == 101
        assert handshake(port, host=f"tunnel:{port}")[0] == 403  # only the port it was given
        assert handshake(port, host=f"evil.example:{port}")[0] == 403


def test_bad_allow_options_are_one_line_errors() -> None:
    with pytest.raises(DronenavError, match=r"^--allow-origin 'app.foxglove.dev' is not an origin"):
        StackOptions(allow_origins=("app.foxglove.dev",))
    with pytest.raises(DronenavError, match=r"^--allow-host 'a/b' is not a host name"):
        StackOptions(allow_hosts=("a/b",))
    with pytest.raises(DronenavError, match=r"^--token must be a non-empty word"):
        StackOptions(token="two words")


# --- the page's HTTP server --------------------------------------------------------------------


def test_the_http_api_refuses_other_sites_and_rebinding_hosts(tmp_path: Path) -> None:
    maps_dir = tmp_path / "maps"
    upload = upload_body(sample_cells(), name="pwned")
    with stack_with_page(tmp_path) as stack:
        port = page_port(stack)
        rebinding = {"host": f"evil.example:{port}", "origin": f"http://evil.example:{port}"}
        for asked in (
            {"origin": EVIL},
            {"origin": "null"},
            rebinding,
            {"host": f"evil.example:{port}"},
        ):
            status, _, reply = http_request(port, "POST", "/api/maps", body=upload, **asked)
            assert status == 403, asked
            assert json.loads(reply)["error"].startswith("refused: "), reply
            status, _, reply = http_request(port, "GET", "/config.json", **asked)
            assert status == 403, asked
            assert b"maps_dir" not in reply
        assert saved(maps_dir) == []
        status, _, reply = http_request(port, "GET", "/", host=f"evil.example:{port}")
        assert status == 403 and b"not this server's name" in reply
        # the page itself, and a client without an Origin
        status, _, reply = http_request(port, "GET", "/config.json")
        assert status == 200 and json.loads(reply)["maps_dir"] == str(maps_dir)
        own = f"http://localhost:{port}"
        status, _, reply = http_request(
            port, "POST", "/api/maps", body=upload, origin=own, host=f"localhost:{port}"
        )
        assert status == 201, reply
    assert saved(maps_dir) == ["pwned.png", "pwned.yaml"]


def test_the_http_server_takes_the_allowed_host_and_origin(tmp_path: Path) -> None:
    options = {"allow_origins": ("https://app.foxglove.dev",), "allow_hosts": ("drone.lan",)}
    with stack_with_page(tmp_path, **options) as stack:
        port = page_port(stack)
        assert (
            http_request(port, "GET", "/config.json", origin="https://app.foxglove.dev")[0] == 200
        )
        status, _, _ = http_request(
            port, "GET", "/config.json", host="drone.lan", origin=f"http://drone.lan:{port}"
        )
        assert status == 200


# --- the token ---------------------------------------------------------------------------------


def test_loopback_needs_no_token_and_a_wildcard_bind_cannot_do_without() -> None:
    assert is_loopback("127.0.0.1") and is_loopback("localhost") and is_loopback("::1")
    assert is_loopback("127.0.0.2")
    assert not is_loopback("0.0.0.0") and not is_loopback("::") and not is_loopback("192.0.2.1")
    assert Access.serving("127.0.0.1").token is None
    made = Access.serving("0.0.0.0").token
    assert made is not None and len(made) >= 40 and made != Access.serving("0.0.0.0").token
    assert Access.serving("0.0.0.0", token="given").token == "given"
    from dronenav.graph import Clock, ClockMode, LocalGraph

    graph = LocalGraph(Clock(ClockMode.WALL))
    with pytest.raises(BridgeError, match="beyond this machine, needs a token"):
        RosbridgeServer(graph, host="0.0.0.0", port=0).start()
    web = WebServer(WebConfig(bridge_port=1, maps_dir=Path("unused"), host="0.0.0.0", port=0))
    with pytest.raises(DronenavError, match="beyond this machine, needs a token"):
        web.start()


@pytest.fixture
def exposed(tmp_path: Path) -> Iterator[Stack]:
    """A stack bound to every address (so beyond loopback), reached here through 127.0.0.1."""
    with stack_with_page(tmp_path, host="0.0.0.0") as stack:
        yield stack


def test_beyond_loopback_the_bridge_needs_the_token(exposed: Stack) -> None:
    token = exposed.token
    assert token is not None
    port = bridge_port(exposed)
    status, body = handshake(port)
    assert status == 403 and body.startswith("refused: no token; give the stack's token")
    assert handshake(port, path="/?token=wrong")[0] == 403
    assert handshake(port, headers={"Authorization": "token wrong"})[0] == 403
    assert handshake(port, path=f"/?token={token}")[0] == 101
    assert handshake(port, headers={"Authorization": f"token {token}"})[0] == 101
    # reached under any name (the token guards it), from the page under that name
    page = page_port(exposed)
    at_lan = {"host": f"drone.lan:{port}", "path": f"/?token={token}"}
    assert handshake(port, origin=f"http://drone.lan:{page}", **at_lan)[0] == 101
    assert handshake(port, origin=EVIL, **at_lan)[0] == 403
    ros = roslibpy.Ros(exposed.access.with_token(f"ws://127.0.0.1:{port}"))
    try:
        ros.run(timeout=10)
        assert ros.is_connected and "/uav/sensors/gps" in ros.get_topics()
    finally:
        ros.close()
    assert exposed.url == f"http://127.0.0.1:{page}/?token={token}"
    # the page opened without its token in the address still has the cookie its server set
    cookie = {"Cookie": f"{token_cookie_name(page)}={token}"}
    assert handshake(port, origin=f"http://127.0.0.1:{page}", headers=cookie)[0] == 101
    cookie = {"Cookie": f"{token_cookie_name(page + 1)}={token}"}  # another page's: not read
    assert handshake(port, headers=cookie)[0] == 403


def test_beyond_loopback_the_page_needs_the_token(exposed: Stack, tmp_path: Path) -> None:
    token = exposed.token
    assert token is not None
    port = page_port(exposed)
    upload = upload_body(sample_cells(), name="pwned")
    for path in ("/", "/static/main.js", "/config.json", "/api/maps"):
        status, _, reply = http_request(port, "GET", path)
        assert status == 403 and b"no token" in reply, path
    assert http_request(port, "POST", "/api/maps", body=upload)[0] == 403
    assert http_request(port, "GET", "/config.json?token=nope")[0] == 403
    assert saved(tmp_path / "maps") == []
    assert (
        http_request(port, "GET", "/config.json", headers={"Authorization": f"token {token}"})[0]
        == 200
    )
    # opening the page with its token sets the cookie its files and requests then carry
    status, headers, _ = http_request(port, "GET", f"/?token={token}")
    assert status == 200
    cookie = headers["set-cookie"]
    assert cookie.startswith(f"{token_cookie_name(port)}={token};")
    assert "HttpOnly" in cookie and "SameSite=Strict" in cookie
    jar = {"Cookie": cookie.split(";")[0]}
    assert http_request(port, "GET", "/static/main.js", headers=jar)[0] == 200
    status, _, _ = http_request(
        port, "POST", "/api/maps", body=upload, headers=jar, origin=f"http://127.0.0.1:{port}"
    )
    assert status == 201
    assert (
        http_request(port, "GET", "/", headers={"Cookie": f"{token_cookie_name(port)}=nope"})[0]
        == 403
    )


def test_a_token_given_on_loopback_is_required(tmp_path: Path) -> None:
    with stack_with_page(tmp_path, token="s3cret") as stack:
        port = bridge_port(stack)
        assert handshake(port)[0] == 403
        assert handshake(port, path="/?token=s3cret")[0] == 101
        assert stack.url.endswith("/?token=s3cret")
        assert http_request(page_port(stack), "GET", "/config.json")[0] == 403


def test_offered_tokens_come_from_the_query_the_header_and_the_cookie() -> None:
    offered = Offered.parse(
        ["h"],
        [],
        query="a=1&token=q",
        authorizations=["token  h ", "Basic xyz"],
        cookies=["other=1; dronenav-token-1=c", "bad cookie \x00"],
        cookie_names=("dronenav-token-1",),
    )
    assert offered.tokens == ("q", "h", "c")


# --- the browser -------------------------------------------------------------------------------

EVIL_PAGE = """<!doctype html><script>
const ws = new WebSocket("ws://127.0.0.1:%d");
ws.onopen = () => { document.title = "open"; };
ws.onerror = () => { document.title = "refused"; };
</script>"""


@contextmanager
def evil_site(bridge: int) -> Iterator[str]:
    """Another site, on this machine: a page that tries to open the bridge."""
    import http.server

    body = (EVIL_PAGE % bridge).encode()

    class Page(http.server.BaseHTTPRequestHandler):
        def do_GET(self) -> None:
            self.send_response(200)
            self.send_header("Content-Type", "text/html")
            self.send_header("Content-Length", str(len(body)))
            self.end_headers()
            self.wfile.write(body)

        def log_message(self, format: str, *args: Any) -> None:
            pass

    server = http.server.ThreadingHTTPServer(("127.0.0.1", 0), Page)
    thread = threading.Thread(target=server.serve_forever, daemon=True)
    thread.start()
    try:
        yield f"http://127.0.0.1:{server.server_address[1]}/"
    finally:
        server.shutdown()
        server.server_close()


@pytest.mark.slow
def test_in_a_browser_another_sites_page_cannot_open_the_bridge(
    chromium: Any, fly_page: Any, caplog: pytest.LogCaptureFixture
) -> None:
    put = fly_page("gap.yaml")
    context = chromium.new_context()
    try:
        page = context.new_page()
        with caplog.at_level(logging.WARNING), evil_site(bridge_port(put.stack)) as url:
            page.goto(url)
            page.wait_for_function("() => document.title !== ''", timeout=10_000)
            assert page.title() == "refused"
        assert any("Origin 'http://127.0.0.1:" in r.getMessage() for r in caplog.records)
    finally:
        context.close()
    assert put.js("() => window.dronenav.ros.connected") is True  # the page itself is in


@pytest.mark.slow
def test_in_a_browser_the_page_opened_with_its_token_flies(fly_page: Any) -> None:
    put = fly_page("gap.yaml", host="0.0.0.0")
    assert "/?token=" in put.stack.url
    # fly_page waited for the bridge connection and the map: the token reached both servers
    assert put.js("() => window.dronenav.ros.connected") is True
    assert put.js("() => window.dronenav.view.map.width") > 0
    assert put.problems == []


def test_a_server_not_told_where_its_page_is_takes_a_page_of_this_machine() -> None:
    from dronenav.graph import Clock, ClockMode, LocalGraph

    graph = LocalGraph(Clock(ClockMode.WALL))
    gps = FakeGps(graph)
    graph.start()
    try:
        with RosbridgeServer(graph, port=0) as server:
            assert handshake(server.port, origin="http://localhost:1234")[0] == 101
            assert handshake(server.port, origin=EVIL)[0] == 403
            assert handshake(server.port, host=f"evil.example:{server.port}")[0] == 403
    finally:
        gps.close()
        graph.shutdown()


def test_a_stack_without_a_page_takes_no_page(tmp_path: Path) -> None:
    with Stack(EMPTY_PLAN, StackOptions(bridge_port=0), extra_nodes=[FakeGps]).start() as stack:
        port = bridge_port(stack)
        assert handshake(port)[0] == 101
        assert handshake(port, origin="http://127.0.0.1:8080")[0] == 403


# --- the command line --------------------------------------------------------------------------


def test_fly_takes_the_access_options(monkeypatch: pytest.MonkeyPatch) -> None:
    from dronenav.cli import build_parser
    from dronenav.cli.fly import options_from_args

    words = ["fly", "--host", "0.0.0.0", "--allow-host", "drone.lan", "--allow-host", "b:1"]
    words += ["--allow-origin", "https://app.foxglove.dev", "--token", "given"]
    options = options_from_args(build_parser().parse_args(words))
    assert (options.host, options.token) == ("0.0.0.0", "given")
    assert options.allow_hosts == ("drone.lan", "b:1")
    assert options.allow_origins == ("https://app.foxglove.dev",)
    monkeypatch.setenv("DRONENAV_TOKEN", "from-env")
    assert options_from_args(build_parser().parse_args(["fly"])).token == "from-env"
    monkeypatch.setenv("DRONENAV_TOKEN", "")
    assert options_from_args(build_parser().parse_args(["fly"])).token is None


@pytest.mark.slow
def test_run_beyond_loopback_prints_its_token_and_requires_it(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    from tests.launch.helpers import Command

    monkeypatch.setenv("DRONENAV_TOKEN", "from-env")
    command = Command("run", "--host", "0.0.0.0", "--port", "0", "map_server", "gap.yaml")
    try:
        line = command.wait_for("dronenav run: rosbridge serving ")
        match = re.search(r"ws://127\.0\.0\.1:(\d+)/\?token=from-env$", line)
        assert match is not None, line
        port = int(match.group(1))
        assert handshake(port)[0] == 403
        assert handshake(port, path="/?token=from-env")[0] == 101
    finally:
        status, _, err = command.interrupt()
    assert status == 0, err
    assert "rosbridge refused: no token" in err


def test_the_command_line_tools_give_the_token(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    from dronenav.cli import main

    monkeypatch.delenv("DRONENAV_TOKEN", raising=False)
    with stack_with_page(tmp_path, token="s3cret") as stack:
        port = str(bridge_port(stack))
        assert main(["topic", "list", "--port", port]) == 2
        err = capsys.readouterr().err.strip()
        assert err.startswith(f"dronenav topic: error: the stack on 127.0.0.1:{port} refused: no")
        assert err.endswith("(the tools take --token or DRONENAV_TOKEN)") and "\n" not in err
        assert main(["topic", "list", "--port", port, "--token", "wrong"]) == 2
        assert "refused: a wrong token" in capsys.readouterr().err
        assert main(["topic", "list", "--port", port, "--token", "s3cret"]) == 0
        assert "/uav/sensors/gps" in capsys.readouterr().out.split()
        monkeypatch.setenv("DRONENAV_TOKEN", "s3cret")
        assert main(["node", "list", "--port", port]) == 0
        assert "/fake_gps" in capsys.readouterr().out.split()
