"""The compiled part of dronenav: the search kernels and grid passes of the planners, in C.

Everything else about the package is in pyproject.toml; this file only declares the extensions,
which need nothing but the C compiler that built Python (and Python's headers).
"""

import os

from setuptools import Extension, setup

# Exact, portable floating point: no fused multiply-adds, so that every platform finds the same
# path and counts the same expansions.
FLAGS = ["/O2", "/fp:precise"] if os.name == "nt" else ["-O2", "-ffp-contract=off"]

#: One extension per C file of src/dronenav/planning/_kernels: (module, source).
KERNELS = [
    ("_jps", "jump point search of grid_path"),
    ("_search", "best-first, Theta* and recorded jump point search of the planners"),
    ("_raster", "inflation and line-of-sight shortcuts"),
]

EXTENSIONS = [
    Extension(
        f"dronenav.planning._kernels.{name}",
        sources=[f"src/dronenav/planning/_kernels/{name}.c"],
        extra_compile_args=FLAGS,
    )
    for name, _ in KERNELS
]

setup(ext_modules=EXTENSIONS)
