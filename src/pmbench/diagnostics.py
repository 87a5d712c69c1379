"""Case-aware diagnostics of a run, beside its errors: what L1 alone hides.

* ``blip_p``: ``max |p_h - p*| / p*`` on the inner 60% of the plateau around
  each contact with a density jump (Euler);
* ``contact_width``: the number of the solver's particles or cells inside
  the 10-90% band of each such contact's density jump (the largest over the
  contacts): how far the contact is smeared;
* ``shock_osc_rho``: ``max |rho_h - rho|`` over the inner 60% of the
  post-shock plateau of each shock, relative to the density jump: the
  post-shock oscillation of a slowly moving shock;
* ``wall_rho`` and ``wall_rho_exact``: density at a reflective wall (the Noh
  wall-heating dip);
* ``overshoot_<f>`` and ``tv_excess_<f>``: how far the values leave the
  exact range, and the total variation above the exact one;
* ``front_x``, ``front_abs_error``, ``front_rel_error``: the wet/dry fronts
  of shallow water against the exact ones (relative to how far they moved).
"""

from __future__ import annotations

import math

import numpy as np

NAN = float("nan")


def _contact_blip(case, result, sol) -> dict:
    """``blip_p = max |p_h - p*| / p*`` over the inner 60% of the plateau
    between the waves next to each contact (the pressure of the exact
    solution is constant there); contacts without a density jump are skipped."""
    waves = sol.waves(result.t)
    worst = NAN
    xs = [w.x for w in waves]
    for i, w in enumerate(waves):
        if w.kind != "contact":
            continue
        lo = xs[i - 1] if i > 0 else case.domain.x[0]
        hi = xs[i + 1] if i + 1 < len(xs) else case.domain.x[1]
        if not hi > lo:
            continue
        margin = 0.2 * (hi - lo)
        xr = np.linspace(lo + margin, hi - margin, 2001)
        side = sol.sample(np.array([lo + margin, hi - margin]), result.t)
        pstar = float(sol.sample(np.array([w.x]), result.t)["p"][0])
        rho_l, rho_r = float(side["rho"][0]), float(side["rho"][1])
        if not pstar > 0 or abs(rho_l - rho_r) <= 1e-9 * max(rho_l, rho_r):
            continue  # no plateau pressure, or a contact of zero strength (no blip to measure)
        ph = _values_in(result, xr)["p"]
        blip = float(np.max(np.abs(ph - pstar)) / pstar)
        worst = blip if not worst >= blip else worst
    return {} if math.isnan(worst) else {"blip_p": worst}


def _values_in(result, xr):
    """The solver's values over [min xr, max xr]: its own particles/cells there
    (so a blip is not smoothed away by interpolation) plus the reconstruction."""
    rec = result.reconstruct(xr)
    x = np.asarray(result.x, dtype=float)
    sel = (x >= xr[0]) & (x <= xr[-1])
    return {k: np.concatenate([rec[k], np.asarray(result.fields[k], dtype=float)[sel]]) for k in rec}


def _wall_density(case, result, sol) -> dict:
    """Density at a reflective wall (the Noh wall-heating dip) against the exact value."""
    out = {}
    a, b = case.domain.x
    for end, xw in (("left", a), ("right", b)):
        if getattr(case.domain, end) != "reflective":
            continue
        x = np.asarray(result.x, dtype=float)
        if len(x) == 0:
            continue
        j = int(np.argmin(np.abs(x - xw)))
        out["wall_rho"] = float(np.asarray(result.fields["rho"])[j])
        out["wall_rho_exact"] = float(sol.sample(np.array([x[j]]), result.t)["rho"][0])
    return out


def _overshoot_and_tv(case, result, sol, fine) -> dict:
    """``overshoot_<f>``: how far the solver's values leave the exact range,
    relative to that range; ``tv_excess_<f>``: (TV of the solver's values -
    TV of the exact solution) / TV exact."""
    out = {}
    ex = fine[2]
    x = np.asarray(result.x, dtype=float)
    order = np.argsort(case.domain.wrap(x) if len(x) else x, kind="stable")
    for f in case.fields:
        e = ex[f]
        rng = float(e.max() - e.min())
        v = np.asarray(result.fields[f], dtype=float)[order]
        if rng > 0 and v.size:
            out[f"overshoot_{f}"] = max(0.0, float(v.max() - e.max()), float(e.min() - v.min())) / rng
        tv_exact = float(np.sum(np.abs(np.diff(e))))
        if tv_exact > 0 and v.size > 1:
            out[f"tv_excess_{f}"] = (float(np.sum(np.abs(np.diff(v)))) - tv_exact) / tv_exact
    return out


def _dry_front(case, result, sol) -> dict:
    """Shallow water: each exact wet/dry front against the solver's nearest
    front of the same side (the outermost particle or cell with h > 1e-6 max h
    next to its dry side), ``front_abs_error`` the largest distance and
    ``front_rel_error`` that distance relative to how far the exact front moved
    during the run (its largest excursion from where it started: the distance
    travelled for a dam break, the sloshing amplitude in a bowl; none for a
    shore at rest). The threshold is low because the depth vanishes
    quadratically at a Ritter front: the exact solution itself would trail by
    sqrt(9 g t^2 eps max h), 0.15% of 2 c t at eps = 1e-6 (4.7% at eps = 1e-3)."""
    if case.equations != "shallow_water":
        return {}
    fronts = sorted(w.x for w in sol.waves(result.t) if w.kind == "dry_front")
    x = np.asarray(result.x, dtype=float)
    if not fronts or len(x) == 0:
        return {}
    order = np.argsort(x)
    x, h = x[order], np.asarray(result.fields["h"], dtype=float)[order]
    wet = h > 1e-6 * h.max()
    if not wet.any():
        return {}
    starts = x[1:][wet[1:] & ~wet[:-1]].tolist() + ([float(x[0])] if wet[0] else [])  # dry on the left
    ends = x[:-1][wet[:-1] & ~wet[1:]].tolist() + ([float(x[-1])] if wet[-1] else [])  # dry on the right
    paths = []
    for s in np.linspace(0.0, result.t, 33):
        at = sorted(w.x for w in sol.waves(float(s)) if w.kind == "dry_front")
        if len(at) == len(fronts):
            paths.append(at)
    paths = np.asarray(paths) if paths else np.asarray([fronts])
    worst_abs, worst_rel, first = 0.0, NAN, None
    a, b = case.domain.x
    delta = 1e-9 * (b - a)
    for i, xe in enumerate(fronts):
        dry_left = float(sol.sample(np.array([max(a, xe - delta)]), result.t)["h"][0]) <= 0.0
        pool = starts if dry_left else ends
        if not pool:
            continue
        xh = min(pool, key=lambda v: abs(v - xe))
        first = first if first is not None else (xh, xe)
        err = abs(xh - xe)
        worst_abs = max(worst_abs, err)
        excursion = float(np.max(np.abs(paths[:, i] - paths[0, i])))
        if excursion > 1e-9 * (b - a):
            rel = err / excursion
            worst_rel = rel if not worst_rel >= rel else worst_rel
    if first is None:
        return {}
    out = {"front_x": first[0], "front_x_exact": first[1], "front_abs_error": worst_abs}
    if not math.isnan(worst_rel):
        out["front_rel_error"] = worst_rel
    return out


def diagnostics(case, result, sol, fine) -> dict:
    """Every diagnostic that applies to the case; ``fine`` is (grid, width, exact there)."""
    out = _overshoot_and_tv(case, result, sol, fine)
    out.update(_dry_front(case, result, sol))
    if case.equations == "euler":
        out.update(_contact_blip(case, result, sol))
        out.update(_contact_width(case, result, sol))
        out.update(_shock_oscillation(case, result, sol))
        out.update(_wall_density(case, result, sol))
    return out




def _plateaus(case, sol, t, kind):
    """For each wave of a kind: (wave, lo, hi) the interval between its neighbouring waves."""
    waves = sol.waves(t)
    xs = [w.x for w in waves]
    a, b = case.domain.x
    for i, w in enumerate(waves):
        if w.kind == kind:
            yield w, (xs[i - 1] if i > 0 else a), (xs[i + 1] if i + 1 < len(xs) else b)


def _sorted_particles(result):
    x = np.asarray(result.x, dtype=float)
    order = np.argsort(x, kind="stable")
    return x[order], {k: np.asarray(v, dtype=float)[order] for k, v in result.fields.items()}


def _contact_width(case, result, sol) -> dict:
    x, f = _sorted_particles(result)
    if len(x) < 2:
        return {}
    widest = NAN
    for w, lo, hi in _plateaus(case, sol, result.t, "contact"):
        side = sol.sample(np.array([0.5 * (lo + w.x), 0.5 * (w.x + hi)]), result.t)["rho"]
        jump = float(side[1] - side[0])
        if abs(jump) <= 1e-9 * max(abs(side[0]), abs(side[1])):
            continue
        sel = (x > lo) & (x < hi)
        frac = (f["rho"][sel] - side[0]) / jump
        count = float(np.sum((frac > 0.1) & (frac < 0.9)))
        widest = count if not widest >= count else widest
    return {} if math.isnan(widest) else {"contact_width": widest}


def _shock_oscillation(case, result, sol) -> dict:
    x, f = _sorted_particles(result)
    if len(x) < 2:
        return {}
    worst = NAN
    for w, lo, hi in _plateaus(case, sol, result.t, "shock"):
        near = sol.sample(np.array([0.5 * (lo + w.x), 0.5 * (w.x + hi)]), result.t)
        post_left = near["p"][0] > near["p"][1]
        a, b = (lo, w.x) if post_left else (w.x, hi)
        if not b > a:
            continue
        a, b = a + 0.2 * (b - a), b - 0.2 * (b - a)
        sel = (x >= a) & (x <= b)
        if not sel.any():
            continue
        jump = abs(float(near["rho"][0] - near["rho"][1]))
        if jump <= 0:
            continue
        exact = sol.sample(x[sel], result.t)["rho"]
        osc = float(np.max(np.abs(f["rho"][sel] - exact))) / jump
        worst = osc if not worst >= osc else worst
    return {} if math.isnan(worst) else {"shock_osc_rho": worst}
