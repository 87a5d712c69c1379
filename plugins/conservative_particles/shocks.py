"""Tracked shocks (choice A; Farjoun & Seibold, arXiv:1001.2840): a shock is
an element at position X whose left state is the similarity interpolant
between the characteristic A (right-facing character of its predecessor) and
the virtual particle QL that entered it last, its right state the interpolant
between QR and B. Instead of integrating dX/dt = [f]/[u] with an ODE solver,
X is the root of the integrated relation

    Phi(X, t) = int_{x_A}^{X} u_l dx + int_{X}^{x_B} u_r dx = Phi0 + (g(u_B) - g(u_A)) (t - t0),

(d/dt Phi = g(u_B) - g(u_A) exactly when X moves at the Rankine-Hugoniot
speed, g = u f' - f), so the shock path is exact to round-off and the area is
conserved by construction. Meeting times with neighbours: Newton in t with an
Illinois bracket, or a safe re-check time."""

from __future__ import annotations

from numba import njit

from pmbench.models.fluxes import df, f

from .area import area_coef, g_of, interp_value
from .chain import charlike, cpos, left_char, next_offset, prev_offset, right_char
from .layout import (EV_MEET, EV_RECHECK, F_PHI, F_S, F_T0, F_TS, F_U, F_X, INF, I_KIND, I_NEXT, I_PREV, I_QL, I_QR,
                     P_D_MAX, P_FLUX_A, P_FLUX_KIND, ST_F, ST_I)


@njit(cache=True)
def shock_anchors(st, prm, sid, t):
    """(A, xA, QL, xql, QR, xqr, B, xB) at time t in the frame of shock sid.

    The left state is the interpolant between A (the right-facing
    characteristic of the predecessor) and the virtual particle QL; the
    right state the interpolant between QR and B."""
    PREV, NEXT = st[ST_I][I_PREV], st[ST_I][I_NEXT]
    ql = st[ST_I][I_QL][sid]
    qr = st[ST_I][I_QR][sid]
    p = PREV[sid]
    if p >= 0:
        A = right_char(st, p)
        xA = cpos(st, A, t) + prev_offset(st, prm, sid)
    else:
        A = ql
        xA = cpos(st, A, t)
    n = NEXT[sid]
    if n >= 0:
        B = left_char(st, n)
        xB = cpos(st, B, t) + next_offset(st, prm, sid)
    else:
        B = qr
        xB = cpos(st, B, t)
    return A, xA, ql, cpos(st, ql, t), qr, cpos(st, qr, t), B, xB


@njit(cache=True)
def shock_states(st, prm, X, A, xA, ql, xql, qr, xqr, B, xB):
    """(u_l, u_r) of a shock at position X: the two interpolants evaluated there."""
    U, S = st[ST_F][F_U], st[ST_F][F_S]
    kind, fa = prm[P_FLUX_KIND], prm[P_FLUX_A]
    ul = interp_value(kind, fa, X, xA, U[A], S[A], xql, U[ql], S[ql])
    ur = interp_value(kind, fa, X, xqr, U[qr], S[qr], xB, U[B], S[B])
    return ul, ur


@njit(cache=True)
def shock_phi(st, prm, X, A, xA, ql, xql, qr, xqr, B, xB):
    """Phi(X) = int_{xA}^{X} u_left + int_{X}^{xB} u_right (signed)."""
    U = st[ST_F][F_U]
    kind, fa = prm[P_FLUX_KIND], prm[P_FLUX_A]
    ul, ur = shock_states(st, prm, X, A, xA, ql, xql, qr, xqr, B, xB)
    return (X - xA) * area_coef(kind, fa, U[A], ul) + (xB - X) * area_coef(kind, fa, ur, U[B]), ul, ur


@njit(cache=True)
def rh_speed(kind, fa, ul, ur):
    """Rankine-Hugoniot speed [f]/[u] (f' at the mean for nearly equal states)."""
    d = ul - ur
    if abs(d) <= 1e-9 * (1.0 + abs(ul) + abs(ur)):
        return df(kind, fa, 0.5 * (ul + ur))
    return (f(kind, fa, ul) - f(kind, fa, ur)) / d


@njit(cache=True, inline='always')
def area_target(st, prm, sid, A, B, t):
    """PHI0 + (g(u_B) - g(u_A)) (t - T0): the area between the anchors A, B of shock sid at t."""
    U = st[ST_F][F_U]
    kind, fa = prm[P_FLUX_KIND], prm[P_FLUX_A]
    return st[ST_F][F_PHI][sid] + (g_of(kind, fa, U[B]) - g_of(kind, fa, U[A])) * (t - st[ST_F][F_T0][sid])


@njit(cache=True)
def shock_x(st, prm, sid, t):
    """Position of tracked shock sid at time t from area conservation:
    Phi(X, t) = PHI0 + (g(u_B) - g(u_A)) (t - T0); Newton safeguarded by
    bisection (dPhi/dX = u_l - u_r). Returns (X, u_l, u_r, ok)."""
    A, xA, ql, xql, qr, xqr, B, xB = shock_anchors(st, prm, sid, t)
    target = area_target(st, prm, sid, A, B, t)
    X = st[ST_F][F_X][sid] + st[ST_F][F_S][sid] * (t - st[ST_F][F_TS][sid])
    span = abs(xB - xA) + abs(xql - xqr) + 1e-300
    lo = -INF
    hi = INF
    sgn = 0.0
    ul = 0.0
    ur = 0.0
    scale = 1e-15 * (1.0 + abs(X) + span)
    for it in range(200):
        phi, ul, ur = shock_phi(st, prm, X, A, xA, ql, xql, qr, xqr, B, xB)
        r = phi - target
        d = ul - ur
        if sgn == 0.0:
            sgn = 1.0 if d > 0.0 else -1.0
        if r == 0.0:
            return X, ul, ur, True
        if r * sgn > 0.0:
            hi = min(hi, X)
        else:
            lo = max(lo, X)
        if d != 0.0 and (d > 0.0) == (sgn > 0.0):
            Xn = X - r / d
        else:
            Xn = X - sgn * span * (1.0 if r * sgn > 0.0 else -1.0)
        if not (Xn > lo and Xn < hi):
            if lo > -INF and hi < INF:
                Xn = 0.5 * (lo + hi)
            elif lo > -INF:
                Xn = lo + span
            else:
                Xn = hi - span
        if abs(Xn - X) <= scale or (hi - lo) <= scale:
            X = Xn
            ul, ur = shock_states(st, prm, X, A, xA, ql, xql, qr, xqr, B, xB)
            return X, ul, ur, True
        X = Xn
    return X, ul, ur, False


@njit(cache=True)
def shock_target(st, prm, sid, t):
    """PHI0 + (g(u_B) - g(u_A)) (t - T0): the area between the anchors of shock sid at t."""
    A, xA, ql, xql, qr, xqr, B, xB = shock_anchors(st, prm, sid, t)
    return area_target(st, prm, sid, A, B, t)


@njit(cache=True)
def shock_phi_at(st, prm, sid, X, t):
    """Phi(X) of shock sid with its anchors at time t."""
    A, xA, ql, xql, qr, xqr, B, xB = shock_anchors(st, prm, sid, t)
    phi, ul, ur = shock_phi(st, prm, X, A, xA, ql, xql, qr, xqr, B, xB)
    return phi


@njit(cache=True)
def commit_shock(st, prm, sid, X, t):
    """Fix the shock at X at time t with its present anchors: PHI0 = Phi(X)."""
    A, xA, ql, xql, qr, xqr, B, xB = shock_anchors(st, prm, sid, t)
    phi, ul, ur = shock_phi(st, prm, X, A, xA, ql, xql, qr, xqr, B, xB)
    st[ST_F][F_X][sid] = X
    st[ST_F][F_TS][sid] = t
    st[ST_F][F_PHI][sid] = phi
    st[ST_F][F_T0][sid] = t
    st[ST_F][F_S][sid] = rh_speed(prm[P_FLUX_KIND], prm[P_FLUX_A], ul, ur)
    st[ST_F][F_U][sid] = 0.5 * (ul + ur)


@njit(cache=True)
def recommit_shock(st, prm, sid, X, t, phi):
    """Fix the shock at X at time t with the area constant PHI0 = phi."""
    commit_shock(st, prm, sid, X, t)
    st[ST_F][F_PHI][sid] = phi


@njit(cache=True)
def elem_x(st, prm, e, t):
    """Position of list element e at time t (its own frame)."""
    if charlike(st[ST_I][I_KIND][e]):
        return st[ST_F][F_X][e] + st[ST_F][F_S][e] * t
    X_, ul, ur, ok = shock_x(st, prm, e, t)
    return X_


@njit(cache=True)
def elem_pos_speed(st, prm, e, t):
    """(position, speed, ok) of element e at time t (its own frame)."""
    if charlike(st[ST_I][I_KIND][e]):
        return cpos(st, e, t), st[ST_F][F_S][e], True
    X, ul, ur, ok = shock_x(st, prm, e, t)
    return X, rh_speed(prm[P_FLUX_KIND], prm[P_FLUX_A], ul, ur), ok


@njit(cache=True)
def elem_speed_spread(st, prm, e, smin, smax):
    """(smin, smax) widened by the characteristic speeds element e is made of."""
    S = st[ST_F][F_S]
    if charlike(st[ST_I][I_KIND][e]):
        return min(smin, S[e]), max(smax, S[e])
    A, xA, ql, xql, qr, xqr, B, xB = shock_anchors(st, prm, e, st[ST_F][F_TS][e])
    for c in (A, ql, qr, B):
        smin = min(smin, S[c])
        smax = max(smax, S[c])
    return smin, smax


@njit(cache=True)
def predict_meet(st, prm, i, j, t0, tlim):
    """The first time >= t0 at which element j (successor of i) meets i, when
    one of them is a tracked shock: Newton's method on the gap h(t) with
    h' = v_j - v_i, a bracket refined by the Illinois method. When Newton
    cannot conclude, a re-check at t0 + h/spread (no meeting can happen
    earlier: every speed involved lies in the spread of the characteristic
    speeds of the states). Returns (time, type)."""
    off = next_offset(st, prm, i)
    xi, vi, ok1 = elem_pos_speed(st, prm, i, t0)
    xj, vj, ok2 = elem_pos_speed(st, prm, j, t0)
    h0 = xj + off - xi
    smin = INF
    smax = -INF
    smin, smax = elem_speed_spread(st, prm, i, smin, smax)
    smin, smax = elem_speed_spread(st, prm, j, smin, smax)
    spread = smax - smin
    if h0 <= 0.0:
        if vj - vi <= 0.0:
            return t0, EV_MEET
        # at one point but separating (a shock leaving the particle it was born
        # next to): look again once the gap can have opened
        if spread > 0.0 and t0 + 0.5 * prm[P_D_MAX] / spread <= tlim:
            return t0 + 0.5 * prm[P_D_MAX] / spread, EV_RECHECK
        return INF, 0
    t_safe = t0 + h0 / spread if spread > 0.0 else INF
    tk = t0
    hk = h0
    dk = vj - vi
    ta = t0
    ha = h0
    found = False
    tb = 0.0
    hb = 0.0
    for it in range(60):
        if not dk < 0.0:
            break
        tn = tk - hk / dk
        if tn > tlim:
            tn = tlim
        if tn <= tk:
            break
        xi, vi, ok1 = elem_pos_speed(st, prm, i, tn)
        xj, vj, ok2 = elem_pos_speed(st, prm, j, tn)
        hn = xj + off - xi
        if hn <= 0.0:
            ta = tk
            ha = hk
            tb = tn
            hb = hn
            found = True
            break
        if tn >= tlim:
            break
        if abs(tn - tk) <= 1e-15 * (1.0 + abs(tn)):
            ta = tk
            ha = hk
            tb = tn
            hb = hn
            found = True
            break
        tk = tn
        hk = hn
        dk = vj - vi
    if found:
        side = 0
        for it in range(200):
            if tb - ta <= 2e-16 * (1.0 + abs(tb)) or hb == 0.0:
                break
            tm = (ta * hb - tb * ha) / (hb - ha) if ha != hb else 0.5 * (ta + tb)
            if not (ta < tm < tb):
                tm = 0.5 * (ta + tb)
            xi, vi, ok1 = elem_pos_speed(st, prm, i, tm)
            xj, vj, ok2 = elem_pos_speed(st, prm, j, tm)
            hm = xj + off - xi
            if hm <= 0.0:
                tb = tm
                hb = hm
                if side == -1:
                    ha *= 0.5
                side = -1
            else:
                ta = tm
                ha = hm
                if side == 1:
                    hb *= 0.5
                side = 1
        return tb, EV_MEET
    if t_safe <= tlim:
        return max(t_safe, t0), EV_RECHECK
    return INF, 0
