"""The compiled search cores behind the planners, each with its pure-Python reference.

Each kernel ``X`` is two modules: ``_X``, C compiled when the package is installed, and ``X``,
the same search in plain Python (the reference a reader follows, and the tests' oracle) plus
what the C is built from (tables, layouts). ``X`` exports the compiled core when ``_X`` can be
imported and its reference otherwise, calling :func:`warn_reference` then: the first kernel
that falls back says so, once, on one line of stderr. Private: the cores trust their
arguments, which the public wrappers validate.
"""

from __future__ import annotations

import functools
import sys

#: What a user reads when a compiled core is missing: what it costs and how to get it.
SLOW_WARNING = (
    "dronenav: warning: the compiled planning core is not installed (built without a C "
    "compiler?); planning runs on the pure-Python reference, about 100x slower; for the fast "
    "core install a dronenav wheel, or a C compiler and then "
    "'pip install --force-reinstall --no-deps --no-binary dronenav dronenav' "
    "(docs/install.md)"
)


@functools.cache  # once per process, however many kernels fall back
def warn_reference() -> None:
    """Says on stderr, once, that planning runs on the pure-Python references."""
    print(SLOW_WARNING, file=sys.stderr)
