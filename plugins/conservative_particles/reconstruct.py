"""The method's own solution between particles, and the shock post-processing.

The field is a list of segments ``[lo_k, lo_{k+1})``, each carrying the
similarity interpolant (19/20) of two characteristic particles
``(xa, ua, sa), (xb, ub, sb)`` (``sa = f'(ua)``): there ``f'(u)`` is linear in
x and u is found by inverting f' on [ua, ub] (closed form for Burgers, LWR,
quartic; Newton/bisection otherwise), exactly. A tracked shock ends one
segment and starts the next (the interpolants of its two sides, cut there).

Post-processing (Remark 18): a run of shock particles (choice B) between the
characteristic particles L and R is shown as a discontinuity at the position
x_s fixed by area conservation,
``int_{x_L}^{x_s} u_left + int_{x_s}^{x_R} u_right = area of the interpolants L..R``.
The two sides are the similarity profiles of the neighbouring pairs
(L-1, L) and (R, R+1) continued up to x_s (f' stays linear in x), so a smooth
side is kept to second order right up to the shock; where that is not
possible (a neighbour that is itself a shock particle, a continuation that
would change the state by more than the jump or reach an inflection value,
or no root) the sides are the constant states u_L and u_R, for which the balance
``(x_s - x_L) u_L + (x_R - x_s) u_R = area`` always has a root in [x_L, x_R].
"""

from __future__ import annotations

import numpy as np
from numba import njit

from pmbench.models.fluxes import df_array

from .area import area_coef, interp_value, inv_df
from .layout import INFL_SHOCK, MERGED

SHOCK_PARTICLES = (MERGED, INFL_SHOCK)


@njit(cache=True)
def eval_segments(kind, fa, xq, idx, seg):
    """u at the points xq, each in segment idx (rows of seg: xa, ua, sa, xb, ub, sb)."""
    out = np.empty(xq.shape[0])
    for q in range(xq.shape[0]):
        k = idx[q]
        out[q] = interp_value(kind, fa, xq[q], seg[k, 0], seg[k, 1], seg[k, 2], seg[k, 3], seg[k, 4], seg[k, 5])
    return out


@njit(cache=True)
def gap_areas(kind, fa, lo, hi, seg):
    """Area of each segment [lo_k, hi_k] of its interpolant."""
    n = lo.shape[0]
    out = np.empty(n)
    for k in range(n):
        xa, ua, sa, xb, ub, sb = seg[k, 0], seg[k, 1], seg[k, 2], seg[k, 3], seg[k, 4], seg[k, 5]
        if lo[k] == xa and hi[k] == xb:
            out[k] = (xb - xa) * area_coef(kind, fa, ua, ub)
        elif ua == ub:
            out[k] = (hi[k] - lo[k]) * ua
        else:
            vl = interp_value(kind, fa, lo[k], xa, ua, sa, xb, ub, sb)
            vh = interp_value(kind, fa, hi[k], xa, ua, sa, xb, ub, sb)
            out[k] = (hi[k] - xa) * area_coef(kind, fa, ua, vh) - (lo[k] - xa) * area_coef(kind, fa, ua, vl)
    return out


def _const(u):
    return [np.nan, u, 0.0, np.nan, u, 0.0]


class Reconstruction:
    """``rec(xgrid) -> {"u": values}`` from the list extracted at the final time."""

    def __init__(self, flux, domain, kinds, pos, ul, ur, gaps, postprocess: bool, continue_sides: bool = True,
                 inflections=()):
        self.continue_sides = bool(continue_sides)
        self.inflections = tuple(float(c) for c in inflections)
        self._wide = 1.0
        self.kind = int(flux.kind)
        self.fa = float(flux.a)
        self.periodic = bool(domain.periodic)
        a, b = domain.x
        self.L = b - a
        kinds = np.asarray(kinds)
        pos = np.asarray(pos, dtype=float)
        ul = np.asarray(ul, dtype=float)
        ur = np.asarray(ur, dtype=float)
        gaps = np.asarray(gaps, dtype=float)
        n = len(pos)
        if self.periodic:
            lo = pos.copy()
            hi = np.append(pos[1:], pos[0] + self.L)
            seg = gaps.copy()
        else:
            lo = pos[:-1].copy()
            hi = pos[1:].copy()
            seg = gaps[: n - 1].copy()
        self.shocks_shown = 0
        self.origin = pos[0]
        if postprocess and n > 2:
            lo, hi, seg = self._postprocess(kinds, pos, ul, ur, lo, hi, seg)
        # constant ends of an open domain
        if not self.periodic:
            lo = np.concatenate([[-np.inf], lo, [pos[-1]]])
            hi = np.concatenate([[pos[0]], hi, [np.inf]])
            seg = np.vstack([np.array([_const(ul[0])]), seg.reshape(-1, 6), np.array([_const(ur[-1])])])
        order = np.argsort(lo, kind="stable")
        self.lo, self.hi, self.seg = lo[order], hi[order], np.ascontiguousarray(seg[order])

    def _postprocess(self, kinds, pos, ul, ur, lo, hi, seg):
        n = len(pos)
        is_shock = np.isin(kinds, SHOCK_PARTICLES)
        if not is_shock.any() or is_shock.all():
            return lo, hi, seg
        L = self.L
        # runs of shock particles, in list order (a periodic list is rotated to start at a
        # characteristic particle, so that no run wraps)
        if self.periodic:
            r0 = int(np.argmin(is_shock))
            order = np.r_[r0:n, 0:r0]
            shift = np.where(np.arange(n) < n - r0, 0.0, L)
            pos_r = pos[order] + shift
            ul_r, ur_r, sh = ul[order], ur[order], is_shock[order]
            lo_r = lo[order] + shift
            hi_r = hi[order] + shift
            seg_r = seg[order].copy()
            seg_r[:, 0] += shift
            seg_r[:, 3] += shift
            self.origin = pos_r[0]
        else:
            pos_r, ul_r, ur_r, sh = pos, ul, ur, is_shock
            lo_r, hi_r, seg_r = lo, hi, seg.copy()
        m = len(lo_r)
        areas = gap_areas(self.kind, self.fa, lo_r, hi_r, seg_r)
        keep = np.ones(m, dtype=bool)
        new_lo, new_hi, new_seg = [], [], []
        d = np.diff(np.concatenate([[0], sh.astype(np.int8), [0]]))
        starts = np.nonzero(d == 1)[0]
        ends = np.nonzero(d == -1)[0] - 1
        for p, q in zip(starts, ends):
            iL, iR = p - 1, q + 1
            if iL < 0:
                continue
            if iR >= n:
                if not self.periodic:
                    continue
                xR_ = pos_r[0] + L
                uR = ul_r[0]
                right_pair = (xR_, uR, seg_r[0]) if n > 1 and not sh[0] else None
            else:
                xR_ = pos_r[iR]
                uR = ul_r[iR]
                right_pair = (xR_, uR, seg_r[iR]) if iR < m and not sh[iR] and (iR + 1 < n or self.periodic) else None
            xL_ = pos_r[iL]
            uL = ur_r[iL]
            left_pair = (xL_, uL, seg_r[iL - 1]) if iL >= 1 and not sh[iL - 1] else None
            A = float(areas[iL:q + 1].sum())
            if not xR_ > xL_:
                continue
            keep[iL:q + 1] = False
            if uL == uR:
                new_lo.append(xL_)
                new_hi.append(xR_)
                new_seg.append(_const(uL))
                continue
            pieces = None
            if self.continue_sides:
                pieces = self._continued(xL_, uL, xR_, uR, A, left_pair, right_pair)
            if pieces is None:
                xs = xL_ + (A - uR * (xR_ - xL_)) / (uL - uR)
                xs = min(max(xs, xL_), xR_)
                pieces = ([xL_, xs], [xs, xR_], [_const(uL), _const(uR)])
            new_lo += pieces[0]
            new_hi += pieces[1]
            new_seg += pieces[2]
            self.shocks_shown += 1
        lo_o = np.concatenate([lo_r[keep], np.array(new_lo, dtype=float)])
        hi_o = np.concatenate([hi_r[keep], np.array(new_hi, dtype=float)])
        seg_o = np.vstack([seg_r[keep].reshape(-1, 6), np.array(new_seg, dtype=float).reshape(-1, 6)])
        return lo_o, hi_o, seg_o

    def _side(self, x0, u0, s0, slope, x):
        """The profile through (x0, u0) with f' = s0 + slope (x - x0), at x
        (inverted within the convexity interval of u0, where f' is monotone)."""
        lo, hi = u0 - self._wide, u0 + self._wide
        for c in self.inflections:
            if c < u0:
                lo = max(lo, c)
            elif c > u0:
                hi = min(hi, c)
        return float(inv_df(self.kind, self.fa, s0 + slope * (x - x0), lo, hi))

    def _continued(self, xL, uL, xR, uR, A, left_pair, right_pair):
        """Segments for the discontinuity with both sides continued (see the
        module docstring), or None."""
        if left_pair is None or right_pair is None:
            return None
        jump = abs(uL - uR)
        self._wide = 4.0 * jump + 1.0
        kind, fa = self.kind, self.fa
        sL = float(df_array(kind, fa, np.array([uL]))[0])
        sR = float(df_array(kind, fa, np.array([uR]))[0])
        gl = left_pair[2]  # interpolant of the pair (L-1, L): xa, ua, sa, xb, ub, sb
        gr = right_pair[2]
        if not (gl[3] > gl[0] and gr[3] > gr[0]):
            return None
        slope_l = (gl[5] - gl[2]) / (gl[3] - gl[0])
        slope_r = (gr[5] - gr[2]) / (gr[3] - gr[0])
        sign = 1.0 if uL > uR else -1.0

        def sides(x):
            return self._side(xL, uL, sL, slope_l, x), self._side(xR, uR, sR, slope_r, x)

        def phi(x):
            vl, vr = sides(x)
            return ((x - xL) * area_coef(kind, fa, uL, vl) + (xR - x) * area_coef(kind, fa, vr, uR) - A), vl, vr

        lo, hi = xL, xR
        flo, vl0, vr0 = phi(lo)
        fhi, vl1, vr1 = phi(hi)
        if not (flo * sign <= 0.0 <= fhi * sign):
            return None
        for _ in range(200):
            mid = 0.5 * (lo + hi)
            fm, vl, vr = phi(mid)
            if fm * sign <= 0.0:
                lo = mid
            else:
                hi = mid
            if hi - lo <= 4e-16 * (1.0 + abs(mid)):
                break
        xs = 0.5 * (lo + hi)
        vl, vr = sides(xs)
        if (vl - vr) * sign <= 0.0 or abs(vl - uL) > jump or abs(vr - uR) > jump:
            return None
        if any(min(vl, uL) <= c <= max(vl, uL) or min(vr, uR) <= c <= max(vr, uR) for c in self.inflections
               if not (c == uL or c == uR)):
            return None
        svl = float(df_array(kind, fa, np.array([vl]))[0])
        svr = float(df_array(kind, fa, np.array([vr]))[0])
        return ([xL, xs], [xs, xR], [[xL, uL, sL, xs, vl, svl], [xs, vr, svr, xR, uR, sR]])

    def __call__(self, xgrid) -> dict:
        xq = np.asarray(xgrid, dtype=float)
        shape = xq.shape
        xq = np.ascontiguousarray(xq.reshape(-1))
        if self.periodic:
            xq = self.origin + np.mod(xq - self.origin, self.L)
        idx = np.clip(np.searchsorted(self.lo, xq, side="right") - 1, 0, len(self.lo) - 1)
        vals = eval_segments(self.kind, self.fa, xq, idx.astype(np.int64), self.seg)
        return {"u": vals.reshape(shape)}

    def total(self, a: float, b: float) -> float:
        """int_a^b of the shown field (a check of the post-processing's balance)."""
        lo = np.maximum(self.lo, a)
        hi = np.minimum(self.hi, b)
        ok = hi > lo
        return float(gap_areas(self.kind, self.fa, lo[ok], hi[ok], np.ascontiguousarray(self.seg[ok])).sum())
