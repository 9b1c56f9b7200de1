"""The browser side of dronenav.

``dronenav.web.bridge`` is the rosbridge v2 endpoint the page (and roslibpy, roslibjs, Foxglove,
the command-line tools) talk to the graph through, with its client; ``dronenav.web.server`` is
the HTTP server of the page, over the pure map functions of ``dronenav.web.maps_api``;
``dronenav.web.access`` is the rule both servers apply to who may connect (Host, Origin,
token); ``static/`` is the page itself.
"""
