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

Over a bottom (:func:`place_fronts_on_bottom`) a front is a shoreline. Its
node goes where the line through the free surface of the last two wet
particles meets the bottom, ``eta_N + s (eta_N - eta_{N-1})/d = b(x_N + s)``
(the surface line, :func:`shore_distance`): at a shoreline with a finite
surface slope the depth vanishes linearly, and the line through two points
of a planar surface is the surface, so for a lake at rest the node is at
``b = eta0`` and for Thacker's lens at its exact shoreline. The celerity line
would put such a shore too far out (the celerity of a linear profile is
concave); it is right at the tip of a dam-break fan, where the surface line
would put the node too close and N too deep (it then runs ahead of the exact
front, by half of its travel at n = 1600 on a dam break onto a dry bed). The
two are blended by how fan-like the last two particles are
(:func:`fan_weight`: in a fan ``du = -2 dc``; a lake, or a lens moving as a
whole, has ``du = 0``). N's cell reaches its node as on a flat bed, which for
a linear profile with the node half a gap out holds exactly N's water (the
force on the water of N's cell is then the force on its mass: on Thacker's
bowl this is 25 times more accurate at n = 800 than a cell reaching half-way,
which would make ``sum m`` the integral of the linear field). The node and
N's depth are found together (mass form), kept in ``[d/4, 4 d]``; where the
line does not fall (a level dam at t = 0) the cell is the symmetric one.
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

ROOT_ITERATIONS = 60
CAP = 4.0  # a node at most this many gaps beyond its particle, as on a flat bed
FAN_FROM = 0.75  # fan_weight's ramp starts here (a fan has r = 2, water moving as a whole 0)
LEVEL = 1e-9  # a relative fall of the extrapolated depth below this is none (a level dam over a slope)


@njit(cache=True)
def _shore_depth(d, s, h_n, m_n, coupled):
    """The last wet particle's depth with its node at distance s: fixed, or (mass
    form) its mass over its cell, ``m_N / (d/2 + s)``."""
    return m_n / (0.5 * d + s) if coupled else h_n


SURFACE_LINE, CELERITY_LINE = 0, 1


@njit(cache=True)
def _shore_residual(rule, d, s, h_in, eta_in, x_n, b_n, side, h_n, m_n, coupled, bottom):
    """Positive while the rule's line has not reached the shore at distance s
    beyond the last wet particle N: ``SURFACE_LINE``, the depth
    ``eta_N + s (eta_N - eta_in)/d - b(x_N + side s)`` on the line through the
    last two surface values; ``CELERITY_LINE``, ``d c_N - s (c_in - c_N)`` with
    ``c = sqrt(h)`` (the celerity line through the last two depths reaches zero
    beyond s while it is positive)."""
    h_s = _shore_depth(d, s, h_n, m_n, coupled)
    if rule == CELERITY_LINE:
        c_s = math.sqrt(h_s)
        return d * c_s - s * (math.sqrt(max(h_in, 0.0)) - c_s)
    eta_s = h_s + b_n
    return eta_s + s * (eta_s - eta_in) / d - bottom_at(bottom, x_n + side * s)


@njit(cache=True)
def _shore_root(rule, d, h_in, eta_in, x_n, b_n, side, h_n, m_n, s_now, coupled, bottom, lo, hi):
    """The rule's shore distance in ``[lo, hi]`` (a bound where the root is beyond it),
    by the Illinois variant of false position (bracketing; to round-off in about
    ten evaluations); where the line does not fall at the node's present
    distance ``s_now`` (up to ``LEVEL``: a level dam at t = 0) there is nothing to
    extrapolate, and the cell is the symmetric one, s = d/2, as on a flat bed."""
    s_now = min(max(s_now, lo), hi)
    h_now = _shore_depth(d, s_now, h_n, m_n, coupled)
    if rule == CELERITY_LINE:
        falls = h_now < (1.0 - LEVEL) * h_in
    else:
        falls = _shore_residual(rule, d, s_now, h_in, eta_in, x_n, b_n, side, h_n, m_n, coupled,
                                bottom) < (1.0 - LEVEL) * h_now
    if not falls:
        return min(max(0.5 * d, lo), hi)
    g_lo = _shore_residual(rule, d, lo, h_in, eta_in, x_n, b_n, side, h_n, m_n, coupled, bottom)
    if g_lo <= 0.0:
        return lo
    g_hi = _shore_residual(rule, d, hi, h_in, eta_in, x_n, b_n, side, h_n, m_n, coupled, bottom)
    if g_hi >= 0.0:
        return hi
    s = lo
    kept = 0
    for _ in range(ROOT_ITERATIONS):
        s = (lo * g_hi - hi * g_lo) / (g_hi - g_lo)
        if not lo < s < hi:
            s = 0.5 * (lo + hi)
        g_s = _shore_residual(rule, d, s, h_in, eta_in, x_n, b_n, side, h_n, m_n, coupled, bottom)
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
def fan_weight(du, c_in, c_n):
    """How much the last two wet particles look like the tip of a dam-break fan
    (0: not at all, 1: fully) from ``r = du / (c_in - c_N)``, ``du`` the velocity
    gain towards the dry side: in a fan running into a dry bed (Ritter's, or
    over a slope, where the C+ invariant ``u + 2c`` changes only with time)
    ``du = -2 dc``, so r = 2; water at rest or moving as a whole (a lake,
    Thacker's lens) has r = 0. The weight ramps from r = 3/4 to r = 7/4."""
    dc = c_in - c_n
    if not dc > 0.0:
        return 0.0
    return min(max(du / dc - FAN_FROM, 0.0), 1.0)


@njit(cache=True)
def shore_distance(d, h_in, eta_in, u_in, x_n, b_n, side, h_n, u_n, m_n, s_now, coupled, bottom, lo, hi, g):
    """Distance s in ``[lo, hi]`` from the last wet particle N (at x_N, bottom b_N,
    velocity u_N, the dry side towards ``side``) to its shoreline over a bottom,
    from its wet neighbour d behind (depth ``h_in``, surface ``eta_in``, velocity
    ``u_in``) and itself. Two extrapolations (:func:`_shore_root`):

    * ``SURFACE_LINE``: where the line through the last two surface values meets
      the bottom: the line through the last two depths carried over a bottom,
      exact for a level or a planar surface, so a lake's shore is where its
      level meets the bottom and Thacker's where his plane does (a finite
      surface slope at the shore: the depth vanishes linearly);
    * ``CELERITY_LINE``: the flat bed's rule, where the line through the last two
      celerities reaches zero: the tip of a dam-break fan, whose celerity is
      linear (the depth vanishes quadratically).

    Each is wrong for the other's water (the celerity line puts a lake's shore
    too far out; the surface line puts a fan's tip too close, and a front
    particle too deep then runs ahead of the exact front, by half of its
    travel at n = 1600 on a dam break onto a dry bed), so they are blended by
    how fan-like the last two particles are (:func:`fan_weight`): the surface
    line alone for a lake or Thacker's lens, the celerity line alone in a fan.
    With ``coupled`` (mass form) N's depth is its mass over its cell, which
    depends on s (:func:`_shore_depth`), and each root is found for both together."""
    w = fan_weight(side * (u_n - u_in), math.sqrt(g * max(h_in, 0.0)), math.sqrt(g * max(h_n, 0.0)))
    s = 0.0
    if w < 1.0:
        s = (1.0 - w) * _shore_root(SURFACE_LINE, d, h_in, eta_in, x_n, b_n, side, h_n, m_n, s_now, coupled,
                                    bottom, lo, hi)
    if w > 0.0:
        s += w * _shore_root(CELERITY_LINE, d, h_in, eta_in, x_n, b_n, side, h_n, m_n, s_now, coupled, bottom,
                             lo, hi)
    return s


@njit(cache=True)
def node_distance(x, h, u, m, k, side, s_now, bottom, coupled, lo_share, hi_share, g):
    """``(s, d)``: the shore distance of the last wet particle k (the dry side
    towards ``side``, its node now ``s_now`` away) by :func:`shore_distance`
    within ``[lo_share d, hi_share d]``; ``s = -1`` if k has no wet neighbour."""
    n = x.shape[0]
    inner = k - int(side)
    if not (0 <= inner < n and m[inner] > 0.0):
        return -1.0, 0.0
    d = abs(x[k] - x[inner])
    eta_in = h[inner] + bottom_at(bottom, x[inner])
    s = shore_distance(d, h[inner], eta_in, u[inner], x[k], bottom_at(bottom, x[k]), side, h[k], u[k], m[k], s_now,
                       coupled, bottom, lo_share * d, hi_share * d, g)
    return s, d


@njit(cache=True)
def place_fronts_on_bottom(x, h, u, m, bottom, mass_form, g):
    """Over a bottom: put every front node at the shoreline of its wet neighbour
    (:func:`node_distance`, kept within ``[d/4, 4 d]`` as on a flat bed), and in
    the mass form set that particle's depth to its mass over its cell; the node's
    velocity is the linear extrapolation of the last two, as on a flat bed."""
    n = x.shape[0]
    for j in range(n):
        if m[j] > 0.0:
            continue
        if j >= 1 and m[j - 1] > 0.0:  # water on the left, dry to the right
            k = j - 1
            side = 1.0
        elif j + 1 < n and m[j + 1] > 0.0:
            k = j + 1
            side = -1.0
        else:
            continue
        s, d = node_distance(x, h, u, m, k, side, abs(x[j] - x[k]), bottom, mass_form, FLOOR, CAP, g)
        if s >= 0.0:
            x[j] = x[k] + side * s
            if mass_form:
                h[k] = _shore_depth(d, s, h[k], m[k], True)
            u[j] = u[k] + (u[k] - u[k - int(side)]) * s / d
        else:
            u[j] = u[k]
