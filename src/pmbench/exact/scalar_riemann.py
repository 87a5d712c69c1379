"""The Riemann problem ``u_L | u_R`` of ``u_t + f(u)_x = 0`` for any flux,
convex or not, by the convex-hull construction.

The entropy solution is self-similar, ``u = u(xi)``, ``xi = (x - x0)/t``. In
the oriented variable ``v = s u``, ``s = sign(u_R - u_L)`` (see
:mod:`.scalar_base`), take the lower convex envelope ``phi_env`` of
``phi(v) = s f(s v)`` on ``[v_L, v_R]``; then ``xi = phi_env'(v)``:

* where ``phi_env`` is a chord (below phi) the solution jumps: a shock with
  the chord's slope ``[f]/[u]`` as speed (Rankine-Hugoniot). The chord lying
  below phi is Oleinik's entropy condition,
  ``(f(u) - f(u_-))/(u - u_-) >= s_shock >= (f(u_+) - f(u))/(u_+ - u)`` for
  every u between the two states;
* where ``phi_env = phi`` (``phi'' >= 0``) it is a rarefaction,
  ``u = (f')^{-1}(xi)`` on that piece.

A chord end inside the interval is a tangency point, ``phi'(v_t) =
(phi(v_t) - phi(v_a))/(v_t - v_a)`` (for Buckley-Leverett: Welge's tangent
construction). The envelope is located on the discrete lower hull of
samples of phi (Andrew's monotone chain) and each tangency point refined by
bisection to round-off.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numba import njit

from ..models import SYSTEMS
from ..models.fluxes import BURGERS, LWR, QUARTIC, df
from .base import ExactNotAvailable, ExactSolution, Wave
from .scalar_base import LineBreakpoints, as_flux, check_states, check_time

__all__ = ["RiemannPiece", "ScalarRiemann"]


@dataclass(frozen=True)
class RiemannPiece:
    """One wave of the Riemann solution, listed left to right.

    ``kind`` is ``"shock"`` or ``"rarefaction"``; ``u_left``/``u_right`` are the
    states on its two sides; ``speed_left <= speed_right`` the similarity speeds
    ``xi = (x - x0)/t`` of its edges: for a shock both equal ``[f]/[u]``, for a
    rarefaction ``f'(u_left)`` and ``f'(u_right)``.
    """

    kind: str
    u_left: float
    u_right: float
    speed_left: float
    speed_right: float


@njit(cache=True)
def _lower_hull(v, y):
    """Indices of the lower convex hull of the points (v_i, y_i), v increasing
    (Andrew's monotone chain; collinear points are dropped)."""
    hull = np.empty(v.size, np.int64)
    m = 0
    for i in range(v.size):
        while m >= 2:
            o, a = hull[m - 2], hull[m - 1]
            cross = (v[a] - v[o]) * (y[i] - y[o]) - (y[a] - y[o]) * (v[i] - v[o])
            if cross > 0:
                break
            m -= 1
        hull[m] = i
        m += 1
    return hull[:m]


def _bisect(fun, lo: float, hi: float) -> float:
    """A root of ``fun`` in [lo, hi] (``fun(lo)``, ``fun(hi)`` of opposite signs),
    bisected until the bracket holds adjacent floats."""
    flo = fun(lo)
    if flo == 0.0:
        return lo
    while True:
        mid = 0.5 * (lo + hi)
        if not lo < mid < hi:
            return mid
        fm = fun(mid)
        if fm == 0.0:
            return mid
        if (fm > 0) == (flo > 0):
            lo, flo = mid, fm
        else:
            hi = mid


def _tangent_point(phi, dphi, samples: np.ndarray, anchor: float, near: float) -> float:
    """The point tau (on the side of ``anchor`` where ``near`` lies, nearest
    ``near``) where the chord from (anchor, phi(anchor)) touches phi:
    ``h(tau) = phi'(tau) (tau - anchor) - (phi(tau) - phi(anchor)) = 0``,
    i.e. ``phi'(tau) = (phi(tau) - phi(anchor)) / (tau - anchor)``.
    Bracketed on the samples, then bisected to round-off."""
    p_anchor = phi(anchor)
    side = samples[samples > anchor] if near > anchor else samples[samples < anchor]
    if side.size == 0:
        return near
    nearest = side[0] if near > anchor else side[-1]
    cand = np.sort(np.concatenate([side, [0.5 * (anchor + nearest)]]))

    def h(tau):
        return float(dphi(tau)) * (tau - anchor) - (float(phi(tau)) - p_anchor)

    hv = dphi(cand) * (cand - anchor) - (phi(cand) - p_anchor)
    change = np.nonzero(np.sign(hv[:-1]) * np.sign(hv[1:]) <= 0)[0]
    if change.size == 0:
        return near
    k = change[np.argmin(np.abs(0.5 * (cand[change] + cand[change + 1]) - near))]
    return _bisect(h, float(cand[k]), float(cand[k + 1]))


def _lower_convex_envelope(phi, dphi, d2phi, lo: float, hi: float, extra, samples: int):
    """The lower convex envelope of phi on [lo, hi] as pieces ``(kind, va, vb)``
    in increasing v, kind ``"chord"`` (envelope linear, below phi) or ``"curve"``
    (envelope = phi, phi'' >= 0).

    phi is sampled (plus the ``extra`` points, e.g. inflection points); the
    discrete lower hull locates the pieces; an edge is a curve where phi'' >= 0
    on all of it; every chord end strictly inside (lo, hi) is a tangency point,
    refined by :func:`_tangent_point` (both ends inside: alternate the two
    one-sided refinements, which converges superlinearly).
    """
    v = np.linspace(lo, hi, samples)
    extra = np.asarray(extra, dtype=float)
    v = np.unique(np.concatenate([v, extra[(extra > lo) & (extra < hi)]]))
    n = v.size
    hull = [int(k) for k in _lower_hull(v, np.ascontiguousarray(phi(v), dtype=float))]
    convex = d2phi(0.5 * (v[:-1] + v[1:])) >= 0
    merged: list[list] = []
    for i, j in zip(hull[:-1], hull[1:]):
        kind = "curve" if convex[i:j].all() else "chord"
        if merged and merged[-1][0] == kind == "curve":
            merged[-1][2] = j
        else:
            merged.append([kind, i, j])
    ends: dict[int, tuple[float, float]] = {}
    for c, (kind, i, j) in enumerate(merged):
        if kind != "chord":
            continue
        va, vb = float(v[i]), float(v[j])
        if i > 0 and j < n - 1:
            for _ in range(60):
                vb_new = _tangent_point(phi, dphi, v, va, vb)
                va_new = _tangent_point(phi, dphi, v, vb_new, va)
                done = abs(va_new - va) <= 4e-16 * (1 + abs(va)) and abs(vb_new - vb) <= 4e-16 * (1 + abs(vb))
                va, vb = va_new, vb_new
                if done:
                    break
        elif i > 0:
            va = _tangent_point(phi, dphi, v, vb, va)
        elif j < n - 1:
            vb = _tangent_point(phi, dphi, v, va, vb)
        ends[c] = (va, vb)
    pieces = []
    for c, (kind, i, j) in enumerate(merged):
        if kind == "chord":
            pieces.append(("chord", *ends[c]))
            continue
        va = ends[c - 1][1] if c > 0 else float(v[i])
        vb = ends[c + 1][0] if c + 1 < len(merged) else float(v[j])
        if vb > va:
            pieces.append(("curve", va, vb))
    return pieces


@njit(cache=True)
def _invert_speed_bisection(kind, a, xi, u_first, u_last, out):
    """u on the fan from u_first (speed f'(u_first)) to u_last (speed
    f'(u_last) >= f'(u_first)), f' monotone between them, with f'(u) = xi:
    bisection to adjacent floats."""
    for i in range(xi.size):
        lo, hi = u_first, u_last
        for _ in range(2000):
            mid = 0.5 * (lo + hi)
            if mid == lo or mid == hi:
                break
            if df(kind, a, mid) < xi[i]:
                lo = mid
            else:
                hi = mid
        out[i] = 0.5 * (lo + hi)
    return out


class ScalarRiemann(LineBreakpoints, ExactSolution):
    """Entropy solution of ``u_t + f(u)_x = 0``, ``u(x, 0) = u_L`` for ``x < x0``
    and ``u_R`` for ``x >= x0``, for any flux.

    Construction: for ``u_L < u_R`` the lower convex envelope of f on
    ``[u_L, u_R]``, for ``u_L > u_R`` the upper concave envelope on
    ``[u_R, u_L]``; the solution is ``u(xi)``, ``xi = (x - x0)/t``, with
    ``xi = f_env'(u)``. Linear pieces of the envelope are shocks with speed the
    chord slope ``[f]/[u]`` (Rankine-Hugoniot; the envelope being below/above f
    is Oleinik's entropy condition); curved pieces (where the envelope is f) are
    rarefactions with ``u = (f')^{-1}(xi)`` restricted to the piece -- closed
    forms for burgers (``u = xi``), lwr (``u = (1 - xi)/2``) and quartic
    (``u = cbrt(xi)``), bisection otherwise. Convex and concave fluxes give one
    wave directly; a nonconvex flux is sampled (``samples`` points plus its
    inflection points), and every tangency point is refined by bisection on
    ``f'(u_t) = (f(u_t) - f(u_a)) / (u_t - u_a)`` to round-off.

    ``pieces`` lists the waves left to right (:class:`RiemannPiece`).
    ``sample(x, t)`` gives the right state at ``x >= x0`` when ``t == 0`` and,
    for ``t > 0``, the right state exactly at a shock (``xi >= speed``).
    ``waves(t)`` lists shocks and rarefaction edges: ``rarefaction_tail`` is a
    fan's left (slower) edge, ``rarefaction_head`` its right (faster) edge; an
    edge attached to a shock (same position, Welge's tangency) is not listed --
    the shock stands for it; the sonic point of a quartic fan through u = 0
    (infinite slope) is a ``kink``. ``cell_averages`` are exact for every flux
    (see :meth:`antiderivative`).

    ``domain`` (optional, not periodic) only serves the base-class contract.
    """

    def __init__(self, flux, u_left: float, u_right: float, x0: float = 0.0, *, domain=None, samples: int = 4097):
        flux = as_flux(flux)
        if domain is not None and domain.periodic:
            raise ExactNotAvailable(
                "a Riemann problem on a periodic domain has a second jump at the wrap point; "
                "use LaxOleinik (convex or concave flux) for such data"
            )
        check_states(flux, [u_left, u_right], "the Riemann states")
        super().__init__(SYSTEMS["scalar"], {"flux": flux.name, "M": flux.a}, domain)
        self.flux = flux
        self.u_left = float(u_left)
        self.u_right = float(u_right)
        self.x0 = float(x0)
        self.pieces: tuple[RiemannPiece, ...] = self._build_pieces(samples)

    # --- construction ---------------------------------------------------------
    def _build_pieces(self, samples: int) -> tuple[RiemannPiece, ...]:
        uL, uR, fl = self.u_left, self.u_right, self.flux
        if uL == uR:
            return ()
        s = 1.0 if uR > uL else -1.0

        def phi(v):
            return s * fl.f(s * np.asarray(v, dtype=float))

        def dphi(v):
            return fl.df(s * np.asarray(v, dtype=float))

        def d2phi(v):
            return s * fl.d2f(s * np.asarray(v, dtype=float))

        vL, vR = s * uL, s * uR
        if fl.shape in ("convex", "concave"):
            rarefaction = (fl.shape == "convex") == (s > 0)
            env = [("curve" if rarefaction else "chord", vL, vR)]
        else:
            infl = fl.inflection_points(min(uL, uR), max(uL, uR))
            env = _lower_convex_envelope(phi, dphi, d2phi, vL, vR, s * infl, samples)
        out = []
        for kind, va, vb in env:
            ua, ub = s * va, s * vb
            if kind == "chord":
                speed = (fl.f(ub) - fl.f(ua)) / (ub - ua)
                out.append(RiemannPiece("shock", ua, ub, speed, speed))
            else:
                out.append(RiemannPiece("rarefaction", ua, ub, fl.df(ua), fl.df(ub)))
        # the outer states exactly as given
        first, last = out[0], out[-1]
        out[0] = RiemannPiece(first.kind, uL, first.u_right, first.speed_left, first.speed_right)
        out[-1] = RiemannPiece(last.kind, out[-1].u_left, uR, last.speed_left, last.speed_right)
        return tuple(out)

    # --- fan inversion ----------------------------------------------------------
    def _fan_state(self, piece: RiemannPiece, xi: np.ndarray) -> np.ndarray:
        """u with f'(u) = xi on the rarefaction ``piece`` (xi clipped to its speeds)."""
        xi = np.clip(xi, piece.speed_left, piece.speed_right)
        kind = self.flux.kind
        if kind == BURGERS:
            u = xi.copy()
        elif kind == LWR:
            u = 0.5 * (1.0 - xi)
        elif kind == QUARTIC:
            u = np.cbrt(xi)
        else:
            u = _invert_speed_bisection(
                kind, float(self.flux.a), np.ascontiguousarray(xi, dtype=float),
                piece.u_left, piece.u_right, np.empty(xi.size),
            )
        lo, hi = min(piece.u_left, piece.u_right), max(piece.u_left, piece.u_right)
        return np.clip(u, lo, hi)

    # --- the contract -----------------------------------------------------------
    def sample(self, x, t: float) -> dict[str, np.ndarray]:
        """``{"u": u(x, t)}``; right state at ``x >= x0`` for t = 0 and at a shock."""
        t = check_time(t)
        x = np.asarray(x, dtype=float)
        u = np.full(x.shape, self.u_left)
        if t == 0:
            u[x >= self.x0] = self.u_right
            return {"u": u}
        xi = (x - self.x0) / t
        for p in self.pieces:
            if p.kind == "shock":
                u[xi >= p.speed_left] = p.u_right
            else:
                fan = xi >= p.speed_left
                u[fan] = self._fan_state(p, xi[fan])
                u[xi >= p.speed_right] = p.u_right
        return {"u": u}

    def waves(self, t: float) -> list[Wave]:
        """Shocks and free rarefaction edges at ``x0 + speed t`` (all at x0 when t = 0)."""
        out = []
        for k, p in enumerate(self.pieces):
            if p.kind == "shock":
                out.append(Wave("shock", self.x0 + p.speed_left * t, p.speed_left))
                continue
            if k == 0 or self.pieces[k - 1].kind != "shock":
                out.append(Wave("rarefaction_tail", self.x0 + p.speed_left * t, p.speed_left))
            if k + 1 == len(self.pieces) or self.pieces[k + 1].kind != "shock":
                out.append(Wave("rarefaction_head", self.x0 + p.speed_right * t, p.speed_right))
            if self.flux.kind == QUARTIC and min(p.u_left, p.u_right) < 0 < max(p.u_left, p.u_right):
                out.append(Wave("kink", self.x0, 0.0))  # u = cbrt(xi): infinite slope at xi = f'(0) = 0
        return sorted(out, key=lambda w: w.x)

    def antiderivative(self, x, t: float) -> np.ndarray:
        """``A(x, t) = (x - x0) u(x, t) - t f(u(x, t))``, an antiderivative of u in x.

        In a fan ``f'(u) = (x - x0)/t`` so ``A_x = u + u_x (x - x0 - t f'(u)) = u``;
        where u is constant ``A_x = u``; across a shock ``[A] = t (s [u] - [f]) = 0``
        by Rankine-Hugoniot. So ``int_{x1}^{x2} u dx = A(x2) - A(x1)`` exactly.
        """
        x = np.asarray(x, dtype=float)
        u = self.sample(x, t)["u"]
        return (x - self.x0) * u - t * self.flux.f(u)

    def cell_averages(self, edges, t: float, order: int = 10) -> dict[str, np.ndarray]:
        """Exact cell averages of u from :meth:`antiderivative` (any flux; ``order`` unused)."""
        edges = np.asarray(edges, dtype=float)
        return {"mass": np.diff(self.antiderivative(edges, t)) / np.diff(edges)}
