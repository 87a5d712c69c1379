"""The particle state (:mod:`.layout`), built from initial particles, grown
on demand, and the per-sample kernels that read it: total area on the domain,
extraction in list order, inflow at open ends, the run between samples."""

from __future__ import annotations

import numpy as np
from numba import njit

from pmbench.models.fluxes import df_array

from .area import area_coef, partial_area
from .chain import charlike, kahan_add, left_char, new_slot, next_offset, right_char
from .events import run_events
from .layout import (CHAR, DEAD, FM_INFLOW, FM_SIZE, F_ROWS, F_S, F_U, F_X, I_FREE, I_KIND, I_NEXT, I_PREV, I_QL, I_QR,
                     I_ROWS, I_VER, M_COUNT, M_FREE, M_HEAD, M_INFLOW_INS, M_SIZE, M_TAIL, M_USED, P_A, P_B, P_D_MAX,
                     P_FLUX_A, P_FLUX_KIND, P_LENGTH, P_PERIODIC, RUN_DONE, RUN_SPACE, ST_F, ST_FMETA, ST_HEAP, ST_I,
                     ST_META)
from .schedule import schedule
from .shocks import elem_x, shock_x


def build_state(x, u, kinds, flux, periodic: bool, capacity: int | None = None) -> tuple:
    """A linked list of characteristic particles at t = 0, sorted by x."""
    n = len(x)
    cap = int(capacity or max(64, 2 * n + 64))
    F = np.zeros((F_ROWS, cap))
    F[F_X, :n] = x
    F[F_U, :n] = u
    F[F_S, :n] = df_array(flux.kind, float(flux.a), np.ascontiguousarray(u, dtype=np.float64))
    I = np.full((I_ROWS, cap), -1, dtype=np.int64)  # noqa: E741
    I[I_KIND, :] = DEAD
    I[I_KIND, :n] = kinds
    I[I_PREV, 1:n] = np.arange(n - 1)
    I[I_NEXT, : n - 1] = np.arange(1, n)
    if periodic:
        I[I_PREV, 0] = n - 1
        I[I_NEXT, n - 1] = 0
    I[I_VER, :] = 0
    I[I_FREE, :] = 0
    meta = np.zeros(M_SIZE, dtype=np.int64)
    meta[M_HEAD] = 0
    meta[M_TAIL] = n - 1
    meta[M_COUNT] = n
    meta[M_USED] = n
    fmeta = np.zeros(FM_SIZE)
    return (F, I, np.zeros((2 * cap, 4)), meta, fmeta)  # blocks ST_F, ST_I, ST_HEAP, ST_META, ST_FMETA


def grow(st: tuple) -> tuple:
    """Twice the element capacity and twice the heap capacity (contents kept)."""
    cap = st[ST_F].shape[1]
    F2 = np.zeros((F_ROWS, 2 * cap))
    F2[:, :cap] = st[ST_F]
    I2 = np.full((I_ROWS, 2 * cap), -1, dtype=np.int64)
    I2[:, :cap] = st[ST_I]
    I2[I_KIND, cap:] = DEAD
    I2[I_VER, cap:] = 0
    I2[I_FREE, cap:] = 0
    H2 = np.zeros((2 * st[ST_HEAP].shape[0], 4))
    H2[: st[ST_HEAP].shape[0]] = st[ST_HEAP]
    return (F2, I2, H2, st[ST_META], st[ST_FMETA])


@njit(cache=True)
def domain_area(st, prm, t):
    """int_a^b u_h dx at time t: the interpolants between consecutive elements
    (a tracked shock cuts the interpolants of its two sides), clipped to
    [a, b] on an open domain (constant states beyond the ends of the list);
    on a periodic domain the list covers exactly one period."""
    X, U, S = st[ST_F][F_X], st[ST_F][F_U], st[ST_F][F_S]
    KIND, NEXT, QL, QR = st[ST_I][I_KIND], st[ST_I][I_NEXT], st[ST_I][I_QL], st[ST_I][I_QR]
    meta = st[ST_META]
    kind, fa, periodic = prm[P_FLUX_KIND], prm[P_FLUX_A], prm[P_PERIODIC]
    a, b = prm[P_A], prm[P_B]
    head = meta[M_HEAD]
    Lp = prm[P_LENGTH] if periodic else 0.0
    total = 0.0
    comp = 0.0  # Kahan compensation
    e = head
    corr = 0.0  # frame correction of e relative to the head frame
    xe = X[e] + S[e] * t if charlike(KIND[e]) else elem_x(st, prm, e, t)  # else: a tracked shock
    if not periodic:
        # constant state left of the list
        c = left_char(st, e)
        if xe > a:
            total, comp = kahan_add(total, comp, (min(xe, b) - a) * U[c])
    for _ in range(meta[M_COUNT]):
        n = NEXT[e]
        if n < 0:
            break
        cn = corr + (Lp if n == head else 0.0)
        xn = (X[n] + S[n] * t if charlike(KIND[n]) else elem_x(st, prm, n, t)) + cn
        A = e if charlike(KIND[e]) else QR[e]
        B = n if charlike(KIND[n]) else QL[n]
        # the interpolant's end points in the frame of e (+corr): A is in e's frame, B in n's
        xa = X[A] + S[A] * t + corr
        xb = X[B] + S[B] * t + cn
        lo = xe
        hi = xn
        if not periodic:
            lo = max(lo, a)
            hi = min(hi, b)
        if hi > lo:
            if lo == xa and hi == xb:
                total, comp = kahan_add(total, comp, (xb - xa) * area_coef(kind, fa, U[A], U[B]))
            elif U[A] == U[B]:
                total, comp = kahan_add(total, comp, (hi - lo) * U[A])
            else:
                piece = partial_area(kind, fa, hi, xa, U[A], S[A], xb, U[B], S[B]) - partial_area(
                    kind, fa, lo, xa, U[A], S[A], xb, U[B], S[B])
                total, comp = kahan_add(total, comp, piece)
        e = n
        xe = xn
        corr = cn
        if periodic and e == head:
            break
    if not periodic:
        c = right_char(st, e)
        if xe < b:
            total, comp = kahan_add(total, comp, (b - max(xe, a)) * U[c])
    return total



@njit(cache=True)
def extract(st, prm, t):
    """The list in order from the head at time t, positions increasing
    (unwrapped across the period): per element its kind, position, left and
    right value, and per gap the interpolant (xa, ua, sa, xb, ub, sb)."""
    X, U, S = st[ST_F][F_X], st[ST_F][F_U], st[ST_F][F_S]
    KIND, NEXT = st[ST_I][I_KIND], st[ST_I][I_NEXT]
    meta = st[ST_META]
    n = meta[M_COUNT]
    kinds = np.empty(n, dtype=np.int64)
    pos = np.empty(n)
    ul = np.empty(n)
    ur = np.empty(n)
    gap = np.empty((n, 6))
    head = meta[M_HEAD]
    e = head
    corr = 0.0
    m = 0
    for k in range(n):
        kinds[k] = KIND[e]
        if charlike(KIND[e]):
            pos[k] = X[e] + S[e] * t + corr
            ul[k] = U[e]
            ur[k] = U[e]
        else:
            X_, l_, r_, ok = shock_x(st, prm, e, t)
            pos[k] = X_ + corr
            ul[k] = l_
            ur[k] = r_
        m = k + 1
        nn = NEXT[e]
        if nn < 0:
            break
        cn = corr + next_offset(st, prm, e)
        A = right_char(st, e)
        B = left_char(st, nn)
        gap[k, 0] = X[A] + S[A] * t + corr
        gap[k, 1] = U[A]
        gap[k, 2] = S[A]
        gap[k, 3] = X[B] + S[B] * t + cn
        gap[k, 4] = U[B]
        gap[k, 5] = S[B]
        e = nn
        corr = cn
        if e == head:
            break
    return kinds[:m], pos[:m], ul[:m], ur[:m], gap[:m]


@njit(cache=True)
def fill_ends(st, prm, t, h):
    """Inflow of the boundary state: where the list has moved into an open
    domain, particles of the end value are added at spacing h up to and
    beyond the boundary (the state there is constant, so the area is
    unchanged). Returns the number added, or -1 when the arrays are full."""
    X, U, S = st[ST_F][F_X], st[ST_F][F_U], st[ST_F][F_S]
    KIND, PREV, NEXT = st[ST_I][I_KIND], st[ST_I][I_PREV], st[ST_I][I_NEXT]
    meta = st[ST_META]
    cap = X.shape[0]
    a, b = prm[P_A], prm[P_B]
    added = 0
    for side in range(2):
        for guard in range(1000000):
            if meta[M_FREE] + (cap - meta[M_USED]) < 64:
                return -1
            e = meta[M_HEAD] if side == 0 else meta[M_TAIL]
            if not charlike(KIND[e]):
                break
            xe = X[e] + S[e] * t
            if side == 0:
                if xe - a < prm[P_D_MAX]:
                    break
                xn = xe - h
            else:
                if b - xe < prm[P_D_MAX]:
                    break
                xn = xe + h
            m = new_slot(st)
            U[m] = U[e]
            S[m] = S[e]
            X[m] = xn - S[m] * t
            KIND[m] = CHAR
            if side == 0:
                PREV[m] = -1
                NEXT[m] = e
                PREV[e] = m
                meta[M_HEAD] = m
                schedule(st, prm, m, t)
            else:
                PREV[m] = e
                NEXT[m] = -1
                NEXT[e] = m
                meta[M_TAIL] = m
                schedule(st, prm, e, t)
            meta[M_COUNT] += 1
            meta[M_INFLOW_INS] += 1
            added += 1
    return added


@njit(cache=True)
def run_samples(st, prm, infl, times, k0, k1, h, mass, inflow, count):
    """Advance through the sample times ``times[k0:k1]`` (events, then the
    inflow of the boundary state at open ends) and record at each the area on
    the domain, the cumulative inflow and the number of list elements.
    Returns (code, k): RUN_DONE and k1, or RUN_SPACE / RUN_FAIL and the
    sample not finished (call again after growing the arrays)."""
    for k in range(k0, k1):
        code = run_events(st, prm, infl, times[k])
        if code != RUN_DONE:
            return code, k
        if not prm[P_PERIODIC] and fill_ends(st, prm, times[k], h) < 0:
            return RUN_SPACE, k
        mass[k] = domain_area(st, prm, times[k])
        inflow[k] = st[ST_FMETA][FM_INFLOW]
        count[k] = st[ST_META][M_COUNT]
    return RUN_DONE, k1
