"""The compiled search core's memory, one per thread, kept between queries.

``_search.Workspace`` holds the per-state arrays of a search, validated by a per-query stamp:
a query reads and writes only the states it reaches, so its cost follows the work done, not the
map's size. A workspace is never shared between threads (the search runs without the GIL).
Importing this module fails with ImportError when the compiled core was not built; the kernel
modules then run their references.
"""

from __future__ import annotations

import threading

from dronenav.planning._kernels._search import Workspace


class _PerThread(threading.local):
    """Each thread's own workspace, made on its first search."""

    def __init__(self) -> None:
        self.core = Workspace()


_THREADS = _PerThread()


def thread_workspace() -> Workspace:
    """This thread's workspace."""
    return _THREADS.core
