"""The package's floors, read from every module's imports (parsed, never executed).

msgs, maps, planning and sim are pure layers; above them graph, then nodes, then launch, then
stack (with web and ros1, the transports' own floors, and bags, the recordings, beside it),
then cli; labkit (the lab's tests of a user's planner) stands on planning alone. A module may
import only from its own floor or below; the package's ``__init__``, ``errors`` and ``inputs`` (the bounds on untrusted input), beneath every
floor, import none. No module but the cli's
sub-command loader imports a dronenav module by a string.
"""

from __future__ import annotations

import ast
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

import pytest

from tests.support import ROOT

PACKAGE = ROOT / "src" / "dronenav"
PURE = ("msgs", "maps", "planning", "sim")
UPPER = ("graph", "nodes", "launch", "stack", "web", "ros1", "bags", "labkit", "cli")
#: The floors nothing is above, so no rule limits them: the commands and ``python -m``.
TOP = ("cli", "__main__")

#: Floor -> the floors it must not import. "" is the package's own ``__init__`` and
#: ``errors``, which every module imports: they import no floor at all, or importing any
#: module would load that floor too.
FORBIDDEN: dict[str, tuple[str, ...]] = {
    "": (*PURE, *UPPER),
    "errors": (*PURE, *UPPER),
    "inputs": (*PURE, *UPPER),
    "msgs": UPPER,
    "maps": UPPER,
    "planning": UPPER,
    "sim": UPPER,
    "graph": ("nodes", "launch", "stack", "web", "ros1", "bags", "cli"),
    "nodes": ("launch", "stack", "web", "ros1", "bags", "cli"),
    "launch": ("nodes", "stack", "web", "ros1", "bags", "cli"),
    "web": ("stack", "ros1", "bags", "cli"),
    "ros1": ("nodes", "launch", "stack", "web", "bags", "cli"),
    "bags": ("nodes", "launch", "stack", "web", "ros1", "cli"),
    "stack": ("cli",),
    # the lab's tests of a user's planner: planning and below (it runs the planner in a child)
    "labkit": ("graph", "nodes", "launch", "stack", "web", "ros1", "bags", "cli"),
}

#: The one module allowed to import dronenav modules by name: the sub-command loader.
# The command line loads its subcommands by name; the planner loader imports the module a user
# names (``--planner mypkg.planning:MyPlanner``), which is no floor of dronenav's.
STRING_IMPORTS_ALLOWED = {
    PACKAGE / "cli" / "__init__.py",
    PACKAGE / "planning" / "planners" / "spec.py",
}
_BY_STRING = {"import_module", "find_spec", "__import__"}


@dataclass(frozen=True)
class Import:
    """One import statement (or import-by-string call) of a module."""

    file: Path
    line: int
    module: str  # the imported module's dotted name; "" for a name not known statically

    def where(self) -> str:
        return f"{self.file.relative_to(ROOT)}:{self.line}"


def module_name(file: Path) -> str:
    """``src/dronenav/sim/world.py`` -> ``dronenav.sim.world`` (a package is its __init__)."""
    parts = list(file.relative_to(PACKAGE.parent).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def _absolute(file: Path, node: ast.ImportFrom) -> str:
    if node.level == 0:
        return node.module or ""
    package = module_name(file).split(".")
    if file.name != "__init__.py":
        package.pop()
    base = package[: len(package) - (node.level - 1)]
    return ".".join([*base, node.module] if node.module else base)


def imports_of(file: Path, source: str | None = None) -> Iterator[Import]:
    """Every dronenav module ``file`` imports, wherever the statement sits (functions and
    ``TYPE_CHECKING`` blocks too)."""
    tree = ast.parse(source if source is not None else file.read_text(), str(file))
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            for alias in node.names:
                yield Import(file, node.lineno, alias.name)
        elif isinstance(node, ast.ImportFrom):
            base = _absolute(file, node)
            if base == "dronenav":  # from dronenav import graph
                for alias in node.names:
                    yield Import(file, node.lineno, f"dronenav.{alias.name}")
            else:
                yield Import(file, node.lineno, base)


def string_imports_of(file: Path, source: str | None = None) -> Iterator[Import]:
    """Calls of ``import_module``/``find_spec``/``__import__`` whose name is a dronenav module
    or not a plain string (so it could be one)."""
    tree = ast.parse(source if source is not None else file.read_text(), str(file))
    for node in ast.walk(tree):
        if not isinstance(node, ast.Call):
            continue
        func = node.func
        name = func.attr if isinstance(func, ast.Attribute) else getattr(func, "id", "")
        if name not in _BY_STRING or not node.args:
            continue
        first = node.args[0]
        if isinstance(first, ast.Constant) and isinstance(first.value, str):
            if first.value == "dronenav" or first.value.startswith("dronenav."):
                yield Import(file, node.lineno, first.value)
        else:
            yield Import(file, node.lineno, "")


def floor_of(module: str) -> str | None:
    """``dronenav.sim.world`` -> ``sim``, ``dronenav.errors`` -> ``errors``, ``dronenav`` ->
    "" (its ``__init__``); None outside the package."""
    parts = module.split(".")
    if parts[0] != "dronenav":
        return None
    return parts[1] if len(parts) > 1 else ""


def violations(file: Path, source: str | None = None) -> list[str]:
    """``file:line: dronenav.X imports dronenav.Y (X must not import Y)`` for each bad import."""
    own = floor_of(module_name(file)) or ""
    banned = FORBIDDEN.get(own, ())
    found = []
    for imp in imports_of(file, source):
        target = floor_of(imp.module)
        if target in banned and target != own:
            found.append(
                f"{imp.where()}: {module_name(file)} imports {imp.module} "
                f"({own or 'dronenav'} must not import {target})"
            )
    if file not in STRING_IMPORTS_ALLOWED:
        for imp in string_imports_of(file, source):
            what = imp.module or "a module named at run time"
            found.append(
                f"{imp.where()}: imports {what} by a string; import it, or take it as a parameter"
            )
    return found


def package_files() -> list[Path]:
    return sorted(PACKAGE.rglob("*.py"))


def test_every_floor_is_checked() -> None:
    files = package_files()
    floors = {floor_of(module_name(f)) for f in files}
    # a floor renamed or emptied would make its rule pass by having nothing to check
    assert set(FORBIDDEN) <= floors
    # and a new floor needs a rule: without one, it could import anything
    assert floors <= {*FORBIDDEN, *TOP}, sorted(str(f) for f in floors - {*FORBIDDEN, *TOP})
    assert len(files) > 50
    assert sum(1 for f in files for _ in imports_of(f)) > 300


def test_no_module_imports_a_higher_floor() -> None:
    found = [v for f in package_files() for v in violations(f)]
    assert found == [], "imports against the layering:\n" + "\n".join(found)


@pytest.mark.parametrize(
    ("where", "source", "expected"),
    [
        ("sim/world.py", "from dronenav.nodes import get_node_type\n", "sim must not import nodes"),
        (
            "sim/world.py",
            "def f():\n    from ..graph import LocalGraph\n",
            ":2: dronenav.sim.world imports dronenav.graph",
        ),
        ("maps/__init__.py", "from dronenav import web\n", "maps must not import web"),
        ("planning/api.py", "import dronenav.stack.mission\n", "planning must not import stack"),
        (
            "graph/local.py",
            "from typing import TYPE_CHECKING\nif TYPE_CHECKING:\n    from dronenav.launch import LaunchPlan\n",
            ":3: ",
        ),
        (
            "nodes/path_planner.py",
            "from dronenav.web.server import WebServer\n",
            "nodes must not import web",
        ),
        (
            "launch/launcher.py",
            "from dronenav.nodes import NODE_TYPES\n",
            "launch must not import nodes",
        ),
        (
            "launch/launcher.py",
            "import importlib\nimportlib.import_module('dronenav.nodes')\n",
            "imports dronenav.nodes by a string",
        ),
        (
            "stack/assembly.py",
            "import importlib.util\nimportlib.util.find_spec(name)\n",
            "a module named at run time",
        ),
        (
            "stack/assembly.py",
            "from dronenav.cli.fly import has_display\n",
            "stack must not import cli",
        ),
        ("errors.py", "from dronenav.maps import MapError\n", "errors must not import maps"),
        ("__init__.py", "from dronenav.cli import main\n", "dronenav must not import cli"),
        ("__init__.py", "from . import graph\n", "dronenav must not import graph"),
    ],
)
def test_the_check_names_file_and_line(where: str, source: str, expected: str) -> None:
    found = violations(PACKAGE / where, source)
    assert len(found) == 1, found
    assert found[0].startswith(f"src/dronenav/{where}:")
    assert expected in found[0]


@pytest.mark.parametrize(
    ("where", "source"),
    [
        (
            "nodes/sim_control.py",
            "from dronenav.graph import Clock\nfrom dronenav.sim.world import ObstacleField\n",
        ),
        (
            "launch/loader.py",
            "from .plan import LaunchPlan\nfrom dronenav.graph.names import join\n",
        ),
        ("planning/api.py", "import importlib\nimportlib.import_module('numba')\n"),
        ("cli/__init__.py", "import importlib\nimportlib.import_module(f'{__name__}.fly')\n"),
        ("__main__.py", "from dronenav.cli import main\n"),
        ("errors.py", "import dataclasses\n"),
    ],
)
def test_what_the_layering_allows(where: str, source: str) -> None:
    assert violations(PACKAGE / where, source) == []
