"""The one error the launcher raises: it names the launch file, the line and the tag."""

from __future__ import annotations

from pathlib import Path

from dronenav.errors import DronenavError
from dronenav.inputs import clip_line


class LaunchError(DronenavError):
    """A launch file that cannot be read, resolved or started.

    ``file`` and ``line`` point at the culprit when it is in a file (``line`` is 1-based, 0 when
    the problem is the file as a whole or the command line).
    """

    def __init__(self, message: str, file: Path | None = None, line: int = 0) -> None:
        self.file = file
        self.line = line
        self.reason = message
        where = ""
        if file is not None:
            where = f"{file}:{line}: " if line else f"{file}: "
        super().__init__(clip_line(where + message))  # file and message may quote input
