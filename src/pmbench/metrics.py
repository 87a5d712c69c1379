"""Error norms, conservation drift and convergence order (the case-aware
diagnostics are in :mod:`pmbench.diagnostics`).

Errors of a particle method: with ``f_h = result.reconstruct`` and the exact
solution ``f`` at the final time, on the midpoints ``x_k`` of a uniform grid
of ``M = max(10^4, 20 n)`` cells of width ``dx`` over the domain,

    L1 = sum_k |f_h - f|(x_k) dx,   L2 = (sum_k |f_h - f|^2 dx)^(1/2),
    Linf = max_k |f_h - f|(x_k),

and ``particle_linf`` the largest error at the particles themselves;
``norm_l1 = sum_k |f|(x_k) dx``, the exact solution's own L1 norm (the scale
of "exact to round-off").
Errors of a grid method (``result.cell_edges`` set): the same sums over its
own cells, against the primitive fields of the exact cell averages of the
conserved variables (point values near a shock would overstate a cell
scheme's error by 25-50%).

Conservation: ``drift_<total> = (Q(t) - Q(0) - inflow(0, t)) / scale`` with Q
from the solver's ``history`` when it has the column (else from its
reconstruction at t and the exact initial integral), inflow from the
history's ``inflow_<total>`` or else from the exact boundary fluxes, and
``scale = int scale_density(U0) dx`` (:mod:`pmbench.models.base`). A total
that a source changes (momentum over a sloping bottom) is measured net of the
solver's own ``source_<total>`` history column, and not at all without it.

Order: the least-squares slope of ``log error`` against ``log n`` (negated),
and the last pairwise order ``log(e_{k-1}/e_k) / log(n_k/n_{k-1})``.
"""

from __future__ import annotations

import math

import numpy as np
import pandas as pd

from .exact_solutions import ExactNotAvailable, exact_solution
from .diagnostics import diagnostics
from .quadrature import integrate

NAN = float("nan")


def fine_grid(domain, n: int, minimum: int = 10_000, per_particle: int = 20):
    """Midpoints of ``max(minimum, per_particle*n)`` equal cells over the domain, and the cell width."""
    a, b = domain.x
    m = int(max(minimum, per_particle * n))
    dx = (b - a) / m
    return a + dx * (np.arange(m) + 0.5), dx


def _exclusion_mask(x, waves, exclude):
    keep = np.ones(x.shape, dtype=bool)
    if exclude and exclude > 0:
        for w in waves:
            if w.discontinuous:
                keep &= np.abs(x - w.x) > exclude
    return keep


def fine_exact(case, result, sol):
    """The fine grid of a result, its width and the exact solution there."""
    xg, dx = fine_grid(case.domain, result.n or len(result.x))
    return xg, dx, sol.sample(xg, result.t)


def field_errors(case, result, sol, exclude: float = 0.0, fine=None) -> dict:
    """``l1_/l2_/linf_<field>`` (and ``particle_linf_<field>`` for particles);
    ``fine`` is :func:`fine_exact` when the caller has it already."""
    out = {}
    t = result.t
    waves = sol.waves(t) if exclude else []
    if result.is_grid:
        edges = np.asarray(result.cell_edges, dtype=float)
        ex = sol.cell_average_primitive(edges, t)
        dx = np.diff(edges)
        centres = 0.5 * (edges[1:] + edges[:-1])
        keep = _exclusion_mask(centres, waves, exclude)
        for f in case.fields:
            e = np.abs(np.asarray(result.fields[f], dtype=float) - ex[f])[keep]
            w = dx[keep]
            out[f"norm_l1_{f}"] = float(np.sum(np.abs(ex[f]) * dx))
            out[f"l1_{f}"] = float(np.sum(e * w))
            out[f"l2_{f}"] = float(np.sqrt(np.sum(e * e * w)))
            out[f"linf_{f}"] = float(e.max()) if e.size else NAN
        return out
    xg, dx, ex = fine if fine is not None else fine_exact(case, result, sol)
    fh = result.reconstruct(xg)
    keep = _exclusion_mask(xg, waves, exclude)
    for f in case.fields:
        e = np.abs(fh[f] - ex[f])[keep]
        out[f"norm_l1_{f}"] = float(np.sum(np.abs(ex[f])) * dx)
        out[f"l1_{f}"] = float(np.sum(e) * dx)
        out[f"l2_{f}"] = float(np.sqrt(np.sum(e * e) * dx))
        out[f"linf_{f}"] = float(e.max()) if e.size else NAN
    if len(result.x):
        xp = np.asarray(result.x, dtype=float)
        exp_ = sol.sample(xp, t)
        keep_p = _exclusion_mask(case.domain.wrap(xp), waves, exclude)
        for f in case.fields:
            e = np.abs(np.asarray(result.fields[f], dtype=float) - exp_[f])[keep_p]
            out[f"particle_linf_{f}"] = float(e.max()) if e.size else NAN
    return out


def initial_totals(case) -> dict:
    """``int U(q0) dx`` over the domain, exactly (Gauss between breakpoints)."""
    a, b = case.domain.x
    sysm, params, init = case.system, case.parameters, case.initial

    def dens(x):
        return sysm.conserved_densities(init.evaluate(x, case.domain), params, x)

    return integrate(dens, a, b, init.breakpoints(case.domain), pieces=256)


def total_scales(case) -> dict:
    a, b = case.domain.x
    sysm, params, init = case.system, case.parameters, case.initial

    def dens(x):
        return sysm.scale_densities(init.evaluate(x, case.domain), params, x)

    scales = integrate(dens, a, b, init.breakpoints(case.domain), pieces=256)
    return {k: (v if v > 0 else 1.0) for k, v in scales.items()}


def _boundary_flux(case, sol, t) -> dict:
    """Net flux into the domain at time t: F(a) - F(b), walls carrying only pressure."""
    a, b = case.domain.x
    q = sol.sample(np.array([a, b]), t)
    if "u" in q:
        for i, end in enumerate((case.domain.left, case.domain.right)):
            if end == "reflective":
                q["u"] = np.array(q["u"], dtype=float)
                q["u"][i] = 0.0
    F = case.system.flux(q, case.parameters, np.array([a, b]))
    return {k: float(v[0] - v[1]) for k, v in F.items()}


def exact_inflow(case, sol, times) -> pd.DataFrame:
    """Cumulative net inflow of every conserved total at the given times (composite Gauss in t)."""
    times = np.asarray(times, dtype=float)
    totals = case.system.conserved
    if case.domain.periodic:
        return pd.DataFrame({k: np.zeros(len(times)) for k in totals})
    nodes, weights = np.polynomial.legendre.leggauss(6)
    out = {k: np.zeros(len(times)) for k in totals}
    acc = {k: 0.0 for k in totals}
    prev = 0.0
    order = np.argsort(times)
    for idx in order:
        t1 = times[idx]
        if t1 > prev:
            pieces = max(1, int(math.ceil(8 * (t1 - prev) / max(case.run.t_end, 1e-300))))
            edges = np.linspace(prev, t1, pieces + 1)
            for lo, hi in zip(edges[:-1], edges[1:]):
                for xi, w in zip(nodes, weights):
                    flux = _boundary_flux(case, sol, 0.5 * (lo + hi) + 0.5 * (hi - lo) * xi)
                    for k in totals:
                        acc[k] += 0.5 * (hi - lo) * w * flux[k]
            prev = t1
        for k in totals:
            out[k][idx] = acc[k]
    return pd.DataFrame(out)


def _reconstructed_totals(case, result) -> dict:
    xg, dx = fine_grid(case.domain, result.n or len(result.x))
    if result.is_grid:
        edges = np.asarray(result.cell_edges, dtype=float)
        centres = 0.5 * (edges[1:] + edges[:-1])
        U = case.system.conserved_densities(result.fields, case.parameters, centres)
        return {k: float(np.sum(v * np.diff(edges))) for k, v in U.items()}
    U = case.system.conserved_densities(result.reconstruct(xg), case.parameters, xg)
    return {k: float(np.sum(v) * dx) for k, v in U.items()}


def drift_history(case, result, sol=None) -> pd.DataFrame:
    """``t`` and ``drift_<total>(t)`` over the solver's history (empty if it has none)."""
    hist = result.history
    totals = case.system.conserved
    if hist is None or len(hist) == 0 or not any(k in hist for k in totals):
        return pd.DataFrame({"t": []})
    scales = total_scales(case)
    times = hist["t"].to_numpy(dtype=float)
    inflow = None
    out = {"t": times}
    for k in totals:
        if k not in hist:
            continue
        q = hist[k].to_numpy(dtype=float)
        if f"inflow_{k}" in hist:
            inf = hist[f"inflow_{k}"].to_numpy(dtype=float)
        else:
            if inflow is None:
                try:
                    inflow = exact_inflow(case, sol or exact_solution(case), times)
                except ExactNotAvailable:
                    inflow = False
            inf = inflow[k].to_numpy() if inflow is not False else np.full(len(times), NAN)
        if f"source_{k}" in hist:  # a source term (the bottom slope's force), as the solver integrated it
            inf = inf + hist[f"source_{k}"].to_numpy(dtype=float)
        elif k in unsourced(case):
            continue  # not conserved, and the solver did not account for the source
        out[f"drift_{k}"] = (q - q[0] - (inf - inf[0])) / scales[k]
    return pd.DataFrame(out)


def unsourced(case) -> tuple[str, ...]:
    """Totals that a source term changes in this case (momentum over a sloping bottom)."""
    if case.equations == "shallow_water" and not case.system.flat(case.parameters):
        return ("momentum",)
    return ()


def conservation_drift(case, result, sol=None) -> dict:
    """``drift_<total>`` at the final time (relative to the scale of that total)."""
    totals = case.system.conserved
    out = {}
    dh = drift_history(case, result, sol)
    have = set(dh.columns) if len(dh) else set()
    missing = [k for k in totals if f"drift_{k}" not in have and k not in unsourced(case)]
    for k in totals:
        if f"drift_{k}" in have:
            out[f"drift_{k}"] = float(dh[f"drift_{k}"].iloc[-1])
    if missing:
        scales = total_scales(case)
        q0 = initial_totals(case)
        q1 = _reconstructed_totals(case, result)
        try:
            inflow = exact_inflow(case, sol or exact_solution(case), [result.t])
        except ExactNotAvailable:
            inflow = None
        for k in missing:
            inf = float(inflow[k].iloc[0]) if inflow is not None else (0.0 if case.domain.periodic else NAN)
            out[f"drift_{k}"] = (q1[k] - q0[k] - inf) / scales[k]
    return out


def errors(case, result, exclude: float = 0.0) -> dict:
    """Every metric of a result: field errors, conservation drift, diagnostics.

    A failed result, or a case without an exact solution, gives NaN errors
    (the drift is still measured where it can be). ``error_basis`` says what
    the errors are measured against: ``exact``, or ``vs reference (solver, n
    = ...)`` with the reference's own accuracy in ``ref_l1_<field>``."""
    out = {}
    try:
        sol = exact_solution(case)
    except ExactNotAvailable as exc:
        sol, out["exact_note"] = None, str(exc)
    if result.ok and sol is not None:
        try:
            fine = fine_exact(case, result, sol)
            out.update(field_errors(case, result, sol, exclude, fine))
            out.update(diagnostics(case, result, sol, fine))
            out["error_basis"] = getattr(sol, "label", "exact")
            for f, v in getattr(sol, "self_l1", {}).items():  # a reference's own accuracy
                out[f"ref_l1_{f}"] = v
        except ExactNotAvailable as exc:
            out["exact_note"] = str(exc)
    for f in case.fields:
        for norm in ("l1", "l2", "linf"):
            out.setdefault(f"{norm}_{f}", NAN)
    if result.ok:
        try:
            out.update(conservation_drift(case, result, sol))
        except ExactNotAvailable:
            pass
    for k in case.system.conserved:
        out.setdefault(f"drift_{k}", NAN)
    for k, v in (result.diagnostics or {}).items():
        out[f"diag_{k}"] = float(v)
    return out


def convergence_order(ns, errs) -> tuple[float, float]:
    """(least-squares order, last pairwise order) from errors at resolutions ns;
    NaN where fewer than two finite positive errors."""
    ns = np.asarray(ns, dtype=float)
    errs = np.asarray(errs, dtype=float)
    ok = np.isfinite(errs) & (errs > 0) & np.isfinite(ns) & (ns > 0)
    ns, errs = ns[ok], errs[ok]
    if len(ns) < 2:
        return NAN, NAN
    order = np.argsort(ns)
    ln, le = np.log(ns[order]), np.log(errs[order])
    slope = np.polyfit(ln, le, 1)[0]
    last = (le[-2] - le[-1]) / (ln[-1] - ln[-2])
    return float(-slope), float(last)
