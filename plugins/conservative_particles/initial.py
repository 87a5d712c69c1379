"""Initial particles of a scalar case.

* A uniform grid of n particles (spacing h = L/n periodic, L/(n-1) open).
* Every breakpoint of piecewise data is a particle; a jump (a breakpoint
  given twice, or a Riemann problem) is two particles at one x carrying the
  left and the right value: u_L < u_R (convex flux) opens a rarefaction fan
  that insertion resolves, u_L > u_R collides at once (a shock from the start).
* Inflection particles (Sec. 6): wherever the data cross an inflection value
  u* of the flux (inside a piece: at the root of u0(x) = u*, by bisection;
  at a jump: at the jump), so that no pair of neighbours straddles u*.
* A jump across an inflection value is resolved on both sides with
  ``JUMP_REFINEMENT``-fold finer spacing (the data's own values): its first
  special merge (at t = 0) widens to the neighbouring particles, which shifts
  the fan's centre by a fraction of their distance -- an error the fan keeps;
  with k-fold finer spacing there it is k times smaller (Buckley-Leverett 1 | 0
  at n = 100: L1 1.0e-2 without, 4.2e-3 with k = 8).
"""

from __future__ import annotations

import numpy as np

from .layout import CHAR, INFL

JUMP_REFINEMENT = 8


def _knots(case):
    """(points, values) of the data's breakpoints inside the domain, jumps doubled."""
    init = case.initial
    a, b = case.domain.x
    if init.kind == "riemann":
        pts = np.array([init.x0, init.x0])
        vals = np.array([init.left["u"], init.right["u"]])
    elif init.kind == "piecewise_linear":
        pts = np.asarray(init.points, dtype=float)
        vals = np.asarray(init.values["u"], dtype=float)
    else:
        return np.empty(0), np.empty(0)
    keep = (pts >= a) & (pts <= b)
    pts, vals = pts[keep], vals[keep]
    # a repeated point with equal values is no jump: keep one
    out_p, out_v = [], []
    for p, v in zip(pts, vals):
        if out_p and out_p[-1] == p and out_v[-1] == v:
            continue
        out_p.append(float(p))
        out_v.append(float(v))
    return np.array(out_p), np.array(out_v)


def initial_particles(case, n: int, inflections: np.ndarray):
    """(x, u, kinds, h): sorted positions, values and kinds at t = 0."""
    a, b = case.domain.x
    L = b - a
    periodic = case.domain.periodic
    n = int(max(n, 2))
    if periodic:
        h = L / n
        grid = a + h * np.arange(n)
    else:
        h = L / (n - 1)
        grid = a + h * np.arange(n)
    kp, kv = _knots(case)
    if len(kp):
        near = np.min(np.abs(grid[:, None] - kp[None, :]), axis=1) <= 1e-9 * h
        grid = grid[~near]
    gv = case.initial.evaluate(grid, case.domain)["u"] if len(grid) else np.empty(0)
    x = np.concatenate([grid, kp])
    u = np.concatenate([gv, kv])
    rank = np.concatenate([np.zeros(len(grid)), 1.0 + np.arange(len(kp))])
    order = np.lexsort((rank, x))
    x, u = x[order], u[order]
    if periodic and case.initial.kind != "expression":
        # a jump across the wrap point: the left value as a particle at b (= a)
        ub = float(case.initial.evaluate(np.array([b]))["u"][0])
        if ub != u[0] and x[0] == a:
            x = np.append(x, b)
            u = np.append(u, ub)
    if len(inflections):
        x, u = _refine_straddling_jumps(case, x, u, h, inflections)
    kinds = np.full(len(x), CHAR, dtype=np.int64)
    if len(inflections):
        x, u, kinds = _add_inflection_particles(case, x, u, kinds, inflections)
    return x, u, kinds, h


def _refine_straddling_jumps(case, x, u, h, inflections):
    """Particles at x0 +- m h/k (m < k) beside every jump whose two values lie on
    different sides of an inflection value (values from the data)."""
    a, b = case.domain.x
    k = JUMP_REFINEMENT
    jumps = np.nonzero(np.diff(x) == 0)[0]
    add = []
    for j in jumps:
        lo, hi = min(u[j], u[j + 1]), max(u[j], u[j + 1])
        if not any(lo < c < hi for c in inflections):
            continue
        x0 = x[j]
        for m in range(1, k):
            for p in (x0 - m * h / k, x0 + m * h / k):
                if a <= p <= b:
                    add.append(p)
    if not add:
        return x, u
    add = np.array(add)
    ua = case.initial.evaluate(add, case.domain)["u"]
    key = np.concatenate([np.arange(len(x), dtype=float), np.full(len(add), -1.0)])
    xx = np.concatenate([x, add])
    uu = np.concatenate([u, ua])
    order = np.lexsort((key, xx))
    return xx[order], uu[order]


def _add_inflection_particles(case, x, u, kinds, inflections):
    """An inflection particle between every pair of neighbours whose values
    straddle an inflection value c: at the jump, or at the root of u0 = c."""
    new_x, new_u, new_key = [], [], []
    for c in inflections:
        idx = np.nonzero((u[:-1] - c) * (u[1:] - c) < 0)[0]
        if len(idx) == 0:
            continue
        lo = x[idx].copy()
        hi = x[idx + 1].copy()
        inside = hi > lo
        if np.any(inside):
            l, r = lo[inside], hi[inside]
            sl = np.sign(u[idx][inside] - c)
            for _ in range(80):
                m = 0.5 * (l + r)
                left = np.sign(case.initial.evaluate(m)["u"] - c) == sl
                l = np.where(left, m, l)
                r = np.where(left, r, m)
            lo[inside] = 0.5 * (l + r)
        new_x.append(lo)
        new_u.append(np.full(len(idx), float(c)))
        new_key.append(idx + 0.5)
    if not new_x:
        return x, u, kinds
    key = np.concatenate([np.arange(len(x), dtype=float)] + new_key)
    x = np.concatenate([x] + new_x)
    u = np.concatenate([u] + new_u)
    kinds = np.concatenate([kinds] + [np.full(len(v), INFL, dtype=np.int64) for v in new_x])
    order = np.lexsort((key, x))
    return x[order], u[order], kinds[order]
