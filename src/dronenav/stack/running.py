"""Run a stack until Ctrl-C or SIGTERM, as ``dronenav fly``, ``launch`` and ``run`` do."""

from __future__ import annotations

import logging
import signal
import sys
import threading
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from types import FrameType

from dronenav.stack.assembly import Stack

#: How often the waiting thread looks at the stop request, wall seconds.
_POLL_S = 0.5
_STOP_SIGNALS = (signal.SIGINT, signal.SIGTERM)


def configure_logging() -> None:
    """Show node logs on stderr (as ``output="screen"`` does), unless logging is set up."""
    root = logging.getLogger()
    if not root.handlers:
        logging.basicConfig(
            level=logging.INFO,
            stream=sys.stderr,
            format="[%(levelname)s] [%(asctime)s] %(message)s",
        )
        # The WebSocket library's own "server listening/closing" lines repeat what the
        # commands print themselves.
        logging.getLogger("websockets").setLevel(logging.WARNING)


class _StopRequest:
    """Set by SIGINT or SIGTERM (or by the caller's event); the waiting thread polls it."""

    def __init__(self, event: threading.Event) -> None:
        self.event = event
        self.reason = "stop"

    def __call__(self, signum: int, frame: FrameType | None) -> None:
        self.reason = signal.Signals(signum).name
        self.event.set()


@contextmanager
def _caught(request: _StopRequest) -> Iterator[Callable[[], None]]:
    """SIGINT and SIGTERM set ``request`` while inside; yields a function that makes a further
    SIGINT do nothing (for the shutdown). Signal handlers can only be set from the main thread:
    elsewhere nothing is caught and only the caller's event stops the run."""
    if threading.current_thread() is not threading.main_thread():
        yield lambda: None
        return

    def ignore_interrupts() -> None:
        signal.signal(signal.SIGINT, signal.SIG_IGN)

    saved = {sig: signal.signal(sig, request) for sig in _STOP_SIGNALS}
    try:
        yield ignore_interrupts
    finally:
        for sig, old in saved.items():
            signal.signal(sig, old)


def run_until_stopped(
    stack: Stack,
    *,
    ready: Callable[[Stack], None] | None = None,
    stop: threading.Event | None = None,
) -> str:
    """Start ``stack``, call ``ready(stack)``, wait for SIGINT or SIGTERM (or ``stop`` to be
    set), close the stack, and return what stopped it: ``"SIGINT"``, ``"SIGTERM"`` or
    ``"stop"``.

    The signals are caught from before the start, so a Ctrl-C while the nodes load still
    shuts down cleanly (then ``ready`` is not called: nothing announces, or opens a browser
    on, a stack that is about to stop); while the stack closes a second Ctrl-C is ignored, so
    nothing is left half-closed. The previous handlers are back on return. A failed start
    closes what had started and raises.
    """
    request = _StopRequest(stop if stop is not None else threading.Event())
    with _caught(request) as ignore_interrupts:
        try:
            stack.start()
            if ready is not None and not request.event.is_set():
                ready(stack)
            while not request.event.wait(_POLL_S):
                pass
        finally:
            ignore_interrupts()
            stack.close()
    return request.reason
