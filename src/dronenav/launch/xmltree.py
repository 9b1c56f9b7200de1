"""Read a launch file into a small element tree that remembers each tag's line number.

``xml.etree`` drops positions, so the tree is built straight from expat, which reports the line
of every start tag; errors then point at the line a person has to fix.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from xml.parsers import expat

from dronenav.inputs import MAX_DEPTH, read_bounded, shorten
from dronenav.launch.errors import LaunchError


@dataclass
class Tag:
    """One XML element: its name, attributes (in file order), children, text and 1-based line."""

    name: str
    attrs: dict[str, str]
    line: int
    children: list[Tag] = field(default_factory=list)
    text: str = ""

    def describe(self) -> str:
        """``<node name="x">`` style label for error messages."""
        name = self.attrs.get("name")
        if name is None:
            return f"<{self.name}>"
        return f'<{self.name} name="{shorten(name)}">'


def parse_xml(text: str | bytes, file: Path) -> Tag:
    """Parse launch-file XML into a :class:`Tag` tree; :class:`LaunchError` names the bad line."""
    parser = expat.ParserCreate()
    parser.ordered_attributes = False
    stack: list[Tag] = []
    roots: list[Tag] = []

    def start(name: str, attrs: dict[str, str]) -> None:
        if len(stack) >= MAX_DEPTH:  # the loader walks the tree recursively
            raise LaunchError(
                f"<{shorten(name)}> is nested deeper than {MAX_DEPTH} levels",
                file,
                parser.CurrentLineNumber,
            )
        tag = Tag(name, dict(attrs), parser.CurrentLineNumber)
        if stack:
            stack[-1].children.append(tag)
        else:
            roots.append(tag)
        stack.append(tag)

    def end(name: str) -> None:
        stack.pop()

    def chars(data: str) -> None:
        # Text only matters inside <rosparam> (inline YAML); keep it for every tag anyway.
        if stack:
            stack[-1].text += data

    parser.StartElementHandler = start
    parser.EndElementHandler = end
    parser.CharacterDataHandler = chars
    try:
        parser.Parse(text, True)
    except expat.ExpatError as exc:
        reason = expat.errors.messages[exc.code] if exc.code is not None else str(exc)
        raise LaunchError(
            f"malformed XML: {reason} (column {exc.offset + 1})", file, exc.lineno
        ) from None
    root = roots[0]
    if root.name != "launch":
        raise LaunchError(
            f"the root tag must be <launch>, not <{shorten(root.name)}>", file, root.line
        )
    return root


def read_xml(file: Path) -> Tag:
    """Read and parse ``file``; an unreadable file is a :class:`LaunchError` naming it."""
    try:
        data = read_bounded(file)
    except OSError as exc:
        raise LaunchError(f"cannot read the launch file: {exc.strerror}", file) from None
    return parse_xml(data, file)
