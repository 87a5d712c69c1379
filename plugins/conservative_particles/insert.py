"""Insertion into a rarefaction gap (Farjoun & Seibold 2009, Sec. 4): once
neighbours are d_max apart, a particle on the interpolant at the midpoint."""

from __future__ import annotations

from numba import njit

from .area import inv_df
from .chain import link_between, new_slot, next_offset
from .layout import CHAR, F_S, F_U, F_X, I_KIND, I_NEXT, I_PREV, M_COUNT, M_INSERTS, M_TAIL
from .schedule import schedule


@njit(cache=True)
def do_insert(st, prm, i, te):
    """A particle at the midpoint of the gap (i, next i) on the interpolant:
    f'(u_m) = (f'(u_i) + f'(u_j))/2 puts it exactly on the similarity profile,
    whose two halves are then the old profile, so the area balance (15) holds."""
    X, U, S = st.F[F_X], st.F[F_U], st.F[F_S]
    KIND, PREV, NEXT = st.I[I_KIND], st.I[I_PREV], st.I[I_NEXT]
    meta = st.meta
    j = NEXT[i]
    xi = X[i] + S[i] * te
    xj = X[j] + S[j] * te + next_offset(st, prm, i)
    m = new_slot(st)
    sm = 0.5 * (S[i] + S[j])
    U[m] = inv_df(prm.flux_kind, prm.flux_a, sm, U[i], U[j])
    S[m] = sm
    X[m] = 0.5 * (xi + xj) - sm * te
    KIND[m] = CHAR
    link_between(PREV, NEXT, m, i, j)
    if not prm.periodic and meta[M_TAIL] == i:
        meta[M_TAIL] = m
    meta[M_COUNT] += 1
    meta[M_INSERTS] += 1
    schedule(st, prm, i, te)
    schedule(st, prm, m, te)
