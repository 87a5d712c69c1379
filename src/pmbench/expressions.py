"""Expressions in x from case files, parsed with :mod:`ast` against a whitelist.

A case file is data, never code: an expression such as ``"1 + 0.5*sin(2*pi*x)"``
is parsed into an AST, every node is checked against the whitelist below, and
the tree is evaluated by walking it with numpy — nothing reaches ``eval``.

Allowed: numbers, the names ``x``, ``pi``, ``e``; ``+ - * / **``, unary minus
and plus; comparisons (``<``, ``<=``, ``>``, ``>=``, ``==``, ``!=``, giving
0/1); and calls of the numpy functions ``sin cos tan exp log sqrt abs tanh
arctan where minimum maximum heaviside``.

Limits, checked before the parser's work can grow: at most
:data:`MAX_LENGTH` characters, brackets nested at most :data:`MAX_DEPTH`
deep (in the text, then in the tree: ``x**x**x...`` nests without brackets),
and numeric literals with ``|value| < 1e100``.

:meth:`Expression.derivative` differentiates the tree symbolically (the
characteristic solver needs ``v'(x)`` exactly, not by finite differences).
Comparisons and ``heaviside`` are piecewise constant, so their derivative is
taken as 0 (it is a delta at a jump, which a pointwise derivative cannot hold).
"""

from __future__ import annotations

import ast
import copy
import math

import numpy as np

USER_FUNCTIONS = {
    "sin": 1,
    "cos": 1,
    "tan": 1,
    "exp": 1,
    "log": 1,
    "sqrt": 1,
    "abs": 1,
    "tanh": 1,
    "arctan": 1,
    "where": 3,
    "minimum": 2,
    "maximum": 2,
    "heaviside": (1, 2),
}
# Functions that only derivatives produce (a user cannot write them).
_INTERNAL_FUNCTIONS = {"sign": 1}
_NUMPY = {
    "sin": np.sin,
    "cos": np.cos,
    "tan": np.tan,
    "exp": np.exp,
    "log": np.log,
    "sqrt": np.sqrt,
    "abs": np.abs,
    "tanh": np.tanh,
    "arctan": np.arctan,
    "where": np.where,
    "minimum": np.minimum,
    "maximum": np.maximum,
    "heaviside": lambda z, h0=0.5: np.heaviside(z, h0),
    "sign": np.sign,
}
CONSTANTS = {"pi": math.pi, "e": math.e}
_BINOPS = {ast.Add: np.add, ast.Sub: np.subtract, ast.Mult: np.multiply, ast.Div: np.divide, ast.Pow: np.power}
_CMPOPS = {
    ast.Lt: np.less,
    ast.LtE: np.less_equal,
    ast.Gt: np.greater,
    ast.GtE: np.greater_equal,
    ast.Eq: np.equal,
    ast.NotEq: np.not_equal,
}
ALLOWED_SUMMARY = (
    "numbers, x, pi, e, + - * / **, unary minus, comparisons and the functions "
    + " ".join(USER_FUNCTIONS)
)


MAX_LENGTH = 500
MAX_DEPTH = 40
MAX_LITERAL = 1e100


class ExpressionError(ValueError):
    """An expression that is not in the whitelist; the message says why in a few words."""


def _describe(node: ast.AST) -> str:
    kinds = {
        ast.Attribute: "attribute access",
        ast.Lambda: "a lambda",
        ast.Subscript: "subscripts",
        ast.ListComp: "a comprehension",
        ast.GeneratorExp: "a comprehension",
        ast.BoolOp: "'and'/'or'",
        ast.IfExp: "'if ... else' (use where)",
        ast.NamedExpr: "an assignment",
        ast.Starred: "a starred argument",
    }
    for t, text in kinds.items():
        if isinstance(node, t):
            return text
    return f"a {type(node).__name__} node"


class Expression:
    """A validated expression ``g(x)``; call it with an array of x."""

    __slots__ = ("source", "_tree")

    def __init__(self, source: str, _tree: ast.AST | None = None):
        if _tree is None:
            if not isinstance(source, str):
                raise ExpressionError(f"expected a string, got {type(source).__name__}")
            _check_text(source)
            try:
                tree = ast.parse(source.strip(), mode="eval").body
            except (SyntaxError, ValueError, MemoryError, RecursionError):
                raise ExpressionError("it is not a valid expression") from None
            _check_depth(tree)
            _check(tree)
            _tree = tree
        self.source = source
        self._tree = _tree

    def __call__(self, x):
        x = np.asarray(x, dtype=float)
        with np.errstate(all="ignore"):
            value = np.asarray(_evaluate(self._tree, x), dtype=float)
        if value.shape == x.shape and value is not x:
            return value
        return np.broadcast_to(value, x.shape).copy()

    def derivative(self) -> "Expression":
        """d/dx of the expression, as a new Expression."""
        d = _simplify(_diff(copy.deepcopy(self._tree)))
        return Expression(f"d/dx[{self.source}]", _tree=d)

    def jumps(self, a: float, b: float, samples: int = 20001) -> list[float]:
        """Where the expression itself jumps on [a, b] (a grid scan, then bisection)."""
        return _steps(self, a, b, samples)

    def kinks(self, a: float, b: float, samples: int = 20001) -> list[float]:
        """Where its derivative jumps on [a, b] (the value is continuous there)."""
        found = _steps(self.derivative(), a, b, samples)
        jumps = self.jumps(a, b, samples)
        return [x for x in found if not any(abs(x - j) <= 1e-9 * max(1.0, abs(j)) for j in jumps)]

    @property
    def is_constant(self) -> bool:
        return not any(isinstance(n, ast.Name) and n.id == "x" for n in ast.walk(self._tree))

    def __repr__(self):
        return f"Expression({self.source!r})"

    def __eq__(self, other):
        return isinstance(other, Expression) and ast.dump(self._tree) == ast.dump(other._tree)

    def __hash__(self):
        return hash(ast.dump(self._tree))

    def __reduce__(self):  # picklable across processes: re-parse the text
        if self.source.startswith("d/dx["):  # a derivative has no source text to re-parse
            return (_rebuild_tree, (self.source, self._tree))
        return (Expression, (self.source,))


def _steps(expr, a: float, b: float, samples: int) -> list[float]:
    """Positions in (a, b) where ``expr`` is discontinuous: a sample step much larger
    than the typical one that does not shrink when the interval is halved 60 times."""
    x = np.linspace(a, b, samples)
    v = expr(x)
    if not np.all(np.isfinite(v)):
        return []
    d = np.abs(np.diff(v))
    typical = float(np.median(d)) if d.size else 0.0
    scale = max(float(np.max(np.abs(v))), 1e-300)
    idx = np.nonzero(d > 50.0 * typical + 1e-12 * scale)[0]
    if idx.size == 0:
        return []
    # bisect every candidate interval at once: keep the half with the larger step
    lo, hi = x[idx].copy(), x[idx + 1].copy()
    vlo, vhi = v[idx].copy(), v[idx + 1].copy()
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        vm = expr(mid)
        left = np.abs(vm - vlo) > np.abs(vhi - vm)
        hi = np.where(left, mid, hi)
        vhi = np.where(left, vm, vhi)
        lo = np.where(left, lo, mid)
        vlo = np.where(left, vlo, vm)
    still = np.abs(vhi - vlo) > 0.25 * d[idx]  # still a step at round-off width: a discontinuity
    out = []
    for p in np.sort(0.5 * (lo + hi)[still]):  # a break on a grid point is found from both sides
        if not out or p - out[-1] > 0.5 * (x[1] - x[0]):
            out.append(float(p))
    return out


def _rebuild_tree(source, tree):
    return Expression(source, _tree=tree)


def _check_text(source: str) -> None:
    if len(source) > MAX_LENGTH:
        raise ExpressionError(f"it has {len(source)} characters (at most {MAX_LENGTH})")
    depth = deepest = 0
    for c in source:
        if c in "([{":
            depth += 1
            deepest = max(deepest, depth)
        elif c in ")]}":
            depth -= 1
    if deepest > MAX_DEPTH:
        raise ExpressionError(f"it nests brackets {deepest} deep (at most {MAX_DEPTH})")


def _check_depth(tree: ast.AST) -> None:
    """The depth of the tree, walked without recursion."""
    stack = [(tree, 1)]
    while stack:
        node, depth = stack.pop()
        if depth > MAX_DEPTH:
            raise ExpressionError(f"it nests operations more than {MAX_DEPTH} deep")
        stack.extend((child, depth + 1) for child in ast.iter_child_nodes(node))


def _check(node: ast.AST) -> None:
    if isinstance(node, ast.Constant):
        if isinstance(node.value, bool) or not isinstance(node.value, (int, float)):
            raise ExpressionError(f"the constant {str(node.value)[:40]!r} is not a number")
        if not abs(node.value) < MAX_LITERAL:  # also NaN; int vs float compares exactly
            raise ExpressionError(f"it has a number with |value| >= {MAX_LITERAL:g}")
        return
    if isinstance(node, ast.Name):
        if node.id != "x" and node.id not in CONSTANTS:
            raise ExpressionError(f"it uses the unknown name '{node.id}'")
        return
    if isinstance(node, ast.BinOp):
        if type(node.op) not in _BINOPS:
            raise ExpressionError(f"the operator {type(node.op).__name__} is not allowed")
        _check(node.left)
        _check(node.right)
        return
    if isinstance(node, ast.UnaryOp):
        if not isinstance(node.op, (ast.USub, ast.UAdd)):
            raise ExpressionError(f"the operator {type(node.op).__name__} is not allowed")
        _check(node.operand)
        return
    if isinstance(node, ast.Compare):
        for op in node.ops:
            if type(op) not in _CMPOPS:
                raise ExpressionError(f"the comparison {type(op).__name__} is not allowed")
        _check(node.left)
        for c in node.comparators:
            _check(c)
        return
    if isinstance(node, ast.Call):
        if not isinstance(node.func, ast.Name):
            raise ExpressionError(f"it calls {_describe(node.func)}, only named functions are allowed")
        name = node.func.id
        if name not in USER_FUNCTIONS:
            raise ExpressionError(f"it calls '{name}', which is not an allowed function")
        if node.keywords:
            raise ExpressionError(f"'{name}' takes no keyword arguments")
        arity = USER_FUNCTIONS[name]
        arities = arity if isinstance(arity, tuple) else (arity,)
        if len(node.args) not in arities:
            raise ExpressionError(f"'{name}' takes {' or '.join(map(str, arities))} argument(s), got {len(node.args)}")
        for a in node.args:
            if isinstance(a, ast.Starred):
                raise ExpressionError("it uses a starred argument")
            _check(a)
        return
    raise ExpressionError(f"it uses {_describe(node)}, which is not allowed")


def _evaluate(node, x):
    if isinstance(node, ast.Constant):
        return float(node.value)
    if isinstance(node, ast.Name):
        return x if node.id == "x" else CONSTANTS[node.id]
    if isinstance(node, ast.BinOp):
        return _BINOPS[type(node.op)](_evaluate(node.left, x), _evaluate(node.right, x))
    if isinstance(node, ast.UnaryOp):
        v = _evaluate(node.operand, x)
        return -v if isinstance(node.op, ast.USub) else v
    if isinstance(node, ast.Compare):
        left = _evaluate(node.left, x)
        result = True
        for op, comp in zip(node.ops, node.comparators):
            right = _evaluate(comp, x)
            result = np.logical_and(result, _CMPOPS[type(op)](left, right))
            left = right
        return np.asarray(result, dtype=float)
    if isinstance(node, ast.Call):
        args = [_evaluate(a, x) for a in node.args]
        if node.func.id == "where":
            args[0] = np.asarray(args[0]) != 0
        return _NUMPY[node.func.id](*args)
    raise ExpressionError(f"cannot evaluate {_describe(node)}")  # unreachable after _check


# --- symbolic differentiation -------------------------------------------------

def _num(v):
    return ast.Constant(value=float(v))


def _call(name, *args):
    return ast.Call(func=ast.Name(id=name, ctx=ast.Load()), args=list(args), keywords=[])


def _bin(op, a, b):
    return ast.BinOp(left=a, op=op, right=b)


def _mul(a, b):
    return _bin(ast.Mult(), a, b)


def _div(a, b):
    return _bin(ast.Div(), a, b)


def _add(a, b):
    return _bin(ast.Add(), a, b)


def _sub(a, b):
    return _bin(ast.Sub(), a, b)


def _pow(a, b):
    return _bin(ast.Pow(), a, b)


def _neg(a):
    return ast.UnaryOp(op=ast.USub(), operand=a)


def _is_const(node) -> bool:
    return not any(isinstance(n, ast.Name) and n.id == "x" for n in ast.walk(node))


def _diff(node):
    """d node / dx as an AST (unsimplified)."""
    if _is_const(node) or isinstance(node, ast.Compare):
        return _num(0)
    if isinstance(node, ast.Name):  # x
        return _num(1)
    if isinstance(node, ast.UnaryOp):
        d = _diff(node.operand)
        return _neg(d) if isinstance(node.op, ast.USub) else d
    if isinstance(node, ast.BinOp):
        a, b = node.left, node.right
        da, db = _diff(a), _diff(b)
        op = node.op
        if isinstance(op, ast.Add):
            return _add(da, db)
        if isinstance(op, ast.Sub):
            return _sub(da, db)
        if isinstance(op, ast.Mult):
            return _add(_mul(da, b), _mul(a, db))
        if isinstance(op, ast.Div):
            return _div(_sub(_mul(da, b), _mul(a, db)), _pow(b, _num(2)))
        if isinstance(op, ast.Pow):
            if _is_const(b):  # b a^(b-1) a'
                return _mul(_mul(b, _pow(a, _sub(b, _num(1)))), da)
            # a^b (b' log a + b a'/a)
            return _mul(node, _add(_mul(db, _call("log", a)), _div(_mul(b, da), a)))
    if isinstance(node, ast.Call):
        name = node.func.id
        args = node.args
        if name == "heaviside" or name == "sign":
            return _num(0)
        if name == "where":
            return _call("where", args[0], _diff(args[1]), _diff(args[2]))
        if name in ("minimum", "maximum"):
            cmp = ast.LtE() if name == "minimum" else ast.GtE()
            cond = ast.Compare(left=args[0], ops=[cmp], comparators=[args[1]])
            return _call("where", cond, _diff(args[0]), _diff(args[1]))
        g = args[0]
        dg = _diff(g)
        outer = {
            "sin": lambda: _call("cos", g),
            "cos": lambda: _neg(_call("sin", g)),
            "tan": lambda: _div(_num(1), _pow(_call("cos", g), _num(2))),
            "exp": lambda: _call("exp", g),
            "log": lambda: _div(_num(1), g),
            "sqrt": lambda: _div(_num(1), _mul(_num(2), _call("sqrt", g))),
            "abs": lambda: _call("sign", g),
            "tanh": lambda: _sub(_num(1), _pow(_call("tanh", g), _num(2))),
            "arctan": lambda: _div(_num(1), _add(_num(1), _pow(g, _num(2)))),
        }[name]()
        return _mul(outer, dg)
    raise ExpressionError(f"cannot differentiate {_describe(node)}")


def _const_value(node):
    if isinstance(node, ast.Constant):
        return float(node.value)
    return None


def _simplify(node):
    """Fold the zeros and ones that differentiation produces (keeps trees small)."""
    for field, value in ast.iter_fields(node):
        if isinstance(value, ast.AST):
            setattr(node, field, _simplify(value))
        elif isinstance(value, list):
            setattr(node, field, [_simplify(v) if isinstance(v, ast.AST) else v for v in value])
    if isinstance(node, ast.BinOp):
        a, b = _const_value(node.left), _const_value(node.right)
        op = node.op
        if a is not None and b is not None and not isinstance(op, ast.Pow):
            with np.errstate(all="ignore"):
                return _num(_BINOPS[type(op)](a, b))
        if isinstance(op, ast.Mult):
            if a == 0.0 or b == 0.0:
                return _num(0)
            if a == 1.0:
                return node.right
            if b == 1.0:
                return node.left
        if isinstance(op, ast.Add):
            if a == 0.0:
                return node.right
            if b == 0.0:
                return node.left
        if isinstance(op, ast.Sub):
            if b == 0.0:
                return node.left
            if a == 0.0:
                return _neg(node.right)
        if isinstance(op, ast.Div) and a == 0.0:
            return _num(0)
        if isinstance(op, ast.Pow) and b == 1.0:
            return node.left
    if isinstance(node, ast.UnaryOp) and isinstance(node.op, ast.USub):
        v = _const_value(node.operand)
        if v is not None:
            return _num(-v)
    return node
