"""Bounds on what untrusted input may cost, one source for each rule.

Input reaches dronenav from files (maps, launch files, rosparam YAML), the command line, the
rosbridge endpoint and the HTTP API. Whatever it holds:

- an error message or log line quotes at most :data:`QUOTE_CHARS` characters of any one value
  (:func:`quote`, :func:`shorten`) and is at most :data:`LINE_CHARS` long (:func:`clip_line`),
  so a 100 MB string comes back as a few hundred characters, not as 100 MB;
- YAML is read with :func:`load_yaml`: at most :data:`MAX_DEPTH` levels of nesting and
  :data:`MAX_YAML_NODES` values once aliases are expanded (a "billion laughs" of 445 bytes is
  refused while it is read, instead of hanging whatever walks or prints it later);
- JSON text is checked with :func:`json_depth_problem` before it is parsed, and XML elements
  may nest :data:`MAX_DEPTH` deep;
- :func:`file_problem` says why a path is not a regular file to read (missing, a folder, or a
  device, fifo or socket, which could block or never end);
- :func:`range_problem` words a value outside its physical range, naming the range.

Errors about YAML name the line and column and never copy the offending text
(:func:`yaml_problem`): the file may not be the user's to show (``/change_map`` can be handed
any path).
"""

from __future__ import annotations

import errno
import math
import re
import reprlib
import stat
from pathlib import Path
from typing import Any

import yaml

__all__ = [
    "LINE_CHARS",
    "MAX_DEPTH",
    "MAX_FILE_BYTES",
    "MAX_YAML_NODES",
    "QUOTE_CHARS",
    "clip_line",
    "file_problem",
    "json_depth_problem",
    "load_yaml",
    "quote",
    "range_problem",
    "read_bounded",
    "read_text_bounded",
    "shorten",
    "yaml_problem",
]

#: Characters of one input value an error message quotes at most.
QUOTE_CHARS = 200
#: Characters of one error message or log line at most (several quoted values and the words).
LINE_CHARS = 2000
#: Levels of nesting a YAML, JSON or XML document, or a ``$(eval)`` expression, may have.
MAX_DEPTH = 100
#: Bytes of a launch file, or of a file a launch file reads in (``textfile=``, ``<rosparam
#: file=>``), read at most.
MAX_FILE_BYTES = 10_000_000
#: Values (scalars, sequences, mappings) a YAML document may hold once its aliases are
#: expanded: far above any map or parameter file, far below what hangs a walk over it.
MAX_YAML_NODES = 1_000_000


def shorten(text: str, limit: int = QUOTE_CHARS) -> str:
    """``text`` cut to ``limit`` characters, saying how long it was when cut."""
    if len(text) <= limit:
        return text
    return f"{text[:limit]}... ({len(text)} characters)"


def clip_line(text: str) -> str:
    """An error message or log line cut to :data:`LINE_CHARS` (the bound on a whole line)."""
    return shorten(text, LINE_CHARS)


class _Quoting(reprlib.Repr):
    """``repr`` that shows a few items and levels of a container, and cuts long values."""

    def __init__(self) -> None:
        super().__init__()
        self.maxlevel = 3
        self.maxstring = self.maxother = QUOTE_CHARS
        self.maxlong = 40
        self.maxlist = self.maxtuple = self.maxdict = self.maxset = 8
        self.maxfrozenset = self.maxdeque = self.maxarray = 8


def quote(value: object) -> str:
    """``repr(value)`` for an error message, at most about :data:`QUOTE_CHARS` characters.

    Strings and bytes are cut before they are formatted (a 100 MB string costs no copy);
    containers show their first items and levels only, so even a structure that shares itself
    a billion times over prints at once.
    """
    if isinstance(value, str | bytes | bytearray):
        if len(value) <= QUOTE_CHARS:
            return repr(value)
        return f"{value[:QUOTE_CHARS]!r}... ({len(value)} {'characters' if isinstance(value, str) else 'bytes'})"
    if isinstance(value, int) and not isinstance(value, bool):
        if value.bit_length() > 128:  # str() of a huge int is slow, and refused past 4300 digits
            return f"<an integer of {value.bit_length()} bits>"
        return shorten(repr(value))
    return shorten(_Quoting().repr(value))


# --- YAML -------------------------------------------------------------------------------------


class _BoundedComposer(yaml.SafeLoader):
    """PyYAML's safe loader, counting nesting and expanded values while the tree is composed."""

    def __init__(self, stream: str | bytes) -> None:
        super().__init__(stream)
        self._depth = 0
        self._sizes: dict[int, int] = {}  # id(node) -> values it expands to

    def compose_node(self, parent: Any, index: Any) -> Any:
        if self._depth >= MAX_DEPTH:
            event = self.peek_event()
            raise yaml.composer.ComposerError(
                None,
                None,
                f"nested deeper than {MAX_DEPTH} levels",
                event.start_mark,
            )
        self._depth += 1
        try:
            node = super().compose_node(parent, index)
        finally:
            self._depth -= 1
        size = self._sizes.get(id(node))
        if (
            node is not None and size is None
        ):  # a new node (an alias gives back its anchor's node, already counted)
            size = 1
            if isinstance(node, yaml.SequenceNode):
                size += sum(self._sizes.get(id(item), 1) for item in node.value)
            elif isinstance(node, yaml.MappingNode):
                size += sum(
                    self._sizes.get(id(k), 1) + self._sizes.get(id(v), 1) for k, v in node.value
                )
            if size > MAX_YAML_NODES:
                raise yaml.composer.ComposerError(
                    None,
                    None,
                    f"expands to more than {MAX_YAML_NODES} values (aliases of aliases)",
                    node.start_mark,
                )
            self._sizes[id(node)] = size
        return node


def load_yaml(text: str | bytes) -> Any:
    """``yaml.safe_load(text)`` within :data:`MAX_DEPTH` and :data:`MAX_YAML_NODES`.

    Raises:
        yaml.YAMLError: not YAML, or over a bound (a ``MarkedYAMLError`` naming the line).
    """
    loader = _BoundedComposer(text)
    try:
        return loader.get_single_data()
    finally:
        loader.dispose()


def yaml_problem(exc: yaml.YAMLError, first_line: int = 1) -> str:
    """What is wrong with a YAML text, and where (``line L, column C``), quoting none of it.

    ``first_line`` is the number of the text's first line in its file (inline YAML).
    """
    problem = getattr(exc, "problem", None)
    mark = getattr(exc, "problem_mark", None) or getattr(exc, "context_mark", None)
    if problem is None:
        context = getattr(exc, "context", None)
        problem = context if isinstance(context, str) else type(exc).__name__
    problem = shorten(" ".join(str(problem).split()))
    if mark is None:
        return problem
    return f"{problem} (line {first_line + mark.line}, column {mark.column + 1})"


# --- JSON -------------------------------------------------------------------------------------

_JSON_STRING_OR_BRACKET = re.compile(rb'"(?:[^"\\]|\\.)*"|[\[\]{}]')


def json_depth_problem(text: str | bytes, max_depth: int = MAX_DEPTH) -> str | None:
    """Why JSON ``text`` nests too deeply to parse (a one-line reason), or None.

    A linear scan that skips strings; ``json.loads`` itself recurses once per level, so a
    deeply nested document would end in ``RecursionError`` instead of an answer.
    """
    data = text.encode("utf-8", "surrogatepass") if isinstance(text, str) else text
    if data.count(b"[") + data.count(b"{") <= max_depth:
        return None  # the common case: no need to scan
    depth = 0
    for match in _JSON_STRING_OR_BRACKET.finditer(data):
        token = match.group()
        if token in (b"[", b"{"):
            depth += 1
            if depth > max_depth:
                return f"JSON nested deeper than {max_depth} levels"
        elif token in (b"]", b"}"):
            depth -= 1
    return None


# --- files ------------------------------------------------------------------------------------


def file_problem(path: Path) -> str | None:
    """Why ``path`` is not a regular file that can be read ("not found", "is a folder", "is
    not a regular file (a character device)"), or None when it is one."""
    try:
        mode = path.stat().st_mode
    except FileNotFoundError:
        return "not found"
    except NotADirectoryError:
        return "not found (a parent is not a folder)"
    except OSError as exc:
        return f"cannot be read: {exc.strerror}"
    except ValueError:  # a NUL character: no file has such a name
        return "not found (a path holds no NUL character)"
    if stat.S_ISREG(mode):
        return None
    if stat.S_ISDIR(mode):
        return "is a folder"
    kind = (
        "a fifo"
        if stat.S_ISFIFO(mode)
        else "a character device"
        if stat.S_ISCHR(mode)
        else "a block device"
        if stat.S_ISBLK(mode)
        else "a socket"
        if stat.S_ISSOCK(mode)
        else "not a file"
    )
    return f"is not a regular file ({kind})"


def read_bounded(path: Path, max_bytes: int = MAX_FILE_BYTES) -> bytes:
    """The bytes of the regular file ``path``, at most ``max_bytes`` of them.

    Raises:
        OSError: as ``open`` does, and also (``strerror`` saying which) for a path that is not a
            regular file (a fifo or device would block, or never end) or a file larger than
            ``max_bytes``.
    """
    problem = file_problem(path)
    if problem is not None and problem.startswith("is "):
        raise OSError(errno.EINVAL, problem.removeprefix("is "), str(path))
    with path.open("rb") as handle:
        data = handle.read(max_bytes + 1)
    if len(data) > max_bytes:
        raise OSError(errno.EFBIG, f"larger than {max_bytes} bytes", str(path))
    return data


def read_text_bounded(path: Path, max_bytes: int = MAX_FILE_BYTES) -> str:
    """:func:`read_bounded` decoded as UTF-8; text that is not UTF-8 is an OSError too."""
    data = read_bounded(path, max_bytes)
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise OSError(errno.EILSEQ, f"not UTF-8 text (byte {exc.start})", str(path)) from None


# --- physical ranges --------------------------------------------------------------------------


def range_problem(name: str, value: float, low: float, high: float, unit: str = "") -> str | None:
    """``"<name> must lie in [low, high] <unit>, got <value>"`` when ``value`` is outside (or
    not a finite number), else None. The one wording of every range check."""
    if isinstance(value, int) and not isinstance(value, bool):
        if low <= value <= high:  # exact, however large (math.isfinite would overflow)
            return None
    elif isinstance(value, float) and math.isfinite(value) and low <= value <= high:
        return None
    units = f" {unit}" if unit else ""
    return f"{name} must lie in [{low:g}, {high:g}]{units}, got {quote(value)}"
