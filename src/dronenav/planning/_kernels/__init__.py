"""The compiled search core behind :func:`dronenav.planning.grid_path.grid_path`.

``_jps`` is C, built when the package is installed; ``jps`` holds what it is built from in
Python (the successor tables, the packed layout). Private: the core trusts its arguments,
which the public wrapper validates.
"""
