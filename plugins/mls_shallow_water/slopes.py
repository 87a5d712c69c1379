"""Slopes of h and u at every point of the extended particle array: the MLS fit and its limiter (numba).

Fit (parameter ``fit``):

* ``"three-point"`` (default): the quadratic least-squares fit (:mod:`.mls`)
  over the point and its two neighbours in the sorted order. Three points
  determine the parabola, so the fit interpolates whatever the weight, and
  its slope at ``x_i`` is, in closed form,

      f_x = (b D_l + a D_r) / (a + b),   a = x_i - x_{i-1},  b = x_{i+1} - x_i,

  ``D_l``, ``D_r`` the difference quotients to the left and right neighbour.
  That is the MLS fit of ``radius`` 1.6 wherever the support holds just the
  two neighbours (on smoothly graded particles: everywhere but at a few
  points of a bore, where the radius fit gives a far third neighbour a
  Gaussian weight of a few percent), without a neighbour search, weights or
  a Cholesky solve: a few flops per point instead of ~150 ns;
* ``"radius"``: the MLS fit over every point within ``radius`` times the
  local spacing, with the chosen weight (:func:`.mls.gradients`).

The first and last point of the array get the one-sided three-point
parabola. Dry points (``h <= 0``, front nodes) carry ``h = 0`` into the fit
of h but are not data for u: a point with a dry neighbour gets the
one-sided difference of u over its wet neighbour (a linear fallback, as the
radius fit does), with no wet neighbour a zero slope.

Limiter (``limiter``): the interface reconstruction uses
``sigma_i = minmod(f_x, theta D_l, theta D_r)`` (``none``: ``f_x``; ``minmod``:
theta = 1; ``mc``, the monotonized central limiter: theta = 2), unchanged at
the ends of the array: it keeps the fit where the data are monotone and not
too steep and sets it to zero at extrema and grid-scale jumps.
"""

from __future__ import annotations

from numba import njit

from .mls import gradients

THREE_POINT, RADIUS = 0, 1
FITS = {"three-point": THREE_POINT, "radius": RADIUS}
NO_LIMITER, MINMOD, MC = 0, 1, 2
LIMITERS = {"none": NO_LIMITER, "minmod": MINMOD, "mc": MC}


@njit(cache=True)
def limit_slope(fx, dl, dr, theta):
    """``minmod(fx, theta dl, theta dr)``: fx kept if it has the sign of both
    difference quotients and is not steeper than theta times either, else cut."""
    if fx > 0.0 and dl > 0.0 and dr > 0.0:
        return min(fx, theta * dl, theta * dr)
    if fx < 0.0 and dl < 0.0 and dr < 0.0:
        return max(fx, theta * dl, theta * dr)
    return 0.0


@njit(cache=True)
def _end_slope(x0, x1, x2, f0, f1, f2):
    """Slope at x0 of the parabola through three points (x0 at one end)."""
    a = x1 - x0
    b = x2 - x1
    return -(2.0 * a + b) / (a * (a + b)) * f0 + (a + b) / (a * b) * f1 - a / (b * (a + b)) * f2


@njit(cache=True)
def _three_point(xe, he, ue, hx, ux):
    """Raw three-point slopes of h and u at every point (module docstring);
    returns the number of linear fallbacks (u next to a dry point)."""
    ne = xe.shape[0]
    fallbacks = 0
    if ne < 2:
        for i in range(ne):
            hx[i] = 0.0
            ux[i] = 0.0
        return ne
    if ne == 2:
        s = (he[1] - he[0]) / (xe[1] - xe[0])
        v = (ue[1] - ue[0]) / (xe[1] - xe[0]) if he[0] > 0.0 and he[1] > 0.0 else 0.0
        hx[0] = hx[1] = s
        ux[0] = ux[1] = v
        return 2
    for i in range(1, ne - 1):
        a = xe[i] - xe[i - 1]
        b = xe[i + 1] - xe[i]
        hx[i] = (b * (he[i] - he[i - 1]) / a + a * (he[i + 1] - he[i]) / b) / (a + b)
        wet_l = he[i - 1] > 0.0
        wet_r = he[i + 1] > 0.0
        if wet_l and wet_r:
            ux[i] = (b * (ue[i] - ue[i - 1]) / a + a * (ue[i + 1] - ue[i]) / b) / (a + b)
        else:
            fallbacks += 1
            if wet_l:
                ux[i] = (ue[i] - ue[i - 1]) / a
            elif wet_r:
                ux[i] = (ue[i + 1] - ue[i]) / b
            else:
                ux[i] = 0.0
    for i, j, k in ((0, 1, 2), (ne - 1, ne - 2, ne - 3)):
        hx[i] = _end_slope(xe[i], xe[j], xe[k], he[i], he[j], he[k])
        if he[j] > 0.0 and he[k] > 0.0:
            ux[i] = _end_slope(xe[i], xe[j], xe[k], ue[i], ue[j], ue[k])
        else:
            fallbacks += 1
            ux[i] = (ue[j] - ue[i]) / (xe[j] - xe[i]) if he[j] > 0.0 else 0.0
    return fallbacks


@njit(cache=True)
def slopes(xe, he, ue, fit, radius, kind, alpha, limit, hx, ux, sh, su):
    """Fill the raw fitted slopes ``hx, ux`` and the limited ones ``sh, su`` at
    every point of the extended arrays; returns the number of linear fallbacks."""
    ne = xe.shape[0]
    if fit == THREE_POINT:
        fallbacks = _three_point(xe, he, ue, hx, ux)
    else:
        fallbacks = gradients(xe, he, ue, 0, ne, radius, kind, alpha, hx, ux)
    if limit == NO_LIMITER or ne < 3:
        for i in range(ne):
            sh[i] = hx[i]
            su[i] = ux[i]
        return fallbacks
    theta = 1.0 if limit == MINMOD else 2.0
    sh[0] = hx[0]
    su[0] = ux[0]
    sh[ne - 1] = hx[ne - 1]
    su[ne - 1] = ux[ne - 1]
    inv = 1.0 / (xe[1] - xe[0])
    dlh = (he[1] - he[0]) * inv
    dlu = (ue[1] - ue[0]) * inv
    for i in range(1, ne - 1):
        inv = 1.0 / (xe[i + 1] - xe[i])
        drh = (he[i + 1] - he[i]) * inv
        dru = (ue[i + 1] - ue[i]) * inv
        sh[i] = limit_slope(hx[i], dlh, drh, theta)
        su[i] = limit_slope(ux[i], dlu, dru, theta)
        dlh = drh
        dlu = dru
    return fallbacks
