"""Shallow water over a bottom, ``h_t + (hu)_x = 0``, ``(hu)_t + (hu^2 + g h^2/2)_x
= -g h b'(x)``: well balanced and depth-preserving, in the shared step (:mod:`.stepper`).

**Scheme.** The hydrostatic reconstruction of Audusse, Bouchut, Bristeau,
Klein & Perthame (SIAM J. Sci. Comput. 25 (2004) 2050-2065), second-order
variant, with the MUSCL-Hancock step of the flat scheme. Each cell has its
mean depth ``h``, velocity ``u`` and free-surface level ``eta``, the level at
which its bed holds ``h`` (:mod:`.bathymetry`: ``eta = h + bbar`` in a wholly
wet cell, the inverse of the storage relation in a partly wet one, the lowest
bed node in a dry one).

1. Slopes ``dh``, ``deta``, ``du`` limited componentwise; faces
   ``h_-+ = h -+ dh/2`` (likewise eta, u) and the face bottoms
   ``z_-+ = eta_-+ - h_-+``. Why these variables: ``h`` limited keeps the
   face depths between neighbouring depths, so >= 0 (positivity); ``eta``
   limited gives ``deta = 0`` for still water (well balance); the bottom
   itself is never limited, it is what the two leave (``dz = deta - dh``).
2. Hancock half step, with the source: ``h_-+ += dm``, ``(hu)_-+ += dq``,
   ``dm = lam/2 (q_- - q_+)``, ``dq = lam/2 ((q_- u_- - q_+ u_+) - g h deta)``:
   the pressure difference ``g (h_-^2 - h_+^2)/2`` plus the centred source
   ``g h (z_- - z_+)`` is ``-g h deta`` exactly (``h = (h_- + h_+)/2``).
   The bed does not move, so the face levels move with the depths.
3. At a face between a left state ``(h_L, u_L, z_L)`` and a right one:
   ``z* = max(z_L, z_R)``, ``h*_L = max(0, h_L - max(0, z_R - z_L))``,
   ``h*_R = max(0, h_R - max(0, z_L - z_R))``; the flux F of the exact
   Riemann solution (or HLL) between ``(h*_L, u_L)`` and ``(h*_R, u_R)``,
   and the pressures ``p_L = g h*_L^2/2``, ``p_R = g h*_R^2/2`` of the two
   star states.
4. Update of cell k (faces k and k+1): ``h' = h - lam (F0_{k+1} - F0_k)``,
   ``(hu)' = hu - lam ((F1_{k+1} - p_L,{k+1}) - (F1_k - p_R,k) + g hbar deta)``,
   ``hbar`` the mean of its two predicted face depths. This is Audusse et
   al.'s update, ``F1 + g (h_face^2 - h*^2)/2`` at each face plus the centred
   source ``g hbar (z_- - z_+)``, regrouped (the face-depth pressures cancel
   against the centred source up to ``g hbar deta``) so that no large terms
   cancel in floating point.

**Lake at rest, discretely.** Still water at ``eta0`` starts with every wet
cell at level ``eta0`` to round-off (the storage relation, :mod:`.bathymetry`)
and every dry cell with all bed nodes at or above ``eta0``. Then (a) every
``deta = 0`` in a wet cell (limited differences of equal levels; at a dry
neighbour the one-sided differences have opposite signs or one is zero) and
``du = 0``, so ``dm = dq = 0``: the predicted faces are the reconstructed
ones; (b) at a face between wet cells both sides have the level ``eta0``, so
``h*_L = h*_R = eta0 - z*`` and ``F = (0, g h*^2/2) = (0, p_L) = (0, p_R)``
(the flux of two equal states at rest is computed as ``0 + g h h/2``, the very
expression of p): both bracketed terms vanish; (c) at a face between a wet
and a dry cell, ``z* >= eta0`` (the dry side's face bottom, a limited value
between levels >= eta0, or its lowest node), so ``h*_L = h*_R = 0``, ``F = 0``,
``p = 0``. So ``h' = h`` and ``(hu)' = 0 - lam (0 - 0 + g hbar 0) = 0``
exactly, and dry cells stay at ``h = 0`` exactly. What round-off does enter
is the level of each cell (``h + bbar`` is ``eta0`` to a few ulps): it makes
``deta`` and the face levels differ in the last bits, hence fluxes of a few
ulps of ``g h^2/2`` per step.

**Positivity.** Face depths ``0 <= h*_{L,R} <= h_{L,R}``, so the first-order
scheme (all slopes zero) is the hydrostatic reconstruction with a positive
Riemann flux, whose depths stay >= 0 under the CFL condition (Audusse et al.,
theorem 2.1). A second-order cell whose new depth would be negative is
reconstructed piecewise constant (with its neighbours) and the step redone,
as in the flat scheme; dry cells (``h <= dry``) are piecewise constant with
``u = 0``.

**Source accounting.** Summing the update over the cells, the numerical
fluxes telescope to the boundary fluxes; what is left is the bottom force the
scheme applied, ``sum_k s_k`` with ``s_k = p_L,{k+1} - p_R,k - g hbar_k
deta_k`` (the face-pressure terms and the centred source). The update writes
it to ``out`` after the totals; the driver integrates it in time
(``source_momentum`` in the history).
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numba import njit

from . import status as st
from . import stepper
from .boundaries import PERIODIC, flag_bad_cell
from .kernels_shallow_water import EXACT, depth_status, max_speed
from .limiters import limited_slope
from .riemann_shallow_water import exact_flux, hll_flux


class ShallowWaterBottomPhysics(NamedTuple):
    g: float
    dry: float         # a depth at or below this is a dry bed
    flux: int          # EXACT or HLL
    bbar: np.ndarray   # the bed of every column (see bathymetry.Bed)
    hfull: np.ndarray
    start: np.ndarray
    beta: np.ndarray
    wcum: np.ndarray
    mcum: np.ndarray
    vcum: np.ndarray
    eta: np.ndarray    # work, per column: the level
    zl: np.ndarray     # work, per column: the bottom at its left and right faces
    zr: np.ndarray
    tilt: np.ndarray   # work, per column: g hbar deta
    pl: np.ndarray     # work, per face: g h*^2/2 of the left and right star states
    pr: np.ndarray


def make_physics(g: float, dry: float, flux: int, bed) -> ShallowWaterBottomPhysics:
    """The physics of a bed (:class:`.bathymetry.Bed`) with its work arrays."""
    N = len(bed.bbar)
    work = [np.zeros(N) for _ in range(6)]
    return ShallowWaterBottomPhysics(float(g), float(dry), int(flux), *bed, *work)


@njit(error_model="numpy")
def level(p, k, h):
    """The level of column k holding mean depth h (the storage relation's inverse)."""
    if h >= p.hfull[k]:
        return h + p.bbar[k]
    s = p.start[k]
    if h <= 0.0:
        return p.beta[s]
    last = p.start[k + 1] - 2  # the last segment [beta_j, beta_{j+1}] below the highest node
    j = s
    while j < last and p.vcum[j + 1] <= h:
        j += 1
    return (h + p.mcum[j]) / p.wcum[j]


@njit(error_model="numpy")
def primitives(p, U, W):
    """W = (h, u) from U = (h, hu) in every column, u = 0 where h <= dry; the levels."""
    for i in range(U.shape[1]):
        h = U[0, i]
        W[0, i] = h
        W[1, i] = U[1, i] / h if h > p.dry else 0.0
        p.eta[i] = level(p, i, h)


@njit(error_model="numpy")
def reconstruct(p, U, W, WL, WR, low, lam, limiter):
    """Half-step face values of cells 1 .. N-2 (steps 1-2 of the module docstring);
    dry or flagged cells, and cells whose half step would drain a face depth
    below half its value, are piecewise constant."""
    g = p.g
    dry = p.dry
    eta = p.eta
    for k in range(1, W.shape[1] - 1):
        h0 = W[0, k]
        u0 = W[1, k]
        e0 = eta[k]
        if low[k] == 0 and h0 > dry:
            dh = limited_slope(limiter, h0 - W[0, k - 1], W[0, k + 1] - h0)
            de = limited_slope(limiter, e0 - eta[k - 1], eta[k + 1] - e0)
            du = limited_slope(limiter, u0 - W[1, k - 1], W[1, k + 1] - u0)
            hl = h0 - 0.5 * dh
            hr = h0 + 0.5 * dh
            ul = u0 - 0.5 * du
            ur = u0 + 0.5 * du
            ql = hl * ul
            qr = hr * ur
            dm = 0.5 * lam * (ql - qr)
            dq = 0.5 * lam * ((ql * ul - qr * ur) - g * h0 * de)
            hl2 = hl + dm
            hr2 = hr + dm
            if hl2 > dry and hr2 > dry and hl2 >= 0.5 * hl and hr2 >= 0.5 * hr:
                WL[0, k] = hl2
                WR[0, k] = hr2
                WL[1, k] = (ql + dq) / hl2
                WR[1, k] = (qr + dq) / hr2
                p.zl[k] = (e0 - 0.5 * de) - hl
                p.zr[k] = (e0 + 0.5 * de) - hr
                p.tilt[k] = g * (h0 + dm) * de
                continue
            low[k] = 1
        WL[0, k] = h0
        WR[0, k] = h0
        WL[1, k] = u0
        WR[1, k] = u0
        p.zl[k] = e0 - h0
        p.zr[k] = e0 - h0
        p.tilt[k] = 0.0


@njit(error_model="numpy")
def face_fluxes(p, WL, WR, F, left, right):
    """Hydrostatic face states, their exact or HLL fluxes and star pressures at the faces 2 .. N-2."""
    exact = p.flux == EXACT
    g = p.g
    N = WL.shape[1]
    for k in range(2, N - 1):
        zm = p.zr[k - 1]
        zp = p.zl[k]
        hm = max(0.0, WR[0, k - 1] - max(0.0, zp - zm))
        hp = max(0.0, WL[0, k] - max(0.0, zm - zp))
        if exact:
            f0, f1 = exact_flux(hm, WR[1, k - 1], hp, WL[1, k], g, p.dry)
        else:
            f0, f1 = hll_flux(hm, WR[1, k - 1], hp, WL[1, k], g, p.dry)
        F[0, k] = f0
        F[1, k] = f1
        p.pl[k] = 0.5 * g * hm * hm
        p.pr[k] = 0.5 * g * hp * hp
    if left == PERIODIC:  # face N-2 is face 2 (the driver copies F; the pressures go with it)
        p.pl[N - 2] = p.pl[2]
        p.pr[N - 2] = p.pr[2]


@njit(error_model="numpy")
def update(p, U, Unew, F, low, lam, dx, left, out):
    """Update of the interior (step 4), its totals, the bottom force applied
    ``sum_k s_k`` (in ``out`` after the totals) and the largest wave speed; a
    negative or non-finite new cell marks itself and its neighbours first
    order; returns the first bad status."""
    N = U.shape[1]
    code = st.OK
    m0 = 0.0
    m1 = 0.0
    force = 0.0
    out[st.OUT_BAD_CELL] = -1.0
    for k in range(2, N - 2):
        h = U[0, k] - lam * (F[0, k + 1] - F[0, k])
        q = U[1, k] - lam * ((F[1, k + 1] - p.pl[k + 1]) - (F[1, k] - p.pr[k]) + p.tilt[k])
        Unew[0, k] = h
        Unew[1, k] = q
        m0 += h
        m1 += q
        force += (p.pl[k + 1] - p.pr[k]) - p.tilt[k]
        bad = depth_status(h, q)
        if bad != st.OK:
            code = flag_bad_cell(code, bad, k, low, out)
    out[st.OUT_TOTALS] = m0 * dx
    out[st.OUT_TOTALS + 1] = m1 * dx
    out[st.OUT_TOTALS + 2] = force
    if code == st.OK:
        out[st.OUT_SPEED] = max_speed(p, Unew, left)
    return code


stepper.register(ShallowWaterBottomPhysics, primitives=primitives, reconstruct=reconstruct,
                 face_fluxes=face_fluxes, update=update, max_speed=max_speed)
