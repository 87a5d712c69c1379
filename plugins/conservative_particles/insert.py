"""Insertion into a rarefaction gap (Farjoun & Seibold 2009, Sec. 4): once
neighbours are d_max apart, a particle on the interpolant at the midpoint."""

from __future__ import annotations

from numba import njit

from .area import inv_df
from .chain import link_between, new_slot
from .layout import (CHAR, F_S, F_U, F_X, I_KIND, I_NEXT, I_PREV, M_COUNT, M_HEAD, M_INSERTS, M_TAIL, P_FLUX_A,
                     P_FLUX_KIND, P_LENGTH, P_PERIODIC, ST_F, ST_I, ST_META)
from .schedule import schedule


@njit(cache=True)
def do_insert(st, prm, i, te):
    """A particle at the midpoint of the gap (i, next i) on the interpolant:
    f'(u_m) = (f'(u_i) + f'(u_j))/2 puts it exactly on the similarity profile,
    whose two halves are then the old profile, so the area balance (15) holds."""
    X, U, S = st[ST_F][F_X], st[ST_F][F_U], st[ST_F][F_S]
    KIND, PREV, NEXT = st[ST_I][I_KIND], st[ST_I][I_PREV], st[ST_I][I_NEXT]
    meta = st[ST_META]
    j = NEXT[i]
    xi = X[i] + S[i] * te
    xj = X[j] + S[j] * te + (prm[P_LENGTH] if (prm[P_PERIODIC] and j == meta[M_HEAD]) else 0.0)  # next_offset
    m = new_slot(st)
    sm = 0.5 * (S[i] + S[j])
    U[m] = inv_df(prm[P_FLUX_KIND], prm[P_FLUX_A], sm, U[i], U[j])
    S[m] = sm
    X[m] = 0.5 * (xi + xj) - sm * te
    KIND[m] = CHAR
    link_between(PREV, NEXT, m, i, j)
    if not prm[P_PERIODIC] and meta[M_TAIL] == i:
        meta[M_TAIL] = m
    meta[M_COUNT] += 1
    meta[M_INSERTS] += 1
    schedule(st, prm, i, te)
    schedule(st, prm, m, te)
