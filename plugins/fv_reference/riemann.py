"""Numerical fluxes at a face between a left state and a right state (shallow
water: :mod:`.riemann_shallow_water`).

* :func:`hllc_euler`: HLLC (Toro, Spruce and Speares) for the Euler
  equations. Wave speeds: the wider of Einfeldt's ``u^ -+ c^`` (Roe averages
  of u and of the enthalpy ``H = (E + p)/rho`` with weights ``sqrt(rho)``,
  ``c^2 = (gamma-1)(H^ - u^^2/2)``, also ``u_L - c_L``, ``u_R + c_R``) and
  the pressure-based ``u_L - c_L q_L``, ``u_R + c_R q_R`` with ``q_K = sqrt(1 +
  (gamma+1)/(2 gamma) (p_pvrs/p_K - 1))`` where ``p_pvrs > p_K`` (else 1).
  The second follows a shock speed closely (Sod); the first still bounds the
  waves of a hypersonic collision, where the linearised p_pvrs is far too
  small (without it mass would leak through the wall in the Noh problem).
  ``S* = (p_R - p_L + rho_L u_L (S_L - u_L) - rho_R u_R (S_R - u_R)) /
  (rho_L (S_L - u_L) - rho_R (S_R - u_R))``.
* :func:`godunov_scalar`: the exact Godunov flux of ``u_t + f(u)_x = 0``,
  ``F = min_{u_L <= u <= u_R} f(u)`` if ``u_L <= u_R`` else
  ``max_{u_R <= u <= u_L} f(u)``, the extremum over the end points and the
  critical points ``f'(u) = 0`` inside (any flux, convex or not).
* :func:`godunov_convex` / :func:`godunov_concave`: the same for a flux with
  one critical point ``c``, in closed form. Convex: the minimum over
  ``[u_L, u_R]`` is at the point of the interval nearest to c,
  ``f(min(max(c, u_L), u_R))``, the maximum at an end point; concave: the
  other way round.
"""

from __future__ import annotations

import math

from numba import njit

from pmbench.models.fluxes import f as scalar_flux


@njit(cache=True, error_model="numpy")
def hllc_euler(rl, ul, pl, rr, ur, pr, gamma):
    """HLLC flux (mass, momentum, energy) for primitive states (rho, u, p) left and right."""
    cl = math.sqrt(gamma * pl / rl)
    cr = math.sqrt(gamma * pr / rr)
    el = pl / (gamma - 1.0) + 0.5 * rl * ul * ul
    er = pr / (gamma - 1.0) + 0.5 * rr * ur * ur
    wl = math.sqrt(rl)
    wr = math.sqrt(rr)
    w = 1.0 / (wl + wr)
    uh = (wl * ul + wr * ur) * w
    hh = (wl * (el + pl) / rl + wr * (er + pr) / rr) * w
    c2 = (gamma - 1.0) * (hh - 0.5 * uh * uh)
    ch = math.sqrt(c2) if c2 > 0.0 else 0.0
    ppv = 0.5 * (pl + pr) - 0.125 * (ur - ul) * (rl + rr) * (cl + cr)
    k = 0.5 * (gamma + 1.0) / gamma
    ql = math.sqrt(1.0 + k * (ppv / pl - 1.0)) if ppv > pl else 1.0
    qr = math.sqrt(1.0 + k * (ppv / pr - 1.0)) if ppv > pr else 1.0
    sl = min(ul - cl * ql, uh - ch)
    sr = max(ur + cr * qr, uh + ch)
    if sl >= 0.0:
        ml = rl * ul
        return ml, ml * ul + pl, ul * (el + pl)
    if sr <= 0.0:
        mr = rr * ur
        return mr, mr * ur + pr, ur * (er + pr)
    dl = rl * (sl - ul)
    dr = rr * (sr - ur)
    ss = (pr - pl + ul * dl - ur * dr) / (dl - dr)
    if ss >= 0.0:
        ml = rl * ul
        rs = dl / (sl - ss)
        es = rs * (el / rl + (ss - ul) * (ss + pl / dl))
        return (ml + sl * (rs - rl),
                ml * ul + pl + sl * (rs * ss - ml),
                ul * (el + pl) + sl * (es - el))
    mr = rr * ur
    rs = dr / (sr - ss)
    es = rs * (er / rr + (ss - ur) * (ss + pr / dr))
    return (mr + sr * (rs - rr),
            mr * ur + pr + sr * (rs * ss - mr),
            ur * (er + pr) + sr * (es - er))


@njit(error_model="numpy")
def godunov_scalar(kind, a, ul, ur, critical):
    """Exact Godunov flux; ``critical`` holds the points where f'(u) = 0."""
    fl = scalar_flux(kind, a, ul)
    fr = scalar_flux(kind, a, ur)
    if ul <= ur:
        F = fl if fl < fr else fr
        for c in critical:
            if ul < c < ur:
                fc = scalar_flux(kind, a, c)
                if fc < F:
                    F = fc
        return F
    F = fl if fl > fr else fr
    for c in critical:
        if ur < c < ul:
            fc = scalar_flux(kind, a, c)
            if fc > F:
                F = fc
    return F


@njit(error_model="numpy")
def godunov_convex(kind, a, ul, ur, c):
    """Exact Godunov flux of a convex flux whose minimum is at c (both branches
    evaluated, then selected: a loop over faces vectorizes)."""
    rising = scalar_flux(kind, a, min(max(c, ul), ur))
    falling = max(scalar_flux(kind, a, ul), scalar_flux(kind, a, ur))
    return rising if ul <= ur else falling


@njit(error_model="numpy")
def godunov_concave(kind, a, ul, ur, c):
    """Exact Godunov flux of a concave flux whose maximum is at c (branch-free as above)."""
    rising = min(scalar_flux(kind, a, ul), scalar_flux(kind, a, ur))
    falling = scalar_flux(kind, a, min(max(c, ur), ul))
    return rising if ul <= ur else falling
