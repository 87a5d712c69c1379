"""The Hopf-Lax (Lax-Oleinik) minimisation for piecewise-linear data and a
convex flux, as numba kernels (used by :mod:`.lax_oleinik`).

In the oriented variable v (see :mod:`.scalar_base`) the flux phi is one of

==============  =============  ============  ===============  =====================
kind            phi            phi'          (phi')^-1(q)     phi*(q)
==============  =============  ============  ===============  =====================
BURGERS         v^2/2          v             q                q^2/2
LWR             v + v^2        1 + 2v        (q - 1)/2        (q - 1)^2/4
QUARTIC         v^4/4          v^3           cbrt(q)          (3/4) abs(q)^(4/3)
==============  =============  ============  ===============  =====================

(LWR: ``w = -u``, ``phi(w) = -f(-w) = w (1 + w)``), with the Legendre transform
``phi*(q) = sup_v (q v - phi(v)) = q (phi')^-1(q) - phi((phi')^-1(q))``.

Hopf-Lax: ``V(x, t) = min_y G(y)``, ``G(y) = V0(y) + t phi*((x - y)/t)``,
``V0' = v0``, and ``v(x, t) = (phi')^-1((x - y*)/t)`` at the minimiser y*.
``dG/dy = v0(y) - (phi')^-1((x - y)/t)``, so a minimiser is a foot of a
characteristic, ``X(y) = y + t phi'(v0(y)) = x``, with
``X'(y) = 1 + t phi''(v0) v0' >= 0`` (where ``X' < 0``,
``G'' = X'/(t phi'') < 0``: a maximum), or the point y_j of an expansive jump
``v- < v+`` with x in its fan ``[y_j + t phi'(v-), y_j + t phi'(v+)]``.
The minimiser y* is nondecreasing in x; it jumps (a shock) exactly over a
*fold*: a sub-piece with ``X' < 0`` or a compressive jump ``v- > v+``.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from ..models.fluxes import BURGERS, LWR, QUARTIC

__all__ = ["char_speed", "candidates_and_folds", "hopf_lax_minimise", "folds_between"]

_PIECE = 0
_FAN = 1


@njit(cache=True)
def _cbrt(q):
    """Real cube root, one Newton correction after np.cbrt."""
    r = np.cbrt(q)
    if r != 0.0:
        r -= (r * r * r - q) / (3.0 * r * r)
    return r


@njit(cache=True)
def char_speed(kind, v):
    """phi'(v) = f'(s v)."""
    if kind == BURGERS:
        return v
    if kind == LWR:
        return 1.0 + 2.0 * v
    return v * v * v


@njit(cache=True)
def _speed_inverse(kind, q):
    """(phi')^{-1}(q)."""
    if kind == BURGERS:
        return q
    if kind == LWR:
        return 0.5 * (q - 1.0)
    return _cbrt(q)


@njit(cache=True)
def _curvature(kind, v):
    """phi''(v)."""
    if kind == BURGERS:
        return 1.0
    if kind == LWR:
        return 2.0
    return 3.0 * v * v


@njit(cache=True)
def _legendre(kind, q):
    """phi*(q) = sup_v (q v - phi(v)) = q (phi')^{-1}(q) - phi((phi')^{-1}(q))."""
    if kind == BURGERS:
        return 0.5 * q * q
    if kind == LWR:
        return 0.25 * (q - 1.0) * (q - 1.0)
    aq = abs(q)
    return 0.75 * aq * _cbrt(aq)




@njit(cache=True)
def _foot(kind, t, x, ylo, yhi, yref, vref, slope, Xlo, Xhi):
    """The y in [ylo, yhi] with X(y) = y + t phi'(vref + slope (y - yref)) = x, X
    increasing there; clamped to the ends when x is outside [Xlo, Xhi].
    Closed form where X is linear (burgers, lwr, constant pieces), else
    safeguarded Newton (quartic)."""
    if x <= Xlo:
        return ylo
    if x >= Xhi:
        return yhi
    if slope == 0.0:
        y = x - t * char_speed(kind, vref)
    elif kind == BURGERS:
        y = yref + (x - yref - t * vref) / (1.0 + t * slope)
    elif kind == LWR:
        y = yref + (x - yref - t * (1.0 + 2.0 * vref)) / (1.0 + 2.0 * t * slope)
    else:
        a, b = ylo, yhi
        y = ylo + (x - Xlo) / (Xhi - Xlo) * (yhi - ylo)
        for _ in range(200):
            v = vref + slope * (y - yref)
            F = y + t * v * v * v - x
            if F == 0.0:
                break
            if F > 0.0:
                b = y
            else:
                a = y
            dF = 1.0 + 3.0 * t * slope * v * v
            yn = y - F / dF if dF > 0.0 else 0.5 * (a + b)
            if not (a < yn < b):
                yn = 0.5 * (a + b)
            if abs(yn - y) <= 2.3e-16 * max(abs(y), abs(yn)) or yn == a or yn == b:
                y = yn
                break
            y = yn
    return min(max(y, ylo), yhi)


@njit(cache=True)
def candidates_and_folds(kind, t, is_jump, ylo, yhi, yref, vref, slope, Vref, vminus, vplus, order):
    """Split the sources (linear pieces and jumps of v0) at time t into
    candidates -- sub-pieces where X is increasing, and fans of expansive jumps,
    with the x-range [Xlo, Xhi] their characteristics cover -- and folds --
    sub-pieces where X decreases (X' = 1 + t phi''(v) slope < 0) and
    compressive jumps: characteristics from a fold have crossed, so a fold lies
    inside every shock's gap of minimisers.

    Returns (candidate arrays..., fold_order, fold_ylo, fold_yhi); folds sorted
    by (order, y)."""
    n = ylo.size
    c_type = np.empty(n, np.int64)
    c_ylo = np.empty(n)
    c_yhi = np.empty(n)
    c_yref = np.empty(n)
    c_vref = np.empty(n)
    c_slope = np.empty(n)
    c_Vref = np.empty(n)
    c_vlo = np.empty(n)
    c_vhi = np.empty(n)
    c_Xlo = np.empty(n)
    c_Xhi = np.empty(n)
    c_order = np.empty(n, np.int64)
    f_order = np.empty(2 * n, np.int64)
    f_ylo = np.empty(2 * n)
    f_yhi = np.empty(2 * n)
    nc = 0
    nf = 0
    for k in range(n):
        if is_jump[k]:
            vm, vp = vminus[k], vplus[k]
            if vm < vp:
                c_type[nc] = _FAN
                c_ylo[nc] = ylo[k]
                c_yhi[nc] = ylo[k]
                c_yref[nc] = ylo[k]
                c_vref[nc] = vm
                c_slope[nc] = 0.0
                c_Vref[nc] = Vref[k]
                c_vlo[nc] = vm
                c_vhi[nc] = vp
                c_Xlo[nc] = ylo[k] + t * char_speed(kind, vm)
                c_Xhi[nc] = ylo[k] + t * char_speed(kind, vp)
                c_order[nc] = order[k]
                nc += 1
            elif vm > vp:
                f_order[nf] = order[k]
                f_ylo[nf] = ylo[k]
                f_yhi[nf] = ylo[k]
                nf += 1
            continue
        sl = slope[k]
        a, b = ylo[k], yhi[k]
        y2 = b
        if kind == QUARTIC and sl < 0.0:
            c = math.sqrt(-1.0 / (3.0 * t * sl))
            y1 = yref[k] + (c - vref[k]) / sl  # v = c: X' = 0, v > c before
            y2 = yref[k] + (-c - vref[k]) / sl  # v = -c: X' = 0, v < -c after
            if y1 > a:
                f_order[nf] = order[k]
                f_ylo[nf] = a
                f_yhi[nf] = min(y1, b)
                nf += 1
            lo_inc, hi_inc = max(a, y1), min(b, y2)
            tail_fold = y2 < b
            increasing = hi_inc > lo_inc
        else:
            c1 = 2.0 if kind == LWR else (1.0 if kind == BURGERS else 0.0)
            increasing = kind == QUARTIC or 1.0 + t * c1 * sl > 0.0
            lo_inc, hi_inc = a, b
            tail_fold = False
            if not increasing:
                f_order[nf] = order[k]
                f_ylo[nf] = a
                f_yhi[nf] = b
                nf += 1
        if increasing:
            c_type[nc] = _PIECE
            c_ylo[nc] = lo_inc
            c_yhi[nc] = hi_inc
            c_yref[nc] = yref[k]
            c_vref[nc] = vref[k]
            c_slope[nc] = sl
            c_Vref[nc] = Vref[k]
            if np.isinf(lo_inc):
                c_Xlo[nc] = -np.inf
            else:
                v_lo = vref[k] if sl == 0.0 else vref[k] + sl * (lo_inc - yref[k])
                c_Xlo[nc] = lo_inc + t * char_speed(kind, v_lo)
            if np.isinf(hi_inc):
                c_Xhi[nc] = np.inf
            else:
                v_hi = vref[k] if sl == 0.0 else vref[k] + sl * (hi_inc - yref[k])
                c_Xhi[nc] = hi_inc + t * char_speed(kind, v_hi)
            if c_Xhi[nc] < c_Xlo[nc]:  # X' ~ 0: round-off
                c_Xhi[nc] = c_Xlo[nc]
            c_vlo[nc] = 0.0
            c_vhi[nc] = 0.0
            c_order[nc] = order[k]
            nc += 1
        if tail_fold:
            f_order[nf] = order[k]
            f_ylo[nf] = max(a, y2)
            f_yhi[nf] = b
            nf += 1
    return (c_type[:nc], c_ylo[:nc], c_yhi[:nc], c_yref[:nc], c_vref[:nc], c_slope[:nc], c_Vref[:nc],
            c_vlo[:nc], c_vhi[:nc], c_Xlo[:nc], c_Xhi[:nc], c_order[:nc],
            f_order[:nf], f_ylo[:nf], f_yhi[:nf])


@njit(cache=True)
def _lower_bound(xs, value):
    """First index i with xs[i] >= value (xs sorted)."""
    lo, hi = 0, xs.size
    while lo < hi:
        mid = (lo + hi) // 2
        if xs[mid] < value:
            lo = mid + 1
        else:
            hi = mid
    return lo


@njit(cache=True)
def _upper_bound(xs, value):
    """First index i with xs[i] > value (xs sorted)."""
    lo, hi = 0, xs.size
    while lo < hi:
        mid = (lo + hi) // 2
        if xs[mid] <= value:
            lo = mid + 1
        else:
            hi = mid
    return lo


@njit(cache=True)
def hopf_lax_minimise(kind, t, xs, c_type, c_ylo, c_yhi, c_yref, c_vref, c_slope, c_Vref,
                       c_vlo, c_vhi, c_Xlo, c_Xhi, c_order):
    """For sorted xs: min over the candidates of G(y) = V0(y) + t phi*((x - y)/t),
    with v, the minimiser y and its source order.

    Each candidate visits only the x in its range [Xlo, Xhi] (two binary
    searches), so the cost is O(candidates log n + n * overlap). The ranges are
    widened by a few ulps so that no x falls between two of them by round-off;
    a foot clamped to a candidate's end is still a value of G, never below the
    minimum."""
    n = xs.size
    best_G = np.full(n, np.inf)
    best_v = np.zeros(n)
    best_y = np.zeros(n)
    best_o = np.full(n, -1, np.int64)
    for c in range(c_type.size):
        xlo, xhi = c_Xlo[c], c_Xhi[c]
        if np.isfinite(xlo):
            xlo -= 1e-13 * (1.0 + abs(xlo))
        if np.isfinite(xhi):
            xhi += 1e-13 * (1.0 + abs(xhi))
        i0 = _lower_bound(xs, xlo)
        i1 = _upper_bound(xs, xhi)
        for i in range(i0, i1):
            x = xs[i]
            if c_type[c] == _FAN:
                y = c_ylo[c]
                q = (x - y) / t
                v = min(max(_speed_inverse(kind, q), c_vlo[c]), c_vhi[c])
                G = c_Vref[c] + t * _legendre(kind, q)
            else:
                sl = c_slope[c]
                y = _foot(kind, t, x, c_ylo[c], c_yhi[c], c_yref[c], c_vref[c], sl, c_Xlo[c], c_Xhi[c])
                dy = y - c_yref[c]
                q = (x - y) / t
                v = c_vref[c] + sl * dy if sl != 0.0 else c_vref[c]
                if sl != 0.0 and abs(t * _curvature(kind, v) * sl) > 1.0:
                    # steep data: v = v0(y) would amplify the round-off of y by |slope|, while
                    # v = (phi')^{-1}((x - y)/t) amplifies it by 1/(t phi''): take the smaller
                    va = c_vref[c] + sl * (c_ylo[c] - c_yref[c])
                    vb = c_vref[c] + sl * (c_yhi[c] - c_yref[c])
                    v = min(max(_speed_inverse(kind, q), min(va, vb)), max(va, vb))
                G = c_Vref[c] + dy * (c_vref[c] + 0.5 * sl * dy) + t * _legendre(kind, q)
            if G < best_G[i]:
                best_G[i] = G
                best_v[i] = v
                best_y[i] = y
                best_o[i] = c_order[c]
    return best_G, best_v, best_y, best_o


@njit(cache=True)
def _key_less(o1, y1, o2, y2):
    """(o1, y1) < (o2, y2) lexicographically."""
    return o1 < o2 or (o1 == o2 and y1 < y2)


@njit(cache=True)
def _fold_between(oa, ya, ob, yb, f_order, f_ylo, f_yhi):
    """Whether a fold lies between the minimiser keys (oa, ya) < (ob, yb): the
    first fold whose upper key exceeds (oa, ya) has its lower key below (ob, yb).
    Minimisers never lie inside a fold, so this holds iff the characteristics
    between the two minimisers have crossed, i.e. iff a shock lies between the
    two x (y* is nondecreasing in x)."""
    lo, hi = 0, f_order.size
    while lo < hi:
        mid = (lo + hi) // 2
        if _key_less(oa, ya, f_order[mid], f_yhi[mid]):
            hi = mid
        else:
            lo = mid + 1
    return lo < f_order.size and _key_less(f_order[lo], f_ylo[lo], ob, yb)


@njit(cache=True)
def folds_between(oa, ya, ob, yb, f_order, f_ylo, f_yhi):
    out = np.zeros(oa.size, np.bool_)
    for i in range(oa.size):
        out[i] = _fold_between(oa[i], ya[i], ob[i], yb[i], f_order, f_ylo, f_yhi)
    return out
