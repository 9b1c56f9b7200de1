"""Types of the compiled jump point search core (``_jps.c``)."""

from typing import Any

PAD: int
ARITY: int

class Workspace:
    def __init__(self, table_nocut: Any, table_cut: Any) -> None: ...
    def search(
        self,
        grid: Any,
        start_row: int,
        start_col: int,
        goal_row: int,
        goal_col: int,
        corner_cutting: bool,
        /,
    ) -> tuple[list[tuple[int, int]] | None, int, int]: ...

def pack(grid: Any, /) -> bytes: ...
