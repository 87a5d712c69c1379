"""The Euler equations, ``U = (rho, rho u, E)``, in the shared step (:mod:`.stepper`).

Per cell, primitive ``W = (rho, u, p)``, limited slopes ``dW``, face values
``W -+ dW/2`` advanced half a step with the primitive equations

    rho_t = -(u rho_x + rho u_x),  u_t = -(u u_x + p_x / rho),
    p_t = -(gamma p u_x + u p_x),

then HLLC fluxes at the faces and ``U_i^{n+1} = U_i - dt/dx (F_{i+1/2} - F_{i-1/2})``.
A cell whose half-step face values, or whose new state, has rho <= 0 or
p <= 0 is reconstructed piecewise constant (with its neighbours) and the
step is redone; only when that does not help does the step fail. A wall is
the mirror ghost state (the HLLC mass flux between mirror states is zero).
"""

from __future__ import annotations

import math
from typing import NamedTuple

from numba import njit

from . import status as st
from . import stepper
from .boundaries import flag_bad_cell
from .limiters import limited_slope
from .riemann import hllc_euler


class EulerPhysics(NamedTuple):
    gamma: float


@njit(error_model="numpy")
def primitives(p, U, W):
    """W = (rho, u, p) from U = (rho, rho u, E) in every column."""
    gamma = p.gamma
    for i in range(U.shape[1]):
        r = U[0, i]
        u = U[1, i] / r
        W[0, i] = r
        W[1, i] = u
        W[2, i] = (gamma - 1.0) * (U[2, i] - 0.5 * U[1, i] * u)


@njit(error_model="numpy")
def reconstruct(p, U, W, WL, WR, low, lam, limiter):
    """Half-step face values of cells 1 .. N-2 (piecewise constant where ``low`` is set
    or where the half step would make rho or p non-positive)."""
    gamma = p.gamma
    for k in range(1, W.shape[1] - 1):
        r0 = W[0, k]
        u0 = W[1, k]
        p0 = W[2, k]
        if low[k] == 0:
            dr = limited_slope(limiter, r0 - W[0, k - 1], W[0, k + 1] - r0)
            du = limited_slope(limiter, u0 - W[1, k - 1], W[1, k + 1] - u0)
            dp = limited_slope(limiter, p0 - W[2, k - 1], W[2, k + 1] - p0)
            hr = -0.5 * lam * (u0 * dr + r0 * du)
            hu = -0.5 * lam * (u0 * du + dp / r0)
            hp = -0.5 * lam * (gamma * p0 * du + u0 * dp)
            rl = r0 - 0.5 * dr + hr
            rr = r0 + 0.5 * dr + hr
            pl = p0 - 0.5 * dp + hp
            pr = p0 + 0.5 * dp + hp
            if rl > 0.0 and rr > 0.0 and pl > 0.0 and pr > 0.0:
                WL[0, k] = rl
                WR[0, k] = rr
                WL[1, k] = u0 - 0.5 * du + hu
                WR[1, k] = u0 + 0.5 * du + hu
                WL[2, k] = pl
                WR[2, k] = pr
                continue
            low[k] = 1
        for v in range(3):
            WL[v, k] = W[v, k]
            WR[v, k] = W[v, k]


@njit(error_model="numpy")
def face_fluxes(p, WL, WR, F, left, right):
    """HLLC fluxes at the faces 2 .. N-2."""
    for k in range(2, WL.shape[1] - 1):
        f0, f1, f2 = hllc_euler(WR[0, k - 1], WR[1, k - 1], WR[2, k - 1], WL[0, k], WL[1, k], WL[2, k], p.gamma)
        F[0, k] = f0
        F[1, k] = f1
        F[2, k] = f2


@njit(error_model="numpy")
def update(p, U, Unew, F, low, lam, dx, left, out):
    """Conservative update of the interior, its totals and max |u| + c; marks
    inadmissible cells and their neighbours first order; returns the status
    of the first bad cell (0 if none)."""
    gamma = p.gamma
    N = U.shape[1]
    code = st.OK
    m0 = 0.0
    m1 = 0.0
    m2 = 0.0
    smax = 0.0
    out[st.OUT_BAD_CELL] = -1.0
    for k in range(2, N - 2):
        r = U[0, k] - lam * (F[0, k + 1] - F[0, k])
        q = U[1, k] - lam * (F[1, k + 1] - F[1, k])
        e = U[2, k] - lam * (F[2, k + 1] - F[2, k])
        Unew[0, k] = r
        Unew[1, k] = q
        Unew[2, k] = e
        m0 += r
        m1 += q
        m2 += e
        bad = st.OK
        if not (math.isfinite(r) and math.isfinite(q) and math.isfinite(e)):
            bad = st.NON_FINITE
        elif r <= 0.0:
            bad = st.NEGATIVE_DENSITY
        else:
            u = q / r
            pr = (gamma - 1.0) * (e - 0.5 * q * u)
            if pr <= 0.0:
                bad = st.NEGATIVE_PRESSURE
            else:
                smax = max(smax, abs(u) + math.sqrt(gamma * pr / r))
        if bad != st.OK:
            code = flag_bad_cell(code, bad, k, low, out)
    out[st.OUT_SPEED] = smax
    out[st.OUT_TOTALS] = m0 * dx
    out[st.OUT_TOTALS + 1] = m1 * dx
    out[st.OUT_TOTALS + 2] = m2 * dx
    return code


@njit(error_model="numpy")
def max_speed(p, U, left):
    """max |u| + c over the interior cells 2 .. N-3 (of the initial state)."""
    gamma = p.gamma
    smax = 0.0
    for k in range(2, U.shape[1] - 2):
        r = U[0, k]
        u = U[1, k] / r
        pr = (gamma - 1.0) * (U[2, k] - 0.5 * U[1, k] * u)
        s = abs(u) + math.sqrt(max(gamma * pr / r, 0.0))
        if s > smax:
            smax = s
    return smax


stepper.register(EulerPhysics, primitives=primitives, reconstruct=reconstruct, face_fluxes=face_fluxes,
                 update=update, max_speed=max_speed)
