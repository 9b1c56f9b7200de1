"""Naming a planner: a registered name, a class in a file, a class in a module, an entry point.

Everywhere a planner is named (``--planner``, the ``path_planner`` node's ``planner`` parameter,
``plan(planner=...)``) one of these is accepted:

* ``astar`` -- a registered name (:func:`~dronenav.planning.planner_names`: dronenav's own, those
  registered in-process with :func:`~dronenav.planning.register_planner`, and those that
  installed packages declare under the ``dronenav.planners`` entry point group);
* ``my_astar.py:AStarPlanner`` -- class ``AStarPlanner`` of the Python file ``my_astar.py``
  (relative to the current folder, or absolute);
* ``mypkg.planning:MyPlanner`` -- class ``MyPlanner`` of the importable module
  ``mypkg.planning``.

The class is either dronenav's :class:`~dronenav.planning.planners.Planner` or has the lab's
shape (``Cls(safe_distance=N).plan(map_data, drone_position, goal_position)``), which
:func:`~dronenav.planning.lab_shape.lab_shape_planner` adapts. :func:`planner_type` checks a
class and returns the :class:`Planner` subclass that runs it, or raises naming what is missing.
"""

from __future__ import annotations

import contextlib
import hashlib
import importlib
import importlib.util
import inspect
import os
import re
import sys
from dataclasses import dataclass
from enum import StrEnum
from pathlib import Path
from types import ModuleType

from dronenav.inputs import quote, shorten
from dronenav.planning.errors import InvalidOptionError, PlannerSpecError
from dronenav.planning.planners.base import Planner

#: The entry point group a package declares its planners in (``name = "module:Class"``).
ENTRY_POINT_GROUP = "dronenav.planners"

_IDENTIFIER = re.compile(r"[A-Za-z_][A-Za-z0-9_]*")
_MODULE = re.compile(r"[A-Za-z_][A-Za-z0-9_]*(\.[A-Za-z_][A-Za-z0-9_]*)*")


class SpecKind(StrEnum):
    """How a planner is named."""

    NAME = "name"
    FILE = "file"
    MODULE = "module"


@dataclass(frozen=True, slots=True)
class PlannerSpec:
    """A parsed planner name (nothing imported yet).

    Attributes:
        text: the text as given.
        kind: a registered name, a file or a module.
        target: the file's path (as given) or the module's dotted name; the name itself for NAME.
        attribute: the class's name in the file or module ("" for NAME).
    """

    text: str
    kind: SpecKind
    target: str
    attribute: str = ""

    @property
    def label(self) -> str:
        """How messages name the planner: ``my_astar.py:AStarPlanner`` (the file's own name)."""
        if self.kind is SpecKind.FILE:
            return f"{Path(self.target).name}:{self.attribute}"
        return self.text

    @property
    def path(self) -> Path:
        """The file of a FILE spec, made absolute against the current folder."""
        return Path(self.target).expanduser().absolute()

    def absolute(self) -> PlannerSpec:
        """The same spec with a file's path made absolute (so that it means the same file from
        another folder); other kinds unchanged."""
        if self.kind is not SpecKind.FILE:
            return self
        path = str(self.path)
        return PlannerSpec(f"{path}:{self.attribute}", self.kind, path, self.attribute)


def parse_planner_spec(text: object) -> PlannerSpec:
    """Parse ``text`` (see the module docstring); only the syntax is checked, and that a file
    exists. Raises :class:`PlannerSpecError` naming the problem."""
    if not isinstance(text, str) or not text.strip():
        raise PlannerSpecError(
            f"a planner is a name, FILE.py:CLASS or MODULE:CLASS, got {quote(text)}"
        )
    text = text.strip()
    if ":" not in text or re.fullmatch(r"[A-Za-z]:[\\/][^:]*", text):
        return PlannerSpec(text, SpecKind.NAME, text)
    target, _, attribute = text.rpartition(":")
    if not _IDENTIFIER.fullmatch(attribute):
        raise PlannerSpecError(
            f"planner {quote(text)}: {quote(attribute)} after the last ':' is not a class name"
        )
    if target.endswith(".py") or os.sep in target or "/" in target:
        path = Path(target).expanduser()
        try:
            is_file = path.is_file()
        except (OSError, ValueError):  # a name too long for the system, a NUL in it
            is_file = False
        if not is_file:
            raise PlannerSpecError(
                f"planner {quote(text)}: there is no file {shorten(str(target))}"
            )
        return PlannerSpec(text, SpecKind.FILE, target, attribute)
    if not _MODULE.fullmatch(target):
        raise PlannerSpecError(
            f"planner {quote(text)}: {quote(target)} is neither a .py file nor a module name"
        )
    return PlannerSpec(text, SpecKind.MODULE, target, attribute)


def _module_name(path: Path) -> str:
    """A module name of its own for a planner file (two files with one stem never collide)."""
    digest = hashlib.sha1(str(path).encode()).hexdigest()[:10]
    stem = re.sub(r"\W", "_", path.stem)
    return f"dronenav_planner_file_{stem}_{digest}"


def load_file_module(path: Path) -> ModuleType:
    """Execute the Python file ``path`` as a new module (each call reads the file afresh).

    The module is entered in ``sys.modules`` (dataclasses and pickling look their class's
    module up there), and the file's folder is first on ``sys.path`` while it runs, so that it
    can import modules beside it, as when run from its folder.
    """
    name = _module_name(path)
    module_spec = importlib.util.spec_from_file_location(name, path)
    if module_spec is None or module_spec.loader is None:
        raise PlannerSpecError(f"cannot load {path} as Python")
    module = importlib.util.module_from_spec(module_spec)
    folder = str(path.parent)
    sys.modules[name] = module
    sys.path.insert(0, folder)
    try:
        module_spec.loader.exec_module(module)
    except BaseException:
        sys.modules.pop(name, None)
        raise
    finally:
        with contextlib.suppress(ValueError):  # the file's code may have removed it already
            sys.path.remove(folder)
    return module


def load_spec_object(spec: PlannerSpec, *, reload: bool = False) -> object:
    """The object a FILE or MODULE spec names (the user's code runs: its exceptions propagate,
    except that a missing module or attribute is a :class:`PlannerSpecError`).

    ``reload``: re-execute a module that was imported before (a file is always read afresh).
    """
    if spec.kind is SpecKind.FILE:
        module = load_file_module(spec.path)
    elif spec.kind is SpecKind.MODULE:
        try:
            module = importlib.import_module(spec.target)
        except ModuleNotFoundError as exc:
            if exc.name is not None and spec.target.startswith(exc.name):
                file = Path(spec.target.replace(".", os.sep) + ".py")
                hint = f" (for the file, name it {file}:{spec.attribute})" if file.is_file() else ""
                raise PlannerSpecError(
                    f"planner {quote(spec.text)}: no module named {exc.name!r}{hint}"
                ) from None
            raise
        if reload:
            module = importlib.reload(module)
    else:
        raise PlannerSpecError(f"planner {quote(spec.text)} is a name, not a file or a module")
    try:
        return getattr(module, spec.attribute)
    except AttributeError:
        where = spec.target if spec.kind is SpecKind.MODULE else Path(spec.target).name
        classes = sorted(n for n, v in vars(module).items() if inspect.isclass(v))
        known = f" (its classes: {', '.join(classes)})" if classes else ""
        raise PlannerSpecError(
            f"planner {quote(spec.text)}: {where} has no {spec.attribute!r}{known}"
        ) from None


def planner_type(obj: object, name: str | None = None) -> type[Planner]:
    """The :class:`Planner` subclass that runs ``obj``: ``obj`` itself when it is one, an
    adapter when it has the lab's shape. ``name`` names it (it then need not set ``name``).

    Raises:
        InvalidOptionError: ``obj`` is neither, or lacks something; one line says what.
    """
    if not inspect.isclass(obj):
        raise InvalidOptionError(f"a planner is a class, got {type(obj).__name__} {obj!r:.60}")
    label = obj.__name__
    if issubclass(obj, Planner):
        if inspect.isabstract(obj):
            missing = ", ".join(sorted(getattr(obj, "__abstractmethods__", ())))
            raise InvalidOptionError(f"planner class {label} does not implement {missing}")
        chosen = name if name is not None else getattr(obj, "name", None)
        if not isinstance(chosen, str) or not chosen:
            raise InvalidOptionError(
                f"planner class {label} needs a name: set name = '...' on the class "
                f"or register it with register_planner({label}, name='...')"
            )
        if not isinstance(getattr(obj, "optimal", None), bool):
            raise InvalidOptionError(
                f"planner class {label} needs optimal = True or False (whether it returns "
                "shortest paths)"
            )
        if chosen == getattr(obj, "name", None):
            return obj
        attributes = {"name": chosen, "planner_origin": obj, "__module__": obj.__module__}
        return type(obj.__name__, (obj,), attributes)
    if callable(getattr(obj, "create_plan", None)):
        raise InvalidOptionError(
            f"class {label} has create_plan but does not subclass dronenav.planning.Planner"
        )
    # Imported here: the adapter imports this package (dronenav's own planners never need it).
    from dronenav.planning.lab_shape import lab_shape_planner, lab_shape_problem

    why = lab_shape_problem(obj)
    if why is not None and not callable(getattr(obj, "plan", None)):
        raise InvalidOptionError(
            f"class {label} is not a planner: it has no create_plan(problem) (subclass "
            "dronenav.planning.Planner) and no plan(map_data, drone_position, goal_position) "
            "(the lab's shape)"
        )
    if why is not None:
        raise InvalidOptionError(f"{label} is not a lab planner: {why}")
    chosen = name if name is not None else getattr(obj, "name", None)
    if not isinstance(chosen, str) or not chosen:
        raise InvalidOptionError(
            f"planner class {label} needs a name: register it with "
            f"register_planner({label}, name='...')"
        )
    return lab_shape_planner(obj, chosen)
