"""Wet/dry fronts: where the water of the last wet particle ends.

A front node is a massless marker (``h = 0``, ``m = 0``) next to the last wet
particle N of a wet run; it is not integrated but placed, at every stage,
from the two last wet particles. Near a dry front the celerity ``c = sqrt(g h)``
is linear in x (the Ritter fan: ``c = (2 c_L - x/t)/3``, so h vanishes
quadratically), so the front is where the line through ``(x_{N-1}, c_{N-1})``
and ``(x_N, c_N)`` reaches zero, at the distance

    s_f = d c_N / (c_{N-1} - c_N)           (d = |x_N - x_{N-1}|)

beyond N, capped by the mass N can hold: about half of ``m_N`` lies beyond N,
and under the linear profile ``h_N (1 - s/s_f)`` that is ``h_N s_f / 2``, so
``s_f <= m_N / h_N`` (the cap also places the front of a level dam at t = 0,
where the line never reaches zero); it is floored at a quarter of ``m_N/h_N``.
(Placing the front where N's cell holds exactly ``m_N`` under a parabola
through the last particles proved unstable: as the front particle thins,
its front moves out and the particle runs ahead of the exact front.) The fits of the wet
particles see ``h = 0`` at the node: that is the free-surface condition. Its
velocity, the linear extrapolation of ``u_{N-1}``, ``u_N`` (u is linear in the
fan), is reported only: the node exerts and feels no force.

Mass form (``depth = "mass"``, :func:`place_fronts_mass`). There the depth of
N is ``m_N / V_N`` with its cell ``V_N = d/2 + s_f`` reaching the node, so the
node and the depth are found together: ``s_f`` solves
``s = d c(s) / (c_{N-1} - c(s))`` with ``c(s) = sqrt(m_N / (d/2 + s))`` (the same
celerity line, now with the depth the cell implies; the right side falls
with s, so bisection finds the root), kept in ``[d/4, 4 d]``; where the line
does not fall (a level dam at t = 0) the cell is the symmetric one, s = d/2,
i.e. the node is at the initial edge of the water. With a cell that reaches
the node, the pair pressure of N's inner interface is the whole force on
the water of N's cell (zero pressure at the node), as it is for every other
particle. (Keeping the mirrored cell ``V_N = d`` instead makes N's depth
too large at a thin tip, and the tip runs ahead of the exact front by 3-4%
of its travel at n = 1600-3200, growing with n.)
"""

from __future__ import annotations

import math

from numba import njit

from .bottom import bottom_at

MASS_CAP = 1.0
FLOOR = 0.25


@njit(cache=True)
def front_distance(d, h_in, h_n, m_n):
    """Distance ``s_f`` from the last wet particle to the front (see the module docstring)."""
    if not (h_n > 0.0 and m_n > 0.0):
        return 0.0
    length = m_n / h_n
    sf = MASS_CAP * length
    c_in = math.sqrt(max(h_in, 0.0))
    c_n = math.sqrt(h_n)
    if d > 0.0 and c_in > c_n:
        sf = min(sf, d * c_n / (c_in - c_n))
    return max(sf, FLOOR * length)


@njit(cache=True)
def place_fronts(x, h, u, m):
    """Set the position and velocity of every front node (h = 0) in place from its
    wet neighbours; a node with no wet neighbour is left where it is."""
    n = x.shape[0]
    for j in range(n):
        if h[j] > 0.0:
            continue
        if j >= 1 and h[j - 1] > 0.0:  # water on the left, dry to the right
            k, side = j - 1, 1.0
        elif j + 1 < n and h[j + 1] > 0.0:
            k, side = j + 1, -1.0
        else:
            continue
        inner = k - int(side)
        if 0 <= inner < n and h[inner] > 0.0:
            d = abs(x[k] - x[inner])
            sf = front_distance(d, h[inner], h[k], m[k])
            x[j] = x[k] + side * sf
            u[j] = u[k] + (u[k] - u[inner]) * sf / d
        else:
            x[j] = x[k] + side * front_distance(0.0, 0.0, h[k], m[k])
            u[j] = u[k]


@njit(cache=True)
def _profile_integral(a, b, sf):
    """``int_a^b (1 - s/sf)^2 ds`` (the quadratic front profile per unit h_N)."""
    return sf / 3.0 * ((1.0 - a / sf) ** 3 - (1.0 - b / sf) ** 3)


@njit(cache=True)
def split_at_front(d, h_in, h_n, m_n, u_in, u_n):
    """Split the last wet particle into two on the front profile.

    Its cell ``[-d/2, s_f]`` (s = 0 at the particle, towards the dry side) is cut
    in the middle e; the children sit at the centres of the halves with the
    depths of the profile ``h_N (1 - s/s_f)^2``, masses ``m_N`` shared in
    proportion to the profile's integrals over the halves, and velocities on
    the line through the two last particles. Returns ``(ok, s_l, h_l, m_l,
    u_l, s_r, h_r, m_r, u_r)``."""
    sf = front_distance(d, h_in, h_n, m_n)
    if not (d > 0.0 and sf > 0.0):
        return False, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0
    lo = -0.5 * d
    e = 0.5 * (lo + sf)
    sl = 0.5 * (lo + e)
    sr = 0.5 * (e + sf)
    wl = _profile_integral(lo, e, sf)
    wr = _profile_integral(e, sf, sf)
    ml = m_n * wl / (wl + wr)
    mr = m_n - ml
    hl = h_n * (1.0 - sl / sf) ** 2
    hr = h_n * (1.0 - sr / sf) ** 2
    slope = (u_n - u_in) / d
    ul = u_n + slope * sl
    ur = u_n + slope * sr
    ok = ml > 0.0 and mr > 0.0 and hl > 0.0 and hr > 0.0
    return ok, sl, hl, ml, ul, sr, hr, mr, ur


@njit(cache=True)
def _mass_front_distance(d, h_in, m_n):
    """Mass form: the front distance s of the last wet particle whose cell
    ``[-d/2, s]`` holds ``m_n``, so that its depth is ``m_n / (d/2 + s)`` and the
    celerity line through the last two particles reaches zero at s. Where the
    line does not fall (the particle is as deep as its neighbour, a level dam)
    the cell is the symmetric one, ``s = d/2``; s is kept in ``[d/4, 4 d]``."""
    c_in = math.sqrt(max(h_in, 0.0))
    lo = 0.25 * d
    hi = 4.0 * d
    if math.sqrt(m_n / d) >= c_in:
        return 0.5 * d
    for _ in range(60):
        s = 0.5 * (lo + hi)
        c = math.sqrt(m_n / (0.5 * d + s))
        if d * c - s * (c_in - c) > 0.0:  # the line reaches zero beyond s
            lo = s
        else:
            hi = s
    return 0.5 * (lo + hi)


@njit(cache=True)
def place_fronts_mass(x, h, u, m):
    """Mass form of :func:`place_fronts`: the node goes to the end of the last wet
    particle's cell (:func:`_mass_front_distance`) and that particle's depth is
    set to ``m / cell`` accordingly."""
    n = x.shape[0]
    for j in range(n):
        if m[j] > 0.0:
            continue
        if j >= 1 and m[j - 1] > 0.0:
            k, side = j - 1, 1.0
        elif j + 1 < n and m[j + 1] > 0.0:
            k, side = j + 1, -1.0
        else:
            continue
        inner = k - int(side)
        if 0 <= inner < n and m[inner] > 0.0:
            d = abs(x[k] - x[inner])
            sf = _mass_front_distance(d, h[inner], m[k])
            x[j] = x[k] + side * sf
            h[k] = m[k] / (0.5 * d + sf)
            u[j] = u[k] + (u[k] - u[inner]) * sf / d
        else:
            u[j] = u[k]


# --- shorelines over a bottom ---------------------------------------------------------

SHORE_SHARE = 0.5  # over a bottom: the last wet particle's cell reaches half-way to its node
ROOT_ITERATIONS = 60


@njit(cache=True)
def _shore_depth(d, s, h_n, m_n, coupled):
    """The last wet particle's depth with its node at distance s: fixed, or (mass
    form) ``m_N / (d/2 + s/2)``, the depth whose linear profile to the node holds m_N."""
    return m_n / (0.5 * d + SHORE_SHARE * s) if coupled else h_n


@njit(cache=True)
def _shore_residual(d, s, eta_in, x_n, b_n, side, h_n, m_n, coupled, bottom):
    """``H(s)``: the depth at distance s beyond the last wet particle on the line
    through the last two surface values, ``eta_N + s (eta_N - eta_in)/d - b(x_N + side s)``."""
    eta_n = _shore_depth(d, s, h_n, m_n, coupled) + b_n
    return eta_n + s * (eta_n - eta_in) / d - bottom_at(bottom, x_n + side * s)


@njit(cache=True)
def shore_distance(d, eta_in, x_n, b_n, side, h_n, m_n, s_now, coupled, bottom, lo, hi):
    """Distance s in ``[lo, hi]`` from the last wet particle N (at x_N, bottom b_N,
    the dry side towards ``side``) to its shoreline over a bottom: where the line
    through the surface ``eta_in`` of its wet neighbour (d behind) and its own
    surface ``eta_N`` meets the bottom, ``H(s) = 0`` (:func:`_shore_residual`).

    The line is the surface's, not the celerity's: at a shoreline with a finite
    surface slope (a lake's, Thacker's) the depth vanishes linearly, and the
    line through two points of a planar surface is that surface. With
    ``coupled`` (mass form) N's depth is its mass over its cell, which depends on
    s (:func:`_shore_depth`), and the root is found for both together (false
    position, Illinois: bracketing, to round-off in about ten evaluations). Where the depth line does not fall at the current distance
    ``s_now`` (the surface at least as steep as the bottom towards the dry side:
    a level dam at t = 0, nothing to extrapolate) s_now is kept; where it
    falls but reaches the bottom beyond hi, or before lo, s is the bound."""
    s_now = min(max(s_now, lo), hi)
    h_now = _shore_depth(d, s_now, h_n, m_n, coupled)
    if _shore_residual(d, s_now, eta_in, x_n, b_n, side, h_n, m_n, coupled, bottom) >= h_now:
        return s_now
    g_lo = _shore_residual(d, lo, eta_in, x_n, b_n, side, h_n, m_n, coupled, bottom)
    if g_lo <= 0.0:
        return lo
    g_hi = _shore_residual(d, hi, eta_in, x_n, b_n, side, h_n, m_n, coupled, bottom)
    if g_hi >= 0.0:
        return hi
    # the Illinois variant of false position: bracketing, superlinear (about 10 evaluations to round-off)
    s = lo
    kept = 0
    for _ in range(ROOT_ITERATIONS):
        s = (lo * g_hi - hi * g_lo) / (g_hi - g_lo)
        if not lo < s < hi:
            s = 0.5 * (lo + hi)
        g_s = _shore_residual(d, s, eta_in, x_n, b_n, side, h_n, m_n, coupled, bottom)
        if g_s > 0.0:
            lo, g_lo = s, g_s
            if kept > 0:
                g_hi *= 0.5
            kept = 1
        elif g_s < 0.0:
            hi, g_hi = s, g_s
            if kept < 0:
                g_lo *= 0.5
            kept = -1
        else:
            return s
        if hi - lo <= 4e-16 * hi:
            break
    return s


@njit(cache=True)
def place_fronts_on_bottom(x, h, u, m, bottom, mass_form):
    """Over a bottom: put every front node at the shoreline of its wet neighbour
    (:func:`shore_distance`, kept within ``[d/4, 4 d]`` as on a flat bed), and in
    the mass form set that particle's depth to its mass over its cell; the node's
    velocity is the linear extrapolation of the last two, as on a flat bed."""
    n = x.shape[0]
    for j in range(n):
        if m[j] > 0.0:
            continue
        if j >= 1 and m[j - 1] > 0.0:  # water on the left, dry to the right
            k = j - 1
            side = 1.0
            inner = j - 2
        elif j + 1 < n and m[j + 1] > 0.0:
            k = j + 1
            side = -1.0
            inner = j + 2
        else:
            continue
        if 0 <= inner < n and m[inner] > 0.0:
            d = abs(x[k] - x[inner])
            b_n = bottom_at(bottom, x[k])
            eta_in = h[inner] + bottom_at(bottom, x[inner])
            s = shore_distance(d, eta_in, x[k], b_n, side, h[k], m[k], abs(x[j] - x[k]), mass_form, bottom,
                               FLOOR * d, 4.0 * d)
            x[j] = x[k] + side * s
            if mass_form:
                h[k] = _shore_depth(d, s, h[k], m[k], True)
            u[j] = u[k] + (u[k] - u[inner]) * s / d
        else:
            u[j] = u[k]
