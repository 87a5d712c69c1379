"""The expression whitelist and its symbolic derivative."""

import math
import pickle

import numpy as np
import pytest

from pmbench.expressions import Expression, ExpressionError

X = np.linspace(-0.9, 0.9, 37)

CASES = [
    # (expression, value, derivative), by hand
    ("1 + 0.5*sin(2*pi*x)", lambda x: 1 + 0.5 * np.sin(2 * np.pi * x), lambda x: np.pi * np.cos(2 * np.pi * x)),
    ("exp(-x**2)*cos(pi*x)", lambda x: np.exp(-x**2) * np.cos(np.pi * x),
     lambda x: np.exp(-x**2) * (-2 * x * np.cos(np.pi * x) - np.pi * np.sin(np.pi * x))),
    ("sqrt(2 + x) / (1 + x**2)", lambda x: np.sqrt(2 + x) / (1 + x**2),
     lambda x: 0.5 / np.sqrt(2 + x) / (1 + x**2) - np.sqrt(2 + x) * 2 * x / (1 + x**2) ** 2),
    ("log(2 + x) - tanh(x) + arctan(3*x)", lambda x: np.log(2 + x) - np.tanh(x) + np.arctan(3 * x),
     lambda x: 1 / (2 + x) - (1 - np.tanh(x) ** 2) + 3 / (1 + 9 * x**2)),
    ("tan(x) + abs(x - 0.05)**3", lambda x: np.tan(x) + np.abs(x - 0.05) ** 3,
     lambda x: 1 / np.cos(x) ** 2 + 3 * np.abs(x - 0.05) * (x - 0.05)),
    ("(2 + x)**x", lambda x: (2 + x) ** x, lambda x: (2 + x) ** x * (np.log(2 + x) + x / (2 + x))),
    ("where(x < 0, x**2, -x)", lambda x: np.where(x < 0, x**2, -x), lambda x: np.where(x < 0, 2 * x, -1.0)),
    ("minimum(x, 0.2) + maximum(x**2, 0.1)", lambda x: np.minimum(x, 0.2) + np.maximum(x**2, 0.1),
     lambda x: np.where(x <= 0.2, 1.0, 0.0) + np.where(x**2 >= 0.1, 2 * x, 0.0)),
    ("heaviside(x) + 2*heaviside(x, 1) + (x > 0.3)", lambda x: np.heaviside(x, 0.5) + 2 * np.heaviside(x, 1) + (x > 0.3),
     lambda x: 0 * x),
    ("-x + +x*e", lambda x: -x + x * math.e, lambda x: -1 + math.e + 0 * x),
]


@pytest.mark.parametrize("src,value,deriv", CASES, ids=[c[0] for c in CASES])
def test_value_and_symbolic_derivative(src, value, deriv):
    e = Expression(src)
    np.testing.assert_allclose(e(X), value(X), rtol=1e-14, atol=1e-14)
    np.testing.assert_allclose(e.derivative()(X), deriv(X), rtol=1e-12, atol=1e-12)


def test_second_derivative_and_pickling():
    e = Expression("sin(3*x)")
    np.testing.assert_allclose(e.derivative().derivative()(X), -9 * np.sin(3 * X), rtol=1e-12, atol=1e-12)
    for obj in (e, e.derivative()):
        np.testing.assert_array_equal(pickle.loads(pickle.dumps(obj))(X), obj(X))


def test_derivative_leaves_the_original_intact():
    e = Expression("2*3*x + x**2")
    before = e(X)
    e.derivative()
    np.testing.assert_array_equal(e(X), before)


@pytest.mark.parametrize("src", ["__import__('os')", "x.real", "lambda: 1", "[x for x in y]", "open('f')",
                                 "x and 1", "y", "f(x)", "'s'", "True", "x @ x", "x // 2", "~x", "(1, 2)",
                                 "exec('1')", "eval('1')", "sin(*[x])"])
def test_whitelist_rejects(src):
    with pytest.raises(ExpressionError):
        Expression(src)


def test_constant_detection():
    assert Expression("pi * 2").is_constant and not Expression("x + 1").is_constant
    np.testing.assert_array_equal(Expression("3")(X), np.full(X.shape, 3.0))


@pytest.mark.parametrize("source, jumps, kinks", [
    ("where(x < 0.3, 1.0, 2.0) + where(x < 0.7, 0.0, 0.5)", [0.3, 0.7], []),
    ("maximum(0.0, 1.0 - abs(x - 0.5) / 0.2)", [], [0.3, 0.5, 0.7]),
    ("sin(2*pi*x) + 10*tanh((x - 0.5) / 0.01)", [], []),   # steep but smooth: no break
    ("where(x < 0.25, x, 0.25) + where(x < 0.6, 0.0, 1.0)", [0.6], [0.25]),
])
def test_breaks_are_found_to_round_off_and_smooth_steep_data_has_none(source, jumps, kinks):
    e = Expression(source)
    assert e.jumps(0.0, 1.0) == pytest.approx(jumps, abs=1e-12)
    assert e.kinks(0.0, 1.0) == pytest.approx(kinks, abs=1e-12)
