"""``$(eval expr)``: roslaunch's Python-expression substitution, evaluated safely.

roslaunch hands the expression to Python's ``eval``. Here it is parsed with :mod:`ast` and only
a small, side-effect-free subset is evaluated: literals, arg names (bare, as roslaunch allows,
or through ``arg('x')``, both typed like ``<param>`` auto values), ``find``/``env``/``optenv``/
``anon``/``dirname``, arithmetic, comparisons, ``and``/``or``/``not``, ``x if c else y``, a few
builtins (``int float str bool len min max abs round``) and plain string methods (``lower upper strip lstrip rstrip startswith endswith split``). Anything else
(attribute access beyond those methods, imports, lambdas, comprehensions) is an error.
"""

from __future__ import annotations

import ast
import operator
from collections.abc import Callable
from typing import Any

from dronenav.inputs import MAX_DEPTH, quote
from dronenav.launch.values import convert_value

_BIN: dict[type[ast.operator], Callable[[Any, Any], Any]] = {
    ast.Add: operator.add,
    ast.Sub: operator.sub,
    ast.Mult: operator.mul,
    ast.Div: operator.truediv,
    ast.FloorDiv: operator.floordiv,
    ast.Mod: operator.mod,
}
_CMP: dict[type[ast.cmpop], Callable[[Any, Any], bool]] = {
    ast.Eq: operator.eq,
    ast.NotEq: operator.ne,
    ast.Lt: operator.lt,
    ast.LtE: operator.le,
    ast.Gt: operator.gt,
    ast.GtE: operator.ge,
    ast.In: lambda a, b: a in b,
    ast.NotIn: lambda a, b: a not in b,
}
_BUILTINS: dict[str, Callable[..., Any]] = {
    "int": int,
    "float": float,
    "str": str,
    "bool": bool,
    "len": len,
    "min": min,
    "max": max,
    "abs": abs,
    "round": round,
}
_STR_METHODS = frozenset(
    ("lower", "upper", "strip", "lstrip", "rstrip", "startswith", "endswith", "split")
)
_CONSTANTS = {"True": True, "False": False, "None": None, "true": True, "false": False}
# Repetition (``"a" * n``) and large results are bounded: an expression must not eat the memory.
_MAX_LEN = 100_000


def _depth(tree: ast.AST) -> int:
    """How many levels the syntax tree ``tree`` has (counted without recursing)."""
    deepest = 0
    level: list[ast.AST] = [tree]
    while level:
        deepest += 1
        if deepest > MAX_DEPTH:
            return deepest
        level = [child for node in level for child in ast.iter_child_nodes(node)]
    return deepest


class EvalError(ValueError):
    """An expression outside the supported subset, or one that fails; the text says which."""


def evaluate(
    expression: str, args: dict[str, str | None], functions: dict[str, Callable[..., str]]
) -> str:
    """The text ``$(eval expression)`` becomes: ``str()`` of the value, as in roslaunch."""
    if "__" in expression:
        raise EvalError("expressions may not contain double underscores")
    try:
        tree = ast.parse(expression.strip(), mode="eval")
    except SyntaxError as exc:
        raise EvalError(f"invalid expression: {exc.msg}") from None
    except (MemoryError, RecursionError):  # the parser's own stack, on thousands of levels
        raise EvalError(f"the expression is nested deeper than {MAX_DEPTH} levels") from None
    if _depth(tree) > MAX_DEPTH:  # the evaluation below recurses once per level
        raise EvalError(f"the expression is nested deeper than {MAX_DEPTH} levels")

    def arg(name: str) -> Any:
        if name not in args:
            declared = ", ".join(sorted(args)) or "none"
            raise EvalError(f"arg '{name}' is not declared; declared args: {declared}")
        value = args[name]
        if value is None:
            raise EvalError(f"arg '{name}' is required but not set (pass {name}:=VALUE)")
        return convert_value(value, "auto")

    calls: dict[str, Callable[..., Any]] = {**_BUILTINS, **functions, "arg": arg}

    def ev(node: ast.AST) -> Any:
        if isinstance(node, ast.Expression):
            return ev(node.body)
        if isinstance(node, ast.Constant) and isinstance(node.value, str | int | float | bool):
            return node.value
        if isinstance(node, ast.Name):
            if node.id in _CONSTANTS:
                return _CONSTANTS[node.id]
            if node.id in args:
                return arg(node.id)
            raise EvalError(f"unknown name '{node.id}' (not a declared arg)")
        if isinstance(node, ast.List | ast.Tuple):
            items = [ev(e) for e in node.elts]
            return items if isinstance(node, ast.List) else tuple(items)
        if isinstance(node, ast.UnaryOp):
            value = ev(node.operand)
            if isinstance(node.op, ast.Not):
                return not value
            if isinstance(node.op, ast.USub):
                return -value
            if isinstance(node.op, ast.UAdd):
                return +value
        if isinstance(node, ast.BoolOp):
            result = ev(node.values[0])
            for sub in node.values[1:]:
                if isinstance(node.op, ast.And) and not result:
                    return result
                if isinstance(node.op, ast.Or) and result:
                    return result
                result = ev(sub)
            return result
        if isinstance(node, ast.BinOp) and type(node.op) in _BIN:
            left, right = ev(node.left), ev(node.right)
            if isinstance(node.op, ast.Mod) and isinstance(left, str):
                raise EvalError("% string formatting is not supported; use +")
            if isinstance(node.op, ast.Mult) and (
                isinstance(left, str | list | tuple) or isinstance(right, str | list | tuple)
            ):
                count = right if isinstance(left, str | list | tuple) else left
                seq = left if isinstance(left, str | list | tuple) else right
                if isinstance(count, int) and len(seq) * count > _MAX_LEN:
                    raise EvalError("the result would be too long")
            return _BIN[type(node.op)](left, right)
        if isinstance(node, ast.Compare):
            left = ev(node.left)
            for op, comparator in zip(node.ops, node.comparators, strict=True):
                right = ev(comparator)
                if not _CMP[type(op)](left, right):
                    return False
                left = right
            return True
        if isinstance(node, ast.IfExp):
            return ev(node.body) if ev(node.test) else ev(node.orelse)
        if isinstance(node, ast.Call) and not node.keywords:
            positional = [ev(a) for a in node.args]
            if isinstance(node.func, ast.Name) and node.func.id in calls:
                return calls[node.func.id](*positional)
            if isinstance(node.func, ast.Attribute) and node.func.attr in _STR_METHODS:
                target = ev(node.func.value)
                if isinstance(target, str):
                    return getattr(target, node.func.attr)(*positional)
                raise EvalError(f".{node.func.attr}() works on strings only, not {quote(target)}")
            raise EvalError(f"unsupported call in {quote(ast.unparse(node))}")
        raise EvalError(f"unsupported expression {quote(ast.unparse(node))}")

    try:
        text = str(ev(tree))
    except EvalError:
        raise
    except (TypeError, ValueError, ArithmeticError, IndexError, KeyError) as exc:
        raise EvalError(f"{type(exc).__name__}: {exc}") from None
    if len(text) > _MAX_LEN:
        raise EvalError("the result would be too long")
    return text
