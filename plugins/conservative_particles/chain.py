"""The list of elements and its bookkeeping: slots, links, neighbours,
frames of a periodic list, and the compensated inflow sum, over the state of
:mod:`.layout`. The small helpers are inlined (``inline='always'``): a numba
call that passes the state tuple costs ~100 ns, more than what they do.

A kernel names the rows it works on at its top (``NEXT = st[ST_I][I_NEXT]``,
a view). A small, hot one that calls other kernels (``schedule``,
``new_slot``, the shock events) reads its rarely used rows in place instead
(``st[ST_I][I_VER][m] += 1``): ``schedule`` ran measurably slower with them
held in locals across its calls (a view is reference counted while it lives)."""

from __future__ import annotations

from numba import njit

from .layout import (CHAR, DEAD, FM_INFLOW, FM_INFLOW_C, F_S, F_X, INFL, INFL_SHOCK, I_FREE, I_KIND, I_NEXT, I_PREV,
                     I_QL, I_QR, I_VER, MERGED, M_COUNT, M_FREE, M_HEAD, M_TAIL, M_USED, P_LENGTH, P_PERIODIC, ST_F,
                     ST_I, ST_META)


@njit(cache=True, inline='always')
def charlike(k):
    """Whether kind k moves on a characteristic (every kind but SHOCK, VIRTUAL, DEAD)."""
    return k == CHAR or k == MERGED or k == INFL or k == INFL_SHOCK


@njit(cache=True, inline='always')
def new_slot(st):
    """A free slot (from the free stack, else the next unused one), a CHAR with no links."""
    KIND, FREE = st[ST_I][I_KIND], st[ST_I][I_FREE]
    meta = st[ST_META]
    if meta[M_FREE] > 0:
        meta[M_FREE] -= 1
        i = FREE[meta[M_FREE]]
    else:
        i = meta[M_USED]
        meta[M_USED] += 1
    KIND[i] = CHAR
    st[ST_I][I_QL][i] = -1
    st[ST_I][I_QR][i] = -1
    st[ST_I][I_PREV][i] = -1
    st[ST_I][I_NEXT][i] = -1
    return i


@njit(cache=True, inline='always')
def free_slot(st, i):
    """Slot i back on the free stack (its pending events become stale)."""
    KIND, VER, FREE = st[ST_I][I_KIND], st[ST_I][I_VER], st[ST_I][I_FREE]
    meta = st[ST_META]
    KIND[i] = DEAD
    VER[i] += 1
    FREE[meta[M_FREE]] = i
    meta[M_FREE] += 1


@njit(cache=True, inline='always')
def next_offset(st, prm, i):
    """+L when the successor of i is the head of a periodic list (the wrap pair)."""
    if prm[P_PERIODIC] and st[ST_I][I_NEXT][i] == st[ST_META][M_HEAD]:
        return prm[P_LENGTH]
    return 0.0


@njit(cache=True, inline='always')
def prev_offset(st, prm, i):
    """-L when i is the head of a periodic list (its predecessor lies one period on)."""
    if prm[P_PERIODIC] and i == st[ST_META][M_HEAD]:
        return -prm[P_LENGTH]
    return 0.0


@njit(cache=True, inline='always')
def cpos(st, c, t):
    """Position of a characteristic (list or virtual) particle at time t."""
    return st[ST_F][F_X][c] + st[ST_F][F_S][c] * t


@njit(cache=True, inline='always')
def right_char(st, e):
    """The characteristic particle that defines the interpolant right of element e."""
    return e if charlike(st[ST_I][I_KIND][e]) else st[ST_I][I_QR][e]


@njit(cache=True, inline='always')
def left_char(st, e):
    """The characteristic particle that defines the interpolant left of element e."""
    return e if charlike(st[ST_I][I_KIND][e]) else st[ST_I][I_QL][e]


@njit(cache=True, inline='always')
def kahan_add(total, comp, v):
    """(total + v, compensation): one step of Kahan's compensated summation."""
    y = v - comp
    t = total + y
    return t, (t - total) - y


@njit(cache=True)
def add_inflow(fmeta, v):
    """Compensated (Kahan) accumulation of the inflow: thousands of small
    boundary-flux increments stay exact to round-off of the total."""
    fmeta[FM_INFLOW], fmeta[FM_INFLOW_C] = kahan_add(fmeta[FM_INFLOW], fmeta[FM_INFLOW_C], v)


@njit(cache=True, inline='always')
def link_between(PREV, NEXT, m, p, n):
    """Link element m between p and n (either may be -1: an open end) in the
    list of the rows PREV, NEXT (passed, not read from the state, so that a
    caller's views are reused)."""
    PREV[m] = p
    NEXT[m] = n
    if p >= 0:
        NEXT[p] = m
    if n >= 0:
        PREV[n] = m


@njit(cache=True)
def unlink(st, prm, e):
    """Remove e from the list (not freed)."""
    PREV, NEXT = st[ST_I][I_PREV], st[ST_I][I_NEXT]
    meta = st[ST_META]
    p = PREV[e]
    n = NEXT[e]
    if p >= 0:
        NEXT[p] = n
    if n >= 0:
        PREV[n] = p
    if meta[M_HEAD] == e:
        meta[M_HEAD] = n
    if meta[M_TAIL] == e:
        meta[M_TAIL] = p
    meta[M_COUNT] -= 1
    PREV[e] = -1
    NEXT[e] = -1
