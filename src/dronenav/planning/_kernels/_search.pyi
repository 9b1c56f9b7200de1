"""Types of the compiled search kernels (``_search.c``)."""

from typing import Any

class Workspace:
    stamp: int
    @property
    def states(self) -> int: ...
    def best_first(
        self,
        grid: Any,
        start: int,
        goal: int,
        start_zone: bool,
        goal_zone: bool,
        corner_cutting: bool,
        w_g: float,
        w_h: float,
        reopen: bool,
        record: bool,
        octile: bool,
        deep_ties: bool,
        exact: bool,
        /,
    ) -> tuple[bytes, float, float, int, bytes, bytes]: ...
    def theta_star(
        self,
        grid: Any,
        start: int,
        goal: int,
        start_zone: bool,
        goal_zone: bool,
        corner_cutting: bool,
        record: bool,
        /,
    ) -> tuple[bytes, float, float, int, bytes, bytes]: ...
    def jump_points(
        self, grid: Any, start: int, goal: int, corner_cutting: bool, record: bool, /
    ) -> tuple[bytes, float, int, bytes, bytes]: ...
