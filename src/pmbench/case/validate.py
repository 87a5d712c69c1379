"""Validating a case: from a dict with the structure of a case file to a
:class:`~pmbench.case.model.Case`.

Every problem is one :class:`CaseError` sentence naming the file, the key,
what was found and what was expected, e.g.
``cases/sod.toml: [initial].left.rho must be a positive number, got -1``.

Numbers must be finite with ``|value| < 1e100`` and, unless zero,
``|value| > 1e-100`` (double precision holds them and their squares);
names are at most :data:`MAX_NAME` characters of letters, digits, ``-``,
``_`` and ``.`` (they become file names); ``t_end`` is at most
:data:`MAX_CROSSINGS` times the time the fastest initial wave needs to cross
the domain (a run past that is a mistake, not a benchmark).
"""

from __future__ import annotations

import math
import re
from pathlib import Path
from typing import Any, Mapping

import numpy as np

from ..expressions import ALLOWED_SUMMARY, Expression, ExpressionError
from ..models import SYSTEMS, EquationSystem
from .expect import parse_expectations
from .numbers import LARGEST, NUMBER, SMALLEST, is_number  # noqa: F401  (SMALLEST re-exported)
from .model import BOUNDARIES, INITIAL_KINDS, Case, CaseError, Domain, Initial, Run, key_text
from .read import read_case_dict

NAME_RE = re.compile(r"^[A-Za-z0-9][A-Za-z0-9_.-]*$")
MAX_NAME = 100
MAX_CROSSINGS = 1e4
MAX_RESOLUTION = 10**8
TOP_KEYS = {"name", "title", "purpose", "equations", "parameters", "domain", "initial", "run", "solver", "expect", "exact",
            "reference"}


def load_case_file(path: str | Path) -> Case:
    """Read and validate one TOML case file."""
    data, shown = read_case_dict(path)
    return case_from_dict(data, source=shown)


def case_from_dict(data: Mapping[str, Any], source: str = "<dict>") -> Case:
    """Validate a dict with the structure of a case file and build the Case."""
    v = _Validator(source)
    if not isinstance(data, Mapping):
        v.fail("", "a table of case keys", data)
    unknown = sorted(map(str, set(data) - TOP_KEYS))
    if unknown:
        raise CaseError(f"{source}: unknown key {_short(unknown[0])} (expected one of {', '.join(sorted(TOP_KEYS))})")
    name = v.name(data, "name", "name")
    title = v.string(data, "title")
    purpose = v.string(data, "purpose", required=False) or ""
    equations = v.string(data, "equations")
    if equations not in SYSTEMS:
        v.fail("equations", "one of " + ", ".join(SYSTEMS), equations)
    system = SYSTEMS[equations]

    domain = _domain(v, v.table(data, "domain"))
    parameters = _parameters(v, system, v.table(data, "parameters", required=False) or {}, domain)
    initial = _initial(v, system, parameters, domain, v.table(data, "initial"))
    run = _run(v, v.table(data, "run"))
    _check_duration(v, system, parameters, domain, initial, run)
    solver, variants = _solver_overrides(v, v.table(data, "solver", required=False) or {})
    expect = parse_expectations(source, data.get("expect", {}), system.fields, system.conserved)
    for sname, table in expect.items():
        for label in table:
            if label and label not in variants.get(sname, {}):
                raise CaseError(f"{source}: [expect.{key_text(sname)}.variants.{key_text(label)}] names no variant of "
                                f"{key_text(sname)} in this case (its variants: {', '.join(variants.get(sname, {})) or 'none'})")
    exact = _named_exact(v, equations, data["exact"]) if "exact" in data else None
    reference = _reference(v, data["reference"]) if "reference" in data else None
    if exact is not None and reference is not None:
        v.fail("reference", "absent when [exact] names an exact solution", data["reference"])
    return Case(name=name, title=title, purpose=purpose, equations=equations, parameters=parameters,
                domain=domain, initial=initial, run=run, solver=solver, variants=variants, expect=expect,
                exact=exact, reference=reference, source=source)


def _short(v: Any, limit: int = 60) -> str:
    """A value as the message shows it: repr, shortened; a huge integer by its size."""
    if isinstance(v, bool):
        return str(v)
    if isinstance(v, int):
        if abs(v) >= LARGEST:
            return f"an integer of about {int(v.bit_length() * 0.30103) + 1} digits"
        return str(v)
    if isinstance(v, float) and v.is_integer() and abs(v) < 1e16:
        return str(int(v))
    text = repr(v)
    return text if len(text) <= limit else text[: limit - 4] + " ..."




class _Validator:
    def __init__(self, source: str):
        self.source = source

    def fail(self, key: str, expected: str, got: Any = None, *, missing: bool = False):
        where = f"{self.source}: {key}" if key else self.source
        if missing:
            raise CaseError(f"{where} is missing (expected {expected})")
        raise CaseError(f"{where} must be {expected}, got {_short(got)}")

    def string(self, table, key, label=None, required=True):
        label = label or key
        if key not in table:
            if required:
                self.fail(label, "a string", missing=True)
            return None
        val = table[key]
        if not isinstance(val, str) or not val.strip():
            self.fail(label, "a non-empty string", val)
        if len(val) > 2000:
            self.fail(label, "a string of at most 2000 characters", val)
        return val

    def name(self, table, key, label):
        val = self.string(table, key, label)
        if len(val) > MAX_NAME or not NAME_RE.fullmatch(val):
            self.fail(label, f"a name of at most {MAX_NAME} letters, digits, '-', '_' or '.'", val)
        return val

    def table(self, table, key, label=None, required=True):
        label = label or f"[{key}]"
        if key not in table:
            if required:
                self.fail(label, "a table", missing=True)
            return None
        val = table[key]
        if not isinstance(val, Mapping):
            self.fail(label, "a table", val)
        return val

    def number(self, table, key, label, required=True):
        if key not in table:
            if required:
                self.fail(label, "a number", missing=True)
            return None
        val = table[key]
        if not is_number(val):
            self.fail(label, NUMBER, val)
        return float(val)


def _domain(v: _Validator, t: Mapping) -> Domain:
    _no_unknown(v, t, {"x", "boundary"}, "[domain]")
    if "x" not in t:
        v.fail("[domain].x", "a pair [a, b] with a < b", missing=True)
    x = t["x"]
    if not (isinstance(x, list) and len(x) == 2 and all(is_number(e) for e in x) and x[0] < x[1]):
        v.fail("[domain].x", f"a pair [a, b] of numbers with a < b, each {NUMBER}", x)
    if not (x[1] - x[0]) > 1e-6 * max(abs(x[0]), abs(x[1])):
        v.fail("[domain].x", "an interval longer than 1e-6 of its distance from 0 (double precision resolves it)", x)
    if "boundary" not in t:
        v.fail("[domain].boundary", "one of " + ", ".join(BOUNDARIES), missing=True)
    b = t["boundary"]
    if isinstance(b, str):
        left = right = b
    elif isinstance(b, list) and len(b) == 2 and all(isinstance(e, str) for e in b):
        left, right = b
    else:
        v.fail("[domain].boundary", "one of " + ", ".join(BOUNDARIES) + " or a pair [left, right] of them", b)
    for end in (left, right):
        if end not in BOUNDARIES:
            v.fail("[domain].boundary", "one of " + ", ".join(BOUNDARIES), end)
    if (left == "periodic") != (right == "periodic"):
        v.fail("[domain].boundary", "periodic at both ends or at neither", b)
    return Domain((float(x[0]), float(x[1])), left, right)


def _no_unknown(v: _Validator, t: Mapping, allowed: set, where: str):
    extra = sorted(set(t) - allowed)
    if extra:
        raise CaseError(f"{v.source}: {where}.{key_text(extra[0])} is not a known key (expected one of {', '.join(sorted(allowed))})")


def _expression(v: _Validator, value, label: str) -> Expression:
    if not isinstance(value, str):
        v.fail(label, f"an expression in x (a string) using {ALLOWED_SUMMARY}", value)
    try:
        return Expression(value)
    except ExpressionError as exc:
        raise CaseError(
            f"{v.source}: {label} must be an expression in x using {ALLOWED_SUMMARY}, got {_short(value, 120)} ({exc})"
        ) from None


def _parameters(v: _Validator, system: EquationSystem, t: Mapping, domain: Domain) -> dict:
    _no_unknown(v, t, set(system.parameters), "[parameters]")
    out: dict[str, Any] = {}
    for key, spec in system.parameters.items():
        label = f"[parameters].{key}"
        if key not in t:
            if spec.default is None:
                v.fail(label, spec.description, missing=True)
            out[key] = spec.default
            continue
        val = t[key]
        if isinstance(spec.default, str) or spec.default is None:
            if not isinstance(val, str):
                v.fail(label, f"a string ({spec.description})", val)
        elif not is_number(val):
            v.fail(label, f"{NUMBER} ({spec.description})", val)
        else:
            val = float(val)
        if spec.check is not None:
            problem = spec.check(val)
            if problem:
                v.fail(label, problem, val)
        out[key] = val
    if system.name == "continuity":
        out["velocity"] = _expression(v, out["velocity"], "[parameters].velocity")
        grid = np.linspace(domain.x[0], domain.x[1], 2001)
        vel = out["velocity"](grid)
        if not np.all(np.isfinite(vel)) or vel.min() <= 0 or vel.max() >= LARGEST:
            v.fail("[parameters].velocity", "positive and finite on the domain", f"{out['velocity'].source} (min {np.nanmin(vel):.3g})")
        if out.get("velocity_dx"):
            out["velocity_dx"] = _expression(v, out["velocity_dx"], "[parameters].velocity_dx")
        else:
            out["velocity_dx"] = out["velocity"].derivative()
    if system.name == "shallow_water":
        out["bottom"] = _expression(v, out["bottom"], "[parameters].bottom")
        grid = np.linspace(domain.x[0], domain.x[1], 2001)
        b = out["bottom"](grid)
        if not np.all(np.isfinite(b)) or np.max(np.abs(b)) >= LARGEST:
            v.fail("[parameters].bottom", "finite on the domain", out["bottom"].source)
        out["bottom_dx"] = out["bottom"].derivative()
    return out


def _state(v: _Validator, system: EquationSystem, params: dict, t, label: str) -> dict:
    if not isinstance(t, Mapping):
        v.fail(label, "a table of " + ", ".join(system.fields), t)
    for key in t:
        if key not in system.fields:
            raise CaseError(f"{v.source}: {label}.{key_text(key)} is not a field of {system.name} (expected {', '.join(system.fields)})")
    out = {}
    for f in system.fields:
        if f not in t:
            v.fail(f"{label}.{f}", "a number", missing=True)
        val = t[f]
        if not is_number(val):
            v.fail(f"{label}.{f}", NUMBER, val)
        problem = system.check_state_value(f, float(val), params)
        if problem:
            v.fail(f"{label}.{f}", problem, val)
        out[f] = float(val)
    return out


def _initial(v: _Validator, system: EquationSystem, params: dict, domain: Domain, t: Mapping) -> Initial:
    if "kind" not in t:
        v.fail("[initial].kind", "one of " + ", ".join(INITIAL_KINDS), missing=True)
    kind = t["kind"]
    if kind not in INITIAL_KINDS:
        v.fail("[initial].kind", "one of " + ", ".join(INITIAL_KINDS), kind)
    fields = system.fields
    if kind == "riemann":
        _no_unknown(v, t, {"kind", "x0", "left", "right"}, "[initial]")
        x0 = v.number(t, "x0", "[initial].x0")
        a, b = domain.x
        if not a <= x0 <= b:
            v.fail("[initial].x0", f"a position in the domain [{a:g}, {b:g}]", x0)
        left = _state(v, system, params, t.get("left"), "[initial].left") if "left" in t else v.fail("[initial].left", "a table of " + ", ".join(fields), missing=True)
        right = _state(v, system, params, t.get("right"), "[initial].right") if "right" in t else v.fail("[initial].right", "a table of " + ", ".join(fields), missing=True)
        return Initial(kind, fields, x0=x0, left=left, right=right)
    if kind == "piecewise_linear":
        _no_unknown(v, t, {"kind", "x", *fields}, "[initial]")
        if "x" not in t:
            v.fail("[initial].x", "a list of breakpoints", missing=True)
        xs = t["x"]
        if not (isinstance(xs, list) and 1 <= len(xs) <= 10000 and all(is_number(e) for e in xs)):
            v.fail("[initial].x", f"a list of 1 to 10000 numbers, each {NUMBER}", xs)
        xs = [float(e) for e in xs]
        for i in range(len(xs) - 1):
            if xs[i + 1] < xs[i]:
                v.fail("[initial].x", "non-decreasing breakpoints", xs)
            if i + 2 < len(xs) and xs[i] == xs[i + 2]:
                v.fail("[initial].x", "breakpoints with no point more than twice (a repeated point is a jump)", xs)
        values = {}
        for f in fields:
            if f not in t:
                v.fail(f"[initial].{f}", f"a list of {len(xs)} values at the breakpoints", missing=True)
            vals = t[f]
            if not (isinstance(vals, list) and len(vals) == len(xs) and all(is_number(e) for e in vals)):
                v.fail(f"[initial].{f}", f"a list of {len(xs)} numbers (one per breakpoint), each {NUMBER}", vals)
            for i, val in enumerate(vals):
                problem = system.check_state_value(f, float(val), params)
                if problem:
                    v.fail(f"[initial].{f}[{i}]", problem, val)
            values[f] = tuple(float(e) for e in vals)
        return Initial(kind, fields, points=tuple(xs), values=values)
    # expression
    _no_unknown(v, t, {"kind", *fields}, "[initial]")
    exprs = {}
    grid = np.linspace(domain.x[0], domain.x[1], 2001)
    for f in fields:
        if f not in t:
            v.fail(f"[initial].{f}", "an expression in x", missing=True)
        e = _expression(v, t[f], f"[initial].{f}")
        vals = e(grid)
        if not np.all(np.isfinite(vals)) or not np.all(np.abs(vals) < LARGEST):
            v.fail(f"[initial].{f}", f"finite with |value| < {LARGEST:g} on the domain", e.source)
        for val in (float(vals.min()), float(vals.max())):
            problem = system.check_state_value(f, val, params)
            if problem:
                v.fail(f"[initial].{f}", f"{problem} everywhere on the domain", f"{e.source} (reaches {val:.6g})")
        exprs[f] = e
    a, b = domain.x
    jumps = sorted({round(x, 15) for e in exprs.values() for x in e.jumps(a, b)})
    breaks = sorted(set(jumps) | {round(x, 15) for e in exprs.values() for x in e.kinks(a, b)})
    return Initial(kind, fields, expressions=exprs, expression_breaks=tuple(breaks), expression_jumps=tuple(jumps))


def _resolutions(v: _Validator, t: Mapping, label: str) -> tuple[int, ...]:
    if "resolutions" not in t:
        v.fail(label, "a list of particle/cell counts", missing=True)
    r = t["resolutions"]
    if not (isinstance(r, list) and 1 <= len(r) <= 64
            and all(isinstance(e, int) and not isinstance(e, bool) and 2 <= e <= MAX_RESOLUTION for e in r)):
        v.fail(label, f"a list of 1 to 64 integers from 2 to {MAX_RESOLUTION:.0e}", r)
    if any(r[i + 1] <= r[i] for i in range(len(r) - 1)):
        v.fail(label, "increasing", r)
    return tuple(r)


def _run(v: _Validator, t: Mapping) -> Run:
    _no_unknown(v, t, {"t_end", "resolutions", "full"}, "[run]")
    t_end = v.number(t, "t_end", "[run].t_end")
    if not t_end > 0:
        v.fail("[run].t_end", "a positive number", t_end)
    res = _resolutions(v, t, "[run].resolutions")
    full = None
    if "full" in t:
        ft = t["full"]
        if not isinstance(ft, Mapping):
            v.fail("[run.full]", "a table with resolutions", ft)
        _no_unknown(v, ft, {"resolutions"}, "[run.full]")
        full = _resolutions(v, ft, "[run.full].resolutions")
    return Run(float(t_end), res, full)


def _solver_overrides(v: _Validator, t: Mapping):
    solver: dict[str, dict] = {}
    variants: dict[str, dict[str, dict]] = {}
    for name, table in t.items():
        if len(name) > MAX_NAME:
            v.fail("[solver]", f"solver names of at most {MAX_NAME} characters", name)
        if not isinstance(table, Mapping):
            v.fail(f"[solver.{key_text(name)}]", "a table of parameter overrides", table)
        base = {}
        for key, val in table.items():
            if key == "variants":
                if not isinstance(val, Mapping) or not all(isinstance(x, Mapping) for x in val.values()):
                    v.fail(f"[solver.{key_text(name)}.variants]", "a table of named tables of parameter overrides", val)
                for label in val:  # a label names the variant's profile folder: no '/', no '..'
                    if len(label) > MAX_NAME or not NAME_RE.fullmatch(label):
                        v.fail(f"[solver.{key_text(name)}.variants]",
                               f"labels of at most {MAX_NAME} letters, digits, '-', '_' or '.' (starting with a letter "
                               "or digit)", label)
                variants[name] = {label: dict(over) for label, over in val.items()}
            else:
                base[key] = val
        solver[name] = base
    return solver, variants


def _initial_speed(system: EquationSystem, params: dict, domain: Domain, initial: Initial) -> float:
    """The largest characteristic speed of the initial data (on a grid, at the states)."""
    if initial.kind == "riemann":
        q = {f: np.array([initial.left[f], initial.right[f]]) for f in initial.fields}
        x = np.array([initial.x0, initial.x0])
    else:
        x = np.linspace(domain.x[0], domain.x[1], 2001)
        q = initial.evaluate(x, domain)
    with np.errstate(all="ignore"):
        s = np.asarray(system.max_speed(q, params, x), dtype=float)
    return float(np.max(np.abs(s))) if s.size else 0.0


def _check_duration(v: _Validator, system, params, domain: Domain, initial: Initial, run: Run) -> None:
    speed = _initial_speed(system, params, domain, initial)
    if not math.isfinite(speed):
        v.fail("[initial]", "data whose wave speeds are finite", f"a speed of {speed}")
    crossings = run.t_end * speed / domain.length
    if crossings > MAX_CROSSINGS:
        v.fail("[run].t_end", f"at most {MAX_CROSSINGS:g} domain crossings of the fastest initial wave "
               f"(t_end * max speed / length = {crossings:.3g})", run.t_end)


def _named_exact(v: _Validator, equations: str, t) -> dict:
    from ..exact_solutions.named import NAMED
    from ..params import ParameterError, resolve

    if not isinstance(t, Mapping):
        v.fail("[exact]", "a table with kind = " + " | ".join(NAMED), t)
    kind = t.get("kind")
    if kind not in NAMED:
        v.fail("[exact].kind", "one of " + ", ".join(NAMED), kind)
    spec = NAMED[kind]
    if spec.equations != equations:
        v.fail("[exact].kind", f"an exact solution of {equations} ({kind} is one of {spec.equations})", kind)
    values = {k: x for k, x in t.items() if k != "kind"}
    for key, x in values.items():
        if not isinstance(x, (bool, str)) and not is_number(x):
            v.fail(f"[exact].{key}", NUMBER, x)
    missing = [k for k, p in spec.parameters.items() if p.default is None and k not in values]
    if missing:
        v.fail(f"[exact].{missing[0]}", spec.parameters[missing[0]].description, missing=True)
    try:
        params = resolve(spec.parameters, [(f"{v.source}: [exact].", values)], f"the exact solution {kind}")
    except ParameterError as exc:
        raise CaseError(str(exc)) from None
    return {"kind": kind, **params}


def _reference(v: _Validator, t) -> dict:
    if not isinstance(t, Mapping):
        v.fail("reference", "a table { solver = NAME, n = CELLS }", t)
    _no_unknown(v, t, {"solver", "n", "params"}, "reference")
    solver = v.name(t, "solver", "reference.solver")
    n = t.get("n")
    if not (isinstance(n, int) and not isinstance(n, bool) and 8 <= n <= 10**6):
        v.fail("reference.n", "an integer from 8 to 1e6 (the reference resolution)", n)
    params = t.get("params", {})
    if not isinstance(params, Mapping):
        v.fail("reference.params", "a table of the reference solver's parameters", params)
    return {"solver": solver, "n": int(n), "params": dict(params)}
