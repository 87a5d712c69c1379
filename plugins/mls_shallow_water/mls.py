"""Moving least squares: derivatives of particle data by a local weighted quadratic fit.

(The solver's steps use this general fit with ``fit = "radius"``; by default
they use its three-point case in closed form, :mod:`.slopes`.)

At a particle ``x0`` with support radius ``R`` the fit is

    q(xi) = C + B xi + A xi^2,   xi = (x - x0) / R   (centred, scaled coordinates),

minimising ``sum_j w(xi_j) (q(xi_j) - (f_j - f_0))^2`` over the neighbours with
``|xi_j| < 1``; then ``f_x(x0) = B / R`` and ``f_xx(x0) = 2 A / R^2``. Fitting the
centred values ``f_j - f_0`` in ``xi`` in [-1, 1] keeps every entry of the normal
matrix ``M = sum_j w_j (1, xi_j, xi_j^2)^T (1, xi_j, xi_j^2)`` of order one, so
``M`` is solved by a Cholesky factorisation without loss of accuracy. When fewer
than three neighbours carry weight, or the last Cholesky pivot is below
``PIVOT_TOL`` times its diagonal entry (the points do not determine a parabola),
the fit falls back to the weighted linear fit ``q = C + B xi``; with a single
point it returns a zero slope. The fit reproduces quadratics exactly (up to
round-off) on any point set, so the derivative is second-order accurate.

Weights of ``|xi| < 1`` (zero outside): ``UNIFORM`` w = 1, ``GAUSSIAN``
``w = exp(-alpha xi^2)``, ``WENDLAND`` (C2) ``w = (1 - |xi|)^4 (4 |xi| + 1)``.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

UNIFORM, GAUSSIAN, WENDLAND = 0, 1, 2
WEIGHTS = {"uniform": UNIFORM, "gaussian": GAUSSIAN, "wendland": WENDLAND}
PIVOT_TOL = 1e-6


@njit(cache=True)
def weight(xi, kind, alpha):
    """w(xi) for |xi| < 1, else 0."""
    a = abs(xi)
    if a >= 1.0:
        return 0.0
    if kind == UNIFORM:
        return 1.0
    if kind == GAUSSIAN:
        return math.exp(-alpha * a * a)
    t = 1.0 - a
    return t * t * t * t * (4.0 * a + 1.0)


@njit(cache=True)
def solve_slope(s0, s1, s2, s3, s4, r0, r1, r2, count):
    """``(B, linear)``: the slope coefficient of the weighted fit with moments
    ``s_k = sum w xi^k`` and ``r_k = sum w xi^k df`` (quadratic by Cholesky, else
    the linear fit, else 0)."""
    if count < 2 or not s0 > 0.0:
        return 0.0, 1
    l11 = math.sqrt(s0)
    l21 = s1 / l11
    l31 = s2 / l11
    d22 = s2 - l21 * l21
    if not d22 > PIVOT_TOL * s2:
        return 0.0, 1
    l22 = math.sqrt(d22)
    y0 = r0 / l11
    y1 = (r1 - l21 * y0) / l22
    if count >= 3:
        l32 = (s3 - l31 * l21) / l22
        d33 = s4 - l31 * l31 - l32 * l32
        if d33 > PIVOT_TOL * s4:
            l33 = math.sqrt(d33)
            y2 = (r2 - l31 * y0 - l32 * y1) / l33
            return (y1 - l32 * (y2 / l33)) / l22, 0
    return y1 / l22, 1


@njit(cache=True)
def fit_slopes(x, f, g, i, lo, hi, R, kind, alpha):
    """Slopes ``(f_x, g_x)`` at ``x[i]`` of the weighted quadratic fits of f and g
    over the points ``lo..hi`` (inclusive), and 1 if a linear fallback was used.
    Points with ``f <= 0`` (dry front nodes: f is the depth) enter the fit of f
    (they carry h = 0) but not that of g (their velocity is not data)."""
    x0 = x[i]
    s0 = s1 = s2 = s3 = s4 = 0.0
    d0 = d1 = d2 = d3 = d4 = 0.0
    f0 = f1 = f2 = 0.0
    g0 = g1 = g2 = 0.0
    count = 0
    dry = 0
    for j in range(lo, hi + 1):
        xi = (x[j] - x0) / R
        w = weight(xi, kind, alpha)
        if w <= 0.0:
            continue
        count += 1
        p1 = w * xi
        p2 = p1 * xi
        p3 = p2 * xi
        p4 = p3 * xi
        s0 += w
        s1 += p1
        s2 += p2
        s3 += p3
        s4 += p4
        df = f[j] - f[i]
        f0 += w * df
        f1 += p1 * df
        f2 += p2 * df
        if f[j] <= 0.0 and j != i:
            dry += 1
            d0 += w
            d1 += p1
            d2 += p2
            d3 += p3
            d4 += p4
            continue
        dg = g[j] - g[i]
        g0 += w * dg
        g1 += p1 * dg
        g2 += p2 * dg
    bf, lf = solve_slope(s0, s1, s2, s3, s4, f0, f1, f2, count)
    if dry == 0:
        bg, lg = solve_slope(s0, s1, s2, s3, s4, g0, g1, g2, count)
    else:
        bg, lg = solve_slope(s0 - d0, s1 - d1, s2 - d2, s3 - d3, s4 - d4, g0, g1, g2, count - dry)
    return bf / R, bg / R, max(lf, lg)


@njit(cache=True)
def support(x, i, radius):
    """Support radius ``R = radius * max(gap to the left, gap to the right)`` at
    particle i and the index range ``lo..hi`` of the points with ``|x_j - x_i| <= R``."""
    n = x.shape[0]
    gap = 0.0
    if i > 0:
        gap = x[i] - x[i - 1]
    if i + 1 < n and x[i + 1] - x[i] > gap:
        gap = x[i + 1] - x[i]
    # an end point sees one side only: its spacing is at least 2/3 of the
    # distance to its second neighbour, so that radius >= 1.5 reaches the two
    # points a one-sided parabola needs
    if i == 0 and n > 2 and (x[2] - x[0]) / 1.5 > gap:
        gap = (x[2] - x[0]) / 1.5
    if i == n - 1 and n > 2 and (x[n - 1] - x[n - 3]) / 1.5 > gap:
        gap = (x[n - 1] - x[n - 3]) / 1.5
    R = radius * gap
    lo = i
    while lo > 0 and x[i] - x[lo - 1] <= R:
        lo -= 1
    hi = i
    while hi + 1 < n and x[hi + 1] - x[i] <= R:
        hi += 1
    return R, lo, hi


@njit(cache=True)
def gradients(x, f, g, first, last, radius, kind, alpha, fx, gx):
    """``fx[k], gx[k]`` = MLS slopes of f and g at the particles ``first + k``,
    ``k < last - first``, using every point of x (ghosts included) as neighbour;
    returns the number of linear fallbacks."""
    fallbacks = 0
    for i in range(first, last):
        R, lo, hi = support(x, i, radius)
        if R <= 0.0:
            fx[i - first] = 0.0
            gx[i - first] = 0.0
            fallbacks += 1
            continue
        a, b, lin = fit_slopes(x, f, g, i, lo, hi, R, kind, alpha)
        fx[i - first] = a
        gx[i - first] = b
        fallbacks += lin
    return fallbacks


def mls_derivative(x, f, radius=2.5, weight="gaussian", alpha=4.0):
    """The MLS derivative of samples f at the sorted points x (a convenience for
    tests and users: every point is a particle, no ghosts)."""
    x = np.ascontiguousarray(x, dtype=np.float64)
    f = np.ascontiguousarray(f, dtype=np.float64)
    fx = np.empty_like(x)
    gx = np.empty_like(x)
    fallbacks = gradients(x, f, f, 0, len(x), float(radius), WEIGHTS[weight], float(alpha), fx, gx)
    return fx, int(fallbacks)
