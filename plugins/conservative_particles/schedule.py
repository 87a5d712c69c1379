"""The next event of each neighbouring pair, pushed onto the heap with the
pair's current version (a changed pair bumps the version: the old entry
becomes stale). Characteristic pairs: collision time (3, 4)
``-(x_j - x_i)/(f'(u_j) - f'(u_i))`` or the time the gap reaches d_max."""

from __future__ import annotations

from numba import njit

from .chain import charlike
from .heap import heap_push
from .layout import EV_COLLIDE, EV_INSERT, F_S, F_X, I_KIND, I_NEXT, I_VER, INF, M_COUNT, M_HEAD, M_PUSHES
from .shocks import predict_meet


@njit(cache=True, inline='always')
def pair_event(st, prm, i, t_now):
    """(time, type) of the next event of the pair (i, next(i))."""
    X, S = st.F[F_X], st.F[F_S]
    KIND, NEXT = st.I[I_KIND], st.I[I_NEXT]
    j = NEXT[i]
    if j < 0:
        return INF, 0
    if charlike(KIND[i]) and charlike(KIND[j]):
        off = prm.length if (prm.periodic and j == st.meta[M_HEAD]) else 0.0
        dX = X[j] + off - X[i]
        ds = S[j] - S[i]
        if ds < 0.0:
            tc = -dX / ds
            return (tc if tc > t_now else t_now), EV_COLLIDE
        if ds > 0.0:
            ti = (prm.d_max - dX) / ds
            return (ti if ti > t_now else t_now), EV_INSERT
        return INF, 0
    return INF, 0


@njit(cache=True)
def schedule(st, prm, i, t_now):
    """Invalidate the pending event of the pair (i, next(i)) and push the new one."""
    if i < 0:
        return
    KIND, NEXT, VER = st.I[I_KIND], st.I[I_NEXT], st.I[I_VER]
    meta = st.meta
    VER[i] += 1
    if KIND[i] < 0 or NEXT[i] < 0:
        return
    j = NEXT[i]
    if charlike(KIND[i]) and charlike(KIND[j]):
        te, ty = pair_event(st, prm, i, t_now)
    else:
        te, ty = predict_meet(st, prm, i, j, t_now, prm.t_end)
    if ty != 0 and te <= prm.t_end:
        heap_push(st.heap, meta, te, i, VER[i], ty)
        meta[M_PUSHES] += 1


@njit(cache=True)
def schedule_all(st, prm, t_now):
    """Schedule every pair of the list (at the start of a run)."""
    NEXT = st.I[I_NEXT]
    meta = st.meta
    i = meta[M_HEAD]
    for _ in range(meta[M_COUNT]):
        schedule(st, prm, i, t_now)
        i = NEXT[i]
        if i < 0 or i == meta[M_HEAD]:
            break
