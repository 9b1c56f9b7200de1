"""Turn a roslaunch XML file into a :class:`LaunchPlan`, following roslaunch's rules.

Scopes work as in roslaunch: ``<group>`` and ``<node>`` copy the enclosing scope (args,
remaps, private ``~params``), so what they declare stays inside them; ``<include>`` starts a new
arg scope fed only by its ``<arg>`` children (or every arg with ``pass_all_args``) but keeps the
remaps and namespace. Everything is resolved here; nothing is started.
"""

from __future__ import annotations

import dataclasses
import difflib
import logging
import os
import shlex
from collections.abc import Mapping, MutableMapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

from dronenav.graph.errors import GraphError
from dronenav.graph.names import check_name, join, normalize
from dronenav.inputs import load_yaml, quote, read_text_bounded, shorten, yaml_problem
from dronenav.launch.errors import LaunchError
from dronenav.launch.plan import LaunchPlan, NodeSpec
from dronenav.launch.substitution import SubstitutionContext, SubstitutionError, substitute
from dronenav.launch.values import convert_value, to_bool
from dronenav.launch.xmltree import Tag, read_xml

_log = logging.getLogger(__name__)

_IFUNLESS = ("if", "unless")

# Tags that exist in roslaunch but mean nothing when every node runs in this one process.
_UNSUPPORTED_TAGS = {
    "env": "environment variables are per process, and every node runs in this one process",
    "machine": "every node runs in this one process, on this machine",
    "test": "rostest tests are not run by the launcher; use pytest",
    "master": "there is no ROS master; the graph is in this process",
}

# Top-level and group children; node and include children are checked separately.
_SCOPE_TAGS = ("arg", "node", "param", "rosparam", "remap", "group", "include")


@dataclass
class _FileArgs:
    """Args handed to one file (command line or ``<include>``) and which of them it declared."""

    passed: dict[str, str]
    used: set[str] = field(default_factory=set)
    lenient: bool = False  # pass_all_args: extra args are fine, as in roslaunch


@dataclass
class _Scope:
    file: Path
    ns: str
    args: dict[str, str | None]
    file_args: _FileArgs
    remaps: list[tuple[str, str]]
    private: list[tuple[str, Any]]  # ~params declared outside a node: set on each later node

    def child(self, ns: str | None = None) -> _Scope:
        return dataclasses.replace(
            self,
            ns=self.ns if ns is None else _ns_join(self.ns, ns),
            args=dict(self.args),
            remaps=list(self.remaps),
            private=list(self.private),
        )


def _ns_join(ns: str, name: str) -> str:
    """roslaunch's ``ns_join``: a global or private name stands alone, else it goes under ns."""
    if name.startswith(("/", "~")):
        return name
    return join(ns, name) if name else ns


class _Loader:
    def __init__(
        self,
        env: Mapping[str, str],
        packages: Mapping[str, Path],
    ) -> None:
        self.env = env
        self.packages = packages
        self.anon: MutableMapping[str, str] = {}
        self.params: dict[str, Any] = {}
        self.nodes: list[NodeSpec] = []
        self.files: list[Path] = []
        self.stack: list[Path] = []

    # --- helpers ---------------------------------------------------------------------------

    def fail(self, scope: _Scope, tag: Tag, message: str) -> LaunchError:
        return LaunchError(f"{tag.describe()}: {message}", scope.file, tag.line)

    def sub(self, scope: _Scope, tag: Tag, attr: str, text: str) -> str:
        ctx = SubstitutionContext(scope.args, self.env, self.packages, scope.file, self.anon)
        try:
            return substitute(text, ctx)
        except SubstitutionError as exc:
            raise self.fail(scope, tag, f"attribute {attr}: {exc.reason}") from None

    def attrs(
        self,
        scope: _Scope,
        tag: Tag,
        allowed: tuple[str, ...],
        required: tuple[str, ...] = (),
    ) -> dict[str, str] | None:
        """The tag's attributes, substituted; None when its if/unless says to skip it.

        An attribute roslaunch does not know for this tag is an error (roslaunch only warns,
        but a misspelt attribute would otherwise be ignored without a word).
        """
        unknown = [a for a in tag.attrs if a not in allowed and a not in _IFUNLESS]
        if unknown:
            raise self.fail(
                scope,
                tag,
                f"unknown attribute '{unknown[0]}'; <{tag.name}> takes: "
                + ", ".join((*allowed, *_IFUNLESS)),
            )
        if not self.enabled(scope, tag):
            return None
        missing = [a for a in required if a not in tag.attrs]
        if missing:
            raise self.fail(scope, tag, f"missing required attribute '{missing[0]}'")
        return {k: self.sub(scope, tag, k, v) for k, v in tag.attrs.items() if k not in _IFUNLESS}

    def enabled(self, scope: _Scope, tag: Tag) -> bool:
        if "if" in tag.attrs and "unless" in tag.attrs:
            raise self.fail(scope, tag, "cannot have both 'if' and 'unless'")
        for key, want in (("if", True), ("unless", False)):
            if key in tag.attrs:
                text = self.sub(scope, tag, key, tag.attrs[key])
                try:
                    return to_bool(text) == want
                except ValueError:
                    raise self.fail(
                        scope, tag, f"attribute {key}: {quote(text)} is not true, false, 1 or 0"
                    ) from None
        return True

    def flag(self, scope: _Scope, tag: Tag, values: dict[str, str], key: str) -> bool:
        if key not in values:
            return False
        try:
            return to_bool(values[key])
        except ValueError:
            raise self.fail(
                scope, tag, f"attribute {key}: {quote(values[key])} is not true or false"
            ) from None

    def check_graph_name(self, scope: _Scope, tag: Tag, what: str, name: str) -> None:
        try:
            check_name(name)
        except GraphError as exc:
            raise self.fail(scope, tag, f"{what}: {exc}") from None

    def path(self, scope: _Scope, text: str) -> Path:
        """A file named in a launch file; relative paths are relative to that launch file.

        (roslaunch uses the working directory, so such files only work from one folder;
        ``$(find pkg)`` and ``$(dirname)`` paths are absolute and behave the same here.)
        """
        path = Path(text).expanduser()
        return path if path.is_absolute() else scope.file.resolve().parent / path

    def set_param(self, name: str, value: Any) -> None:
        """Set a global parameter as the parameter server would: a mapping replaces the
        whole namespace, flattened to its leaves."""
        name = normalize(name)
        for key in [k for k in self.params if k == name or k.startswith(name + "/")]:
            del self.params[key]
        self._set_leaves(name, value)

    def _set_leaves(self, name: str, value: Any) -> None:
        if isinstance(value, Mapping):
            for key, sub in value.items():
                self._set_leaves(_ns_join(name, str(key)), sub)
        else:
            self.params[normalize(name)] = value

    # --- files ---------------------------------------------------------------------------

    def load_file(
        self,
        file: Path,
        file_args: _FileArgs,
        ns: str,
        remaps: list[tuple[str, str]],
        private: list[tuple[str, Any]],
    ) -> _Scope:
        resolved = file.resolve()
        if resolved in self.stack:
            chain = " -> ".join(str(p) for p in [*self.stack, resolved])
            raise LaunchError(f"include cycle: {chain}", file)
        root = read_xml(file)
        self.files.append(file)
        scope = _Scope(file, ns, {}, file_args, remaps, private)
        allowed = ("deprecated",)
        values = self.attrs(scope, root, allowed)
        if values is None:
            return scope
        if "deprecated" in values:
            _log.warning("%s is deprecated: %s", file, values["deprecated"])
        self.stack.append(resolved)
        try:
            self.children(scope, root)
        finally:
            self.stack.pop()
        if not file_args.lenient:
            unused = sorted(set(file_args.passed) - file_args.used)
            if unused:
                declared = ", ".join(sorted(scope.args)) or "none"
                hints = [
                    f"{u} -> {m[0]}?"
                    for u in unused
                    if (m := difflib.get_close_matches(u, list(scope.args), n=1))
                ]
                hint = f" (did you mean: {', '.join(hints)})" if hints else ""
                raise LaunchError(
                    f"unknown arg(s) {', '.join(unused)}: not declared by this file; "
                    f"it declares: {declared}{hint}",
                    file,
                )
        return scope

    def children(self, scope: _Scope, parent: Tag) -> None:
        for tag in parent.children:
            handler = getattr(self, f"tag_{tag.name}", None)
            if tag.name in _SCOPE_TAGS and handler is not None:
                handler(scope, tag)
            elif tag.name in _UNSUPPORTED_TAGS:
                raise self.fail(scope, tag, f"not supported: {_UNSUPPORTED_TAGS[tag.name]}")
            else:
                raise self.fail(
                    scope,
                    tag,
                    f"unknown tag inside <{parent.name}>; known: {', '.join(_SCOPE_TAGS)}",
                )

    # --- tags ----------------------------------------------------------------------------

    def tag_arg(self, scope: _Scope, tag: Tag) -> None:
        values = self.attrs(scope, tag, ("name", "value", "default", "doc"), ("name",))
        if values is None:
            return
        name = values["name"]
        if not name or any(c.isspace() or c in "$()" for c in name):
            raise self.fail(scope, tag, f"invalid arg name {quote(name)}")
        if "value" in values and "default" in values:
            raise self.fail(scope, tag, "an <arg> takes value= or default=, not both")
        fa = scope.file_args
        if name in scope.args and not fa.lenient:
            raise self.fail(scope, tag, f"arg '{shorten(name)}' is declared twice")
        fa.used.add(name)
        if "value" in values:
            if name in fa.passed and not fa.lenient and fa.passed[name] != values["value"]:
                raise self.fail(
                    scope,
                    tag,
                    f"arg '{name}' is fixed to {quote(values['value'])} (value=) and cannot be set "
                    f"to {quote(fa.passed[name])}",
                )
            scope.args[name] = values["value"]
        else:
            scope.args[name] = fa.passed.get(name, values.get("default"))

    def tag_param(self, scope: _Scope, tag: Tag, node: str | None = None) -> None:
        allowed = ("name", "value", "type", "textfile", "binfile", "command")
        values = self.attrs(scope, tag, allowed, ("name",))
        if values is None:
            return
        for key, why in (
            ("binfile", "binary parameters cannot travel as rosbridge JSON"),
            ("command", "running shell commands from launch files is not supported"),
        ):
            if key in values:
                raise self.fail(scope, tag, f"attribute {key}: not supported: {why}")
        sources = [k for k in ("value", "textfile") if k in values]
        if len(sources) != 1:
            raise self.fail(scope, tag, "a <param> takes exactly one of value= or textfile=")
        name = values["name"].strip()
        self.check_graph_name(scope, tag, "param name", name)
        type_name = values.get("type", "auto")
        if sources[0] == "textfile":
            path = self.path(scope, values["textfile"])
            try:
                text = read_text_bounded(path)
            except OSError as exc:
                raise self.fail(scope, tag, f"textfile {path}: {exc.strerror}") from None
            type_name = values.get("type", "str")
        else:
            text = values["value"]
        try:
            value = convert_value(text, type_name)
        except ValueError as exc:
            raise self.fail(scope, tag, f"param {shorten(name)}: {exc}") from None
        self.place_param(scope, name, value, node)

    def place_param(self, scope: _Scope, name: str, value: Any, node: str | None) -> None:
        """Put a parameter where roslaunch puts it: inside a node, relative and ``~`` names are
        the node's private ones; outside, ``~`` names wait for each later node of the scope."""
        if node is not None:
            target = name if name.startswith("/") else join(node, name.lstrip("~"))
            self.set_param(target, value)
        elif name.startswith("~"):
            scope.private.append((name[1:], value))
        else:
            self.set_param(_ns_join(scope.ns, name), value)

    def tag_rosparam(self, scope: _Scope, tag: Tag, node: str | None = None) -> None:
        allowed = ("command", "ns", "file", "param", "subst_value")
        values = self.attrs(scope, tag, allowed)
        if values is None:
            return
        command = values.get("command", "load")
        if command != "load":
            raise self.fail(
                scope,
                tag,
                f"command={quote(command)} is not supported (only load); "
                "dump and delete act on a running parameter server, not on a launch",
            )
        if "file" in values:
            path = self.path(scope, values["file"])
            try:
                text = read_text_bounded(path)
            except OSError as exc:
                raise self.fail(scope, tag, f"file {path}: {exc.strerror}") from None
            first_line = 1
        else:
            text = tag.text
            first_line = tag.line
        if self.flag(scope, tag, values, "subst_value"):
            text = self.sub(scope, tag, "(text)", text)
        try:
            value = load_yaml(text)
        except yaml.YAMLError as exc:
            raise self.fail(scope, tag, f"invalid YAML: {yaml_problem(exc, first_line)}") from None
        ns, param = values.get("ns", ""), values.get("param", "")
        # ns= is roslaunch's older spelling of a prefix for param=; either may be absent.
        name = param if not ns or param.startswith(("/", "~")) else f"{ns.rstrip('/')}/{param}"
        name = name.rstrip("/") if param else ns
        if value is None:
            return
        if not name:
            if not isinstance(value, Mapping):
                raise self.fail(
                    scope, tag, "a value that is not a mapping needs a param= name to load into"
                )
            for key, sub in value.items():
                self.check_graph_name(scope, tag, "rosparam key", str(key))
                self.place_param(scope, str(key), sub, node)
            return
        self.check_graph_name(scope, tag, "rosparam name", name)
        self.place_param(scope, name, value, node)

    def tag_remap(self, scope: _Scope, tag: Tag, into: list[tuple[str, str]] | None = None) -> None:
        values = self.attrs(scope, tag, ("from", "to"), ("from", "to"))
        if values is None:
            return
        for key in ("from", "to"):
            self.check_graph_name(scope, tag, key, values[key])
        (scope.remaps if into is None else into).append((values["from"], values["to"]))

    def ns_attr(self, scope: _Scope, tag: Tag, values: dict[str, str]) -> str | None:
        if "ns" not in values:
            return None
        ns = values["ns"]
        if not ns:
            raise self.fail(scope, tag, "attribute ns is empty")
        self.check_graph_name(scope, tag, "ns", ns)
        if ns.startswith("~"):
            raise self.fail(scope, tag, "attribute ns cannot be a private (~) name")
        return ns

    def no_clear_params(self, scope: _Scope, tag: Tag, values: dict[str, str]) -> None:
        if self.flag(scope, tag, values, "clear_params"):
            raise self.fail(
                scope,
                tag,
                "clear_params=true is not supported: nodes share one parameter server that "
                "cannot delete names through the Transport interface; launch into a fresh graph",
            )

    def tag_group(self, scope: _Scope, tag: Tag) -> None:
        values = self.attrs(scope, tag, ("ns", "clear_params"))
        if values is None:
            return
        self.no_clear_params(scope, tag, values)
        self.children(scope.child(self.ns_attr(scope, tag, values)), tag)

    def tag_node(self, scope: _Scope, tag: Tag) -> None:
        allowed = (
            "name", "pkg", "type", "args", "ns", "output", "respawn", "respawn_delay",
            "required", "cwd", "clear_params", "launch-prefix", "machine",
        )  # fmt: skip
        values = self.attrs(scope, tag, allowed, ("name", "pkg", "type"))
        if values is None:
            return
        name = values["name"]
        if not name or "/" in name or name.startswith("~"):
            raise self.fail(scope, tag, f"node name {quote(name)} must be a base name (no / or ~)")
        self.check_graph_name(scope, tag, "node name", name)
        if values["pkg"] not in self.packages:
            raise self.fail(
                scope,
                tag,
                f"unknown package '{shorten(values['pkg'])}'; known packages: "
                + ", ".join(sorted(self.packages)),
            )
        if values.get("output", "log") not in ("log", "screen"):
            raise self.fail(
                scope, tag, f"attribute output: {quote(values['output'])} is not log or screen"
            )
        for key in ("respawn", "required"):
            self.flag(scope, tag, values, key)  # validated; every node lives in this process
        if values.get("machine"):
            raise self.fail(
                scope, tag, f"attribute machine: not supported: {_UNSUPPORTED_TAGS['machine']}"
            )
        if values.get("launch-prefix"):
            raise self.fail(
                scope, tag, "attribute launch-prefix: not supported: nodes are not processes"
            )
        self.no_clear_params(scope, tag, values)
        node_scope = scope.child(self.ns_attr(scope, tag, values))
        full = join(node_scope.ns, name)
        for other in self.nodes:
            if other.full_name == full:
                raise self.fail(
                    scope,
                    tag,
                    f"a node named {full} is already declared at {other.file}:{other.line}",
                )
        try:
            args = tuple(shlex.split(values.get("args", "")))
        except ValueError as exc:
            raise self.fail(scope, tag, f"attribute args: {exc}") from None
        remaps = list(node_scope.remaps)
        for key, value in scope.private:
            self.set_param(join(full, key), value)
        for child in tag.children:
            if child.name == "remap":
                self.tag_remap(node_scope, child, into=remaps)
            elif child.name in ("param", "rosparam"):
                getattr(self, f"tag_{child.name}")(node_scope, child, node=full)
            elif child.name == "env":
                raise self.fail(scope, child, f"not supported: {_UNSUPPORTED_TAGS['env']}")
            else:
                raise self.fail(
                    scope, child, "unknown tag inside <node>; known: remap, param, rosparam"
                )
        self.nodes.append(
            NodeSpec(
                name=name,
                namespace=node_scope.ns,
                pkg=values["pkg"],
                type=values["type"],
                args=args,
                remaps=tuple(remaps),
                file=scope.file,
                line=tag.line,
            )
        )

    def tag_include(self, scope: _Scope, tag: Tag) -> None:
        values = self.attrs(scope, tag, ("file", "ns", "clear_params", "pass_all_args"), ("file",))
        if values is None:
            return
        self.no_clear_params(scope, tag, values)
        child = scope.child(self.ns_attr(scope, tag, values))
        lenient = self.flag(scope, tag, values, "pass_all_args")
        passed: dict[str, str] = {}
        if lenient:
            passed = {k: v for k, v in scope.args.items() if v is not None}
        for arg in tag.children:
            if arg.name != "arg":
                raise self.fail(scope, arg, "unknown tag inside <include>; known: arg")
            arg_values = self.attrs(scope, arg, ("name", "value", "default", "doc"), ("name",))
            if arg_values is None:
                continue
            given = [k for k in ("value", "default") if k in arg_values]
            if len(given) != 1:
                raise self.fail(
                    scope, arg, "an <arg> passed to <include> takes value= (or default=)"
                )
            passed[arg_values["name"]] = arg_values[given[0]]
        path = self.path(scope, values["file"])
        if not path.is_file():
            raise self.fail(scope, tag, f"cannot include {path}: no such file")
        try:
            self.load_file(
                path,
                _FileArgs(passed, lenient=lenient),
                child.ns,
                child.remaps,
                child.private,
            )
        except LaunchError as exc:
            raise LaunchError(
                f"{exc.reason} (included from {scope.file}:{tag.line})", exc.file, exc.line
            ) from None


def load_plan(
    file: Path,
    args: Mapping[str, str],
    *,
    packages: Mapping[str, Path],
    env: Mapping[str, str] | None = None,
) -> LaunchPlan:
    """Resolve the launch ``file`` with command-line ``args`` into a :class:`LaunchPlan`.

    ``packages`` is what ``$(find pkg)`` knows; ``env`` defaults to ``os.environ``.
    """
    loader = _Loader(os.environ if env is None else env, packages)
    file_args = _FileArgs({str(k): str(v) for k, v in args.items()})
    scope = loader.load_file(file, file_args, "/", [], [])
    resolved = {k: v for k, v in scope.args.items() if v is not None}
    return LaunchPlan(
        file=file,
        args=resolved,
        params=dict(loader.params),
        nodes=tuple(loader.nodes),
        files=tuple(loader.files),
    )
