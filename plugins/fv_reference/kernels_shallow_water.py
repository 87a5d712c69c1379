"""Shallow water, ``U = (h, h u)``, dry beds included, in the shared step (:mod:`.stepper`).

Primitive ``W = (h, u)`` with the desingularised velocity ``u = hu/h`` where
``h > dry`` and ``u = 0`` elsewhere; slopes of h and u limited in the
characteristic fields of the cell; face values advanced half a step with the
cell's own flux difference; the exact Godunov flux or HLL
(:mod:`.riemann_shallow_water`) and the conservative update. Face depths are
kept >= 0 by construction (see :func:`reconstruct`); a cell whose new depth
is negative is reconstructed piecewise constant (with its neighbours) and the
step redone, so ``h >= 0`` holds or the step fails with the reason. A wall is
the mirror ghost state (both fluxes give zero mass flux between mirror states).
"""

from __future__ import annotations

import math
from typing import NamedTuple

from numba import njit

from . import status as st
from . import stepper
from .boundaries import flag_bad_cell
from .limiters import limited_slope
from .riemann_shallow_water import exact_flux, hll_flux

EXACT = 0
HLL = 1
FLUXES = {"exact": EXACT, "hll": HLL}


class ShallowWaterPhysics(NamedTuple):
    g: float
    dry: float   # a depth at or below this is a dry bed
    flux: int    # EXACT or HLL


@njit(error_model="numpy")
def primitives(p, U, W):
    """W = (h, u) from U = (h, hu) in every column, u = 0 where h <= dry."""
    for i in range(U.shape[1]):
        h = U[0, i]
        W[0, i] = h
        W[1, i] = U[1, i] / h if h > p.dry else 0.0


@njit(error_model="numpy")
def reconstruct(p, U, W, WL, WR, low, lam, limiter):
    """Half-step face values of cells 1 .. N-2.

    Slopes limited in the characteristic fields of the cell, ``b_-+ = dh -+
    sqrt(h/g) du`` (differences of ``h`` and of the Riemann invariants scaled
    by ``h/c``), falling back to limiting h and u themselves if a face depth
    would be negative. The face values advance half a step with the cell's own
    flux difference, ``U_{L,R} += dt/(2 dx) (F(U_L) - F(U_R))``. Dry cells,
    flagged cells, and cells whose half step would drain a face depth below
    half its value (next to a dry front) stay piecewise constant."""
    g = p.g
    dry = p.dry
    for k in range(1, W.shape[1] - 1):
        h0 = W[0, k]
        u0 = W[1, k]
        if low[k] == 0 and h0 > dry:
            sc = math.sqrt(h0 / g)
            ahm = h0 - W[0, k - 1]
            ahp = W[0, k + 1] - h0
            aum = sc * (u0 - W[1, k - 1])
            aup = sc * (W[1, k + 1] - u0)
            b1 = limited_slope(limiter, ahm - aum, ahp - aup)
            b2 = limited_slope(limiter, ahm + aum, ahp + aup)
            dh = 0.5 * (b1 + b2)
            du = 0.5 * (b2 - b1) / sc
            if abs(dh) > 2.0 * h0:
                dh = limited_slope(limiter, ahm, ahp)
                du = limited_slope(limiter, u0 - W[1, k - 1], W[1, k + 1] - u0)
            hl = h0 - 0.5 * dh
            hr = h0 + 0.5 * dh
            ul = u0 - 0.5 * du
            ur = u0 + 0.5 * du
            ql = hl * ul
            qr = hr * ur
            dm = 0.5 * lam * (ql - qr)
            # grouped as differences, so that a mirror ghost gets exactly -dq (walls stay impermeable)
            dq = 0.5 * lam * ((ql * ul - qr * ur) + 0.5 * g * (hl * hl - hr * hr))
            hl2 = hl + dm
            hr2 = hr + dm
            if hl2 > dry and hr2 > dry and hl2 >= 0.5 * hl and hr2 >= 0.5 * hr:
                WL[0, k] = hl2
                WR[0, k] = hr2
                WL[1, k] = (ql + dq) / hl2
                WR[1, k] = (qr + dq) / hr2
                continue
            low[k] = 1
        WL[0, k] = h0
        WR[0, k] = h0
        WL[1, k] = u0
        WR[1, k] = u0


@njit(error_model="numpy")
def face_fluxes(p, WL, WR, F, left, right):
    """Exact or HLL fluxes at the faces 2 .. N-2."""
    exact = p.flux == EXACT
    for k in range(2, WL.shape[1] - 1):
        if exact:
            f0, f1 = exact_flux(WR[0, k - 1], WR[1, k - 1], WL[0, k], WL[1, k], p.g, p.dry)
        else:
            f0, f1 = hll_flux(WR[0, k - 1], WR[1, k - 1], WL[0, k], WL[1, k], p.g, p.dry)
        F[0, k] = f0
        F[1, k] = f1


@njit(error_model="numpy")
def max_speed(p, U, left):
    """The largest wave speed: |u| + c in wet cells, |u| + 2c at a wet cell next
    to a dry one (the dry-bed front speed)."""
    N = U.shape[1]
    dry = p.dry
    smax = 0.0
    for k in range(2, N - 2):
        h = U[0, k]
        if h <= dry:
            continue
        u = U[1, k] / h
        c = math.sqrt(p.g * h)
        s = abs(u) + c
        if (k > 2 and U[0, k - 1] <= dry) or (k < N - 3 and U[0, k + 1] <= dry):
            s += c
        if s > smax:
            smax = s
    return smax


@njit(error_model="numpy")
def depth_status(h, q):
    """The status of a new cell (depth h, discharge q): non-finite, negative depth or OK."""
    if not (math.isfinite(h) and math.isfinite(q)):
        return st.NON_FINITE
    if h < 0.0:
        return st.NEGATIVE_DEPTH
    return st.OK


@njit(error_model="numpy")
def update(p, U, Unew, F, low, lam, dx, left, out):
    """Conservative update of the interior, its totals and largest wave speed;
    a negative or non-finite new cell marks itself and its neighbours first
    order; returns the first bad status."""
    N = U.shape[1]
    code = st.OK
    m0 = 0.0
    m1 = 0.0
    out[st.OUT_BAD_CELL] = -1.0
    for k in range(2, N - 2):
        h = U[0, k] - lam * (F[0, k + 1] - F[0, k])
        q = U[1, k] - lam * (F[1, k + 1] - F[1, k])
        Unew[0, k] = h
        Unew[1, k] = q
        m0 += h
        m1 += q
        bad = depth_status(h, q)
        if bad != st.OK:
            code = flag_bad_cell(code, bad, k, low, out)
    out[st.OUT_TOTALS] = m0 * dx
    out[st.OUT_TOTALS + 1] = m1 * dx
    if code == st.OK:
        out[st.OUT_SPEED] = max_speed(p, Unew, left)
    return code


stepper.register(ShallowWaterPhysics, primitives=primitives, reconstruct=reconstruct, face_fluxes=face_fluxes,
                 update=update, max_speed=max_speed)
