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

Over a bottom the depth-like field that is fitted is the free surface
``eta = h + b`` (:func:`slopes_of`; a front node carries its ``b``), so a level
surface has zero slopes and a planar one its exact slope; the depths still
say which points are dry for the fit of u.

The first and last point of the array get the one-sided three-point
parabola. Dry points (``h <= 0``, front nodes) carry ``h = 0`` into the fit
of h but are not data for u: a point with a dry neighbour gets the
one-sided difference of u over its wet neighbour (a linear fallback, as the
radius fit does), with no wet neighbour a zero slope.

Limiter (``limiter``): the interface reconstruction uses
``sigma_i = minmod(f_x, theta D_l, theta D_r)`` (``none``: ``f_x``; ``minmod``:
the generalized minmod limiter with ``theta`` (default 1.5; 1 is the classical
minmod, and theta in [1, 2] keeps it TVD); ``mc``, the monotonized central
limiter: theta = 2), unchanged at the ends of the array: it keeps the fit
where the data are monotone and not too steep and sets it to zero at extrema
and grid-scale jumps.
"""

from __future__ import annotations

import numpy as np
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
def _ends(xe, fe, he, ue, hx, ux):
    """One-sided three-point slopes of fe and u at the first and last point (ne >= 3);
    returns the number of linear fallbacks (u next to a dry point, h <= 0)."""
    ne = xe.shape[0]
    fallbacks = 0
    for i, j, k in ((0, 1, 2), (ne - 1, ne - 2, ne - 3)):
        hx[i] = _end_slope(xe[i], xe[j], xe[k], fe[i], fe[j], fe[k])
        if he[j] > 0.0 and he[k] > 0.0:
            ux[i] = _end_slope(xe[i], xe[j], xe[k], ue[i], ue[j], ue[k])
        else:
            fallbacks += 1
            ux[i] = (ue[j] - ue[i]) / (xe[j] - xe[i]) if he[j] > 0.0 else 0.0
    return fallbacks


@njit(cache=True)
def _three_point(xe, fe, he, ue, limited, theta, hx, ux, sh, su):
    """Three-point slopes of fe (h, or the surface eta) and u (raw: hx, ux; with
    ``limited`` limited with theta, else copied: sh, su) at every point, in one pass
    carrying each gap's difference quotients to the next point; the dry points
    (``he <= 0``) are not data for u. Returns the number of linear fallbacks."""
    ne = xe.shape[0]
    fallbacks = _ends(xe, fe, he, ue, hx, ux)
    a = xe[1] - xe[0]
    dlh = (fe[1] - fe[0]) / a
    dlu = (ue[1] - ue[0]) / a
    for i in range(1, ne - 1):
        b = xe[i + 1] - xe[i]
        inv = 1.0 / b
        drh = (fe[i + 1] - fe[i]) * inv
        dru = (ue[i + 1] - ue[i]) * inv
        wr = a / (a + b)  # f_x = (b D_l + a D_r) / (a + b) = D_l + wr (D_r - D_l)
        fh = dlh + wr * (drh - dlh)
        wet_l = he[i - 1] > 0.0
        wet_r = he[i + 1] > 0.0
        if wet_l and wet_r:
            fu = dlu + wr * (dru - dlu)
        else:
            fallbacks += 1
            fu = dlu if wet_l else (dru if wet_r else 0.0)
        hx[i] = fh
        ux[i] = fu
        if limited:
            sh[i] = limit_slope(fh, dlh, drh, theta)
            su[i] = limit_slope(fu, dlu, dru, theta)
        else:
            sh[i] = fh
            su[i] = fu
        a = b
        dlh = drh
        dlu = dru
    for i in (0, ne - 1):
        sh[i] = hx[i]
        su[i] = ux[i]
    return fallbacks


@njit(cache=True)
def _limit_all(xe, he, ue, theta, hx, ux, sh, su):
    """Limited slopes ``sh, su`` from given raw slopes (unchanged at the array ends)."""
    ne = xe.shape[0]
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


@njit(cache=True)
def slopes(xe, he, ue, fit, radius, kind, alpha, limit, theta, hx, ux, sh, su):
    """Fill the raw fitted slopes ``hx, ux`` and the limited ones ``sh, su`` of h and
    u at every point of the extended arrays (``theta``: of the minmod limiter; the MC
    limiter is theta = 2); returns the number of linear fallbacks."""
    return _slopes(xe, he, he, ue, False, fit, radius, kind, alpha, limit, theta, hx, ux, sh, su)


@njit(cache=True)
def slopes_of(xe, fe, he, ue, fit, radius, kind, alpha, limit, theta, hx, ux, sh, su):
    """:func:`slopes` with the depth-like field given apart: ``fe`` (the free surface
    ``eta = h + b`` over a bottom) is fitted into ``hx, sh``; the depths ``he`` say
    which points are dry for the fit of u."""
    return _slopes(xe, fe, he, ue, True, fit, radius, kind, alpha, limit, theta, hx, ux, sh, su)


@njit(cache=True)
def _slopes(xe, fe, he, ue, separate, fit, radius, kind, alpha, limit, theta, hx, ux, sh, su):
    ne = xe.shape[0]
    limited = limit != NO_LIMITER
    if limit == MC:
        theta = 2.0
    if ne < 3:  # one pair at most: its difference quotients
        for i in range(ne):
            s = (fe[1] - fe[0]) / (xe[1] - xe[0]) if ne == 2 else 0.0
            v = (ue[1] - ue[0]) / (xe[1] - xe[0]) if ne == 2 and he[0] > 0.0 and he[1] > 0.0 else 0.0
            hx[i] = sh[i] = s
            ux[i] = su[i] = v
        return ne
    if fit == THREE_POINT:
        return _three_point(xe, fe, he, ue, limited, theta, hx, ux, sh, su)
    fallbacks = gradients(xe, he, ue, 0, ne, radius, kind, alpha, hx, ux)
    if separate:  # the fit of fe alone (every point is data for it)
        spare = np.empty(ne)
        gradients(xe, fe, fe, 0, ne, radius, kind, alpha, hx, spare)
    if limited:
        _limit_all(xe, fe, ue, theta, hx, ux, sh, su)
    else:
        for i in range(ne):
            sh[i] = hx[i]
            su[i] = ux[i]
    return fallbacks
