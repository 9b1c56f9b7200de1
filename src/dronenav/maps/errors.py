"""The error every map problem raises."""

from __future__ import annotations

from dronenav.errors import DronenavError


class MapError(DronenavError, ValueError):
    """A map file (YAML or image) or a map value that cannot be used.

    The message names the file and the key or value at fault, so that the command line can
    print it as one line.
    """


class MapExistsError(MapError, FileExistsError):
    """Saving would replace a file that is already there (and nothing was written)."""


class NotAMapFileError(MapError):
    """The path names no map YAML file: missing, not a regular file, unreadable, or not a YAML
    mapping. Its messages say which, but quote nothing of the file's content."""
