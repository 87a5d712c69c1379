"""Exact solutions of the standard cases, one module per system.

:func:`exact_solution` picks the exact solver for a case:

* continuity: characteristics traced back through the travel-time integral
  (:mod:`.continuity`);
* scalar laws with a convex (or concave) flux: the Lax-Oleinik formula
  (:mod:`.scalar`), exact after shocks form and interact; a nonconvex flux
  with piecewise-constant data: the superposition of convex-hull Riemann
  solutions while their waves do not meet;
* shallow water and Euler with piecewise-constant data: the superposition of
  exact Riemann solutions (:mod:`.shallow_water`, :mod:`.euler`) while their
  waves do not meet; a reflective wall is the mirror-image Riemann problem;
* Euler with smooth density, constant velocity and pressure: advection.

Anything else raises :class:`ExactNotAvailable` with the reason.

The package itself is callable: ``pmbench.exact(case, x, t=None)`` is
:func:`sample_case` (the public API names the function and the package alike).
"""

from __future__ import annotations

import sys
import types
from collections import OrderedDict

import numpy as np

from .base import WAVE_KINDS, ExactNotAvailable, ExactSolution, Wave

__all__ = ["exact_solution", "sample_case", "ExactSolution", "ExactNotAvailable", "Wave", "WAVE_KINDS"]


def _riemann_problem(system, params, left, right, x0):
    if system.name == "euler":
        from .euler import EulerRiemann

        return EulerRiemann(left, right, params["gamma"], x0=x0)
    if system.name == "shallow_water":
        from .shallow_water import ShallowWaterRiemann

        return ShallowWaterRiemann(left, right, params["g"], x0=x0)
    if system.name == "scalar":
        from .scalar_riemann import ScalarRiemann

        return ScalarRiemann(system.flux_of(params), left["u"], right["u"], x0=x0)
    raise ExactNotAvailable(f"no Riemann solver for {system.name}")


def _mirror(system, state):
    """The mirror image of a state across a wall (velocity reversed)."""
    if "u" not in state or system.name not in ("euler", "shallow_water"):
        raise ExactNotAvailable(f"a reflective wall has no mirror state for {system.name}")
    return {**state, "u": -state["u"]}


class RiemannSuperposition(ExactSolution):
    """Piecewise-constant data as independent Riemann problems at the jumps,
    exact while the waves of neighbouring problems do not meet (checked at
    every time asked) and, at a wall, while no wave reaches it."""

    def __init__(self, system, params, domain, problems, walls=()):
        super().__init__(system, params, domain)
        self.problems = sorted(problems, key=lambda p: p.x0)
        self.walls = walls  # positions of reflective walls

    def _extent(self, problem, t):
        ws = problem.waves(t)
        if not ws:
            return problem.x0, problem.x0
        xs = [w.x for w in ws]
        return min(xs), max(xs)

    def _line_problems(self, t):
        """The problems on the line (replicated by one period when periodic) with their extents."""
        items = []
        L = self.domain.length
        shifts = (-L, 0.0, L) if self.domain.periodic else (0.0,)
        for s in shifts:
            for p in self.problems:
                lo, hi = self._extent(p, t)
                items.append((p.x0 + s, s, p, lo + s, hi + s))
        items.sort(key=lambda it: it[0])
        for (xa, _, pa, _, hia), (xb, _, pb, lob, _) in zip(items[:-1], items[1:]):
            if hia > lob + 1e-12 * max(1.0, abs(lob)):
                raise ExactNotAvailable(
                    f"the waves of the Riemann problems at x = {xa:g} and x = {xb:g} meet before t = {t:g}"
                )
        for wall in self.walls:
            for x0, s, p, lo, hi in items:
                if s == 0.0 and abs(x0 - wall) > 1e-14 and lo < wall < hi:
                    raise ExactNotAvailable(f"a wave of the Riemann problem at x = {x0:g} reaches the wall at x = {wall:g} before t = {t:g}")
        return items

    def sample(self, x, t):
        x = np.asarray(x, dtype=float)
        xq = self.domain.wrap(x) if self.domain.periodic else x
        items = self._line_problems(t)
        if not items:
            raise ExactNotAvailable("no Riemann problems")
        # region boundaries in the constant states between neighbouring problems
        bounds = np.array([0.5 * (a[4] + b[3]) for a, b in zip(items[:-1], items[1:])])
        which = np.searchsorted(bounds, xq, side="right")
        out = {f: np.empty(x.shape) for f in self.fields}
        for k, (x0, shift, p, _, _) in enumerate(items):
            sel = which == k
            if np.any(sel):
                vals = p.sample(xq[sel] - shift, t)
                for f in self.fields:
                    out[f][sel] = vals[f]
        return out

    def waves(self, t):
        items = self._line_problems(t)
        a, b = self.domain.x
        out = []
        for x0, shift, p, _, _ in items:
            for w in p.waves(t):
                xw = w.x + shift
                if a - 1e-12 <= xw <= b + 1e-12:
                    out.append(Wave(w.kind, xw, w.speed))
        out.sort(key=lambda w: w.x)
        return out


class Advection(ExactSolution):
    """Euler with constant u and p: the density is carried, ``rho(x, t) = rho0(x - u t)``."""

    def __init__(self, system, params, domain, initial, u, p):
        super().__init__(system, params, domain)
        self.initial, self.u, self.p = initial, u, p

    def sample(self, x, t):
        x = np.asarray(x, dtype=float)
        foot = x - self.u * t
        if not self.domain.periodic and t > 0:
            a, b = self.domain.x
            if np.any((foot < a) | (foot > b)):
                raise ExactNotAvailable("the advected profile would need inflow data")
        rho = self.initial.evaluate(foot, self.domain)["rho"]
        return {"rho": rho, "u": np.full(x.shape, self.u), "p": np.full(x.shape, self.p)}

    def waves(self, t):
        return []


class Wrapped(ExactSolution):
    """An exact solver object with ``sample(x, t)``/``waves(t)`` seen as an ExactSolution."""

    def __init__(self, system, params, domain, inner):
        super().__init__(system, params, domain)
        self.inner = inner

    def sample(self, x, t):
        x = np.asarray(x, dtype=float)
        return self.inner.sample(self.domain.wrap(x) if self.domain.periodic else x, t)

    def waves(self, t):
        return list(self.inner.waves(t))

    def __getattr__(self, name):  # expose the inner solver's details (l1_error_bound, ...)
        if name == "inner":
            raise AttributeError(name)
        return getattr(self.inner, name)


def _piecewise_constant_solution(case):
    system, params, domain, initial = case.system, case.parameters, case.domain, case.initial
    try:
        jumps = initial.jumps(domain)
    except ValueError as exc:
        raise ExactNotAvailable(str(exc)) from None
    a, b = domain.x
    walls = []
    problems = []
    for x0, left, right in jumps:
        if domain.left == "reflective" and x0 <= a:
            continue  # replaced by the wall problem
        if domain.right == "reflective" and x0 >= b:
            continue
        problems.append(_riemann_problem(system, params, left, right, x0))
    if domain.left == "reflective":
        s = {f: float(v[0]) for f, v in initial.evaluate(np.array([a]), domain).items()}
        problems.append(_riemann_problem(system, params, _mirror(system, s), s, a))
        walls.append(a)
    if domain.right == "reflective":
        s = {f: float(v[0]) for f, v in initial.evaluate(np.array([np.nextafter(b, a)]), domain).items()}
        problems.append(_riemann_problem(system, params, s, _mirror(system, s), b))
        walls.append(b)
    if not problems:
        # uniform state: one trivial problem
        s = {f: float(v[0]) for f, v in initial.evaluate(np.array([a]), domain).items()}
        problems.append(_riemann_problem(system, params, s, s, 0.5 * (a + b)))
    return RiemannSuperposition(system, params, domain, problems, walls)


def _scalar_solution(case):
    from .lax_oleinik import LaxOleinik

    flux = case.flux
    domain, initial = case.domain, case.initial
    if "reflective" in (domain.left, domain.right):
        raise ExactNotAvailable("no exact solution for a scalar law with a reflective boundary")
    if flux.shape == "nonconvex":
        return _piecewise_constant_solution(case)
    if initial.kind == "riemann":
        inner = LaxOleinik(flux, [initial.x0, initial.x0], [initial.left["u"], initial.right["u"]], domain=domain)
    elif initial.kind == "piecewise_linear":
        inner = LaxOleinik(flux, list(initial.points), list(initial.values["u"]), domain=domain)
    else:
        a, b = domain.x
        inner = LaxOleinik.from_smooth(
            flux, lambda x: initial.evaluate(x, domain)["u"], a, b, periodic=domain.periodic
        )
    return Wrapped(case.system, case.parameters, domain, inner)


def _continuity_solution(case):
    from .continuity import ContinuityExact

    domain, initial = case.domain, case.initial
    rho0 = lambda x: initial.evaluate(x, domain)["rho"]  # noqa: E731
    kwargs = {"rho0_jumps": tuple(initial.discontinuities(domain))}
    if not domain.periodic:
        kwargs["inflow"] = float(rho0(np.array([domain.x[0]]))[0])
    inner = ContinuityExact(case.parameters["velocity"], rho0, domain, **kwargs)
    return Wrapped(case.system, case.parameters, domain, inner)


def _build(case) -> ExactSolution:
    eq = case.equations
    if eq == "continuity":
        return _continuity_solution(case)
    if eq == "scalar":
        return _scalar_solution(case)
    if case.initial.kind == "expression":
        if eq == "euler":
            ex = case.initial.expressions
            if ex["u"].is_constant and ex["p"].is_constant:
                u = float(ex["u"](np.zeros(1))[0])
                p = float(ex["p"](np.zeros(1))[0])
                return Advection(case.system, case.parameters, case.domain, case.initial, u, p)
        raise ExactNotAvailable(f"no exact solution for {eq} with this smooth initial data")
    return _piecewise_constant_solution(case)


_CACHE: "OrderedDict[bytes, ExactSolution]" = OrderedDict()


def _key(case) -> bytes:
    """The content of a case (what its exact solution depends on), so that
    copies of one case (unpickled in worker processes) share one solution."""
    import hashlib
    import pickle

    content = (case.equations, sorted(case.parameters.items(), key=lambda kv: kv[0]), case.domain, case.initial)
    return hashlib.sha1(pickle.dumps(content)).digest()


def exact_solution(case) -> ExactSolution:
    """The exact solution of a case (cached by the case's content)."""
    key = _key(case)
    hit = _CACHE.get(key)
    if hit is not None:
        _CACHE.move_to_end(key)
        return hit
    sol = _build(case)
    _CACHE[key] = sol
    while len(_CACHE) > 64:
        _CACHE.popitem(last=False)
    return sol


def sample_case(case, x, t=None) -> dict:
    """The exact primitive fields of a case (object, name, path or dict) at
    points x and time t (default: the case's ``t_end``)."""
    from ..run import get_case

    case = get_case(case)
    return exact_solution(case).sample(np.asarray(x, dtype=float), case.run.t_end if t is None else float(t))


class _CallableModule(types.ModuleType):
    def __call__(self, case, x, t=None):
        return sample_case(case, x, t)


sys.modules[__name__].__class__ = _CallableModule
