"""Who may talk to the stack's servers: the one rule the rosbridge endpoint and the page share.

Any web page open in a browser on this machine may open a WebSocket to ``ws://127.0.0.1:9090``
and send requests to ``http://127.0.0.1:8080``; a page whose own name resolves to 127.0.0.1
(DNS rebinding) even chooses the ``Host`` and ``Origin`` it sends. So every request and every
WebSocket upgrade is checked, in this order:

* ``Host``: one of this machine's loopback names (``127.0.0.1``, ``localhost``, ``[::1]``), the
  address the server is bound to, or a name added with ``--allow-host``; with or without the
  server's own port (a name added as ``NAME:PORT`` allows that port). A server bound to every
  address (``0.0.0.0``) is reached under names it cannot know, so there any ``Host`` passes and
  the token guards it.
* ``Origin``: none (command-line clients and roslibpy send none), the page's own
  (``http://HOST:PAGE_PORT`` for an allowed host), or one added with ``--allow-origin``.
  ``Origin: null`` (sandboxed frames, ``file:`` pages) is refused like any other site.
* token: when the server has one, the client must give it, as the query parameter ``token=``,
  the header ``Authorization: token ...``, or (the page's files) the cookie the page's server
  sets when the page is opened with ``?token=``. A server bound beyond loopback must have one.
"""

from __future__ import annotations

import hmac
import ipaddress
import os
import re
import secrets
import socket
import urllib.parse
from dataclasses import dataclass, field, replace
from http.cookies import CookieError, SimpleCookie

from dronenav.errors import DronenavError

#: The names of this machine every server accepts in ``Host``.
LOOPBACK_NAMES = ("127.0.0.1", "localhost", "::1")
#: Addresses that mean "every interface" when bound.
WILDCARD_HOSTS = ("", "0.0.0.0", "::")
#: Environment variable the command-line tools read the token from.
TOKEN_ENV = "DRONENAV_TOKEN"

_TOKEN_CHARS = re.compile(r"[A-Za-z0-9._~-]+")
_PORT = re.compile(r"[0-9]{1,5}")
_SHOWN = 60  # characters of a refused header a log line shows


def is_loopback(host: str) -> bool:
    """Whether a server bound to ``host`` is reachable from this machine only (an address in
    127.0.0.0/8 or ::1, or a name that resolves only to such)."""
    name = host.strip("[]").lower()
    if name in WILDCARD_HOSTS:
        return False
    if name == "localhost":
        return True
    try:
        return ipaddress.ip_address(name).is_loopback
    except ValueError:
        pass
    try:
        found = socket.getaddrinfo(name, None, proto=socket.IPPROTO_TCP)
    except (OSError, UnicodeError):
        return False  # cannot tell: treat it as exposed
    return bool(found) and all(
        ipaddress.ip_address(str(info[4][0]).split("%")[0]).is_loopback for info in found
    )


def shown(value: str | None) -> str:
    """A header value for a log line or an answer: quoted, cut short, "none" when absent."""
    if value is None:
        return "none"
    return repr(value if len(value) <= _SHOWN else value[:_SHOWN] + "...")


def given_token(flag: str | None) -> str | None:
    """The token a command uses: ``--token``'s value, else ``$DRONENAV_TOKEN``'s (unset or
    empty: none)."""
    return flag if flag is not None else os.environ.get(TOKEN_ENV) or None


def new_token() -> str:
    """A fresh random token (URL-safe, 32 bytes of entropy)."""
    return secrets.token_urlsafe(32)


def _split_host(value: str) -> tuple[str, int | None] | None:
    """``"[::1]:9090"`` -> ``("::1", 9090)``, ``"localhost"`` -> ``("localhost", None)``;
    None when it is no host[:port]."""
    value = value.strip().lower()
    if value.startswith("["):
        name, bracket, rest = value[1:].partition("]")
        if not bracket:
            return None
    elif value.count(":") > 1:
        return None  # an IPv6 address must be bracketed in Host
    else:
        name, colon, digits = value.partition(":")
        rest = colon + digits
    if not name or any(c.isspace() or c in "/?#@[]" for c in name):
        return None
    if not rest:
        return name, None
    if not rest.startswith(":") or not _PORT.fullmatch(rest[1:]):
        return None
    port = int(rest[1:])
    return (name, port) if port <= 65535 else None


def _origin_parts(origin: str) -> tuple[str, str, int] | None:
    """``"http://LocalHost:8080"`` -> ``("http", "localhost", 8080)`` (default ports filled in);
    None when it is not ``scheme://host[:port]``."""
    try:
        url = urllib.parse.urlsplit(origin.strip())
        port = url.port
    except ValueError:
        return None
    if url.scheme not in ("http", "https") or not url.hostname:
        return None
    if url.path not in ("", "/") or url.query or url.fragment or url.username or url.password:
        return None
    return url.scheme, url.hostname.lower(), port or (443 if url.scheme == "https" else 80)


def _format_origin(parts: tuple[str, str, int]) -> str:
    scheme, name, port = parts
    host = f"[{name}]" if ":" in name else name
    default = 443 if scheme == "https" else 80
    return f"{scheme}://{host}" if port == default else f"{scheme}://{host}:{port}"


def _format_host(name: str, port: int | None = None) -> str:
    host = f"[{name}]" if ":" in name else name
    return host if port is None else f"{host}:{port}"


@dataclass(frozen=True)
class Offered:
    """What a client sent that the rule reads: every ``Host`` and ``Origin`` header (a repeated
    one is refused), and the tokens it gave (query, ``Authorization: token``, cookie)."""

    hosts: tuple[str, ...]
    origins: tuple[str, ...] = ()
    tokens: tuple[str, ...] = ()

    @classmethod
    def parse(
        cls,
        hosts: list[str] | tuple[str, ...],
        origins: list[str] | tuple[str, ...],
        *,
        query: str = "",
        authorizations: list[str] | tuple[str, ...] = (),
        cookies: list[str] | tuple[str, ...] = (),
        cookie_names: tuple[str, ...] = (),
    ) -> Offered:
        """From the raw header values and the request's query string; the tokens in the
        cookies named ``cookie_names`` count too."""
        tokens = _query_tokens(query)
        for value in authorizations:
            scheme, _, credential = value.strip().partition(" ")
            if scheme.lower() == "token" and credential.strip():
                tokens.append(credential.strip())
        for value in cookies if cookie_names else ():
            jar: SimpleCookie = SimpleCookie()
            try:
                jar.load(value)
            except CookieError:
                continue
            tokens.extend(jar[name].value for name in cookie_names if name in jar)
        return cls(tuple(hosts), tuple(origins), tuple(tokens))


@dataclass(frozen=True)
class Access:
    """The rule of who may connect (see the module), beyond its fixed part: the names,
    origins and token a stack adds, and where its page is.

    Attributes:
        allow_hosts: more names accepted in ``Host`` (``NAME`` with or without the server's
            port, or ``NAME:PORT``), from ``--allow-host``.
        allow_origins: more origins accepted (``https://app.foxglove.dev``), from
            ``--allow-origin``.
        token: the secret a client must give; None: none needed (loopback only).
        page_ports: the ports the page is served on, whose origins
            ``http://HOST:PORT`` are the page's own; None: not told (a server started
            alone), so a page on any port of an allowed host counts as its page. The stack
            always tells: () without a page, the page's port with one.
    """

    allow_hosts: tuple[str, ...] = ()
    allow_origins: tuple[str, ...] = ()
    token: str | None = field(default=None, repr=False)
    page_ports: tuple[int, ...] | None = None
    _hosts: tuple[tuple[str, int | None], ...] = field(init=False, repr=False, compare=False)
    _origins: frozenset[str] = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        hosts = []
        for value in self.allow_hosts:
            parts = _split_host(value) if isinstance(value, str) else None
            if parts is None:
                raise DronenavError(
                    f"--allow-host {value!r} is not a host name or NAME:PORT "
                    "(an IPv6 address in brackets: [fe80::1])"
                )
            hosts.append(parts)
        origins = set()
        for value in self.allow_origins:
            origin = _origin_parts(value) if isinstance(value, str) else None
            if origin is None:
                raise DronenavError(
                    f"--allow-origin {value!r} is not an origin: give scheme://host[:port], "
                    "as https://app.foxglove.dev"
                )
            origins.add(_format_origin(origin))
        if self.token is not None and not (
            isinstance(self.token, str) and _TOKEN_CHARS.fullmatch(self.token)
        ):
            raise DronenavError(
                "--token must be a non-empty word of letters, digits and - . _ ~ "
                f"(it travels in URLs), got {shown(str(self.token))}"
            )
        for port in self.page_ports or ():
            if isinstance(port, bool) or not isinstance(port, int) or not 0 < port <= 65535:
                raise DronenavError(f"access: a page port must be 1..65535, got {port!r}")
        object.__setattr__(self, "_hosts", tuple(hosts))
        object.__setattr__(self, "_origins", frozenset(origins))

    @classmethod
    def serving(
        cls,
        host: str,
        *,
        token: str | None = None,
        allow_hosts: tuple[str, ...] = (),
        allow_origins: tuple[str, ...] = (),
    ) -> Access:
        """The rule for the servers of a stack bound to ``host``: with ``token``, or a new one
        when ``host`` is beyond loopback and none is given; no page yet (see
        :meth:`with_page_port`)."""
        if token is None and not is_loopback(host):
            token = new_token()
        return cls(allow_hosts, allow_origins, token, page_ports=())

    def with_page_port(self, port: int) -> Access:
        """The same rule, with the page (also) served on ``port``."""
        known = self.page_ports or ()
        return self if port in known else replace(self, page_ports=(*known, port))

    def unguarded(self, host: str) -> str | None:
        """Why a server may not listen on ``host`` under this rule (beyond loopback without a
        token), or None."""
        if self.token is None and not is_loopback(host):
            return (
                f"serving on {host}, beyond this machine, needs a token "
                "(give --token, or let the stack make one)"
            )
        return None

    def refusal(self, offered: Offered, *, bound: str, port: int) -> str | None:
        """Why a client that sent ``offered`` to a server bound to ``bound:port`` is refused
        (one line), or None when it may connect."""
        if len(offered.hosts) != 1:
            return "refused: the request needs exactly one Host header"
        host = _split_host(offered.hosts[0])
        if host is None:
            return f"refused: Host {shown(offered.hosts[0])} is not a host name"
        any_host = bound.strip("[]").lower() in WILDCARD_HOSTS
        if not any_host and not self._host_allowed(host, bound, port):
            return (
                f"refused: Host {shown(offered.hosts[0])} is not this server's name "
                "(127.0.0.1, localhost, [::1]; add one with --allow-host)"
            )
        if len(offered.origins) > 1:
            return "refused: the request has more than one Origin header"
        if offered.origins and not self._origin_allowed(offered.origins[0], host[0], bound):
            origin = offered.origins[0]
            kind = " (a sandboxed frame or a local file)" if origin.strip() == "null" else ""
            return (
                f"refused: Origin {shown(origin)}{kind} is another site, not the stack's "
                "page (allow a site with --allow-origin)"
            )
        if self.token is not None and not any(self.accepts(given) for given in offered.tokens):
            given = "a wrong token" if offered.tokens else "no token"
            return (
                f"refused: {given}; give the stack's token as ?token=... "
                "or the header Authorization: token ..."
            )
        return None

    def accepts(self, given: str) -> bool:
        """Whether ``given`` is the token (compared in constant time)."""
        token = self.token
        return token is not None and hmac.compare_digest(given.encode(), token.encode())

    def cookie_names(self) -> tuple[str, ...]:
        """The token cookies of the page's ports (a browser sends the page's cookie to the
        bridge too: cookies do not tell ports apart)."""
        return tuple(token_cookie_name(port) for port in self.page_ports or ())

    def cookie_for(self, query: str, port: int) -> str | None:
        """The ``Set-Cookie`` value that answers a request to the page on ``port`` whose
        ``query`` holds the right token (the page opened from its printed address), else None.
        """
        if not any(self.accepts(given) for given in _query_tokens(query)):
            return None
        assert self.token is not None
        return f"{token_cookie_name(port)}={self.token}; Path=/; HttpOnly; SameSite=Strict"

    def _names(self, bound: str) -> set[str]:
        """The host names accepted with or without the server's port."""
        names = set(LOOPBACK_NAMES)
        names.add(bound.strip("[]").lower())
        names.update(name for name, port in self._hosts if port is None)
        return names - set(WILDCARD_HOSTS)

    def _host_allowed(self, host: tuple[str, int | None], bound: str, port: int) -> bool:
        name, given = host
        if (name, given) in self._hosts:
            return True
        return name in self._names(bound) and given in (None, port)

    def _origin_allowed(self, origin: str, request_host: str, bound: str) -> bool:
        parts = _origin_parts(origin)
        if parts is None:
            return False
        if _format_origin(parts) in self._origins:
            return True
        scheme, name, port = parts
        page_hosts = self._names(bound) | {n for n, _ in self._hosts}
        if bound.strip("[]").lower() in WILDCARD_HOSTS:
            page_hosts.add(request_host)  # the page, under whatever name it was reached by
        page_port = self.page_ports is None or port in self.page_ports
        return scheme == "http" and page_port and name in page_hosts

    def with_token(self, base: str) -> str:
        """``base`` (``ws://host:port`` or a page address ending in ``/``) with the query
        ``?token=...`` when a token is needed, else as it is."""
        if self.token is None:
            return base
        query = urllib.parse.urlencode({"token": self.token})
        return f"{base}?{query}" if base.endswith("/") else f"{base}/?{query}"


def _query_tokens(query: str) -> list[str]:
    """The ``token=`` values of a URL's query string."""
    return list(urllib.parse.parse_qs(query, keep_blank_values=True).get("token", []))


def token_cookie_name(port: int) -> str:
    """The page's token cookie on ``port`` (cookies ignore ports; two stacks must not clash)."""
    return f"dronenav-token-{port}"


def url_host(host: str) -> str:
    """``host`` as it is written in a URL a client on this machine can open: a wildcard bind as
    127.0.0.1, an IPv6 address in brackets."""
    name = host.strip("[]")
    if name.lower() in WILDCARD_HOSTS:
        return "127.0.0.1"
    return _format_host(name)


__all__ = [
    "LOOPBACK_NAMES",
    "TOKEN_ENV",
    "WILDCARD_HOSTS",
    "Access",
    "Offered",
    "given_token",
    "is_loopback",
    "new_token",
    "shown",
    "token_cookie_name",
    "url_host",
]
