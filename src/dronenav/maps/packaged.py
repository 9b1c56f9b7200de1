"""The maps shipped with dronenav, found by bare name (``medium0`` or ``medium0.yaml``)."""

from __future__ import annotations

from importlib import resources
from pathlib import Path

from dronenav.inputs import file_problem, shorten
from dronenav.maps.errors import NotAMapFileError


def data_dir() -> Path:
    """The folder holding the packaged maps (``dronenav/maps/data``)."""
    return Path(str(resources.files("dronenav.maps") / "data"))


def packaged_maps() -> list[str]:
    """Names of the packaged maps, sorted (``["bug_trap", "gap", "large0", ...]``)."""
    return sorted(p.stem for p in data_dir().glob("*.yaml"))


def resolve_map(name: str | Path) -> Path:
    """The YAML file meant by ``name``: an existing path, else a packaged map's bare name.

    ``"maps/office.yaml"`` is used as it is when it exists; ``"medium0"`` and
    ``"medium0.yaml"`` (no folder part) fall back to the packaged map of that name.

    Raises:
        NotAMapFileError: neither a file nor a packaged map (the message lists the packaged
            names), or something there that is not a regular file (a folder, fifo, device).
    """
    path = Path(name)
    problem = file_problem(path)
    if problem is None:
        return path
    text = str(name)
    if path.name == text and text:
        stem = text[:-5] if text.endswith(".yaml") else text
        candidate = data_dir() / f"{stem}.yaml"
        if file_problem(candidate) is None:  # (is_file raises on a name too long)
            return candidate
    if problem == "is a folder":
        raise NotAMapFileError(f"{path}: is a folder, not a map YAML file")
    if problem.startswith("not found"):
        raise NotAMapFileError(
            f"{shorten(text)}: map file not found (and not a packaged map: "
            f"{', '.join(packaged_maps())})"
        )
    raise NotAMapFileError(f"{shorten(text)}: map file {problem}")
