"""A small, safe expression language for case files (regions and profiles).

Case files describe the initial water (``region = "x < 0.1 and y < 0.2"``) and
inflow profiles (``u = "4*0.3*y*(0.41-y)/0.41**2"``) as text. The text is parsed
with :mod:`ast` and evaluated by walking the tree over numpy arrays; it is never
handed to Python's ``eval``. Anything outside the grammar below is refused when
the case is loaded, with a :class:`CaseError` that names the key.

Grammar (Python syntax, a subset of it)::

    expr     := expr ("or" | "and") expr | "not" expr | compare
    compare  := arith (("<" | ">" | "<=" | ">=") arith)*      # chains: a < b < c
    arith    := arith ("+" | "-" | "*" | "/" | "**") arith | ("-" | "+") arith
              | number | name | call | "(" expr ")"
    name     := one of the variables of the key (x, y, ...) | "pi" | "e"
    call     := f "(" expr ")"          f in sin cos tan exp log sqrt abs tanh
              | ("min" | "max") "(" expr ("," expr)+ ")"
              | "where" "(" expr "," expr "," expr ")"

``and``, ``or`` and ``not`` act element by element (numpy logical operations);
``where(c, a, b)`` is ``a`` where ``c`` holds and ``b`` elsewhere. An expression
whose top node is a comparison or a logical operation is *boolean* (a region);
any other is *numeric* (a profile).
"""

from __future__ import annotations

import ast
import functools
import math
from dataclasses import dataclass

import numpy as np

from .errors import CaseError

MAX_TEXT_LENGTH = 2000

CONSTANTS = {"pi": math.pi, "e": math.e}

UNARY_FUNCTIONS = {
    "sin": np.sin,
    "cos": np.cos,
    "tan": np.tan,
    "exp": np.exp,
    "log": np.log,
    "sqrt": np.sqrt,
    "abs": np.abs,
    "tanh": np.tanh,
}
REDUCING_FUNCTIONS = {"min": np.minimum, "max": np.maximum}
WHERE = "where"
FUNCTION_NAMES = (*UNARY_FUNCTIONS, *REDUCING_FUNCTIONS, WHERE)

BINARY_OPERATORS = {
    ast.Add: np.add,
    ast.Sub: np.subtract,
    ast.Mult: np.multiply,
    ast.Div: np.divide,
    ast.Pow: np.power,
}
UNARY_OPERATORS = {ast.USub: np.negative, ast.UAdd: np.positive, ast.Not: np.logical_not}
COMPARISONS = {ast.Lt: np.less, ast.Gt: np.greater, ast.LtE: np.less_equal, ast.GtE: np.greater_equal}
LOGICAL_OPERATORS = {ast.And: np.logical_and, ast.Or: np.logical_or}

REFUSED_OPERATOR_SYMBOLS = {
    ast.Eq: "==",
    ast.NotEq: "!=",
    ast.Is: "is",
    ast.IsNot: "is not",
    ast.In: "in",
    ast.NotIn: "not in",
    ast.Mod: "%",
    ast.FloorDiv: "//",
    ast.MatMult: "@",
    ast.BitAnd: "&",
    ast.BitOr: "|",
    ast.BitXor: "^",
    ast.LShift: "<<",
    ast.RShift: ">>",
    ast.Invert: "~",
}
REFUSED_NODE_NAMES = {
    ast.Attribute: "attribute access",
    ast.Subscript: "subscripts",
    ast.Lambda: "lambda",
    ast.List: "lists",
    ast.Tuple: "tuples",
    ast.Dict: "dictionaries",
    ast.Set: "sets",
    ast.IfExp: "if-else",
    ast.JoinedStr: "f-strings",
    ast.NamedExpr: "assignment (:=)",
    ast.Starred: "starred arguments",
    ast.ListComp: "comprehensions",
    ast.GeneratorExp: "comprehensions",
}


def allowed_text(variables: tuple[str, ...]) -> str:
    """What the language accepts, for error messages."""
    names = ", ".join((*variables, *CONSTANTS))
    return (
        f"allowed: numbers, names {names}; + - * / ** and unary -; comparisons < > <= >=;"
        f" and, or, not; functions {', '.join(UNARY_FUNCTIONS)}, min(a, b, ...), max(a, b, ...),"
        " where(condition, a, b)"
    )


class _Refused(Exception):
    """Raised while checking a tree: the text uses something outside the grammar."""


@dataclass(frozen=True)
class Expression:
    """A checked expression; call it with one array (or scalar) per variable."""

    text: str
    variables: tuple[str, ...]
    tree: ast.expr

    @property
    def is_boolean(self) -> bool:
        """True for a region (comparison or logical operation), False for a profile."""
        return _is_boolean_node(self.tree)

    def __call__(self, **arrays) -> np.ndarray:
        """Evaluate element by element; scalars broadcast to the arrays' shape."""
        missing = set(self.variables) - set(arrays)
        if missing:
            raise TypeError(f"expression {self.text!r} needs values for {sorted(missing)}")
        values = dict(
            zip(arrays, np.broadcast_arrays(*(np.asarray(a, dtype=float) for a in arrays.values())), strict=True)
        )
        shape = np.broadcast_shapes(*(v.shape for v in values.values()))
        with np.errstate(all="ignore"):
            result = _evaluate(self.tree, values)
        return np.array(np.broadcast_to(result, shape))


def compile_expression(text: str, variables: tuple[str, ...], key: str) -> Expression:
    """Parse and check ``text``; raise :class:`CaseError` naming ``key`` if refused."""
    if not isinstance(text, str):
        raise CaseError(key, text, "must be an expression written as a string")
    if len(text) > MAX_TEXT_LENGTH:
        raise CaseError(key, text[:40] + "...", f"must be at most {MAX_TEXT_LENGTH} characters")
    try:
        tree = ast.parse(text.strip(), mode="eval").body
        _check(tree, variables)
    except SyntaxError as error:
        raise CaseError(key, text, f"does not parse ({error.msg}); {allowed_text(variables)}") from None
    except (RecursionError, MemoryError, ValueError):
        raise CaseError(key, text, f"is too deeply nested or malformed; {allowed_text(variables)}") from None
    except _Refused as refusal:
        raise CaseError(key, text, f"refused {refusal}; {allowed_text(variables)}") from None
    return Expression(text, tuple(variables), tree)


def _is_boolean_node(node: ast.expr) -> bool:
    return isinstance(node, (ast.Compare, ast.BoolOp)) or (
        isinstance(node, ast.UnaryOp) and isinstance(node.op, ast.Not)
    )


def _check(node: ast.expr, variables: tuple[str, ...]) -> None:
    """Raise :class:`_Refused` unless every node of the tree is in the grammar."""
    if isinstance(node, ast.Constant):
        _check_number(node.value)
    elif isinstance(node, ast.Name):
        if node.id not in variables and node.id not in CONSTANTS:
            raise _Refused(f"the name {node.id!r}")
    elif isinstance(node, ast.BinOp):
        _check_operator(node.op, BINARY_OPERATORS)
        _check_all((node.left, node.right), variables)
    elif isinstance(node, ast.UnaryOp):
        _check_operator(node.op, UNARY_OPERATORS)
        _check(node.operand, variables)
    elif isinstance(node, ast.Compare):
        for operator in node.ops:
            _check_operator(operator, COMPARISONS)
        _check_all((node.left, *node.comparators), variables)
    elif isinstance(node, ast.BoolOp):
        _check_all(node.values, variables)
    elif isinstance(node, ast.Call):
        _check_call(node, variables)
    else:
        raise _Refused(f"{REFUSED_NODE_NAMES.get(type(node), type(node).__name__)} ({ast.unparse(node)!r})")


def _check_all(nodes, variables: tuple[str, ...]) -> None:
    for child in nodes:
        _check(child, variables)


def _check_number(value) -> None:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise _Refused(f"the constant {value!r}")
    try:
        finite = math.isfinite(float(value))
    except OverflowError:
        finite = False
    if not finite:
        raise _Refused(f"the constant {value!r} (not a finite number)")


def _check_operator(operator: ast.AST, allowed: dict) -> None:
    if type(operator) not in allowed:
        raise _Refused(f"the operator {REFUSED_OPERATOR_SYMBOLS.get(type(operator), type(operator).__name__)!r}")


def _check_call(node: ast.Call, variables: tuple[str, ...]) -> None:
    if not isinstance(node.func, ast.Name) or node.func.id not in FUNCTION_NAMES:
        raise _Refused(f"calling {ast.unparse(node.func)!r}")
    name = node.func.id
    if node.keywords:
        raise _Refused(f"keyword arguments to {name}")
    count = len(node.args)
    if name in UNARY_FUNCTIONS and count != 1:
        raise _Refused(f"{name} with {count} arguments (it takes 1)")
    if name in REDUCING_FUNCTIONS and count < 2:
        raise _Refused(f"{name} with {count} argument(s) (it takes 2 or more)")
    if name == WHERE and count != 3:
        raise _Refused(f"where with {count} arguments (it takes 3)")
    _check_all(node.args, variables)


def _evaluate(node: ast.expr, values: dict[str, np.ndarray]):
    """Value of a checked tree over the variable arrays."""
    if isinstance(node, ast.Constant):
        return np.float64(node.value)
    if isinstance(node, ast.Name):
        return values[node.id] if node.id in values else np.float64(CONSTANTS[node.id])
    if isinstance(node, ast.BinOp):
        return BINARY_OPERATORS[type(node.op)](_evaluate(node.left, values), _evaluate(node.right, values))
    if isinstance(node, ast.UnaryOp):
        return UNARY_OPERATORS[type(node.op)](_evaluate(node.operand, values))
    if isinstance(node, ast.Compare):
        return _evaluate_comparison(node, values)
    if isinstance(node, ast.BoolOp):
        combine = LOGICAL_OPERATORS[type(node.op)]
        return functools.reduce(combine, [_evaluate(child, values) for child in node.values])
    return _evaluate_call(node, values)


def _evaluate_comparison(node: ast.Compare, values: dict[str, np.ndarray]):
    operands = [_evaluate(child, values) for child in (node.left, *node.comparators)]
    results = [COMPARISONS[type(op)](a, b) for op, a, b in zip(node.ops, operands, operands[1:], strict=False)]
    return functools.reduce(np.logical_and, results)


def _evaluate_call(node: ast.Call, values: dict[str, np.ndarray]):
    name = node.func.id
    arguments = [_evaluate(child, values) for child in node.args]
    if name in UNARY_FUNCTIONS:
        return UNARY_FUNCTIONS[name](arguments[0])
    if name in REDUCING_FUNCTIONS:
        return functools.reduce(REDUCING_FUNCTIONS[name], arguments)
    condition, if_true, if_false = arguments
    return np.where(condition, if_true, if_false)
