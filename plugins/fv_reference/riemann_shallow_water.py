"""Face fluxes for shallow water, ``h_t + (hu)_x = 0``, ``(hu)_t + (hu^2 + g h^2/2)_x = 0``,
between a left state ``(h_L, u_L)`` and a right state ``(h_R, u_R)``; a depth
``<= dry`` is a dry bed. ``c = sqrt(g h)``.

* :func:`exact_flux`: the Godunov flux, the physical flux of the exact
  Riemann solution at ``x/t = 0`` (Toro, *Shock-capturing methods for
  free-surface shallow flows*, ch. 5). Wet | wet: the middle depth ``h*``
  solves ``f_L(h*) + f_R(h*) + u_R - u_L = 0`` with ``f_K(h) = 2 (sqrt(g h) -
  c_K)`` for ``h <= h_K`` (rarefaction) and ``(h - h_K) sqrt(g/2 (1/h +
  1/h_K))`` for ``h > h_K`` (shock); ``u* = (u_L + u_R)/2 + (f_R(h*) -
  f_L(h*))/2``. ``f`` is increasing and concave, so Newton's method from the
  two-rarefaction depth ``h_0 = ((c_L + c_R)/2 - (u_R - u_L)/4)^2 / g``
  converges from below after its first step, quadratically: once a step is
  below ``1e-8 h`` the error left, ``|f''/(2 f')| step^2`` with ``|h f''/(2
  f')| <= 1/4`` on a rarefaction branch and smaller on a shock branch, is
  round-off. ``h_0`` is exact when ``h_0 <= min(h_L, h_R)`` (two
  rarefactions) and exact to round-off for shocks of strength ``s = h_0 /
  min(h_L, h_R) - 1 <= 1e-5``: with ``h = h_K (1 + d)`` the shock and
  rarefaction branches are
  ``c_K (d - d^2/4 + 7 d^3/32)`` and ``c_K (d - d^2/4 + 4 d^3/32)``, so the
  two-rarefaction root is off by ``|h_0 - h*| / h* <= (3/32) s^3 (1 + O(s))``
  (two shocks; half that for one), below 1e-16; the small jumps between the
  cells of a smooth flow take this path.
* :func:`hll_flux`: HLL (in 1D without a passive tracer HLLC's two star
  states carry the same depth and velocity, so HLLC is HLL). Wet | wet:
  Einfeldt's speeds ``S_L = min(u_L - c_L, u^ - c^)``, ``S_R = max(u_R + c_R,
  u^ + c^)`` with ``u^ = (sqrt(h_L) u_L + sqrt(h_R) u_R) / (sqrt(h_L) +
  sqrt(h_R))``, ``c^ = sqrt(g (h_L + h_R) / 2)``; next to a dry bed the exact
  front speed ``u_L + 2 c_L`` (or ``u_R - 2 c_R``); dry | dry: no flux.
  Because ``S_L <= u_L`` and ``S_R >= u_R`` the HLL middle depth
  ``(h_R (S_R - u_R) + h_L (u_L - S_L)) / (S_R - S_L)`` is non-negative.
"""

from __future__ import annotations

import math

from numba import njit

WEAK = 1e-5          # h_0 <= (1 + WEAK) min(h_L, h_R): the two-rarefaction depth is exact to round-off
NEWTON_STEP = 1e-8   # relative Newton step after which the iterate is exact to round-off
NEWTON_MAX = 30      # iterations (quadratic convergence from below needs 1-5)


@njit(cache=True, error_model="numpy")
def _wave(h, hk, ck, g):
    """f_K(h) and f_K'(h) of the wave between the side state (h_K, c_K) and the middle depth h."""
    if h <= hk:
        c = math.sqrt(g * h)
        return 2.0 * (c - ck), g / c
    s = math.sqrt(0.5 * g * (1.0 / h + 1.0 / hk))
    return (h - hk) * s, s - (h - hk) * g / (4.0 * h * h * s)


@njit(cache=True, error_model="numpy")
def _physical(h, u, g):
    q = h * u
    return q, q * u + 0.5 * g * h * h


@njit(cache=True, error_model="numpy")
def _left_fan(ul, cl, g):
    c = (ul + 2.0 * cl) / 3.0
    return _physical(c * c / g, c, g)


@njit(cache=True, error_model="numpy")
def _right_fan(ur, cr, g):
    u = (ur - 2.0 * cr) / 3.0
    return _physical(u * u / g, u, g)


@njit(cache=True, error_model="numpy")
def _middle_state(hl, ul, cl, hr, ur, cr, g):
    """(h*, u*) of the wet | wet problem without a dry middle (2 (c_L + c_R) > u_R - u_L)."""
    du = ur - ul
    c0 = 0.5 * (cl + cr) - 0.25 * du
    h = c0 * c0 / g
    if h <= (1.0 + WEAK) * min(hl, hr):  # two rarefactions (or weak shocks), f_R - f_L = 2 (c_L - c_R)
        return h, 0.5 * (ul + ur) + cl - cr
    fl = fr = dl = dr = step = 0.0
    for _ in range(NEWTON_MAX):
        fl, dl = _wave(h, hl, cl, g)
        fr, dr = _wave(h, hr, cr, g)
        step = (fl + fr + du) / (dl + dr)
        if step >= h:
            h *= 1e-3  # f(0+) < 0: restart from below the root
            continue
        h -= step
        if abs(step) <= NEWTON_STEP * h:
            break
    # f_K at the new h to first order in the last step (its error is round-off, as that of h)
    return h, 0.5 * (ul + ur) + 0.5 * ((fr - dr * step) - (fl - dl * step))


@njit(cache=True, error_model="numpy")
def exact_flux(hl, ul, hr, ur, g, dry):
    """Godunov flux (mass, momentum) of the exact Riemann solution at x/t = 0."""
    wet_l = hl > dry
    wet_r = hr > dry
    if not wet_l and not wet_r:
        return 0.0, 0.0
    if hl == hr and ul == ur:
        return _physical(hl, ul, g)  # no wave: most faces of a piecewise-smooth flow
    cl = math.sqrt(g * hl) if wet_l else 0.0
    cr = math.sqrt(g * hr) if wet_r else 0.0
    if not wet_r or not wet_l or 2.0 * (cl + cr) <= ur - ul:
        # rarefactions towards a dry bed or a dry middle; fronts u_L + 2 c_L, u_R - 2 c_R
        if wet_l and ul + 2.0 * cl > 0.0:
            if ul - cl >= 0.0:
                return _physical(hl, ul, g)
            return _left_fan(ul, cl, g)
        if wet_r and ur - 2.0 * cr < 0.0:
            if ur + cr <= 0.0:
                return _physical(hr, ur, g)
            return _right_fan(ur, cr, g)
        return 0.0, 0.0
    hs, us = _middle_state(hl, ul, cl, hr, ur, cr, g)
    if us >= 0.0:  # x/t = 0 lies left of the middle speed: sample the left wave
        if hs > hl:
            if ul - cl * math.sqrt(0.5 * (hs + hl) * hs) / hl >= 0.0:
                return _physical(hl, ul, g)
            return _physical(hs, us, g)
        if ul - cl >= 0.0:
            return _physical(hl, ul, g)
        if us - math.sqrt(g * hs) <= 0.0:
            return _physical(hs, us, g)
        return _left_fan(ul, cl, g)
    if hs > hr:
        if ur + cr * math.sqrt(0.5 * (hs + hr) * hs) / hr <= 0.0:
            return _physical(hr, ur, g)
        return _physical(hs, us, g)
    if ur + cr <= 0.0:
        return _physical(hr, ur, g)
    if us + math.sqrt(g * hs) >= 0.0:
        return _physical(hs, us, g)
    return _right_fan(ur, cr, g)


@njit(cache=True, error_model="numpy")
def hll_flux(hl, ul, hr, ur, g, dry):
    """HLL flux (mass, momentum) for (h, u) left and right; a depth <= dry is a dry bed."""
    wet_l = hl > dry
    wet_r = hr > dry
    if not wet_l and not wet_r:
        return 0.0, 0.0
    cl = math.sqrt(g * hl) if wet_l else 0.0
    cr = math.sqrt(g * hr) if wet_r else 0.0
    if not wet_r:
        sl = ul - cl
        sr = ul + 2.0 * cl
    elif not wet_l:
        sl = ur - 2.0 * cr
        sr = ur + cr
    else:
        rl = math.sqrt(hl)
        rr = math.sqrt(hr)
        uh = (rl * ul + rr * ur) / (rl + rr)
        ch = math.sqrt(0.5 * g * (hl + hr))
        sl = min(ul - cl, uh - ch)
        sr = max(ur + cr, uh + ch)
    ml, fl1 = _physical(hl, ul, g)
    mr, fr1 = _physical(hr, ur, g)
    if sl >= 0.0:
        return ml, fl1
    if sr <= 0.0:
        return mr, fr1
    w = 1.0 / (sr - sl)
    return ((sr * ml - sl * mr + sl * sr * (hr - hl)) * w,
            (sr * fl1 - sl * fr1 + sl * sr * (mr - ml)) * w)
