"""The maps shipped with dronenav, found by bare name (``medium0`` or ``medium0.yaml``)."""

from __future__ import annotations

import difflib
from collections.abc import Sequence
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


def resolve_map(name: str | Path, folders: Sequence[Path] = ()) -> Path:
    """The YAML file meant by ``name``: an existing path, else a packaged map's bare name,
    else a map saved under that name in one of ``folders`` (the maps folder).

    ``"maps/office.yaml"`` is used as it is when it exists; ``"medium0"`` and
    ``"medium0.yaml"`` (no folder part) fall back to the packaged map of that name, then to
    ``FOLDER/medium0.yaml``.

    Raises:
        NotAMapFileError: none of those (or something there that is not a regular file: a
            folder, a fifo, a device); the message suggests the closest packaged or saved names
            (for the lab's ``map_small0.yaml``: ``small0``, and that the lab's own file is
            given by its path) and lists the packaged names.
    """
    path = Path(name).expanduser()
    problem = file_problem(path)
    if problem is None:
        return path
    text = str(name)
    stem = text[:-5] if text.endswith(".yaml") else text
    bare = Path(text).name == text and bool(text)
    if bare:
        for folder in (data_dir(), *(Path(f).expanduser() for f in folders)):
            candidate = folder / f"{stem}.yaml"
            if file_problem(candidate) is None:  # (is_file raises on a name too long)
                return candidate
    if problem == "is a folder":
        raise NotAMapFileError(f"{path}: is a folder, not a map YAML file")
    if not problem.startswith("not found"):
        raise NotAMapFileError(f"{shorten(text)}: map file {problem}")
    saved = sorted({p.stem for f in folders for p in Path(f).expanduser().glob("*.yaml")})
    hint = _closest(shorten(Path(stem).name), [*packaged_maps(), *saved])
    if Path(stem).name.startswith("map_"):
        # dronenav's own maps share the lab's names, not its files
        hint += f" (the lab's own {shorten(Path(stem).name)}.yaml is a file: give its path)"
    where = "".join(
        f"; none saved as {shorten(stem)}.yaml in {Path(f).expanduser()}" for f in folders if bare
    )
    raise NotAMapFileError(
        f"{shorten(text)}: map file not found (and not a packaged map: {', '.join(packaged_maps())})"
        f"{where}{hint}"
    )


def _closest(stem: str, names: list[str]) -> str:
    """``"; did you mean small0?"`` for the names nearest ``stem`` ("" when none is near).
    The lab's files are called ``map_NAME``: the name without that prefix is tried too."""
    wanted = [stem, stem.removeprefix("map_")]
    found: list[str] = []
    for word in wanted:
        for match in difflib.get_close_matches(word, names, n=3, cutoff=0.6):
            if match not in found:
                found.append(match)
    if not found:
        return ""
    return f"; did you mean {' or '.join(found[:3])}?"
