"""Open (outflow) ends: particles that leave are dropped once their inner
neighbour has left too (the interpolant across the boundary is kept), the
boundary state flows in, and the net inflow ``int f(u(a,t)) - f(u(b,t)) dt``
is integrated exactly between events; area a merge moves across a boundary
is counted as boundary flux (``window_area``)."""

from __future__ import annotations

from numba import njit

from pmbench.models.fluxes import f

from .area import area_coef, g_of, partial_between
from .chain import add_inflow, charlike, free_slot, left_char, right_char, unlink
from .layout import (FM_TB, F_S, F_U, F_X, INF, I_KIND, I_NEXT, I_PREV, I_QL, I_QR, M_COUNT, M_DROPPED, M_HEAD, M_TAIL,
                     P_A, P_B, P_FLUX_A, P_FLUX_KIND, ST_F, ST_FMETA, ST_I, ST_META)
from .schedule import schedule
from .shocks import elem_x, recommit_shock, shock_phi_at, shock_target, shock_x


@njit(cache=True)
def cross_time(st, prm, e, xb, t0, t1):
    """First time in (t0, t1) at which element e reaches xb (inf if none):
    linear for a characteristic; for a tracked shock a sign change of
    X(t) - xb over [t0, t1], refined by the Illinois method."""
    if charlike(st[ST_I][I_KIND][e]):
        s = st[ST_F][F_S][e]
        if s == 0.0:
            return INF
        tc = (xb - st[ST_F][F_X][e]) / s
        return tc if t0 < tc < t1 else INF
    ha = elem_x(st, prm, e, t0) - xb
    hb = elem_x(st, prm, e, t1) - xb
    if ha == 0.0 or (ha > 0.0) == (hb > 0.0):
        return INF
    ta = t0
    tb = t1
    side = 0
    for it in range(200):
        tm = (ta * hb - tb * ha) / (hb - ha)
        if not (ta < tm < tb):
            tm = 0.5 * (ta + tb)
        hm = elem_x(st, prm, e, tm) - xb
        if (hm > 0.0) == (ha > 0.0):
            ta = tm
            ha = hm
            if side == 1:
                hb *= 0.5
            side = 1
        else:
            tb = tm
            hb = hm
            if side == -1:
                ha *= 0.5
            side = -1
        if tb - ta <= 4e-16 * (1.0 + abs(tb)):
            break
    return tb if tb < t1 else INF


@njit(cache=True)
def beyond(x, v, xb, outward):
    """True when a point at x moving with speed v is outside the boundary xb
    (outward = +1 at the right end, -1 at the left); within round-off of xb
    the direction of motion decides, so a crossing found at time t counts."""
    tol = 1e-14 * (1.0 + abs(xb))
    d = (x - xb) * outward
    if d > tol:
        return True
    if d < -tol:
        return False
    return v * outward >= 0.0


@njit(cache=True)
def drop_end(st, prm, side, t):
    """Remove the end element on this side (it and its inner neighbour are
    outside the domain). A tracked shock that becomes the end, or whose anchor
    was the dropped element, keeps its area relation (PHI carried over as in
    an absorption); a dropped shock frees its virtual particles."""
    KIND, PREV, NEXT = st[ST_I][I_KIND], st[ST_I][I_PREV], st[ST_I][I_NEXT]
    meta = st[ST_META]
    e = meta[M_HEAD] if side == 0 else meta[M_TAIL]
    n = NEXT[e] if side == 0 else PREV[e]
    shock_n = not charlike(KIND[n])
    Xn = 0.0
    tg = 0.0
    phi_old = 0.0
    if shock_n:
        Xn, ul, ur, ok = shock_x(st, prm, n, t)
        tg = shock_target(st, prm, n, t)
        phi_old = shock_phi_at(st, prm, n, Xn, t)
    unlink(st, prm, e)
    if shock_n:
        recommit_shock(st, prm, n, Xn, t, tg + shock_phi_at(st, prm, n, Xn, t) - phi_old)
    if not charlike(KIND[e]):
        free_slot(st, st[ST_I][I_QL][e])
        free_slot(st, st[ST_I][I_QR][e])
    free_slot(st, e)
    meta[M_DROPPED] += 1
    schedule(st, prm, n, t)
    if side == 1 and PREV[n] >= 0:
        schedule(st, prm, PREV[n], t)


@njit(cache=True)
def boundary_flux(st, prm, t0, t1):
    """Net inflow int_{t0}^{t1} f(u(a,t)) - f(u(b,t)) dt of an open domain,
    exactly, and drops the elements that have left (an end element goes once
    its inner neighbour is outside too, so the interpolant across the boundary
    is kept). With the boundary inside a segment whose interpolant runs between
    the characteristics A and B, d/dt int_{x_A(t)}^{a} u dx = -f(u(a,t)) - g(u_A),
    so int f(u(a,t)) dt = -[int_{x_A}^{a} u dx] - g(u_A)(t1 - t0); beyond the
    list the state is constant. The interval is split where an element crosses."""
    X, U, S = st[ST_F][F_X], st[ST_F][F_U], st[ST_F][F_S]
    PREV, NEXT = st[ST_I][I_PREV], st[ST_I][I_NEXT]
    meta, fmeta = st[ST_META], st[ST_FMETA]
    kind, fa = prm[P_FLUX_KIND], prm[P_FLUX_A]
    if t1 <= t0:
        return
    for side in range(2):
        xb = prm[P_A] if side == 0 else prm[P_B]
        sign = 1.0 if side == 0 else -1.0
        tc = t0
        for guard in range(1000000):
            if tc >= t1:
                break
            # drop elements that have left on this side
            while meta[M_COUNT] > 2:
                e = meta[M_HEAD] if side == 0 else meta[M_TAIL]
                n = NEXT[e] if side == 0 else PREV[e]
                if beyond(elem_x(st, prm, n, tc), S[n], xb, -sign):
                    drop_end(st, prm, side, tc)
                    continue
                break
            if side == 0:
                e = meta[M_HEAD]
                n = NEXT[e]
            else:
                n = meta[M_TAIL]
                e = PREV[n]
            xe = elem_x(st, prm, e, tc)
            xn = elem_x(st, prm, n, tc)
            tnext = t1
            if side == 0 and not beyond(xe, S[e], xb, -1.0):
                # boundary left of the list: the constant state of its left end
                tnext = min(t1, cross_time(st, prm, e, xb, tc, t1))
                add_inflow(fmeta, f(kind, fa, U[left_char(st, e)]) * (tnext - tc))
            elif side == 1 and not beyond(xn, S[n], xb, 1.0):
                tnext = min(t1, cross_time(st, prm, n, xb, tc, t1))
                add_inflow(fmeta, -(f(kind, fa, U[right_char(st, n)]) * (tnext - tc)))
            else:
                # boundary inside the segment (e, n): interpolant between A and B
                tnext = min(t1, cross_time(st, prm, e, xb, tc, t1), cross_time(st, prm, n, xb, tc, t1))
                A = right_char(st, e)
                B = left_char(st, n)
                if U[A] == U[B]:
                    add_inflow(fmeta, sign * f(kind, fa, U[A]) * (tnext - tc))
                else:
                    p0 = partial_between(kind, fa, xb, X[A] + S[A] * tc, U[A], S[A], X[B] + S[B] * tc, U[B], S[B])
                    p1 = partial_between(kind, fa, xb, X[A] + S[A] * tnext, U[A], S[A], X[B] + S[B] * tnext, U[B], S[B])
                    flux_int = -(p1 - p0) - g_of(kind, fa, U[A]) * (tnext - tc)
                    add_inflow(fmeta, sign * flux_int)
            tc = tnext
    fmeta[FM_TB] = t1


@njit(cache=True)
def window_area(st, prm, P, Q, t):
    """int over [a, b] of the characteristic list from P to Q (list order,
    open domain), with the constant states beyond the list if P or Q is an end."""
    X, U, S = st[ST_F][F_X], st[ST_F][F_U], st[ST_F][F_S]
    PREV, NEXT = st[ST_I][I_PREV], st[ST_I][I_NEXT]
    a, b = prm[P_A], prm[P_B]
    kind, fa = prm[P_FLUX_KIND], prm[P_FLUX_A]
    total = 0.0
    xk = X[P] + S[P] * t
    if PREV[P] < 0 and xk > a:
        total += (min(xk, b) - a) * U[P]
    k = P
    while k != Q:
        n = NEXT[k]
        xn = X[n] + S[n] * t
        lo = max(xk, a)
        hi = min(xn, b)
        if hi > lo:
            if lo == xk and hi == xn:
                total += (xn - xk) * area_coef(kind, fa, U[k], U[n])
            else:
                total += partial_between(kind, fa, hi, xk, U[k], S[k], xn, U[n], S[n]) - partial_between(
                    kind, fa, lo, xk, U[k], S[k], xn, U[n], S[n])
        k = n
        xk = xn
    if NEXT[Q] < 0 and xk < b:
        total += (b - max(xk, a)) * U[Q]
    return total

