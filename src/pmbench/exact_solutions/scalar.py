"""Exact entropy solutions of the scalar conservation law ``u_t + f(u)_x = 0``.

* :class:`ScalarRiemann` -- the Riemann problem ``u_L | u_R`` at ``x0`` for any
  flux, convex or not, by the convex-hull construction (Oleinik; for
  Buckley-Leverett this is Welge's tangent construction).
* :class:`LaxOleinik` -- piecewise-linear data on the line or on a periodic
  domain, for a convex or concave flux, through the Hopf-Lax (Lax-Oleinik)
  formula; :meth:`LaxOleinik.from_smooth` samples smooth data finely and states
  the L1 error bound of that sampling.

Orientation. Both reduce to a *convex* problem: with a sign ``s = +-1`` put
``v = s u`` and ``phi(v) = s f(s v)``; then ``v_t + phi(v)_x = 0`` and
``phi'(v) = f'(s v)`` is the same characteristic speed. The Riemann problem
takes ``s = sign(u_R - u_L)`` (so that ``v_L < v_R``; the upper concave envelope
of ``f`` becomes the lower convex envelope of ``phi``); Lax-Oleinik takes
``s = +1`` for a convex flux and ``s = -1`` for a concave one (LWR:
``phi(w) = w + w^2``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit

from ..case import Domain
from ..models import SYSTEMS
from ..models.fluxes import BURGERS, LWR, QUARTIC, Flux, df
from .base import ExactNotAvailable, ExactSolution, Wave

__all__ = ["RiemannPiece", "ScalarRiemann", "LaxOleinik", "Shock"]


def _as_flux(flux) -> Flux:
    """A :class:`Flux` from a Flux or a flux name (Buckley-Leverett: M = 0.5)."""
    if isinstance(flux, Flux):
        return flux
    if isinstance(flux, str):
        return Flux(flux, 0.5 if flux == "buckley_leverett" else 0.0)
    raise TypeError(f"expected a Flux or a flux name, got {type(flux).__name__}")


def _check_states(flux: Flux, values, what: str) -> None:
    r = flux.u_range
    vals = np.asarray(values, dtype=float)
    if not np.all(np.isfinite(vals)):
        raise ValueError(f"{what} must be finite numbers")
    if r is not None and (vals.min() < r[0] or vals.max() > r[1]):
        raise ValueError(f"{what} must lie in [{r[0]:g}, {r[1]:g}] for the {flux.name} flux")


def _check_time(t) -> float:
    t = float(t)
    if not t >= 0:
        raise ValueError(f"the time must be a non-negative number, got {t!r}")
    return t


class _LineBreakpoints:
    """``breakpoints`` that also work without a domain (the real line)."""

    def breakpoints(self, t: float) -> np.ndarray:
        if self.domain is not None:
            return ExactSolution.breakpoints(self, t)
        return np.unique(np.asarray([w.x for w in self.waves(t)], dtype=float))


# =============================================================================
# The Riemann problem: convex-hull construction
# =============================================================================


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


class ScalarRiemann(_LineBreakpoints, ExactSolution):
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
        flux = _as_flux(flux)
        if domain is not None and domain.periodic:
            raise ExactNotAvailable(
                "a Riemann problem on a periodic domain has a second jump at the wrap point; "
                "use LaxOleinik (convex or concave flux) for such data"
            )
        _check_states(flux, [u_left, u_right], "the Riemann states")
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
        t = _check_time(t)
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


# =============================================================================
# Lax-Oleinik: piecewise-linear data, convex (or concave) flux
# =============================================================================
#
# In the oriented variable v (see the module docstring) the flux phi is one of
#   kind BURGERS  phi = v^2/2    phi' = v        (phi')^-1(q) = q          phi*(q) = q^2/2
#   kind LWR      phi = v + v^2  phi' = 1 + 2v   (phi')^-1(q) = (q - 1)/2  phi*(q) = (q - 1)^2/4
#   kind QUARTIC  phi = v^4/4    phi' = v^3      (phi')^-1(q) = cbrt(q)    phi*(q) = (3/4)|q|^(4/3)
# (LWR: w = -u, phi(w) = -f(-w) = w (1 + w)).  phi*(q) = q (phi')^-1(q) - phi((phi')^-1(q)).
#
# Hopf-Lax: V(x, t) = min_y G(y),  G(y) = V0(y) + t phi*((x - y)/t),  V0' = v0,
# and v(x, t) = (phi')^{-1}((x - y*)/t).  dG/dy = v0(y) - (phi')^{-1}((x - y)/t), so a
# minimiser is a foot of a characteristic, X(y) = y + t phi'(v0(y)) = x, with
# X'(y) = 1 + t phi''(v0) v0' >= 0 (where X' < 0, G'' = X'/(t phi'') < 0: a maximum),
# or the point y_j of an expansive jump v- < v+ with x in its fan
# [y_j + t phi'(v-), y_j + t phi'(v+)].

_PIECE = 0
_FAN = 1


@njit(cache=True)
def _cbrt(q):
    """Real cube root, one Newton correction after np.cbrt."""
    r = np.cbrt(q)
    if r != 0.0:
        r -= (r * r * r - q) / (3.0 * r * r)
    return r


@njit(cache=True)
def _speed(kind, v):
    """phi'(v) = f'(s v)."""
    if kind == BURGERS:
        return v
    if kind == LWR:
        return 1.0 + 2.0 * v
    return v * v * v


@njit(cache=True)
def _speed_inverse(kind, q):
    """(phi')^{-1}(q)."""
    if kind == BURGERS:
        return q
    if kind == LWR:
        return 0.5 * (q - 1.0)
    return _cbrt(q)


@njit(cache=True)
def _curvature(kind, v):
    """phi''(v)."""
    if kind == BURGERS:
        return 1.0
    if kind == LWR:
        return 2.0
    return 3.0 * v * v


@njit(cache=True)
def _legendre(kind, q):
    """phi*(q) = sup_v (q v - phi(v)) = q (phi')^{-1}(q) - phi((phi')^{-1}(q))."""
    if kind == BURGERS:
        return 0.5 * q * q
    if kind == LWR:
        return 0.25 * (q - 1.0) * (q - 1.0)
    aq = abs(q)
    return 0.75 * aq * _cbrt(aq)


@njit(cache=True)
def _compensated_cumtrapz(p, w):
    """V_i = int_{p_0}^{p_i} v0 for piecewise-linear v0 (trapezoids, Kahan-summed)."""
    n = p.size
    out = np.zeros(n)
    s = 0.0
    c = 0.0
    for i in range(n - 1):
        term = 0.5 * (p[i + 1] - p[i]) * (w[i] + w[i + 1]) - c
        tmp = s + term
        c = (tmp - s) - term
        s = tmp
        out[i + 1] = s
    return out


@njit(cache=True)
def _foot(kind, t, x, ylo, yhi, yref, vref, slope, Xlo, Xhi):
    """The y in [ylo, yhi] with X(y) = y + t phi'(vref + slope (y - yref)) = x, X
    increasing there; clamped to the ends when x is outside [Xlo, Xhi].
    Closed form where X is linear (burgers, lwr, constant pieces), else
    safeguarded Newton (quartic)."""
    if x <= Xlo:
        return ylo
    if x >= Xhi:
        return yhi
    if slope == 0.0:
        y = x - t * _speed(kind, vref)
    elif kind == BURGERS:
        y = yref + (x - yref - t * vref) / (1.0 + t * slope)
    elif kind == LWR:
        y = yref + (x - yref - t * (1.0 + 2.0 * vref)) / (1.0 + 2.0 * t * slope)
    else:
        a, b = ylo, yhi
        y = ylo + (x - Xlo) / (Xhi - Xlo) * (yhi - ylo)
        for _ in range(200):
            v = vref + slope * (y - yref)
            F = y + t * v * v * v - x
            if F == 0.0:
                break
            if F > 0.0:
                b = y
            else:
                a = y
            dF = 1.0 + 3.0 * t * slope * v * v
            yn = y - F / dF if dF > 0.0 else 0.5 * (a + b)
            if not (a < yn < b):
                yn = 0.5 * (a + b)
            if abs(yn - y) <= 2.3e-16 * max(abs(y), abs(yn)) or yn == a or yn == b:
                y = yn
                break
            y = yn
    return min(max(y, ylo), yhi)


@njit(cache=True)
def _prepare(kind, t, is_jump, ylo, yhi, yref, vref, slope, Vref, vminus, vplus, order):
    """Split the sources (linear pieces and jumps of v0) at time t into
    candidates -- sub-pieces where X is increasing, and fans of expansive jumps,
    with the x-range [Xlo, Xhi] their characteristics cover -- and folds --
    sub-pieces where X decreases (X' = 1 + t phi''(v) slope < 0) and
    compressive jumps: characteristics from a fold have crossed, so a fold lies
    inside every shock's gap of minimisers.

    Returns (candidate arrays..., fold_order, fold_ylo, fold_yhi); folds sorted
    by (order, y)."""
    n = ylo.size
    c_type = np.empty(n, np.int64)
    c_ylo = np.empty(n)
    c_yhi = np.empty(n)
    c_yref = np.empty(n)
    c_vref = np.empty(n)
    c_slope = np.empty(n)
    c_Vref = np.empty(n)
    c_vlo = np.empty(n)
    c_vhi = np.empty(n)
    c_Xlo = np.empty(n)
    c_Xhi = np.empty(n)
    c_order = np.empty(n, np.int64)
    f_order = np.empty(2 * n, np.int64)
    f_ylo = np.empty(2 * n)
    f_yhi = np.empty(2 * n)
    nc = 0
    nf = 0
    for k in range(n):
        if is_jump[k]:
            vm, vp = vminus[k], vplus[k]
            if vm < vp:
                c_type[nc] = _FAN
                c_ylo[nc] = ylo[k]
                c_yhi[nc] = ylo[k]
                c_yref[nc] = ylo[k]
                c_vref[nc] = vm
                c_slope[nc] = 0.0
                c_Vref[nc] = Vref[k]
                c_vlo[nc] = vm
                c_vhi[nc] = vp
                c_Xlo[nc] = ylo[k] + t * _speed(kind, vm)
                c_Xhi[nc] = ylo[k] + t * _speed(kind, vp)
                c_order[nc] = order[k]
                nc += 1
            elif vm > vp:
                f_order[nf] = order[k]
                f_ylo[nf] = ylo[k]
                f_yhi[nf] = ylo[k]
                nf += 1
            continue
        sl = slope[k]
        a, b = ylo[k], yhi[k]
        y2 = b
        if kind == QUARTIC and sl < 0.0:
            c = math.sqrt(-1.0 / (3.0 * t * sl))
            y1 = yref[k] + (c - vref[k]) / sl  # v = c: X' = 0, v > c before
            y2 = yref[k] + (-c - vref[k]) / sl  # v = -c: X' = 0, v < -c after
            if y1 > a:
                f_order[nf] = order[k]
                f_ylo[nf] = a
                f_yhi[nf] = min(y1, b)
                nf += 1
            lo_inc, hi_inc = max(a, y1), min(b, y2)
            tail_fold = y2 < b
            increasing = hi_inc > lo_inc
        else:
            c1 = 2.0 if kind == LWR else (1.0 if kind == BURGERS else 0.0)
            increasing = kind == QUARTIC or 1.0 + t * c1 * sl > 0.0
            lo_inc, hi_inc = a, b
            tail_fold = False
            if not increasing:
                f_order[nf] = order[k]
                f_ylo[nf] = a
                f_yhi[nf] = b
                nf += 1
        if increasing:
            c_type[nc] = _PIECE
            c_ylo[nc] = lo_inc
            c_yhi[nc] = hi_inc
            c_yref[nc] = yref[k]
            c_vref[nc] = vref[k]
            c_slope[nc] = sl
            c_Vref[nc] = Vref[k]
            if np.isinf(lo_inc):
                c_Xlo[nc] = -np.inf
            else:
                v_lo = vref[k] if sl == 0.0 else vref[k] + sl * (lo_inc - yref[k])
                c_Xlo[nc] = lo_inc + t * _speed(kind, v_lo)
            if np.isinf(hi_inc):
                c_Xhi[nc] = np.inf
            else:
                v_hi = vref[k] if sl == 0.0 else vref[k] + sl * (hi_inc - yref[k])
                c_Xhi[nc] = hi_inc + t * _speed(kind, v_hi)
            if c_Xhi[nc] < c_Xlo[nc]:  # X' ~ 0: round-off
                c_Xhi[nc] = c_Xlo[nc]
            c_vlo[nc] = 0.0
            c_vhi[nc] = 0.0
            c_order[nc] = order[k]
            nc += 1
        if tail_fold:
            f_order[nf] = order[k]
            f_ylo[nf] = max(a, y2)
            f_yhi[nf] = b
            nf += 1
    return (c_type[:nc], c_ylo[:nc], c_yhi[:nc], c_yref[:nc], c_vref[:nc], c_slope[:nc], c_Vref[:nc],
            c_vlo[:nc], c_vhi[:nc], c_Xlo[:nc], c_Xhi[:nc], c_order[:nc],
            f_order[:nf], f_ylo[:nf], f_yhi[:nf])


@njit(cache=True)
def _lower_bound(xs, value):
    """First index i with xs[i] >= value (xs sorted)."""
    lo, hi = 0, xs.size
    while lo < hi:
        mid = (lo + hi) // 2
        if xs[mid] < value:
            lo = mid + 1
        else:
            hi = mid
    return lo


@njit(cache=True)
def _upper_bound(xs, value):
    """First index i with xs[i] > value (xs sorted)."""
    lo, hi = 0, xs.size
    while lo < hi:
        mid = (lo + hi) // 2
        if xs[mid] <= value:
            lo = mid + 1
        else:
            hi = mid
    return lo


@njit(cache=True)
def _hopf_lax_minimise(kind, t, xs, c_type, c_ylo, c_yhi, c_yref, c_vref, c_slope, c_Vref,
                       c_vlo, c_vhi, c_Xlo, c_Xhi, c_order):
    """For sorted xs: min over the candidates of G(y) = V0(y) + t phi*((x - y)/t),
    with v, the minimiser y and its source order.

    Each candidate visits only the x in its range [Xlo, Xhi] (two binary
    searches), so the cost is O(candidates log n + n * overlap). The ranges are
    widened by a few ulps so that no x falls between two of them by round-off;
    a foot clamped to a candidate's end is still a value of G, never below the
    minimum."""
    n = xs.size
    best_G = np.full(n, np.inf)
    best_v = np.zeros(n)
    best_y = np.zeros(n)
    best_o = np.full(n, -1, np.int64)
    for c in range(c_type.size):
        xlo, xhi = c_Xlo[c], c_Xhi[c]
        if np.isfinite(xlo):
            xlo -= 1e-13 * (1.0 + abs(xlo))
        if np.isfinite(xhi):
            xhi += 1e-13 * (1.0 + abs(xhi))
        i0 = _lower_bound(xs, xlo)
        i1 = _upper_bound(xs, xhi)
        for i in range(i0, i1):
            x = xs[i]
            if c_type[c] == _FAN:
                y = c_ylo[c]
                q = (x - y) / t
                v = min(max(_speed_inverse(kind, q), c_vlo[c]), c_vhi[c])
                G = c_Vref[c] + t * _legendre(kind, q)
            else:
                sl = c_slope[c]
                y = _foot(kind, t, x, c_ylo[c], c_yhi[c], c_yref[c], c_vref[c], sl, c_Xlo[c], c_Xhi[c])
                dy = y - c_yref[c]
                q = (x - y) / t
                v = c_vref[c] + sl * dy if sl != 0.0 else c_vref[c]
                if sl != 0.0 and abs(t * _curvature(kind, v) * sl) > 1.0:
                    # steep data: v = v0(y) would amplify the round-off of y by |slope|, while
                    # v = (phi')^{-1}((x - y)/t) amplifies it by 1/(t phi''): take the smaller
                    va = c_vref[c] + sl * (c_ylo[c] - c_yref[c])
                    vb = c_vref[c] + sl * (c_yhi[c] - c_yref[c])
                    v = min(max(_speed_inverse(kind, q), min(va, vb)), max(va, vb))
                G = c_Vref[c] + dy * (c_vref[c] + 0.5 * sl * dy) + t * _legendre(kind, q)
            if G < best_G[i]:
                best_G[i] = G
                best_v[i] = v
                best_y[i] = y
                best_o[i] = c_order[c]
    return best_G, best_v, best_y, best_o


@njit(cache=True)
def _key_less(o1, y1, o2, y2):
    """(o1, y1) < (o2, y2) lexicographically."""
    return o1 < o2 or (o1 == o2 and y1 < y2)


@njit(cache=True)
def _fold_between(oa, ya, ob, yb, f_order, f_ylo, f_yhi):
    """Whether a fold lies between the minimiser keys (oa, ya) < (ob, yb): the
    first fold whose upper key exceeds (oa, ya) has its lower key below (ob, yb).
    Minimisers never lie inside a fold, so this holds iff the characteristics
    between the two minimisers have crossed, i.e. iff a shock lies between the
    two x (y* is nondecreasing in x)."""
    lo, hi = 0, f_order.size
    while lo < hi:
        mid = (lo + hi) // 2
        if _key_less(oa, ya, f_order[mid], f_yhi[mid]):
            hi = mid
        else:
            lo = mid + 1
    return lo < f_order.size and _key_less(f_order[lo], f_ylo[lo], ob, yb)


@njit(cache=True)
def _folds_between(oa, ya, ob, yb, f_order, f_ylo, f_yhi):
    out = np.zeros(oa.size, np.bool_)
    for i in range(oa.size):
        out[i] = _fold_between(oa[i], ya[i], ob[i], yb[i], f_order, f_ylo, f_yhi)
    return out


@dataclass(frozen=True)
class Shock:
    """A shock at time t: position ``x``, one-sided states ``u_left`` (at x-) and
    ``u_right`` (at x+), and its instantaneous speed ``[f]/[u]``."""

    x: float
    u_left: float
    u_right: float
    speed: float


def _piecewise_linear(p: np.ndarray, w: np.ndarray, x: np.ndarray) -> np.ndarray:
    """Right-continuous piecewise-linear interpolation, constant beyond the ends;
    a repeated breakpoint is a jump."""
    if p.size == 1:
        return np.full(x.shape, float(w[0]))
    i = np.clip(np.searchsorted(p, x, side="right") - 1, 0, p.size - 2)
    dp = p[i + 1] - p[i]
    with np.errstate(all="ignore"):
        lam = np.where(dp > 0, (x - p[i]) / np.where(dp > 0, dp, 1.0), 1.0)
    out = w[i] + np.clip(lam, 0.0, 1.0) * (w[i + 1] - w[i])
    out = np.where(x < p[0], w[0], out)
    return np.where(x >= p[-1], w[-1], out)


class LaxOleinik(_LineBreakpoints, ExactSolution):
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

    Memory: a periodic solution at time t holds ``(2K + 1)`` copies of the
    data's breakpoints (about 150 bytes each at the peak of an evaluation); past
    :attr:`max_sources` breakpoints (~630 MB) the time is refused with
    ExactNotAvailable before anything is allocated: for sin(2 pi x) on [0, 1]
    (131073 breakpoints) that is beyond about 14 domain crossings.
    """

    max_sources = 2**22

    def __init__(self, flux, points, values, domain=None, *, kinks: bool = True, detection_points: int | None = None):
        flux = _as_flux(flux)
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
        _check_states(flux, u, "the values")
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
            p, w = self._one_period(p, w, a, b)
            self.period = b - a
        p, w = self._drop_repeats(p, w)
        self._p, self._w = p, w
        self._vmin, self._vmax = float(w.min()), float(w.max())
        self.detection_points = detection_points or int(min(max(2048, 4 * p.size), 2**20))
        self._sources_cache: dict[int, dict] = {}
        self._prepared_cache: dict[float, tuple] = {}
        self._shock_cache: dict[float, list] = {}

    # --- data ----------------------------------------------------------------
    @staticmethod
    def _one_period(p, w, a, b):
        """The data on [a, b] with breakpoints a and b (a jump at a or b is
        dropped: its outer value lies outside [a, b))."""
        if p.size >= 2 and p[0] == p[1] == a:
            p, w = p[1:], w[1:]
        if p.size >= 2 and p[-1] == p[-2] == b:
            p, w = p[:-1], w[:-1]
        if p[0] > a:
            p, w = np.concatenate([[a], p]), np.concatenate([[w[0]], w])
        if p[-1] < b:
            p, w = np.concatenate([p, [b]]), np.concatenate([w, [w[-1]]])
        return p, w

    @staticmethod
    def _drop_repeats(p, w):
        """Merge repeated points with equal values (no jump there)."""
        keep = np.ones(p.size, bool)
        keep[1:] = ~((p[1:] == p[:-1]) & (w[1:] == w[:-1]))
        return p[keep], w[keep]

    def _max_speed(self) -> float:
        """max |phi'(v)| over the data range (phi' is increasing)."""
        return max(abs(float(_speed(self.flux.kind, self._vmin))), abs(float(_speed(self.flux.kind, self._vmax))))

    def _replicas(self, t: float) -> int:
        """Periods repeated on each side: K = ceil(t max|f'| / L) + 1; raises
        ExactNotAvailable, before anything is allocated, when the repeated data
        would hold more than :attr:`max_sources` breakpoints."""
        periods = t * self._max_speed() / self.period
        size = (2.0 * (math.ceil(periods) + 1.0) + 1.0) * self._p.size if math.isfinite(periods) else math.inf
        if size + 2 > self.max_sources:
            raise ExactNotAvailable(
                f"t = {t:g} needs the periodic data repeated over about {2 * periods:.3g} periods "
                f"({size:.3g} breakpoints); this exact solution handles at most {self.max_sources:.3g}"
            )
        return int(math.ceil(periods)) + 1

    def _data_line(self, K: int):
        """Breakpoints and oriented values of the data the minimisation sees, and
        V0 at the breakpoints (V0(points[0]) = 0 on the line, V0(a) = 0 periodic)."""
        p, w = self._p, self._w
        if not self.periodic:
            return p, w, _compensated_cumtrapz(p, w)
        L = self.period
        a = float(self.domain.x[0])
        blocks = [a + m * L + (p - a) for m in range(-K, K + 1)]
        for m in range(len(blocks) - 1):  # the junctions coincide exactly
            blocks[m][-1] = blocks[m + 1][0]
        P = np.concatenate(blocks)
        W = np.tile(w, 2 * K + 1)
        P, W = self._drop_repeats(P, W)
        V = _compensated_cumtrapz(P, W)
        V -= V[int(np.searchsorted(P, a, side="left"))]
        return P, W, V

    def _sources(self, t: float) -> dict:
        """Linear pieces and jumps of v0 in y order, each with its order index."""
        K = self._replicas(t) if self.periodic else 0
        if K in self._sources_cache:
            return self._sources_cache[K]
        P, W, V = self._data_line(K)
        n = P.size
        dp = np.diff(P)
        jump = dp == 0
        keep = ~jump | (W[:-1] != W[1:])
        i = np.nonzero(keep)[0]
        with np.errstate(all="ignore"):
            slope = np.where(jump[i], 0.0, (W[i + 1] - W[i]) / np.where(jump[i], 1.0, dp[i]))
        src = {
            "is_jump": jump[i].copy(),
            "ylo": P[i].copy(),
            "yhi": P[i + 1].copy(),
            "yref": P[i].copy(),
            "vref": W[i].copy(),
            "slope": slope,
            "Vref": V[i].copy(),
            "vminus": W[i].copy(),
            "vplus": W[i + 1].copy(),
            "order": (i + 1).astype(np.int64),
        }
        if not self.periodic:  # constant ends on the line
            ends = {
                "is_jump": ([False], [False]),
                "ylo": ([-np.inf], [P[-1]]),
                "yhi": ([P[0]], [np.inf]),
                "yref": ([P[0]], [P[-1]]),
                "vref": ([W[0]], [W[-1]]),
                "slope": ([0.0], [0.0]),
                "Vref": ([V[0]], [V[-1]]),
                "vminus": ([W[0]], [W[-1]]),
                "vplus": ([W[0]], [W[-1]]),
                "order": ([0], [n]),
            }
            for k, (left, right) in ends.items():
                dtype = src[k].dtype
                src[k] = np.concatenate([np.asarray(left, dtype=dtype), src[k], np.asarray(right, dtype=dtype)])
        self._sources_cache = {K: src}
        return src

    def _prepared(self, t: float):
        t = _check_time(t)
        if t not in self._prepared_cache:
            s = self._sources(t)
            prep = _prepare(self.flux.kind, float(t), s["is_jump"], s["ylo"], s["yhi"], s["yref"], s["vref"],
                            s["slope"], s["Vref"], s["vminus"], s["vplus"], s["order"])
            if len(self._prepared_cache) > 8:
                self._prepared_cache.clear()
            self._prepared_cache[t] = prep
        return self._prepared_cache[t]

    def _minimise_sorted(self, xs: np.ndarray, t: float):
        """(G, v, y*, order) at sorted points xs (unwrapped), t > 0."""
        prep = self._prepared(t)
        return _hopf_lax_minimise(self.flux.kind, float(t), np.ascontiguousarray(xs, dtype=float), *prep[:12])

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
        return _piecewise_linear(self._p, self._w, x)

    # --- the contract -----------------------------------------------------------
    def sample(self, x, t: float) -> dict[str, np.ndarray]:
        """``{"u": u(x, t)}`` (vectorised)."""
        t = _check_time(t)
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
        t = _check_time(t)
        x = np.asarray(x, dtype=float)
        if t == 0:
            if self.periodic:
                P, W, V = self._data_line(1)
            else:
                P, W, V = self._p, self._w, _compensated_cumtrapz(self._p, self._w)
            xf = x.reshape(-1)
            v = _piecewise_linear(P, W, xf)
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
        lo = self._p[0] + t * _speed(kind, self._vmin)
        hi = self._p[-1] + t * _speed(kind, self._vmax)
        pad = 1e-9 * (1.0 + abs(lo) + abs(hi)) + 1e-6 * (hi - lo)
        return np.linspace(lo - pad, hi + pad, self.detection_points)

    def shocks(self, t: float) -> list[Shock]:
        """The shocks at time t, sorted by x (wrapped into the period), with their
        one-sided states and instantaneous speed [f]/[u]."""
        t = _check_time(t)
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
            idx = np.nonzero(_folds_between(og[:-1], yg[:-1], og[1:], yg[1:], *folds))[0]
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
                more = _folds_between(o_hi, y_hi, o_end, y_end, *folds) & (hi < x_end)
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
            left = _folds_between(o_lo, y_lo, om, ym, *folds)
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
        sm = np.array([_speed(kind, e) for e in vm])
        sp = np.array([_speed(kind, e) for e in vp])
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
        speeds = np.array([_speed(kind, e) for e in vk])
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

        def second_differences(uu):
            """max |u0''| estimated by second differences of samples on a uniform grid of [a, b]."""
            h = (b - a) / (uu.size - 1)
            return float(np.max(np.abs(uu[2:] - 2.0 * uu[1:-1] + uu[:-2]))) / (h * h) if uu.size >= 3 else 0.0

        def second_derivative_estimate(n):
            return second_differences(np.asarray(u0(np.linspace(a, b, n + 1)), dtype=float))

        M2 = u0_second_derivative_bound
        if pieces is None:
            m2 = M2 if M2 is not None else second_derivative_estimate(4096)
            need = math.sqrt((b - a) ** 3 * m2 / (8.0 * target_l1_error)) if m2 > 0 else 1.0
            pieces = 1024
            while pieces < need and pieces < max_pieces:
                pieces *= 2
        pieces = int(pieces)
        points = np.linspace(a, b, pieces + 1)
        values = np.asarray(u0(points), dtype=float).copy()
        if M2 is None:
            M2 = max(second_derivative_estimate(4096), second_differences(values))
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
