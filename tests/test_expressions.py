"""The safe expression language: accepted grammar, refusals, vectorised values."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from blockwave.case import CaseError
from blockwave.case.expressions import compile_expression

XY = ("x", "y")


def evaluate(text, **arrays):
    return compile_expression(text, tuple(arrays), "test.key")(**arrays)


def test_region_is_boolean_and_elementwise():
    region = compile_expression("x < 0.1 and y < 0.2", XY, "water.region")
    assert region.is_boolean
    x, y = np.array([0.05, 0.05, 0.5]), np.array([0.1, 0.3, 0.1])
    assert region(x=x, y=y).tolist() == [True, False, False]


@pytest.mark.parametrize(
    "text, expected",
    [
        ("not x < 1", [False, True]),
        ("x < 1 or y > 5", [True, True]),
        ("0 < x < 1.5", [True, False]),
        ("0 < x <= 0.5 <= y", [True, False]),
        ("where(x > 1, 10, -10)", [-10.0, 10.0]),
        ("min(x, y, 1)", [0.5, 1.0]),
        ("max(x, 3)", [3.0, 3.0]),
        ("2 ** -1 + -x", [0.0, -1.5]),
        ("sqrt(abs(-4)) * cos(0) + log(e) + tanh(0) + exp(0) + sin(pi / 2) + tan(0)", [5.0, 5.0]),
    ],
)
def test_grammar_values(text, expected):
    result = evaluate(text, x=np.array([0.5, 2.0]), y=np.array([6.0, 7.0]))
    assert np.allclose(result, expected) and result.shape == (2,)


def test_constants_broadcast_to_the_arrays_shape():
    y = np.linspace(0, 1, 7)
    profile = compile_expression("0", ("y",), "boundary.inflow.v")
    assert not profile.is_boolean
    assert profile(y=y).shape == (7,) and not profile(y=y).any()
    grid = np.zeros((3, 4))
    assert evaluate("x + 1", x=grid).shape == (3, 4)
    assert evaluate("x + y", x=np.zeros((3, 1)), y=np.zeros((1, 4))).shape == (3, 4)


def test_division_by_zero_is_quiet_and_not_finite():
    assert np.isinf(evaluate("1 / x", x=np.array([0.0]))).all()


@pytest.mark.parametrize(
    "text, named",
    [
        ("x.real", "attribute access"),
        ("__import__('os').system('true')", "refused calling"),
        ("open('f')", "calling 'open'"),
        ("'water'", "the constant 'water'"),
        ("x[0]", "subscripts"),
        ("lambda: 1", "lambda"),
        ("z < 1", "the name 'z'"),
        ("t", "the name 't'"),
        ("x == 1", "'=='"),
        ("x % 2", "'%'"),
        ("x // 2", "'//'"),
        ("True", "the constant True"),
        ("1j", "the constant 1j"),
        ("1e999", "not a finite number"),
        ("sin(x, y)", "sin with 2 arguments"),
        ("max(x)", "max with 1 argument"),
        ("where(x, y)", "where with 2 arguments"),
        ("sin(x=1)", "keyword arguments"),
        ("[x, y]", "lists"),
        ("x if y else 1", "if-else"),
        ("(x := 1)", "assignment"),
        ("x +", "does not parse"),
        ("", "does not parse"),
        ("x < 1; import os", "does not parse"),
        ("(" * 500 + "x" + ")" * 500, "nested"),
    ],
)
def test_refusals_name_key_text_and_grammar(text, named):
    with pytest.raises(CaseError) as caught:
        compile_expression(text, XY, "water.region")
    message = str(caught.value)
    assert message.startswith("case error: water.region = ")
    assert named in message and "allowed:" in message
    assert "\n" not in message


def test_non_string_is_refused():
    with pytest.raises(CaseError, match="must be an expression written as a string"):
        compile_expression(3.0, XY, "water.region")


# --------------------------------------------------------------- property test
def leaves():
    numbers = st.floats(0.1, 10.0).map(lambda c: (repr(c), lambda x, y, c=c: np.full_like(x, c)))
    names = st.sampled_from(
        [("x", lambda x, y: x), ("y", lambda x, y: y), ("pi", lambda x, y: np.full_like(x, math.pi))]
    )
    return numbers | names


def combine(children):
    binary = st.sampled_from([("+", np.add), ("-", np.subtract), ("*", np.multiply), ("/", np.divide)])
    functions = st.sampled_from([("sin", np.sin), ("cos", np.cos), ("tanh", np.tanh), ("abs", np.abs)])

    def binary_node(parts):
        (symbol, operation), (left, f), (right, g) = parts
        return f"({left} {symbol} {right})", lambda x, y: operation(f(x, y), g(x, y))

    def function_node(parts):
        (name, function), (inner, f) = parts
        return f"{name}({inner})", lambda x, y: function(f(x, y))

    def negation(part):
        inner, f = part
        return f"-({inner})", lambda x, y: -f(x, y)

    def extreme(parts):
        (left, f), (right, g) = parts
        return f"max({left}, {right})", lambda x, y: np.maximum(f(x, y), g(x, y))

    return (
        st.tuples(binary, children, children).map(binary_node)
        | st.tuples(functions, children).map(function_node)
        | children.map(negation)
        | st.tuples(children, children).map(extreme)
    )


formulas = st.recursive(leaves(), combine, max_leaves=12)
coordinates = arrays(np.float64, 16, elements=st.floats(-5.0, 5.0))


@settings(max_examples=200, deadline=None)
@given(formulas, coordinates, coordinates)
def test_evaluates_like_the_numpy_formula(formula, x, y):
    text, numpy_formula = formula
    with np.errstate(all="ignore"):
        expected = numpy_formula(x, y)
    result = compile_expression(text, XY, "k")(x=x, y=y)
    np.testing.assert_array_equal(result, expected)


@settings(max_examples=100, deadline=None)
@given(coordinates, coordinates, st.floats(-5, 5), st.floats(-5, 5))
def test_regions_like_numpy_logic(x, y, a, b):
    region = compile_expression(f"x < {a!r} and not y >= {b!r} or x > y", XY, "k")
    expected = (np.less(x, a) & ~np.greater_equal(y, b)) | (x > y)
    np.testing.assert_array_equal(region(x=x, y=y), expected)
