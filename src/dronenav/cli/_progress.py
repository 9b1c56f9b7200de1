"""A progress line for long work: one line on a terminal, rewritten in place.

Commands that run for a while (a mission of many goals, a long wait, the lab's test cases) show
where they are with :class:`ProgressLine`: on a terminal the line is rewritten in place (a
carriage return and an erase-to-end-of-line) at most :data:`MIN_INTERVAL_S` apart and erased when
the work ends; when the stream is not a terminal (piped, redirected to a file), ``TERM`` is
``dumb``, or the command prints JSON, it writes nothing at all. Log records printed meanwhile
erase the line first, so that a warning never runs into it.
"""

from __future__ import annotations

import logging
import os
import shutil
import sys
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from typing import TextIO

#: Wall seconds between two redraws: often enough to look alive, rarely enough to cost nothing.
MIN_INTERVAL_S = 0.1

_ERASE = "\r\x1b[K"


def wants_progress(stream: TextIO, *, json_output: bool = False) -> bool:
    """Whether a progress line belongs on ``stream``: a terminal, not ``TERM=dumb``, no JSON."""
    if json_output or os.environ.get("TERM") == "dumb":
        return False
    try:
        return stream.isatty()
    except (AttributeError, ValueError):  # closed, or no real file behind it
        return False


class ProgressLine:
    """One line of progress on ``stream`` (stderr by default); see the module.

    ``enabled`` defaults to :func:`wants_progress` of the stream. Use it as a context manager:
    the line is erased on leaving, whatever happened.
    """

    def __init__(
        self,
        stream: TextIO | None = None,
        *,
        enabled: bool | None = None,
        clock: Callable[[], float] = time.monotonic,
    ) -> None:
        self.stream = sys.stderr if stream is None else stream
        self.enabled = wants_progress(self.stream) if enabled is None else enabled
        self._clock = clock
        self._last = -float("inf")
        self._shown = False

    def show(self, text: str, *, force: bool = False) -> None:
        """Draw ``text`` (cut to the terminal's width), unless drawn less than
        :data:`MIN_INTERVAL_S` ago and not ``force``."""
        if not self.enabled:
            return
        now = self._clock()
        if not force and now - self._last < MIN_INTERVAL_S:
            return
        self._last = now
        width = shutil.get_terminal_size((80, 24)).columns
        # One column short of the width: a full line would wrap and break the rewrite.
        line = text.replace("\n", " ")[: max(width - 1, 1)]
        self.stream.write(_ERASE + line)
        self.stream.flush()
        self._shown = True

    def clear(self) -> None:
        """Erase the line (when one is drawn)."""
        if self._shown:
            self.stream.write(_ERASE)
            self.stream.flush()
            self._shown = False

    def __enter__(self) -> ProgressLine:
        return self

    def __exit__(self, *exc: object) -> None:
        self.clear()

    @contextmanager
    def around_logging(self) -> Iterator[ProgressLine]:
        """While inside, every log record that the root logger's handlers print erases the
        line first (the next :meth:`show` draws it again)."""
        if not self.enabled:
            yield self
            return

        def erase_first(record: logging.LogRecord) -> bool:
            self.clear()
            return True

        handlers = list(logging.getLogger().handlers)
        for handler in handlers:
            handler.addFilter(erase_first)
        try:
            yield self
        finally:
            for handler in handlers:
                handler.removeFilter(erase_first)
            self.clear()
