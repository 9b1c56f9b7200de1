"""The browser side of dronenav.

``dronenav.web.bridge`` is the rosbridge v2 endpoint the page (and roslibpy, roslibjs, Foxglove,
the command-line tools) talk to the graph through, with its client; this package's own API is
the page's HTTP server (:class:`WebServer`, configured by :class:`WebConfig`), over the pure
map functions of ``dronenav.web.maps_api``; ``dronenav.web.access`` is the rule both servers
apply to who may connect (Host, Origin, token); ``static/`` is the page itself.
"""

from dronenav.web.maps_api import WebError
from dronenav.web.server import DEFAULT_HTTP_PORT, WebConfig, WebServer, port_is_free, static_dir

__all__ = [
    "DEFAULT_HTTP_PORT",
    "WebConfig",
    "WebError",
    "WebServer",
    "port_is_free",
    "static_dir",
]
