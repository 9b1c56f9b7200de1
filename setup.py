"""The compiled parts of dronenav: the C cores of the planning kernels.

Everything else about the package is in pyproject.toml; this file only declares the extensions,
which need nothing but the C compiler that built Python (and Python's headers).

Every extension is optional: where one cannot be built (no compiler, a failing one), the
install still succeeds, and its kernel runs on the pure-Python reference beside it
(``planning/_kernels/X.py`` for ``_X.c``), with one warning when it is first used.
``DRONENAV_PURE_PYTHON=1`` builds none of them, on purpose (to test that fallback);
``DRONENAV_REQUIRE_EXTENSIONS=1`` makes a failed one fail the build (wheels must hold them).
"""

import os

from setuptools import Extension, setup

# Exact, portable floating point: no fused multiply-adds, so that every platform finds the same
# path and counts the same expansions.
FLAGS = ["/O2", "/fp:precise"] if os.name == "nt" else ["-O2", "-ffp-contract=off"]

KERNELS = "src/dronenav/planning/_kernels"


def flag(name: str) -> bool:
    """Whether the environment variable ``name`` is set to something other than 0."""
    return os.environ.get(name, "").strip() not in ("", "0")


PURE = flag("DRONENAV_PURE_PYTHON")
REQUIRED = flag("DRONENAV_REQUIRE_EXTENSIONS")


def kernel(name: str, *headers: str) -> Extension:
    """The compiled core ``dronenav.planning._kernels._<name>``, built from ``_<name>.c``.

    ``headers`` are files of the same folder it includes, so that a change to one rebuilds it.
    """
    return Extension(
        f"dronenav.planning._kernels._{name}",
        sources=[f"{KERNELS}/_{name}.c"],
        depends=[f"{KERNELS}/{h}" for h in headers],
        extra_compile_args=FLAGS,
        optional=not REQUIRED,
    )


#: Every compiled core of the package, one entry each.
EXTENSIONS = [
    kernel("jps"),
    kernel("search"),
    kernel("raster"),
]

setup(ext_modules=[] if PURE else EXTENSIONS)
