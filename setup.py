"""The compiled part of dronenav: the jump point search core of ``grid_path``, in C.

Everything else about the package is in pyproject.toml; this file only declares the extension,
which needs nothing but the C compiler that built Python (and Python's headers).
"""

import os

from setuptools import Extension, setup

# Exact, portable floating point: no fused multiply-adds, so that every platform finds the same
# path and counts the same expansions.
FLAGS = ["/O2", "/fp:precise"] if os.name == "nt" else ["-O2", "-ffp-contract=off"]

setup(
    ext_modules=[
        Extension(
            "dronenav.planning._kernels._jps",
            sources=["src/dronenav/planning/_kernels/_jps.c"],
            extra_compile_args=FLAGS,
        )
    ]
)
