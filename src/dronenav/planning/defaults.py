"""The planner every entry point uses when none is named: ``DEFAULT_PLANNER``.

``jps`` (A* with jump-point pruning) finds paths of exactly A*'s optimal length while pushing
only jump points onto its open list, so its cost follows the turns of the way rather than the
area it floods: on a 4000 x 4000 map the first waypoint arrives within half a second, where
A*'s four million expansions take seconds. ``astar``, the lab's algorithm and the page's cell by
cell search flood, stays registered: ``--planner astar``, ``planner:=astar``.

It imports nothing itself, so every module of the package can read it without an import
cycle (importing it still runs the package's ``__init__``: the commands read it only once they
run, so that ``dronenav --help`` loads no numpy).
"""

from __future__ import annotations

#: The planner the stack, the commands, the page and :func:`dronenav.planning.plan` use unless
#: told otherwise (a registered name, see :func:`dronenav.planning.planner_names`).
DEFAULT_PLANNER = "jps"
