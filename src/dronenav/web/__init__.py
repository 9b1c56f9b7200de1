"""The browser side of dronenav, in parts a reader (and an importer) takes one at a time.

``dronenav.web.bridge`` is the rosbridge v2 endpoint the page (and roslibpy, roslibjs, Foxglove,
the command-line tools) talk to the graph through, with its client; ``dronenav.web.server`` is
the page's HTTP server (:class:`~dronenav.web.server.WebServer`, configured by
:class:`~dronenav.web.server.WebConfig`), over the pure map functions of
``dronenav.web.maps_api``; ``dronenav.web.access`` is the rule both servers apply to who may
connect (Host, Origin, token); ``static/`` is the page itself.

This package imports none of them: a command-line tool that only needs the bridge's client
does not load the page server, Pillow and the map loader.
"""

__all__: list[str] = []
