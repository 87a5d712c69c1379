"""What the method needs of the flux, built only from ``f``, ``f'``, ``f''``
(:mod:`pmbench.models.fluxes`), so that a new flux needs no change here.

Between two particles (x1, u1), (x2, u2) the interpolant is the similarity
profile of Farjoun & Seibold (2009), eq. (19/20): f'(u) is linear in x,

    x(v) = x1 + (f'(v) - f'(u1)) / (f'(u2) - f'(u1)) (x2 - x1),

which requires f' monotone between u1 and u2 (no inflection value strictly
between them). Its area is ``(x2 - x1) a(u1, u2)`` with (14)

    a(u1, u2) = [f'(u) u - f(u)] / [f'(u)] = int v f''(v) dv / int f''(v) dv,

the mean of v over [u1, u2] weighted by f''. The quotient of differences loses
digits as u1 -> u2; there the weighted mean is evaluated by 6-point
Gauss-Legendre quadrature (exact for quadratic and quartic fluxes, error
~|u2 - u1|^12 otherwise), which tends to (u1 + u2)/2 smoothly.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from pmbench.models.fluxes import BURGERS, LWR, QUARTIC, d2f, df, f

# 6-point Gauss-Legendre nodes and weights on [-1, 1]
_GL_X = np.array([-0.9324695142031521, -0.6612093864662645, -0.2386191860831969,
                  0.2386191860831969, 0.6612093864662645, 0.9324695142031521])
_GL_W = np.array([0.1713244923791704, 0.3607615730481386, 0.4679139345726910,
                  0.4679139345726910, 0.3607615730481386, 0.1713244923791704])

# below this |u2 - u1| (relative to 1 + |u1| + |u2|) the weighted mean is used
QUADRATURE_BELOW = 0.05


@njit(cache=True)
def g_of(kind, fa, u):
    """g(u) = u f'(u) - f(u): the area of an interpolant changes at the rate [g] (Sec. 3)."""
    return u * df(kind, fa, u) - f(kind, fa, u)


@njit(cache=True)
def area_coef(kind, fa, u1, u2):
    """a(u1, u2) of eq. (14): the area of the interpolant per unit length."""
    d = u2 - u1
    if abs(d) > QUADRATURE_BELOW * (1.0 + abs(u1) + abs(u2)):
        ds = df(kind, fa, u2) - df(kind, fa, u1)
        if ds != 0.0:
            return (g_of(kind, fa, u2) - g_of(kind, fa, u1)) / ds
    if d == 0.0:
        return u1
    m = 0.5 * (u1 + u2)
    h = 0.5 * d
    num = 0.0
    den = 0.0
    for k in range(6):
        v = m + h * _GL_X[k]
        c = _GL_W[k] * d2f(kind, fa, v)
        num += c * v
        den += c
    if den == 0.0:
        return m
    r = num / den
    lo = min(u1, u2)
    hi = max(u1, u2)
    return min(max(r, lo), hi)


@njit(cache=True)
def inv_df(kind, fa, s, u1, u2):
    """The u between u1 and u2 with f'(u) = s (f' monotone there; clamped to the
    interval). Closed forms for Burgers, LWR and the quartic flux; otherwise
    Newton's method safeguarded by bisection, to round-off."""
    lo = min(u1, u2)
    hi = max(u1, u2)
    if lo == hi:
        return lo
    if kind == BURGERS:
        return min(max(s, lo), hi)
    if kind == LWR:
        return min(max(0.5 * (1.0 - s), lo), hi)
    if kind == QUARTIC:
        r = np.cbrt(s)
        return min(max(r, lo), hi)
    slo = df(kind, fa, lo) - s
    shi = df(kind, fa, hi) - s
    if slo == 0.0:
        return lo
    if shi == 0.0:
        return hi
    if (slo > 0.0) == (shi > 0.0):
        return lo if abs(slo) < abs(shi) else hi
    increasing = shi > 0.0
    u = lo + (hi - lo) * (-slo) / (shi - slo)
    for _ in range(100):
        r = df(kind, fa, u) - s
        if r == 0.0:
            return u
        if (r > 0.0) == increasing:
            hi = u
        else:
            lo = u
        dr = d2f(kind, fa, u)
        un = u - r / dr if dr != 0.0 else 0.5 * (lo + hi)
        if not (lo < un < hi):
            un = 0.5 * (lo + hi)
        if abs(un - u) <= 2e-16 * max(1.0, abs(u)) or hi - lo <= 4e-16 * max(1.0, abs(u)):
            return un
        u = un
    return u


@njit(cache=True)
def interp_value(kind, fa, x, xa, ua, sa, xb, ub, sb):
    """The similarity interpolant (19/20) between (xa, ua) and (xb, ub) at x:
    f'(u) linear in x, inverted on [ua, ub]."""
    if ua == ub or xb <= xa:
        return ua if x < 0.5 * (xa + xb) or ua == ub else ub
    w = (x - xa) / (xb - xa)
    if w <= 0.0:
        return ua
    if w >= 1.0:
        return ub
    s = sa + w * (sb - sa)
    return inv_df(kind, fa, s, ua, ub)


@njit(cache=True)
def partial_area(kind, fa, x, xa, ua, sa, xb, ub, sb):
    """int_{xa}^{x} of the interpolant between (xa, ua) and (xb, ub), x in [xa, xb]:
    the piece [xa, x] is itself the similarity profile from ua to u(x), so its
    area is (x - xa) a(ua, u(x))."""
    if x <= xa:
        return 0.0
    if x >= xb:
        return (xb - xa) * area_coef(kind, fa, ua, ub)
    v = interp_value(kind, fa, x, xa, ua, sa, xb, ub, sb)
    return (x - xa) * area_coef(kind, fa, ua, v)


@njit(cache=True)
def partial_between(kind, fa, x, xa, ua, sa, xb, ub, sb):
    """int_{xa}^{x} of the interpolant, signed, for any x: outside [xa, xb] the
    interpolant continues as the constant end states ua (left) and ub (right)."""
    if x <= xa:
        return (x - xa) * ua
    if x >= xb:
        return (xb - xa) * area_coef(kind, fa, ua, ub) + (x - xb) * ub
    return partial_area(kind, fa, x, xa, ua, sa, xb, ub, sb)


@njit(cache=True)
def compatible(u1, u2, inflections):
    """True when no inflection value lies strictly between u1 and u2 (f' monotone)."""
    lo = min(u1, u2)
    hi = max(u1, u2)
    for i in range(inflections.shape[0]):
        c = inflections[i]
        if lo < c < hi:
            return False
    return True


@njit(cache=True)
def entropy_coef(kind, fa, u1, u2):
    """The mean of the entropy eta(u) = u^2/2 over the interpolant per unit length:
    int eta(v) f''(v) dv / int f''(v) dv (6-point Gauss; exact for polynomial
    fluxes of degree <= 9). Used to check that a merge does not create entropy."""
    if u1 == u2:
        return 0.5 * u1 * u1
    m = 0.5 * (u1 + u2)
    h = 0.5 * (u2 - u1)
    num = 0.0
    den = 0.0
    for k in range(6):
        v = m + h * _GL_X[k]
        c = _GL_W[k] * d2f(kind, fa, v)
        num += c * 0.5 * v * v
        den += c
    if den == 0.0:
        return 0.5 * m * m
    return num / den
