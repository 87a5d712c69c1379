"""The next event of each neighbouring pair, pushed onto the heap with the
pair's current version (a changed pair bumps the version: the old entry
becomes stale). Characteristic pairs: collision time (3, 4)
``-(x_j - x_i)/(f'(u_j) - f'(u_i))`` or the time the gap reaches d_max."""

from __future__ import annotations

from numba import njit

from .chain import charlike
from .heap import heap_push
from .layout import (EV_COLLIDE, EV_INSERT, F_S, F_X, INF, I_KIND, I_NEXT, I_VER, M_COUNT, M_HEAD, M_PUSHES, P_D_MAX,
                     P_LENGTH, P_PERIODIC, P_T_END, ST_F, ST_HEAP, ST_I, ST_META)
from .shocks import predict_meet


@njit(cache=True, inline='always')
def pair_event(st, prm, i, t_now):
    """(time, type) of the next event of the pair (i, next(i))."""
    X, S = st[ST_F][F_X], st[ST_F][F_S]
    KIND, NEXT = st[ST_I][I_KIND], st[ST_I][I_NEXT]
    j = NEXT[i]
    if j < 0:
        return INF, 0
    if charlike(KIND[i]) and charlike(KIND[j]):
        off = prm[P_LENGTH] if (prm[P_PERIODIC] and j == st[ST_META][M_HEAD]) else 0.0
        dX = X[j] + off - X[i]
        ds = S[j] - S[i]
        if ds < 0.0:
            tc = -dX / ds
            return (tc if tc > t_now else t_now), EV_COLLIDE
        if ds > 0.0:
            ti = (prm[P_D_MAX] - dX) / ds
            return (ti if ti > t_now else t_now), EV_INSERT
        return INF, 0
    return INF, 0


@njit(cache=True)
def schedule(st, prm, i, t_now):
    """Invalidate the pending event of the pair (i, next(i)) and push the new one."""
    if i < 0:
        return
    VER = st[ST_I][I_VER]
    meta = st[ST_META]
    VER[i] += 1
    # rows read in place (a row view held across the calls below costs)
    if st[ST_I][I_KIND][i] < 0 or st[ST_I][I_NEXT][i] < 0:
        return
    j = st[ST_I][I_NEXT][i]
    if charlike(st[ST_I][I_KIND][i]) and charlike(st[ST_I][I_KIND][j]):
        te, ty = pair_event(st, prm, i, t_now)
    else:
        te, ty = predict_meet(st, prm, i, j, t_now, prm[P_T_END])
    if ty != 0 and te <= prm[P_T_END]:
        heap_push(st[ST_HEAP], meta, te, i, VER[i], ty)
        meta[M_PUSHES] += 1


@njit(cache=True)
def schedule_all(st, prm, t_now):
    """Schedule every pair of the list (at the start of a run)."""
    meta = st[ST_META]
    i = meta[M_HEAD]
    for _ in range(meta[M_COUNT]):
        schedule(st, prm, i, t_now)
        i = st[ST_I][I_NEXT][i]
        if i < 0 or i == meta[M_HEAD]:
            break
