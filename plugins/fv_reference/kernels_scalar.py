"""A scalar law ``u_t + f(u)_x = 0`` with the exact Godunov flux, in the shared
step (:mod:`.stepper`).

Limited slopes ``du``, face values ``u -+ du/2`` advanced half a step with the
cell's own flux difference, ``u_{L,R} += dt/(2 dx) (f(u_L) - f(u_R))``, then
``F = godunov(u_R of the left cell, u_L of the right cell)`` (in closed form
for a convex or concave flux with one critical point, else the extremum over
the end points and all critical points) and the conservative update. A
reflective end is a wall: its face carries no flux. The time step uses the
largest ``|f'|`` over the interval between neighbouring cells: ``max |f'(u_k)|``
when ``f'`` is monotone, else also ``|f'|`` at the inflection points between
them (``speed_points``).
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numba import njit

from pmbench.models.fluxes import df as flux_speed
from pmbench.models.fluxes import f as scalar_flux

from . import status as st
from . import stepper
from .boundaries import PERIODIC, REFLECTIVE, flag_bad_cell
from .limiters import limited_slope
from .riemann import godunov_concave, godunov_convex, godunov_scalar

GENERAL = 0
CONVEX = 1    # f'' >= 0 with exactly one critical point
CONCAVE = 2   # f'' <= 0 with exactly one critical point


class ScalarPhysics(NamedTuple):
    kind: int                # the flux, see pmbench.models.fluxes
    a: float                 # its parameter
    shape: int               # GENERAL, CONVEX or CONCAVE
    critical: np.ndarray     # the roots of f'
    speed_points: np.ndarray  # the roots of f'' (empty when f' is monotone)


@njit(error_model="numpy")
def primitives(p, U, W):
    """Nothing to do: u is its own primitive variable (reconstruct reads U)."""


@njit(error_model="numpy")
def reconstruct(p, U, W, WL, WR, low, lam, limiter):
    """Half-step face values of cells 1 .. N-2 (piecewise constant where ``low`` is
    set: the slope is multiplied by 0 there rather than branched around, so the
    loop vectorizes, 2 ns per cell faster on smooth data; the face values are
    then u exactly, as the half step f(u) - f(u) is 0)."""
    for k in range(1, U.shape[1] - 1):
        u0 = U[0, k]
        du = limited_slope(limiter, u0 - U[0, k - 1], U[0, k + 1] - u0) * (1.0 - low[k])
        ul = u0 - 0.5 * du
        ur = u0 + 0.5 * du
        half = 0.5 * lam * (scalar_flux(p.kind, p.a, ul) - scalar_flux(p.kind, p.a, ur))
        WL[0, k] = ul + half
        WR[0, k] = ur + half


@njit(error_model="numpy")
def face_fluxes(p, WL, WR, F, left, right):
    """Godunov fluxes at the faces 2 .. N-2; none through a wall."""
    N = WL.shape[1]
    if p.shape == CONVEX:
        c = p.critical[0]
        for k in range(2, N - 1):
            F[0, k] = godunov_convex(p.kind, p.a, WR[0, k - 1], WL[0, k], c)
    elif p.shape == CONCAVE:
        c = p.critical[0]
        for k in range(2, N - 1):
            F[0, k] = godunov_concave(p.kind, p.a, WR[0, k - 1], WL[0, k], c)
    else:
        for k in range(2, N - 1):
            F[0, k] = godunov_scalar(p.kind, p.a, WR[0, k - 1], WL[0, k], p.critical)
    if left == REFLECTIVE:
        F[0, 2] = 0.0
    if right == REFLECTIVE:
        F[0, N - 2] = 0.0


@njit(error_model="numpy")
def _speed_on(kind, a, u1, u2, points):
    """max |f'(u)| for u between u1 and u2 (end points and the interior points
    where |f'| may have an extremum)."""
    lo = u1 if u1 < u2 else u2
    hi = u2 if u1 < u2 else u1
    s = max(abs(flux_speed(kind, a, lo)), abs(flux_speed(kind, a, hi)))
    for c in points:
        if lo < c < hi:
            s = max(s, abs(flux_speed(kind, a, c)))
    return s


@njit(error_model="numpy")
def max_speed(p, U, left):
    """max over neighbouring interior cells (and the periodic wrap) of max |f'| between them."""
    N = U.shape[1]
    smax = 0.0
    if p.speed_points.shape[0] == 0:  # f' monotone: its extremes are at the cell values
        for k in range(2, N - 2):
            smax = max(smax, abs(flux_speed(p.kind, p.a, U[0, k])))
        return smax
    smax = abs(flux_speed(p.kind, p.a, U[0, 2]))
    for k in range(2, N - 3):
        smax = max(smax, _speed_on(p.kind, p.a, U[0, k], U[0, k + 1], p.speed_points))
    if left == PERIODIC:
        smax = max(smax, _speed_on(p.kind, p.a, U[0, N - 3], U[0, 2], p.speed_points))
    return smax


@njit(error_model="numpy")
def update(p, U, Unew, F, low, lam, dx, left, out):
    """Conservative update of the interior, its total and largest speed (see
    :func:`max_speed`); non-finite cells flag themselves and their neighbours
    (looked for only when the total or the speed is not finite, which any
    non-finite cell makes them)."""
    N = U.shape[1]
    total = 0.0
    smax = 0.0
    for k in range(2, N - 2):
        u = U[0, k] - lam * (F[0, k + 1] - F[0, k])
        Unew[0, k] = u
        total += u
        smax = max(smax, abs(flux_speed(p.kind, p.a, u)))
    out[st.OUT_TOTALS] = total * dx
    out[st.OUT_BAD_CELL] = -1.0
    if not (math.isfinite(total) and math.isfinite(smax)):
        code = st.OK
        for k in range(2, N - 2):
            if not math.isfinite(Unew[0, k]):
                code = flag_bad_cell(code, st.NON_FINITE, k, low, out)
        return st.NON_FINITE
    out[st.OUT_SPEED] = smax if p.speed_points.shape[0] == 0 else max_speed(p, Unew, left)
    return st.OK


stepper.register(ScalarPhysics, primitives=primitives, reconstruct=reconstruct, face_fluxes=face_fluxes,
                 update=update, max_speed=max_speed)
