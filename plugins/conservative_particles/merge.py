"""The merge of colliding particles (choice B; Farjoun & Seibold 2009, Sec. 4
and 6): the pair, and every neighbour at the same point running into it,
become one particle whose value solves the area balance (16) over the
stencil of their neighbours L..R,

    (x_m - x_L) a(u_L, w) + (x_R - x_m) a(w, u_R) = int_{x_L}^{x_R} u_h dx,

so the total area is unchanged; the root lies between the merged values (TVD)
and the merge does not increase the entropy int u^2/2 dx (Lemma 26, checked).
A stencil whose values straddle an inflection value of the flux gives an
inflection particle placed by the balance (the special merge of Sec. 6)."""

from __future__ import annotations

import numpy as np
from numba import njit

from pmbench.models.fluxes import d2f, df

from .area import area_coef, compatible, entropy_coef
from .boundaries import window_area
from .chain import add_inflow, charlike, free_slot, link_between, next_offset, prev_offset
from .layout import (FAIL_FEW, FAIL_NAN, FAIL_ORDER, FAIL_SPECIAL, F_S, F_U, F_X, INF, INFL_SHOCK, I_KIND, I_NEXT,
                     I_PREV, I_VER, MERGED, M_BOUNDARY_MERGES, M_CLUSTER, M_COUNT, M_ENTROPY_VIOL, M_HEAD,
                     M_MAXCLUSTER, M_MERGES, M_SPECIAL, M_TAIL, M_TVD_VIOL, P_A, P_B, P_FLUX_A, P_FLUX_KIND, P_LENGTH,
                     P_PERIODIC, ST_F, ST_FMETA, ST_I, ST_META)
from .schedule import schedule


@njit(cache=True)
def merge_value(kind, fa, xL, uL, xc, xR, uR, A, wlo, whi):
    """The u of a particle at xc with neighbours (xL, uL), (xR, uR) whose two
    interpolants hold the area A: (xc - xL) a(uL, w) + (xR - xc) a(w, uR) = A
    (16). F is increasing in w; Newton with da/dw = f''(w)(w - a)/[f'] and a
    bisection safeguard on [wlo, whi]. Returns (w, bracketed)."""
    dl = xc - xL
    dr = xR - xc
    Flo = dl * area_coef(kind, fa, uL, wlo) + dr * area_coef(kind, fa, wlo, uR) - A
    Fhi = dl * area_coef(kind, fa, uL, whi) + dr * area_coef(kind, fa, whi, uR) - A
    if Flo >= 0.0:
        return wlo, Flo == 0.0 or Flo <= 1e-14 * (abs(A) + 1e-300)
    if Fhi <= 0.0:
        return whi, Fhi == 0.0 or -Fhi <= 1e-14 * (abs(A) + 1e-300)
    lo = wlo
    hi = whi
    w = wlo + (whi - wlo) * (-Flo) / (Fhi - Flo)
    for it in range(100):
        al = area_coef(kind, fa, uL, w)
        ar = area_coef(kind, fa, w, uR)
        F = dl * al + dr * ar - A
        if F == 0.0:
            return w, True
        if F > 0.0:
            hi = w
        else:
            lo = w
        c2 = d2f(kind, fa, w)
        sw = df(kind, fa, w)
        Dl = sw - df(kind, fa, uL)
        Dr = df(kind, fa, uR) - sw
        dal = c2 * (w - al) / Dl if abs(Dl) > 1e-8 * (1.0 + abs(sw)) else 0.5
        dar = c2 * (ar - w) / Dr if abs(Dr) > 1e-8 * (1.0 + abs(sw)) else 0.5
        dF = dl * dal + dr * dar
        wn = w - F / dF if dF > 0.0 else 0.5 * (lo + hi)
        if not (lo < wn < hi):
            wn = 0.5 * (lo + hi)
        if abs(wn - w) <= 1e-16 * (1.0 + abs(w)) or hi - lo <= 4e-16 * (1.0 + abs(w)):
            return wn, True
        w = wn
    return w, True


@njit(cache=True, inline='always')
def _next_gap(X, S, NEXT, k, xk, head, Lp, t):
    """(n, x_n): the successor of k in the list and its position at t in the
    frame of xk (a step across the wrap of a periodic list adds Lp)."""
    n = NEXT[k]
    return n, X[n] + S[n] * t + (Lp if n == head else 0.0) + (xk - (X[k] + S[k] * t))


@njit(cache=True)
def stencil_integral(st, prm, L, R, t, entropy):
    """Over the interpolants from element L to element R (list order), in L's
    frame: int u_h dx, or with ``entropy`` int eta(u_h) dx, eta = u^2/2."""
    X, U, S = st[ST_F][F_X], st[ST_F][F_U], st[ST_F][F_S]
    NEXT = st[ST_I][I_NEXT]
    kind, fa = prm[P_FLUX_KIND], prm[P_FLUX_A]
    head = st[ST_META][M_HEAD]
    Lp = prm[P_LENGTH] if prm[P_PERIODIC] else 0.0
    total = 0.0
    k = L
    xk = X[k] + S[k] * t
    while k != R:
        n, xn = _next_gap(X, S, NEXT, k, xk, head, Lp, t)
        coef = entropy_coef(kind, fa, U[k], U[n]) if entropy else area_coef(kind, fa, U[k], U[n])
        total += (xn - xk) * coef
        k = n
        xk = xn
    return total


@njit(cache=True)
def do_merge(st, prm, infl, i, te):
    """Merge the colliding pair (i, next i) together with every neighbour at the
    same point that is running into it (several collisions at one time are
    handled together): one particle at the collision point whose value solves
    the area balance (16) over the stencil L..R, marked as a shock particle.
    The root lies between the merged values (TVD); ``M_TVD_VIOL`` counts the
    merges where round-off pushed it outside (the entropy check of the
    two-particle merge: the merged value is between u_3 and u_2).

    Non-convex flux (Sec. 6): when the stencil's values straddle an inflection
    value u*, the merged particle is an inflection particle (value u*) placed
    where the area balance holds (linear in its position); if that position
    leaves the stencil, the stencil is widened by one neighbour and the merge
    repeated. At an open end of the list the outer value is kept and the
    position carries the balance. Returns a failure code (0 = fine)."""
    X, U, S = st[ST_F][F_X], st[ST_F][F_U], st[ST_F][F_S]
    KIND, PREV, NEXT = st[ST_I][I_KIND], st[ST_I][I_PREV], st[ST_I][I_NEXT]
    meta = st[ST_META]
    kind, fa, periodic = prm[P_FLUX_KIND], prm[P_FLUX_A], prm[P_PERIODIC]
    head = meta[M_HEAD]
    j = NEXT[i]
    # positions in i's frame: x(k) = X[k] + S[k] te + c_k
    xi = X[i] + S[i] * te
    xj = X[j] + S[j] * te + next_offset(st, prm, i)
    xc = 0.5 * (xi + xj)
    tol = 1e-12 * (abs(prm[P_B] - prm[P_A]) + abs(xc))
    first = i
    last = j
    c_first = 0.0
    c_last = next_offset(st, prm, i)
    # gather the cluster: neighbours at the same point, running into it
    while True:
        p = PREV[first]
        if p < 0 or p == last or not charlike(KIND[p]):
            break
        cp = c_first + prev_offset(st, prm, first)
        xp = X[p] + S[p] * te + cp
        if abs(xp - xc) <= tol and S[p] >= S[first]:
            first = p
            c_first = cp
        else:
            break
    while True:
        n = NEXT[last]
        if n < 0 or n == first or not charlike(KIND[n]):
            break
        cn = c_last + next_offset(st, prm, last)
        xn = X[n] + S[n] * te + cn
        if abs(xn - xc) <= tol and S[n] <= S[last]:
            last = n
            c_last = cn
        else:
            break
    special = False
    w = 0.0
    xm = xc
    done = False
    check_entropy = False
    E_before = 0.0
    xL = 0.0
    xR = 0.0
    uL = 0.0
    uR = 0.0
    for widen in range(64):
        L = PREV[first]
        R = NEXT[last]
        if L == last or R == first or (L == R and L >= 0):
            return FAIL_FEW
        if L < 0 and R < 0:
            return FAIL_FEW
        if L >= 0 and not charlike(KIND[L]):
            return FAIL_SPECIAL
        if R >= 0 and not charlike(KIND[R]):
            return FAIL_SPECIAL
        vmin = INF
        vmax = -INF
        k = first
        while True:
            vmin = min(vmin, U[k])
            vmax = max(vmax, U[k])
            if k == last:
                break
            k = NEXT[k]
        xf = X[first] + S[first] * te + c_first
        xl = X[last] + S[last] * te + c_last
        if L < 0:
            # open left end of the list: keep the outer value u_first; the
            # position carries the balance (xm - xf) w + (xR - xm) a(w, uR) = A
            cR = c_last + next_offset(st, prm, last)
            xR = X[R] + S[R] * te + cR
            Aarea = stencil_integral(st, prm, first, R, te, False)
            w = U[first]
            a1 = area_coef(kind, fa, w, U[R])
            xm = xc if w == a1 else (Aarea - (xR - xf) * a1) / (w - a1) + xf
            if not compatible(w, U[R], infl):
                return FAIL_SPECIAL
            if xm > xR:
                last = R
                c_last = cR
                continue
            done = True
            break
        if R < 0:
            cL = c_first + prev_offset(st, prm, first)
            xL = X[L] + S[L] * te + cL
            Aarea = stencil_integral(st, prm, L, last, te, False)
            w = U[last]
            a1 = area_coef(kind, fa, U[L], w)
            xm = xc if w == a1 else xL + (Aarea - (xl - xL) * w) / (a1 - w)
            if not compatible(U[L], w, infl):
                return FAIL_SPECIAL
            if xm < xL:
                first = L
                c_first = cL
                continue
            done = True
            break
        cL = c_first + prev_offset(st, prm, first)
        cR = c_last + next_offset(st, prm, last)
        xL = X[L] + S[L] * te + cL
        xR = X[R] + S[R] * te + cR
        Aarea = stencil_integral(st, prm, L, R, te, False)
        uL = U[L]
        uR = U[R]
        lo = min(vmin, min(uL, uR))
        hi = max(vmax, max(uL, uR))
        cstar = np.nan
        for q in range(infl.shape[0]):
            if lo < infl[q] < hi:
                cstar = infl[q]
                break
        if cstar == cstar:
            # special merge: an inflection particle placed by the area balance
            a1 = area_coef(kind, fa, uL, cstar)
            a2 = area_coef(kind, fa, cstar, uR)
            if a1 == a2:
                return FAIL_SPECIAL
            xm = xL + (Aarea - (xR - xL) * a2) / (a1 - a2)
            if xm < xL:
                first = L
                c_first = cL
                continue
            if xm > xR:
                last = R
                c_last = cR
                continue
            w = cstar
            special = True
            done = True
            break
        xm = min(max(xc, xL), xR)
        E_before = stencil_integral(st, prm, L, R, te, True)
        check_entropy = True
        w, ok = merge_value(kind, fa, xL, uL, xm, xR, uR, Aarea, vmin, vmax)
        if not ok:
            w, ok = merge_value(kind, fa, xL, uL, xm, xR, uR, Aarea, lo, hi)
            meta[M_TVD_VIOL] += 1
        done = True
        break
    if not done:
        return FAIL_SPECIAL
    if w != w or xm != xm:
        return FAIL_NAN
    if check_entropy:
        # Lemma 26 (entropy check): the merge must not increase int eta(u), eta = u^2/2
        E_after = (xm - xL) * entropy_coef(kind, fa, uL, w) + (xR - xm) * entropy_coef(kind, fa, w, uR)
        if E_after > E_before + 1e-12 * (abs(E_before) + 1e-300):
            meta[M_ENTROPY_VIOL] += 1
    # rebuild the list: L <-> m <-> R; m reuses the slot of `first`
    L = PREV[first]
    R = NEXT[last]
    # on an open domain a stencil across a boundary moves area through it:
    # that amount is counted as boundary flux
    across = False
    area_before = 0.0
    if not periodic:
        P0 = L if L >= 0 else first
        Q0 = R if R >= 0 else last
        xP0 = X[P0] + S[P0] * te
        xQ0 = X[Q0] + S[Q0] * te
        across = L < 0 or R < 0 or xP0 < prm[P_A] or xQ0 > prm[P_B] or min(xm, xc) < prm[P_A] or max(xm, xc) > prm[P_B]
        if across:
            area_before = window_area(st, prm, P0, Q0, te)
    head_in = False
    cnt = 0
    k = first
    while True:
        cnt += 1
        if k == head:
            head_in = True
        n = NEXT[k]
        if k != first:
            free_slot(st, k)
        if k == last:
            break
        k = n
    if periodic and meta[M_COUNT] - cnt + 1 < 2:
        return FAIL_FEW
    m = first
    st[ST_I][I_VER][m] += 1
    KIND[m] = INFL_SHOCK if special else MERGED
    U[m] = w
    S[m] = df(kind, fa, w)
    X[m] = (xm - c_first) - S[m] * te
    link_between(PREV, NEXT, m, L, R)
    if head_in:
        if periodic and first != head:
            meta[M_HEAD] = R
        else:
            meta[M_HEAD] = m
    if not periodic and R < 0:
        meta[M_TAIL] = m
    if across:
        d_area = window_area(st, prm, L if L >= 0 else m, R if R >= 0 else m, te) - area_before
        if d_area != 0.0:
            add_inflow(st[ST_FMETA], d_area)
            meta[M_BOUNDARY_MERGES] += 1
    meta[M_COUNT] -= cnt - 1
    meta[M_MERGES] += 1
    if cnt > 2:
        meta[M_CLUSTER] += 1
    if cnt > meta[M_MAXCLUSTER]:
        meta[M_MAXCLUSTER] = cnt
    if special:
        meta[M_SPECIAL] += 1
    # the list must stay ordered
    xmn = X[m] + S[m] * te
    if L >= 0:
        xLn = X[L] + S[L] * te - next_offset(st, prm, L)
        if xmn < xLn - 1e-9 * (1.0 + abs(xLn)):
            return FAIL_ORDER
    if R >= 0:
        xRn = X[R] + S[R] * te + next_offset(st, prm, m)
        if xRn < xmn - 1e-9 * (1.0 + abs(xmn)):
            return FAIL_ORDER
    if L >= 0:
        schedule(st, prm, L, te)
    schedule(st, prm, m, te)
    return 0
