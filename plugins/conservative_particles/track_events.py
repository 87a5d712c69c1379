"""The events of tracked shocks: creation at a collision, absorption of a
characteristic from either side, and the meeting of two shocks. Each keeps
the area exactly: the area constant Phi0 of the new anchors is carried over
from the old relation (``target_old + Phi_new(X) - Phi_old(X)``), so the
error of a Newton solve for X never accumulates."""

from __future__ import annotations

from numba import njit

from .area import area_coef
from .chain import free_slot, link_between, new_slot, next_offset, prev_offset, unlink
from .layout import (FAIL_SHOCK, F_S, F_U, F_X, I_KIND, I_NEXT, I_PREV, I_QL, I_QR, I_VER, M_ABSORB, M_COUNT, M_HEAD,
                     M_SHOCKMERGE, M_SHOCKS, M_TAIL, P_FLUX_A, P_FLUX_KIND, SHOCK, ST_F, ST_I, ST_META, VIRTUAL)
from .schedule import schedule
from .shocks import commit_shock, recommit_shock, shock_phi_at, shock_target, shock_x


@njit(cache=True)
def create_shock(st, prm, i, te):
    """Colliding characteristics i, j become the virtual particles QL, QR of a
    new tracked shock at the collision point."""
    X, S = st[ST_F][F_X], st[ST_F][F_S]
    KIND, PREV, NEXT = st[ST_I][I_KIND], st[ST_I][I_PREV], st[ST_I][I_NEXT]
    meta = st[ST_META]
    j = NEXT[i]
    off = next_offset(st, prm, i)
    xi = X[i] + S[i] * te
    xj = X[j] + S[j] * te + off
    s = new_slot(st)
    KIND[s] = SHOCK
    p = PREV[i]
    n = NEXT[j]
    was_head_i = meta[M_HEAD] == i
    was_head_j = meta[M_HEAD] == j
    # link s in place of i, j
    link_between(PREV, NEXT, s, p, n)
    if was_head_i:
        meta[M_HEAD] = s
    elif was_head_j:
        meta[M_HEAD] = n
    if meta[M_TAIL] == j:
        meta[M_TAIL] = s
    meta[M_COUNT] -= 1
    X[j] += off  # j into i's (= the shock's) frame
    KIND[i] = VIRTUAL
    KIND[j] = VIRTUAL
    PREV[i] = -1
    NEXT[i] = -1
    PREV[j] = -1
    NEXT[j] = -1
    st[ST_I][I_VER][i] += 1
    st[ST_I][I_VER][j] += 1
    st[ST_I][I_QL][s] = i
    st[ST_I][I_QR][s] = j
    commit_shock(st, prm, s, 0.5 * (xi + xj), te)
    meta[M_SHOCKS] += 1
    if p >= 0:
        schedule(st, prm, p, te)
    schedule(st, prm, s, te)


@njit(cache=True)
def absorb(st, prm, s, c, from_left, te):
    """Characteristic c runs into shock s from the left (c becomes the new QL)
    or from the right (c becomes the new QR)."""
    X = st[ST_F][F_X]
    KIND = st[ST_I][I_KIND]
    q_row = I_QL if from_left else I_QR  # the virtual particle c replaces
    Xe, ul, ur, ok = shock_x(st, prm, s, te)
    if not ok:
        return FAIL_SHOCK
    # the area constant is carried over exactly: PHI_new = target_old + Phi_new(Xe) - Phi_old(Xe)
    # (the difference of the two Phi does not depend on Xe to first order, so the
    # error of the Newton solve for Xe does not accumulate over absorptions)
    target_old = shock_target(st, prm, s, te)
    phi_old = shock_phi_at(st, prm, s, Xe, te)
    off = prev_offset(st, prm, s) if from_left else next_offset(st, prm, s)
    unlink(st, prm, c)
    X[c] += off
    free_slot(st, st[ST_I][q_row][s])
    st[ST_I][q_row][s] = c
    KIND[c] = VIRTUAL
    st[ST_I][I_VER][c] += 1
    recommit_shock(st, prm, s, Xe, te, target_old + shock_phi_at(st, prm, s, Xe, te) - phi_old)
    st[ST_META][M_ABSORB] += 1
    p = st[ST_I][I_PREV][s]  # from the left: the predecessor c had
    if p >= 0:
        schedule(st, prm, p, te)
    schedule(st, prm, s, te)
    return 0


@njit(cache=True)
def merge_shocks(st, prm, s1, s2, te):
    """Shocks s1 < s2 meet: one shock with the left state of s1 and the right state of s2."""
    X = st[ST_F][F_X]
    X1, a1, b1, ok1 = shock_x(st, prm, s1, te)
    X2, a2, b2, ok2 = shock_x(st, prm, s2, te)
    if not (ok1 and ok2):
        return FAIL_SHOCK
    # exact area: the two relations overlap on the interpolant between them (QR1, QL2)
    U, S = st[ST_F][F_U], st[ST_F][F_S]
    off = next_offset(st, prm, s1)
    tg = shock_target(st, prm, s1, te) + shock_target(st, prm, s2, te)
    qr1 = st[ST_I][I_QR][s1]
    ql2 = st[ST_I][I_QL][s2]
    x_qr1 = X[qr1] + S[qr1] * te
    x_ql2 = X[ql2] + S[ql2] * te + off
    tg -= (x_ql2 - x_qr1) * area_coef(prm[P_FLUX_KIND], prm[P_FLUX_A], U[qr1], U[ql2])
    qr2 = st[ST_I][I_QR][s2]
    free_slot(st, qr1)
    free_slot(st, ql2)
    X[qr2] += off
    st[ST_I][I_QR][s1] = qr2
    unlink(st, prm, s2)
    free_slot(st, s2)
    recommit_shock(st, prm, s1, 0.5 * (X1 + X2 + off), te, tg)
    st[ST_META][M_SHOCKMERGE] += 1
    p = st[ST_I][I_PREV][s1]
    if p >= 0:
        schedule(st, prm, p, te)
    schedule(st, prm, s1, te)
    return 0
