"""Where a rosbridge server listens unless told otherwise (rosbridge_server's port).

Constants alone, importing nothing: a command's options name them without loading the bridge,
the graph or the message types (``dronenav map info`` answers in a fraction of a second).
"""

from __future__ import annotations

DEFAULT_HOST = "127.0.0.1"
DEFAULT_PORT = 9090

__all__ = ["DEFAULT_HOST", "DEFAULT_PORT"]
