"""The exact entropy solution of ``u_t + f(u)_x = 0`` for piecewise-linear data
and a convex flux (burgers, quartic) or a concave one (lwr): the Lax-Oleinik
(Hopf-Lax) formula.

For convex f, with ``U0' = u0`` and the Legendre transform
``f*(q) = sup_u (q u - f(u))``,

    U(x, t) = min_y [ U0(y) + t f*((x - y)/t) ],      u(x, t) = (f')^{-1}((x - y*)/t),

y* the minimiser; ``U`` is an antiderivative of the entropy solution at every
t (``U_x = u``), so ``int_{x1}^{x2} u dx = U(x2, t) - U(x1, t)`` exactly,
across shocks. A shock is where y* jumps: two minimisers tie. A concave flux
is solved through ``w = -u`` (see :mod:`.scalar_base`). The minimisation over
the pieces of the data is in :mod:`.hopf_lax`; the data in
:mod:`.piecewise_data`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..case import Domain
from ..models import SYSTEMS
from ..models.fluxes import BURGERS, LWR, QUARTIC
from .base import ExactNotAvailable, ExactSolution, Wave
from .hopf_lax import candidates_and_folds, char_speed, folds_between, hopf_lax_minimise
from .piecewise_data import (compensated_cumtrapz, drop_repeats, one_period, periodic_line, piecewise_linear,
                             sample_smooth, source_arrays)
from .scalar_base import LineBreakpoints, as_flux, check_states, check_time

__all__ = ["LaxOleinik", "Shock"]


@dataclass(frozen=True)
class Shock:
    """A shock at time t: position ``x``, one-sided states ``u_left`` (at x-) and
    ``u_right`` (at x+), and its instantaneous speed ``[f]/[u]``."""

    x: float
    u_left: float
    u_right: float
    speed: float


class LaxOleinik(LineBreakpoints, ExactSolution):
    """Exact entropy solution for piecewise-linear data and a convex flux
    (burgers, quartic) or a concave one (lwr), by the Hopf-Lax formula.

    Data: breakpoints ``points`` (non-decreasing; a point given twice is a jump,
    no point thrice) with ``values``; right-continuous, linear between
    breakpoints, constant beyond the ends on the line -- or, when
    ``domain.periodic``, the same function on one period ``[a, b)`` (points
    inside [a, b]; constant from a to the first point and from the last to b)
    repeated, with a jump at the wrap point when the end values differ.

    Formula (convex f): ``u(x, t) = (f')^{-1}((x - y*)/t)`` with y* minimising
    ``G(y) = U0(y) + t f*((x - y)/t)``, ``U0' = u0`` (piecewise quadratic) and
    ``f*(q) = q (f')^{-1}(q) - f((f')^{-1}(q))`` the Legendre transform. A
    concave flux is solved through ``w = -u``, ``g(w) = -f(-w)`` (convex).
    Minimisers are feet of characteristics, ``y + t f'(u0(y)) = x`` on a piece
    (closed form for burgers and lwr, Newton for quartic on each sub-piece where
    ``X(y)`` is monotone), or the point of an expansive jump with x inside its
    fan; each piece visits only the query points its characteristics reach
    (numba kernel, cost O(pieces + points x overlap)). On a periodic domain
    the data are repeated over as many periods as ``|x - y| <= t max|f'(u0)|``
    needs, with ``U0`` carrying the mean-value drift.

    Shocks (:meth:`shocks`) are found where the minimiser jumps over a fold
    (a sub-piece where X decreases, or a compressive jump) between two points
    of a detection grid (``detection_points`` over the region of the waves),
    then bisected on x to adjacent floats (where the two candidate minima tie);
    the rest of the grid interval is searched again, so close shocks are all
    found.
    ``waves(t)`` lists shocks (speed nan: it is not constant; see
    :meth:`shocks` for the instantaneous ``[f]/[u]``), the free edges of fans
    from expansive jumps (``rarefaction_tail`` left, ``rarefaction_head``
    right), the sonic point of a quartic fan through u = 0 (``kink``: u_x is
    infinite there) and, when ``kinks`` is true, the characteristics carrying
    the slope breaks of the data (``kink``). ``cell_averages`` are exact
    (differences of the Hopf-Lax potential). ``sample`` at a shock position
    gives whichever side round-off favours. A nonconvex flux raises
    :class:`ExactNotAvailable`.
    """

    max_sources = 20_000_000

    def __init__(self, flux, points, values, domain=None, *, kinks: bool = True, detection_points: int | None = None):
        flux = as_flux(flux)
        if flux.shape == "nonconvex":
            raise ExactNotAvailable(
                f"the {flux.name} flux is not convex or concave, so the Hopf-Lax formula does not hold; "
                "only Riemann data (ScalarRiemann) have an exact solution here"
            )
        if flux.kind not in (BURGERS, LWR, QUARTIC):
            raise ExactNotAvailable(f"no closed-form Legendre transform is coded for the {flux.name} flux")
        p = np.asarray(points, dtype=float).reshape(-1)
        u = np.asarray(values, dtype=float).reshape(-1)
        if p.size == 0 or p.size != u.size:
            raise ValueError(f"points and values must be non-empty and of equal length, got {p.size} and {u.size}")
        if not np.all(np.isfinite(p)):
            raise ValueError("points must be finite numbers")
        if np.any(np.diff(p) < 0):
            raise ValueError("points must be non-decreasing")
        if p.size >= 3 and np.any(p[2:] == p[:-2]):
            raise ValueError("no point may appear more than twice (a repeated point is a jump)")
        check_states(flux, u, "the values")
        super().__init__(SYSTEMS["scalar"], {"flux": flux.name, "M": flux.a}, domain)
        self.flux = flux
        self.points = p
        self.values = u
        self.kinks = bool(kinks)
        self.sign = 1.0 if flux.shape == "convex" else -1.0
        self.periodic = domain is not None and domain.periodic
        w = self.sign * u
        if self.periodic:
            a, b = (float(e) for e in domain.x)
            if p[0] < a or p[-1] > b:
                raise ValueError(f"points must lie in the periodic domain [{a:g}, {b:g}]")
            p, w = one_period(p, w, a, b)
            self.period = b - a
        p, w = drop_repeats(p, w)
        self._p, self._w = p, w
        self._vmin, self._vmax = float(w.min()), float(w.max())
        self.detection_points = detection_points or int(min(max(2048, 4 * p.size), 2**20))
        self._sources_cache: dict[int, dict] = {}
        self._prepared_cache: dict[float, tuple] = {}
        self._shock_cache: dict[float, list] = {}

    # --- data ----------------------------------------------------------------
    def _max_speed(self) -> float:
        """max |phi'(v)| over the data range (phi' is increasing)."""
        kind = self.flux.kind
        return max(abs(float(char_speed(kind, self._vmin))), abs(float(char_speed(kind, self._vmax))))

    def _replicas(self, t: float) -> int:
        """Periods repeated on each side: K = ceil(t max|f'| / L) + 1."""
        return int(math.ceil(t * self._max_speed() / self.period)) + 1

    def _data_line(self, K: int):
        """Breakpoints and oriented values of the data the minimisation sees, and
        V0 at the breakpoints (V0(points[0]) = 0 on the line, V0(a) = 0 periodic)."""
        if not self.periodic:
            return self._p, self._w, compensated_cumtrapz(self._p, self._w)
        return periodic_line(self._p, self._w, float(self.domain.x[0]), self.period, K)

    def _sources(self, t: float) -> dict:
        """Linear pieces and jumps of v0 in y order, each with its order index."""
        K = self._replicas(t) if self.periodic else 0
        if K in self._sources_cache:
            return self._sources_cache[K]
        P, W, V = self._data_line(K)
        n = P.size
        if (n - 1) + 2 > self.max_sources:
            raise ExactNotAvailable(
                f"t = {t:g} needs the periodic data repeated over {2 * K + 1} periods ({n} breakpoints); "
                "that is more than this exact solution handles"
            )
        src = source_arrays(P, W, V, not self.periodic)
        self._sources_cache = {K: src}
        return src

    def _prepared(self, t: float):
        t = check_time(t)
        if t not in self._prepared_cache:
            s = self._sources(t)
            prep = candidates_and_folds(self.flux.kind, float(t), s["is_jump"], s["ylo"], s["yhi"], s["yref"],
                                        s["vref"], s["slope"], s["Vref"], s["vminus"], s["vplus"], s["order"])
            if len(self._prepared_cache) > 8:
                self._prepared_cache.clear()
            self._prepared_cache[t] = prep
        return self._prepared_cache[t]

    def _minimise_sorted(self, xs: np.ndarray, t: float):
        """(G, v, y*, order) at sorted points xs (unwrapped), t > 0."""
        prep = self._prepared(t)
        return hopf_lax_minimise(self.flux.kind, float(t), np.ascontiguousarray(xs, dtype=float), *prep[:12])

    def _minimise(self, x, t: float):
        """(G, v, y*, order) at any points x (wrapped into the period if periodic)."""
        x = np.asarray(x, dtype=float).reshape(-1)
        if self.periodic:
            x = self.domain.wrap(x)
        order = np.argsort(x, kind="stable")
        res = self._minimise_sorted(x[order], t)
        out = []
        for r in res:
            o = np.empty_like(r)
            o[order] = r
            out.append(o)
        return tuple(out)

    def _initial(self, x: np.ndarray) -> np.ndarray:
        """Oriented data v0 at x."""
        if self.periodic:
            x = self.domain.wrap(x)
        return piecewise_linear(self._p, self._w, x)

    # --- the contract -----------------------------------------------------------
    def sample(self, x, t: float) -> dict[str, np.ndarray]:
        """``{"u": u(x, t)}`` (vectorised)."""
        t = check_time(t)
        x = np.asarray(x, dtype=float)
        if t == 0:
            return {"u": self.sign * self._initial(x.reshape(-1)).reshape(x.shape)}
        _, v, _, _ = self._minimise(x, t)
        return {"u": (self.sign * v).reshape(x.shape)}

    def potential(self, x, t: float) -> np.ndarray:
        """The Hopf-Lax value ``U(x, t) = min_y G`` (physical sign), with
        ``U_x = u``: ``int_{x1}^{x2} u dx = U(x2, t) - U(x1, t)``; on a periodic
        domain x must lie in [a, b] (not wrapped: U grows by the mean over a
        period). ``U(x, 0) = U0(x)``,
        ``U0(points[0]) = 0`` on the line, ``U0(a) = 0`` periodic."""
        t = check_time(t)
        x = np.asarray(x, dtype=float)
        if t == 0:
            if self.periodic:
                P, W, V = self._data_line(1)
            else:
                P, W, V = self._p, self._w, compensated_cumtrapz(self._p, self._w)
            xf = x.reshape(-1)
            v = piecewise_linear(P, W, xf)
            i = np.clip(np.searchsorted(P, xf, side="right") - 1, 0, P.size - 1)
            Vx = V[i] + 0.5 * (xf - P[i]) * (W[i] + v)
            Vx = np.where(xf < P[0], V[0] + (xf - P[0]) * W[0], Vx)
            Vx = np.where(xf >= P[-1], V[-1] + (xf - P[-1]) * W[-1], Vx)
            return (self.sign * Vx).reshape(x.shape)
        xf = x.reshape(-1)
        order = np.argsort(xf, kind="stable")
        G = np.empty(xf.size)
        G[order] = self._minimise_sorted(xf[order], t)[0]
        return (self.sign * G).reshape(x.shape)

    def cell_averages(self, edges, t: float, order: int = 10) -> dict[str, np.ndarray]:
        """Exact cell averages ``(U(x_{i+1}, t) - U(x_i, t)) / (x_{i+1} - x_i)`` from
        the Hopf-Lax potential (:meth:`potential`), valid across shocks, fans and
        the infinite slope of a quartic sonic point alike; round-off
        ``~1e-16 max|U| / dx``. On a periodic domain the edges must lie in
        [a, b] (otherwise: Gauss quadrature split at the waves, ``order`` points)."""
        edges = np.asarray(edges, dtype=float)
        if self.periodic and (edges.min() < self.domain.x[0] or edges.max() > self.domain.x[1]):
            return ExactSolution.cell_averages(self, edges, t, order)
        return {"mass": np.diff(self.potential(edges, t)) / np.diff(edges)}

    def _detection_grid(self, t: float) -> np.ndarray:
        """Points covering every place a wave can be at time t."""
        if self.periodic:
            a, b = self.domain.x
            return np.linspace(a, b, self.detection_points + 1)
        kind = self.flux.kind
        lo = self._p[0] + t * char_speed(kind, self._vmin)
        hi = self._p[-1] + t * char_speed(kind, self._vmax)
        pad = 1e-9 * (1.0 + abs(lo) + abs(hi)) + 1e-6 * (hi - lo)
        return np.linspace(lo - pad, hi + pad, self.detection_points)

    def shocks(self, t: float) -> list[Shock]:
        """The shocks at time t, sorted by x (wrapped into the period), with their
        one-sided states and instantaneous speed [f]/[u]."""
        t = check_time(t)
        if t in self._shock_cache:
            return self._shock_cache[t]
        fl, s = self.flux, self.sign
        out: list[Shock] = []
        if t == 0:
            p, w = self._p, self._w
            for k in np.nonzero((p[1:] == p[:-1]) & (w[1:] < w[:-1]))[0]:
                ul, ur = s * w[k], s * w[k + 1]
                out.append(Shock(float(p[k]), float(ul), float(ur), float((fl.f(ur) - fl.f(ul)) / (ur - ul))))
            if self.periodic and w[-1] > w[0]:
                ul, ur = s * w[-1], s * w[0]
                out.append(Shock(float(p[0]), float(ul), float(ur), float((fl.f(ur) - fl.f(ul)) / (ur - ul))))
        else:
            prep = self._prepared(t)
            folds = prep[12:]
            xg = self._detection_grid(t)
            _, vg, yg, og = self._minimise_sorted(xg, t)
            idx = np.nonzero(folds_between(og[:-1], yg[:-1], og[1:], yg[1:], *folds))[0]
            # bracket [lo, hi] with minimiser keys/states at both ends, and the interval's end
            lo, hi = xg[idx].copy(), xg[idx + 1].copy()
            o_lo, y_lo, v_lo = og[idx].copy(), yg[idx].copy(), vg[idx].copy()
            o_hi, y_hi, v_hi = og[idx + 1].copy(), yg[idx + 1].copy(), vg[idx + 1].copy()
            x_end, o_end, y_end = hi.copy(), o_hi.copy(), y_hi.copy()
            found = []
            for _ in range(1000):  # rounds: a second shock in the same grid interval, and so on
                if lo.size == 0:
                    break
                self._bisect_shocks(t, folds, lo, hi, o_lo, y_lo, v_lo, o_hi, y_hi, v_hi)
                found += [(0.5 * (a + b), vl, vr) for a, b, vl, vr in zip(lo, hi, v_lo, v_hi)]
                more = folds_between(o_hi, y_hi, o_end, y_end, *folds) & (hi < x_end)
                lo, o_lo, y_lo, v_lo = hi[more], o_hi[more], y_hi[more], v_hi[more]
                hi, x_end, o_end, y_end = x_end[more], x_end[more], o_end[more], y_end[more]
                o_hi, y_hi = o_end.copy(), y_end.copy()
                v_hi = self._minimise_sorted(hi, t)[1] if hi.size else hi.copy()
            for x, vl, vr in found:
                if self.periodic:
                    x = float(self.domain.wrap(x))
                ul, ur = s * vl, s * vr
                speed = (fl.f(ur) - fl.f(ul)) / (ur - ul) if ur != ul else float(fl.df(ul))
                out.append(Shock(float(x), float(ul), float(ur), float(speed)))
        out.sort(key=lambda sh: sh.x)
        if len(self._shock_cache) > 8:
            self._shock_cache.clear()
        self._shock_cache[t] = out
        return out

    def _bisect_shocks(self, t, folds, lo, hi, o_lo, y_lo, v_lo, o_hi, y_hi, v_hi) -> None:
        """Shrink each bracket [lo, hi] (in place, with the minimiser keys and states
        at its ends) to adjacent floats around the leftmost shock in it: the shock is
        in [lo, mid] iff a fold lies between the minimisers at lo and mid."""
        for _ in range(200):
            mid = 0.5 * (lo + hi)
            active = (mid > lo) & (mid < hi)
            if not active.any():
                return
            _, vm, ym, om = self._minimise_sorted(mid, t)
            left = folds_between(o_lo, y_lo, om, ym, *folds)
            for end, o_end, y_end, v_end, take in ((hi, o_hi, y_hi, v_hi, active & left),
                                                   (lo, o_lo, y_lo, v_lo, active & ~left)):
                end[take], o_end[take], y_end[take], v_end[take] = mid[take], om[take], ym[take], vm[take]

    def _alive(self, x: np.ndarray, y_source: np.ndarray, t: float, room: np.ndarray) -> np.ndarray:
        """Whether the minimiser at x is y_source (mod the period), to a tolerance
        of 1e-11 (relative), or a quarter of ``room`` (the distance to the
        neighbouring breakpoints) if smaller, but not below round-off (1e-14):
        breakpoints closer than that are one point as far as x can tell."""
        if x.size == 0:
            return np.zeros(0, bool)
        _, _, y, _ = self._minimise(x, t)
        size = 1.0 + np.abs(y_source) + t * self._max_speed()
        scale = np.maximum(np.minimum(1e-11 * size, 0.25 * room), 1e-14 * size)
        d = y - y_source
        if self.periodic:
            L = self.period
            d = d - L * np.round(d / L)
        return np.abs(d) <= scale

    def _breakpoint_data(self):
        """Breakpoints and oriented values padded so that every breakpoint of the
        data (one period when periodic, with the wrap junction at a) has
        neighbours on both sides, and the indices of those breakpoints."""
        if self.periodic:
            P, W, _ = self._data_line(1)
            a, b = self.domain.x
            first = int(np.searchsorted(P, a, side="left"))
            last = int(np.searchsorted(P, b, side="left"))
            return P, W, np.arange(first, last)
        p, w = self._p, self._w
        P = np.concatenate([[p[0] - 1.0], p, [p[-1] + 1.0]])
        W = np.concatenate([[w[0]], w, [w[-1]]])
        return P, W, np.arange(1, p.size + 1)

    def waves(self, t: float) -> list[Wave]:
        """Shocks (speed nan), free fan edges, quartic sonic points and (if
        ``kinks``) the kinks carried from the data, sorted by x."""
        t = float(t)
        kind = self.flux.kind
        out = [Wave("shock", sh.x) for sh in self.shocks(t)]
        P, W, idx = self._breakpoint_data()
        jumps = idx[(P[idx + 1] == P[idx]) & (W[idx + 1] > W[idx])]  # expansive jumps
        yj, vm, vp = P[jumps], W[jumps], W[jumps + 1]
        sm = np.array([char_speed(kind, e) for e in vm])
        sp = np.array([char_speed(kind, e) for e in vp])
        if t == 0:
            out += [Wave("rarefaction_tail", float(y), float(c)) for y, c in zip(yj, sm)]
            out += [Wave("rarefaction_head", float(y), float(c)) for y, c in zip(yj, sp)]
        elif jumps.size:
            room = np.minimum(P[jumps] - P[jumps - 1], P[jumps + 2] - P[jumps + 1])
            for pos, speeds, name in ((yj + t * sm, sm, "rarefaction_tail"), (yj + t * sp, sp, "rarefaction_head")):
                alive = self._alive(pos, yj, t, room)
                out += [Wave(name, float(x), float(c)) for x, c in zip(pos[alive], speeds[alive])]
            if kind == QUARTIC:  # u = cbrt((x - y_j)/t) has an infinite slope at x = y_j
                sonic = (vm < 0) & (vp > 0)
                alive = self._alive(yj[sonic], yj[sonic], t, room[sonic])
                out += [Wave("kink", float(x), 0.0) for x in yj[sonic][alive]]
        if self.kinks:
            out += self._kink_waves(P, W, idx, t)
        if self.periodic:
            out = [Wave(wv.kind, float(self.domain.wrap(wv.x)), wv.speed) for wv in out]
        return sorted(out, key=lambda wv: wv.x)

    def _kink_waves(self, P, W, idx, t: float) -> list[Wave]:
        """Characteristics ``X = y_k + t f'(u0(y_k))`` from the breakpoints where the
        data are continuous with a slope break, where still free at time t."""
        kind = self.flux.kind
        inner = idx[(P[idx - 1] < P[idx]) & (P[idx] < P[idx + 1])]
        left = (W[inner] - W[inner - 1]) / (P[inner] - P[inner - 1])
        right = (W[inner + 1] - W[inner]) / (P[inner + 1] - P[inner])
        k = inner[left != right]
        if k.size == 0:
            return []
        yk, vk = P[k], W[k]
        speeds = np.array([char_speed(kind, e) for e in vk])
        pos = yk + t * speeds
        room = np.minimum(P[k] - P[k - 1], P[k + 1] - P[k])
        alive = self._alive(pos, yk, t, room) if t > 0 else np.ones(yk.size, bool)
        return [Wave("kink", float(x), float(c)) for x, c in zip(pos[alive], speeds[alive])]

    # --- smooth data ------------------------------------------------------------
    @classmethod
    def from_smooth(cls, flux, u0, a: float, b: float, pieces: int | None = None, periodic: bool = False,
                    u0_second_derivative_bound: float | None = None, *, target_l1_error: float = 1e-9,
                    max_pieces: int = 2**20, kinks: bool = False) -> "LaxOleinik":
        """The exact solution for the piecewise-linear interpolant of smooth data
        ``u0`` at ``pieces + 1`` equidistant points of [a, b] (periodic on [a, b),
        or constant beyond a and b on the line).

        Error bound: the entropy solution operator is L1-contractive, so
        ``||u(t) - u_PL(t)||_L1 <= ||u0 - u0_PL||_L1 <= (b - a) delta^2 max|u0''| / 8``
        (``delta = (b - a)/pieces``; linear interpolation errs by at most
        ``delta^2 max|u0''| / 8`` pointwise). The bound is the attribute
        ``l1_error_bound``; ``max|u0''|`` is ``u0_second_derivative_bound`` when
        given, else estimated by second differences on the sampling grid (and a
        preliminary 4097-point grid) -- an estimate, not a guarantee.
        ``pieces`` defaults to the smallest power of two (>= 1024, <= max_pieces)
        with a bound <= ``target_l1_error`` (1e-9): 131072 for sin(2 pi x) on [0, 1]
        (bound 2.9e-10). Slope breaks of the interpolant are not listed as waves
        unless ``kinks``.
        """
        a, b = float(a), float(b)
        if not b > a:
            raise ValueError(f"need a < b, got [{a:g}, {b:g}]")
        pieces, points, values, M2 = sample_smooth(u0, a, b, pieces, u0_second_derivative_bound,
                                                   target_l1_error, max_pieces)
        domain = None
        if periodic:
            values[-1] = values[0]
            domain = Domain((a, b), "periodic", "periodic")
        obj = cls(flux, points, values, domain, kinks=kinks)
        delta = (b - a) / pieces
        obj.n_pieces = pieces
        obj.sampling_step = delta
        obj.u0_second_derivative_bound = float(M2)
        obj.l1_error_bound = (b - a) * delta * delta * float(M2) / 8.0
        return obj
