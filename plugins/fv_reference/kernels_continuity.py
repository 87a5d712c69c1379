"""The continuity equation ``rho_t + (v(x) rho)_x = 0`` in the shared step (:mod:`.stepper`).

``v`` is given at the faces (``v[k]`` at the left face of column k). Limited
slopes ``d``, face values ``rho -+ d/2`` advanced half a step with the cell's
own flux difference, ``rho_{L,R} -= dt/(2 dx) (v_{k+1} rho_R - v_k rho_L)``,
then the upwind flux ``F_k = v_k rho_R(k-1)`` if ``v_k >= 0`` else
``v_k rho_L(k)``, and the conservative update. A reflective end is a wall
(no flux). The density stays positive under the CFL condition; a cell whose
face values, or new density, are not positive is reconstructed piecewise
constant and the step redone.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numba import njit

from . import status as st
from . import stepper
from .boundaries import REFLECTIVE, flag_bad_cell
from .limiters import limited_slope


class ContinuityPhysics(NamedTuple):
    v: np.ndarray  # the velocity at the N + 1 faces


@njit(error_model="numpy")
def primitives(p, U, W):
    """Nothing to do: rho is its own primitive variable (reconstruct reads U)."""


@njit(error_model="numpy")
def reconstruct(p, U, W, WL, WR, low, lam, limiter):
    v = p.v
    for k in range(1, U.shape[1] - 1):
        r0 = U[0, k]
        if low[k] == 0:
            d = limited_slope(limiter, r0 - U[0, k - 1], U[0, k + 1] - r0)
            rl = r0 - 0.5 * d
            rr = r0 + 0.5 * d
            half = -0.5 * lam * (v[k + 1] * rr - v[k] * rl)
            rl += half
            rr += half
            if rl > 0.0 and rr > 0.0:
                WL[0, k] = rl
                WR[0, k] = rr
                continue
            low[k] = 1
        WL[0, k] = r0
        WR[0, k] = r0


@njit(error_model="numpy")
def face_fluxes(p, WL, WR, F, left, right):
    """Upwind fluxes at the faces 2 .. N-2; none through a wall."""
    v = p.v
    N = WL.shape[1]
    for k in range(2, N - 1):
        F[0, k] = v[k] * (WR[0, k - 1] if v[k] >= 0.0 else WL[0, k])
    if left == REFLECTIVE:
        F[0, 2] = 0.0
    if right == REFLECTIVE:
        F[0, N - 2] = 0.0


@njit(error_model="numpy")
def max_speed(p, U, left):
    """max |v| over the faces 2 .. N-2 of the interior (v has N + 1 entries)."""
    s = 0.0
    for k in range(2, p.v.shape[0] - 2):
        s = max(s, abs(p.v[k]))
    return s


@njit(error_model="numpy")
def update(p, U, Unew, F, low, lam, dx, left, out):
    """Conservative update of the interior and its total; a non-positive or
    non-finite cell flags itself and its neighbours. The speed is max |v|."""
    N = U.shape[1]
    code = st.OK
    total = 0.0
    out[st.OUT_BAD_CELL] = -1.0
    for k in range(2, N - 2):
        r = U[0, k] - lam * (F[0, k + 1] - F[0, k])
        Unew[0, k] = r
        total += r
        bad = st.OK
        if not math.isfinite(r):
            bad = st.NON_FINITE
        elif r <= 0.0:
            bad = st.NEGATIVE_DENSITY
        if bad != st.OK:
            code = flag_bad_cell(code, bad, k, low, out)
    out[st.OUT_TOTALS] = total * dx
    out[st.OUT_SPEED] = max_speed(p, Unew, left)
    return code


stepper.register(ContinuityPhysics, primitives=primitives, reconstruct=reconstruct, face_fluxes=face_fluxes,
                 update=update, max_speed=max_speed)
