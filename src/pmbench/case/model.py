"""The data model of a case: one scene (equations, parameters, domain,
initial data, run, per-solver settings and expectations), immutable once
validated. Cases are built by :mod:`.validate` from a dict, which
:mod:`.read` gets from a TOML file."""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from typing import Any, Mapping

import numpy as np

from ..models import SYSTEMS, EquationSystem, Flux

BOUNDARIES = ("outflow", "periodic", "reflective")
INITIAL_KINDS = ("riemann", "piecewise_linear", "expression")


class CaseError(ValueError):
    """A case file (or dict) that does not follow the schema; the message is one sentence."""


_PLAIN_KEY = re.compile(r"[A-Za-z0-9_.*-]{1,60}")


def key_text(key) -> str:
    """A table key as a message shows it: bare when it is a short plain name,
    else quoted and shortened (a key may hold a newline or a megabyte)."""
    text = str(key)
    if _PLAIN_KEY.fullmatch(text):
        return text
    shown = repr(text)
    return shown if len(shown) <= 60 else shown[:56] + " ..."


@dataclass(frozen=True)
class Domain:
    """The interval ``x = (a, b)`` and its boundary conditions.

    ``boundary`` is a string when both ends agree (``"periodic"``, ...) and a
    ``(left, right)`` pair otherwise; ``left``/``right`` always name each end.
    """

    x: tuple[float, float]
    left: str
    right: str

    @property
    def boundary(self):
        return self.left if self.left == self.right else (self.left, self.right)

    @property
    def length(self) -> float:
        return self.x[1] - self.x[0]

    @property
    def periodic(self) -> bool:
        return self.left == "periodic"

    def wrap(self, x):
        """x mapped into [a, b) for a periodic domain (unchanged otherwise)."""
        if not self.periodic:
            return np.asarray(x, dtype=float)
        a, b = self.x
        return a + np.mod(np.asarray(x, dtype=float) - a, b - a)


@dataclass(frozen=True)
class Initial:
    """Initial data of one of three kinds.

    * ``riemann``: ``x0``, ``left`` and ``right`` (dicts of primitive fields);
      the right state holds at ``x >= x0``.
    * ``piecewise_linear``: breakpoints ``points`` (non-decreasing; a point
      given twice is a jump, right-continuous) and per field the values at the
      breakpoints; constant beyond the first and last breakpoint.
    * ``expression``: per field an :class:`Expression` in x.
    """

    kind: str
    fields: tuple[str, ...]
    x0: float | None = None
    left: Mapping[str, float] | None = None
    right: Mapping[str, float] | None = None
    points: tuple[float, ...] | None = None
    values: Mapping[str, tuple[float, ...]] | None = None
    expressions: Mapping[str, Expression] | None = None
    expression_breaks: tuple[float, ...] = ()  # expressions: where a field jumps or kinks
    expression_jumps: tuple[float, ...] = ()   # expressions: where a field jumps

    def evaluate(self, x, domain: Domain | None = None) -> dict[str, np.ndarray]:
        """The primitive fields at points x (wrapped into a periodic domain)."""
        x = np.asarray(x, dtype=float)
        if domain is not None:
            x = domain.wrap(x)
        if self.kind == "riemann":
            right = x >= self.x0
            return {f: np.where(right, self.right[f], self.left[f]).astype(float) for f in self.fields}
        if self.kind == "piecewise_linear":
            return {f: _piecewise_linear(np.asarray(self.points), np.asarray(self.values[f]), x) for f in self.fields}
        return {f: self.expressions[f](x) for f in self.fields}

    def breakpoints(self, domain: Domain | None = None) -> np.ndarray:
        """Where the data may jump or kink (sorted, unique), inside the domain."""
        if self.kind == "riemann":
            pts = np.array([self.x0])
        elif self.kind == "piecewise_linear":
            pts = np.unique(np.asarray(self.points, dtype=float))
        else:
            pts = np.asarray(self.expression_breaks, dtype=float)
        if domain is not None:
            a, b = domain.x
            pts = pts[(pts > a) & (pts < b)]
        return pts

    def discontinuities(self, domain: Domain | None = None) -> np.ndarray:
        """Positions where the data jump (any kind)."""
        if self.kind == "riemann":
            pts = np.array([self.x0]) if self.left != self.right else np.empty(0)
        elif self.kind == "piecewise_linear":
            p = np.asarray(self.points, dtype=float)
            jump = (p[:-1] == p[1:]) & np.array([any(self.values[f][i] != self.values[f][i + 1] for f in self.fields)
                                                  for i in range(len(p) - 1)], dtype=bool)
            pts = p[:-1][jump]
        else:
            pts = np.asarray(self.expression_jumps, dtype=float)
        if domain is not None:
            a, b = domain.x
            pts = pts[(pts >= a) & (pts <= b)]
        return pts

    def jumps(self, domain: Domain | None = None) -> list[tuple[float, dict, dict]]:
        """The discontinuities ``(x, left_state, right_state)`` of piecewise
        constant data, including the wrap point of a periodic domain; raises
        ValueError when the data are not piecewise constant."""
        if self.kind == "riemann":
            out = [(float(self.x0), dict(self.left), dict(self.right))]
            lstate, rstate = dict(self.left), dict(self.right)
        elif self.kind == "piecewise_linear":
            pts = np.asarray(self.points, dtype=float)
            vals = {f: np.asarray(self.values[f], dtype=float) for f in self.fields}
            out = []
            for i in range(len(pts) - 1):
                same = all(vals[f][i] == vals[f][i + 1] for f in self.fields)
                if pts[i] == pts[i + 1]:
                    if not same:
                        out.append((float(pts[i]), {f: float(vals[f][i]) for f in self.fields}, {f: float(vals[f][i + 1]) for f in self.fields}))
                elif not same:
                    raise ValueError("the data are not piecewise constant")
            lstate = {f: float(vals[f][0]) for f in self.fields}
            rstate = {f: float(vals[f][-1]) for f in self.fields}
        else:
            raise ValueError("expression data are not piecewise constant")
        if domain is not None:
            a, b = domain.x
            out = [j for j in out if a <= j[0] <= b]
            if domain.periodic and lstate != rstate:
                out.append((float(a), rstate, lstate))
                out.sort(key=lambda j: j[0])
        return out


def _piecewise_linear(xs: np.ndarray, vs: np.ndarray, x: np.ndarray) -> np.ndarray:
    """Right-continuous piecewise-linear interpolation; a repeated breakpoint is a jump."""
    n = len(xs)
    if n == 1:
        return np.full(x.shape, float(vs[0]))
    i = np.searchsorted(xs, x, side="right") - 1
    inside = (i >= 0) & (i < n - 1)
    ic = np.clip(i, 0, n - 2)
    x0, x1 = xs[ic], xs[ic + 1]
    v0, v1 = vs[ic], vs[ic + 1]
    with np.errstate(all="ignore"):
        w = np.where(x1 > x0, (x - x0) / np.where(x1 > x0, x1 - x0, 1.0), 0.0)
    out = v0 + w * (v1 - v0)
    out = np.where(inside, out, np.where(i < 0, vs[0], vs[-1]))
    return out.astype(float)


@dataclass(frozen=True)
class Run:
    """End time and resolutions (particle or cell counts) of the default run;
    ``full_resolutions`` (from ``[run.full]``) for ``pmbench run --full``."""

    t_end: float
    resolutions: tuple[int, ...]
    full_resolutions: tuple[int, ...] | None = None


@dataclass(frozen=True)
class Case:
    """One validated scene. ``parameters`` holds every parameter of the
    equations (defaults filled in; expressions parsed); ``solver`` maps a
    solver name to its parameter overrides, and ``variants`` (label -> extra
    overrides) to further runs of the same solver (see :meth:`settings`);
    ``expect`` maps a solver and a variant label ('' for the base run) to its
    :class:`~pmbench.case.expect.Expectation`. ``exact`` names an analytic
    solution (:data:`pmbench.exact_solutions.named.NAMED`) and ``reference`` a
    stored high-resolution run to compare with where no exact solution exists."""

    name: str
    title: str
    equations: str
    parameters: Mapping[str, Any]
    domain: Domain
    initial: Initial
    run: Run
    purpose: str = ""
    solver: Mapping[str, Mapping[str, Any]] = field(default_factory=dict)
    variants: Mapping[str, Mapping[str, Mapping[str, Any]]] = field(default_factory=dict)
    expect: Mapping[str, Mapping[str, Any]] = field(default_factory=dict)  # solver -> variant -> Expectation
    exact: Mapping[str, Any] | None = None  # a named exact solution: {"kind": ..., parameters}
    reference: Mapping[str, Any] | None = None  # {"solver": ..., "n": ..., "params": {...}}: compare with its run
    source: str = "<dict>"

    @property
    def system(self) -> EquationSystem:
        return SYSTEMS[self.equations]

    @property
    def fields(self) -> tuple[str, ...]:
        return self.system.fields

    @property
    def flux(self) -> Flux:
        """The flux of a scalar case."""
        if self.equations != "scalar":
            raise AttributeError(f"case {self.name} is not a scalar law")
        return SYSTEMS["scalar"].flux_of(self.parameters)

    def settings(self, solver: str) -> list[tuple[str, dict]]:
        """``[(variant_label, params), ...]``: the base run ('' label) with the
        case's overrides, then one per variant (base overrides + variant's)."""
        base = dict(self.solver.get(solver, {}))
        out = [("", base)]
        for label, extra in self.variants.get(solver, {}).items():
            out.append((label, {**base, **extra}))
        return out

    def expectation(self, solver: str, variant: str = ""):
        """The Expectation of a (solver, variant), or None when the case declares none."""
        return self.expect.get(solver, {}).get(variant)

    def with_t_end(self, t_end: float) -> "Case":
        from dataclasses import replace

        return replace(self, run=replace(self.run, t_end=float(t_end)))

    def __repr__(self):
        return f"Case({self.name!r}, {self.equations}, source={self.source!r})"


