"""Exact solutions of scalar conservation laws: ScalarRiemann (any flux) and
LaxOleinik (convex/concave flux, piecewise-linear and smooth data).

Every tolerance is round-off (a small multiple of 1e-16 times the scale of the
quantity) or a bound derived in the test from theory; no number comes from a
previous run of the code under test.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st
from scipy.optimize import brentq

from pmbench.case import Domain
from pmbench.exact.base import ExactNotAvailable
from pmbench.exact.lax_oleinik import LaxOleinik
from pmbench.exact.scalar_riemann import ScalarRiemann
from pmbench.models.fluxes import Flux
from pmbench.quadrature import cell_integrals

# state ranges per flux (lwr and Buckley-Leverett live on [0, 1])
RANGES = {"burgers": (-2.0, 2.0), "lwr": (0.0, 1.0), "quartic": (-1.5, 1.5), "buckley_leverett": (0.0, 1.0)}
CONVEX_OR_CONCAVE = ("burgers", "lwr", "quartic")
PERIODIC = Domain((0.0, 1.0), "periodic", "periodic")

hypothesis_settings = settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])


def floats(lo, hi):
    return st.floats(lo, hi, allow_nan=False, allow_infinity=False, allow_subnormal=False)


@st.composite
def riemann_problems(draw, fluxes=tuple(RANGES)):
    name = draw(st.sampled_from(fluxes))
    lo, hi = RANGES[name]
    flux = Flux(name, draw(floats(0.2, 5.0))) if name == "buckley_leverett" else Flux(name)
    return flux, draw(floats(lo, hi)), draw(floats(lo, hi)), draw(floats(-1.0, 1.0))


def u_integrand(sol, t):
    return lambda x: {"mass": sol.sample(x, t)["u"]}


def resolved_cell_integrals(sol, t, edges, scale):
    """Gauss quadrature of ``sample`` over each cell, split at the waves, with a 20- and a
    40-point rule; returns the 40-point integrals and the cells where the two agree to
    1e-14 scale (where they do not -- near the sqrt-like fan end of Buckley-Leverett close
    to its inflection point, near the cbrt point of a quartic fan -- the integrand is not
    resolved and the cell says nothing about the solution)."""
    bps = sol.breakpoints(t)
    q20 = cell_integrals(u_integrand(sol, t), edges, bps, 20)["mass"]
    q40 = cell_integrals(u_integrand(sol, t), edges, bps, 40)["mass"]
    return q40, np.abs(q20 - q40) <= 1e-14 * scale


# =============================================================================
# Riemann problem
# =============================================================================


@hypothesis_settings
@given(riemann_problems())
def test_riemann_waves_satisfy_rankine_hugoniot_oleinik_and_fan_relation(problem):
    flux, uL, uR, x0 = problem
    sol = ScalarRiemann(flux, uL, uR, x0)
    pieces = sol.pieces
    if uL == uR:
        assert pieces == ()
        return
    # the pieces connect u_L to u_R, left to right, with nondecreasing speeds
    assert pieces[0].u_left == uL and pieces[-1].u_right == uR
    for a, b in zip(pieces[:-1], pieces[1:]):
        assert a.u_right == b.u_left
        assert a.speed_right <= b.speed_left + 1e-12
        assert a.kind != b.kind  # the envelope alternates chords and curves
    fscale = 1.0 + float(np.max(np.abs(flux.f(np.linspace(min(uL, uR), max(uL, uR), 201)))))
    increasing = uR > uL
    t = 0.8
    for k, p in enumerate(pieces):
        if p.kind == "shock":
            um, up, s = p.u_left, p.u_right, p.speed_left
            # Rankine-Hugoniot: s [u] = [f]
            assert abs(s * (up - um) - (flux.f(up) - flux.f(um))) <= 1e-13 * fscale
            # Oleinik: chord below f (u- < u+) or above f (u- > u+) between the states
            u = np.linspace(um, up, 2001)[1:-1]
            gap = flux.f(u) - (flux.f(um) + s * (u - um))
            if um < up:
                assert gap.min() >= -1e-13 * fscale
            else:
                assert gap.max() <= 1e-13 * fscale
            # Lax (weak form, implied by Oleinik): f'(u-) >= s >= f'(u+)
            assert flux.df(um) >= s - 1e-9 and s >= flux.df(up) - 1e-9
            continue
        # rarefaction: u = (f')^{-1}(xi) on the piece, inside its states, where
        # the envelope follows f (f'' >= 0 for u_L < u_R, <= 0 for u_L > u_R)
        xi = np.linspace(p.speed_left, p.speed_right, 203)[1:-1]
        u = sol.sample(x0 + xi * t, t)["u"]
        xi_used = ((x0 + xi * t) - x0) / t
        assert np.abs(flux.df(u) - xi_used).max() <= 1e-12 * (1 + np.abs(xi).max())
        lo, hi = min(p.u_left, p.u_right), max(p.u_left, p.u_right)
        assert u.min() >= lo and u.max() <= hi
        curvature = flux.d2f(u) * (1 if increasing else -1)
        assert curvature.min() >= -1e-9
        # a fan attached to a shock is tangent to it (Welge): f'(shared state) = shock speed
        for j, side in ((k - 1, p.u_left), (k + 1, p.u_right)):
            if 0 <= j < len(pieces) and pieces[j].kind == "shock":
                assert abs(flux.df(side) - pieces[j].speed_left) <= 1e-12 * (1 + abs(pieces[j].speed_left))
    # the Riemann solution is monotone in x between the two states
    x = x0 + np.linspace(-6, 6, 4001) * t
    du = np.diff(sol.sample(x, t)["u"])
    assert (du >= 0).all() if increasing else (du <= 0).all()


@settings(max_examples=25, deadline=None)
@given(floats(0.0, 1.0), floats(0.0, 1.0), floats(0.2, 5.0))
def test_buckley_leverett_fan_inverts_the_speed_like_brentq(uL, uR, M):
    flux = Flux("buckley_leverett", M)
    sol = ScalarRiemann(flux, uL, uR)
    for p in sol.pieces:
        if p.kind != "rarefaction" or p.speed_right - p.speed_left < 1e-6:
            continue
        lo, hi = min(p.u_left, p.u_right), max(p.u_left, p.u_right)
        for xi in np.linspace(p.speed_left, p.speed_right, 7)[1:-1]:
            ref = brentq(lambda u: flux.df(u) - xi, lo, hi, xtol=1e-15, rtol=1e-15)
            assert abs(sol.sample(np.array([xi]), 1.0)["u"][0] - ref) <= 1e-12


def test_buckley_leverett_welge_tangent_shock():
    """BL 1 | 0, M = 1/2: a rarefaction from 1 down to u_s, then a shock u_s -> 0.

    The shock is the chord from (0, f(0) = 0), tangent to f at u_s:
    f'(u_s) = f(u_s)/u_s. With D = u^2 + M(1-u)^2, f = u^2/D, f' = 2Mu(1-u)/D^2:
    2M u(1-u)/D^2 = u/D  <=>  2M(1-u) = D  <=>  M(1-u)(1+u) = u^2,
    so u_s^2 = M/(1+M): u_s = sqrt(1/3) for M = 1/2; speed f(u_s)/u_s."""
    M = 0.5
    flux = Flux("buckley_leverett", M)
    sol = ScalarRiemann(flux, 1.0, 0.0)
    kinds = [p.kind for p in sol.pieces]
    assert kinds == ["rarefaction", "shock"]
    fan, shock = sol.pieces
    u_s = math.sqrt(M / (1 + M))
    assert abs(shock.u_left - u_s) <= 1e-13
    assert abs(flux.df(shock.u_left) - flux.f(shock.u_left) / shock.u_left) <= 1e-13
    speed = flux.f(u_s) / u_s
    assert abs(shock.speed_left - speed) <= 1e-13
    assert fan.u_left == 1.0 and fan.speed_left == flux.df(1.0) == 0.0
    assert abs(fan.speed_right - speed) <= 1e-13
    # waves: the fan tail at x0, its head is attached to the shock (only the shock is listed)
    waves = sol.waves(0.2)
    assert [w.kind for w in waves] == ["rarefaction_tail", "shock"]
    assert abs(waves[1].x - 0.2 * speed) <= 1e-14


@settings(max_examples=20, deadline=None)
@given(floats(0.2, 5.0))
def test_buckley_leverett_tangent_states_for_any_mobility_ratio(M):
    """u_s^2 = M/(1+M) for 1 | 0 (above), and for 0 | 1 the mirror: with w = 1-u,
    1 - f(u) is the BL flux of w with 1/M, so the tangent state is
    u_t = 1 - sqrt((1/M)/(1 + 1/M)) = 1 - sqrt(1/(1+M))."""
    flux = Flux("buckley_leverett", M)
    down = ScalarRiemann(flux, 1.0, 0.0).pieces
    assert abs(down[-1].u_left - math.sqrt(M / (1 + M))) <= 1e-13
    up = ScalarRiemann(flux, 0.0, 1.0).pieces
    assert [p.kind for p in up] == ["rarefaction", "shock"]
    assert abs(up[0].u_right - (1 - math.sqrt(1 / (1 + M)))) <= 1e-13


def test_riemann_sample_conventions():
    sol = ScalarRiemann("burgers", 1.0, 0.0, x0=0.25)
    assert sol.sample(np.array([0.0, 0.25, 0.5]), 0.0)["u"].tolist() == [1.0, 0.0, 0.0]
    # shock speed 1/2: at t = 0.5 it is at 0.5 exactly; the right state is returned there
    assert sol.sample(np.array([0.5 - 1e-12, 0.5, 0.5 + 1e-12]), 0.5)["u"].tolist() == [1.0, 0.0, 0.0]
    assert sol.waves(0.5)[0].x == 0.5
    assert ScalarRiemann("burgers", 0.3, 0.3).waves(1.0) == []


@hypothesis_settings
@given(riemann_problems(), floats(0.05, 0.6))
def test_riemann_cell_averages_conserve_the_integral(problem, t):
    """sum_i |cell_i| avg_i = int u(x, 0) + (f(u_L) - f(u_R)) t, and the exact
    cell averages agree with Gauss quadrature of ``sample`` split at the waves,
    in every cell the quadrature resolves."""
    flux, uL, uR, x0 = problem
    sol = ScalarRiemann(flux, uL, uR, x0)
    A, B = x0 - 3.0, x0 + 3.0  # max |f'| t <= 2 * 0.6 < 3 for every flux and range here
    edges = np.linspace(A, B, 241)
    avg = sol.cell_averages(edges, t)["mass"]
    total = float(np.sum(avg * np.diff(edges)))
    expected = (x0 - A) * uL + (B - x0) * uR + (flux.f(uL) - flux.f(uR)) * t
    scale = (B - A) * max(abs(uL), abs(uR), 1e-3) + t * max(abs(flux.f(uL)), abs(flux.f(uR)))
    assert abs(total - expected) <= 1e-12 * scale
    size = max(abs(uL), abs(uR), 1e-3)
    quad, resolved = resolved_cell_integrals(sol, t, edges, size * np.diff(edges))
    assert resolved.mean() >= 0.9
    assert np.abs(quad / np.diff(edges) - avg)[resolved].max() <= 1e-12 * size


# =============================================================================
# Lax-Oleinik
# =============================================================================

RIEMANN_CASES = [
    ("burgers", 1.0, -0.5),  # shock
    ("burgers", 0.2, 1.0),  # rarefaction
    ("burgers", -1.0, 0.7),  # transonic rarefaction
    ("quartic", 1.0, -0.5),
    ("quartic", 0.3, 1.1),
    ("quartic", -1.0, 0.8),  # transonic: u = cbrt(xi) through 0
    ("lwr", 0.2, 0.9),  # shock (concave)
    ("lwr", 0.7, 0.6),  # rarefaction, f' = 1 - 2u < 0
    ("lwr", 0.9, 0.1),  # transonic rarefaction
]


@pytest.mark.parametrize("name,uL,uR", RIEMANN_CASES)
def test_lax_oleinik_reproduces_the_riemann_solution(name, uL, uR):
    x0, t = 0.3, 0.8
    riemann = ScalarRiemann(name, uL, uR, x0)
    lo = LaxOleinik(name, [x0, x0], [uL, uR])
    x = np.linspace(-3, 3, 6001)
    shocks = [w.x for w in riemann.waves(t) if w.kind == "shock"]
    for xs in shocks:
        x = x[np.abs(x - xs) > 1e-9]
    assert np.abs(lo.sample(x, t)["u"] - riemann.sample(x, t)["u"]).max() <= 1e-13
    mine = [(w.kind, w.x) for w in lo.waves(t)]
    theirs = [(w.kind, w.x) for w in riemann.waves(t)]
    assert [k for k, _ in mine] == [k for k, _ in theirs]
    assert max(abs(a - b) for (_, a), (_, b) in zip(mine, theirs)) <= 1e-13
    for sh, w in zip(lo.shocks(t), (w for w in riemann.waves(t) if w.kind == "shock")):
        assert abs(sh.speed - w.speed) <= 1e-13
    # exact cell averages: Hopf-Lax potential differences against the Riemann antiderivative
    edges = np.linspace(-3, 3, 301)
    diff = lo.cell_averages(edges, t)["mass"] - riemann.cell_averages(edges, t)["mass"]
    assert np.abs(diff).max() <= 1e-12


PL_DATA = ([-1.0, -0.3, 0.4, 1.0], [0.2, 0.9, 0.1, 0.5])  # slopes 1, -8/7, 2/3


@pytest.mark.parametrize(
    "name,t",
    [
        # breaking time of a compressive piece of slope -k: 1/(k max f'') before any shock;
        # burgers f'' = 1: t_b = 7/8; quartic f'' = 3u^2 <= 2.43: t_b >= 7/(8*2.43) = 0.36;
        # lwr (concave) compresses where u0' > 0: slope 1, |f''| = 2, t_b = 1/2
        ("burgers", 0.6),
        ("quartic", 0.3),
        ("lwr", 0.4),
    ],
)
def test_lax_oleinik_agrees_with_the_implicit_solution_before_breaking(name, t):
    flux = Flux(name)
    points, values = PL_DATA
    lo = LaxOleinik(flux, points, values)
    assert [w for w in lo.waves(t) if w.kind == "shock"] == []
    x = np.linspace(-1.5, 2.0, 301)
    u = lo.sample(x, t)["u"]
    u0 = lambda y: np.interp(y, points, values)  # noqa: E731  (continuous data)
    for xi, ui in zip(x, u):
        # g(u) = u - u0(x - f'(u) t) is increasing before breaking: one root in [min u0, max u0]
        ref = brentq(lambda v: v - u0(xi - flux.df(v) * t), 0.1, 0.9, xtol=1e-15, rtol=1e-15)
        assert abs(ui - ref) <= 1e-12


def implicit_sine(x, t):
    """u = sin(2 pi (x - u t)): the smooth Burgers solution before breaking (unique root in [-1, 1])."""
    return brentq(lambda v: v - np.sin(2 * np.pi * (x - v * t)), -1, 1, xtol=1e-15, rtol=1e-15)


def smooth_sine():
    return LaxOleinik.from_smooth("burgers", lambda x: np.sin(2 * np.pi * x), 0.0, 1.0, periodic=True)


def test_from_smooth_default_pieces_meet_the_l1_bound_and_track_the_smooth_solution():
    """u0 = sin(2 pi x): max|u0''| = 4 pi^2; t_b = 1/max(-u0') = 1/(2 pi).

    Pointwise before breaking (Burgers): u_PL = u0_PL(x - u_PL t), u = u0(x - u t);
    with e = u_PL - u and eps = delta^2 max|u0''|/8 the interpolation error,
    e = -t u0'(xi) e + O(eps), so |e| <= eps / (1 - t / t_b)."""
    lo = LaxOleinik.from_smooth("burgers", lambda x: np.sin(2 * np.pi * x), 0.0, 1.0, periodic=True,
                                u0_second_derivative_bound=4 * np.pi**2)
    assert lo.l1_error_bound <= 1e-9
    assert lo.l1_error_bound == pytest.approx(lo.sampling_step**2 * 4 * np.pi**2 / 8, rel=1e-12)
    estimated = smooth_sine()
    assert estimated.n_pieces == lo.n_pieces and estimated.l1_error_bound <= 1e-9
    tb = 1 / (2 * np.pi)
    t = 0.5 * tb
    eps = lo.sampling_step**2 * 4 * np.pi**2 / 8
    x = np.linspace(0.0, 1.0, 401)[:-1]
    u = lo.sample(x, t)["u"]
    ref = np.array([implicit_sine(xi, t) for xi in x])
    assert np.abs(u - ref).max() <= eps / (1 - t / tb) + 1e-14
    # and in L1 (Gauss, 10 points in each of 200 cells): within the contraction bound
    edges = np.linspace(0, 1, 201)
    g, w = np.polynomial.legendre.leggauss(10)
    half = 0.5 * np.diff(edges)[:, None]
    xq = (0.5 * (edges[:-1] + edges[1:])[:, None] + half * g).ravel()
    wq = (half * w).ravel()
    uq = lo.sample(xq, t)["u"]
    refq = np.array([implicit_sine(xi, t) for xi in xq])
    assert np.abs(uq - refq).max() <= eps / (1 - t / tb) + 1e-14
    assert float(np.sum(wq * np.abs(uq - refq))) <= lo.l1_error_bound


def test_n_wave_shock_sits_at_one_half():
    """u0 = sin(2 pi x) periodic, t = 3 t_b. u0 is odd about 1/2 (and 0), so u(1/2 + z) = -u(1/2 - z):
    the single shock forms at 1/2, where u0' is most negative, and stays there (speed (u- + u+)/2 = 0).
    Its left state is the characteristic from the smooth data that reaches 1/2,
    y + t sin(2 pi y) = 1/2 with X'(y) = 1 + 2 pi t cos(2 pi y) > 0; the PL data move it by at most
    eps (1 + t |u0'(y)| / X'(y)) (perturbed root of the same equation, eps the interpolation error).
    The Oleinik estimate holds exactly for Lax-Oleinik (y* nondecreasing):
    u(x2) - u(x1) <= (x2 - x1)/t; the mean (0) is conserved, and U(1) - U(0) = int u = 0."""
    lo = smooth_sine()
    tb = 1 / (2 * np.pi)
    t = 3 * tb
    shocks = lo.shocks(t)
    assert len(shocks) == 1
    (sh,) = shocks
    assert abs(sh.x - 0.5) <= 1e-12
    assert abs(sh.u_left + sh.u_right) <= 1e-12 and abs(sh.speed) <= 1e-12
    assert [w.kind for w in lo.waves(t)] == ["shock"]
    z = np.linspace(1e-4, 0.5 - 1e-4, 2001)
    assert np.abs(lo.sample(0.5 + z, t)["u"] + lo.sample(0.5 - z, t)["u"]).max() <= 1e-12
    # the plateau state against the smooth-data equal-area state
    y_crit = math.acos(-1 / (2 * np.pi * t)) / (2 * np.pi)  # X'(y) = 0
    y_minus = brentq(lambda y: y + t * math.sin(2 * math.pi * y) - 0.5, 0.0, y_crit, xtol=1e-15)
    u_minus = math.sin(2 * math.pi * y_minus)
    du0 = 2 * math.pi * math.cos(2 * math.pi * y_minus)
    eps = lo.sampling_step**2 * lo.u0_second_derivative_bound / 8
    assert abs(sh.u_left - u_minus) <= 1.01 * eps * (1 + t * abs(du0) / (1 + t * du0))
    # Oleinik's one-sided Lipschitz bound
    x = np.linspace(0, 1, 20001)[:-1]
    u = lo.sample(x, t)["u"]
    assert (np.diff(u) <= np.diff(x) / t + 1e-12).all()
    # mean value and potential
    edges = np.linspace(0, 1, 101)
    total = cell_integrals(u_integrand(lo, t), edges, lo.breakpoints(t), 10)["mass"].sum()
    assert abs(total) <= 1e-12
    U = lo.potential(np.array([0.0, 1.0]), t)
    assert abs(U[1] - U[0]) <= 1e-12


@st.composite
def pl_data(draw, name):
    lo, hi = RANGES[name]
    n = draw(st.integers(2, 6))
    pts = sorted(draw(st.lists(floats(-1.0, 1.0), min_size=n, max_size=n)))
    if draw(st.booleans()):  # a jump
        k = draw(st.integers(0, n - 1))
        pts.insert(k, pts[k])
    pts = np.array(pts)
    assume(pts.size < 3 or not np.any(pts[2:] == pts[:-2]))
    vals = np.array(draw(st.lists(floats(lo, hi), min_size=pts.size, max_size=pts.size)))
    return pts, vals


def reference_U0(points, values, y):
    """int_{points[0]}^y u0 for right-continuous piecewise-linear data, constant beyond the ends."""
    y = np.asarray(y, dtype=float)
    out = np.where(y < points[0], (y - points[0]) * values[0], 0.0)
    for i in range(points.size - 1):
        d = np.clip(y, points[i], points[i + 1]) - points[i]
        if points[i + 1] > points[i]:
            s = (values[i + 1] - values[i]) / (points[i + 1] - points[i])
            out = out + d * values[i] + 0.5 * s * d * d
    return out + np.where(y > points[-1], (y - points[-1]) * values[-1], 0.0)


LEGENDRE = {  # the convex phi in v = s u and its Legendre transform phi*
    "burgers": (1.0, lambda q: 0.5 * q * q, lambda v: v),
    "quartic": (1.0, lambda q: 0.75 * np.abs(q) ** (4 / 3), lambda v: v**3),  # (3/4)|q|^(4/3)
    "lwr": (-1.0, lambda q: 0.25 * (q - 1) ** 2, lambda v: 1 + 2 * v),
}


@settings(max_examples=30, deadline=None)
@given(st.sampled_from(CONVEX_OR_CONCAVE).flatmap(lambda n: st.tuples(st.just(n), pl_data(n), floats(0.05, 2.0))))
def test_lax_oleinik_minimum_is_global_and_its_derivative_is_u(case):
    """Brute force: G(y) = V0(y) + t phi*((x - y)/t) on a dense y grid never goes below
    the potential (the reported minimum), and comes within the grid's resolution of it;
    and int_{x1}^{x2} u = U(x2) - U(x1) (Gauss quadrature of ``sample`` split at the waves)."""
    name, (points, values), t = case
    s, legendre, speed = LEGENDRE[name]
    lo = LaxOleinik(name, points, values)
    reach = t * max(abs(speed(s * values.min())), abs(speed(s * values.max())))
    x = np.linspace(points[0] - reach - 0.2, points[-1] + reach + 0.2, 9)
    U = lo.potential(x, t)
    for xi, Ui in zip(x, U):
        y = np.unique(np.concatenate([np.linspace(xi - reach - 0.1, xi + reach + 0.1, 40001), points]))
        G = s * reference_U0(points, values, y) + t * legendre((xi - y) / t)
        scale = 1 + abs(Ui) + abs(G.min())
        assert G.min() >= s * Ui - 1e-13 * scale
        assert G.min() <= s * Ui + 1e-4 * scale
    edges = np.linspace(x[0], x[-1], 81)
    pot = np.diff(lo.potential(edges, t))
    assert np.allclose(lo.cell_averages(edges, t)["mass"] * np.diff(edges), pot, rtol=0, atol=1e-15)
    # burgers and lwr solutions are linear in x between breakpoints (Gauss is exact); a quartic one
    # is analytic there, but x = y + t v(y)^3 has complex turning points near the real axis for steep
    # data and a fan cbrt((x - y_j)/t) is singular at y_j: compare where the quadrature resolves it
    scale = 1 + np.abs(lo.potential(edges, t)).max()
    quad, resolved = resolved_cell_integrals(lo, t, edges, scale)
    if name != "quartic":
        assert resolved.all()
    assert resolved.mean() >= 0.5
    assert np.abs(quad - pot)[resolved].max() <= 1e-12 * scale


def shock_speed_by_differences(sol, t, h):
    """(x_s(t+h) - x_s(t-h)) / 2h for each shock at t (matched by order), and |x_s''| estimates."""
    now, before, after = sol.shocks(t), sol.shocks(t - h), sol.shocks(t + h)
    assert len(now) == len(before) == len(after)
    L = sol.period if sol.periodic else np.inf
    out = []
    for a, b, c in zip(before, now, after):
        d1 = (c.x - a.x + 0.5 * L) % L - 0.5 * L if np.isfinite(L) else c.x - a.x
        dc = (c.x - b.x + 0.5 * L) % L - 0.5 * L if np.isfinite(L) else c.x - b.x
        da = (b.x - a.x + 0.5 * L) % L - 0.5 * L if np.isfinite(L) else b.x - a.x
        out.append((b, d1 / (2 * h), abs(dc - da) / h**2))
    return out


PERIODIC_PL = {
    "burgers": ([0.0, 0.2, 0.45, 0.45, 0.7, 1.0], [0.3, 1.2, 0.4, -0.6, 0.1, 0.5]),
    # quartic: positive values, so no fan reaches u = 0 where u = cbrt(xi) defeats Gauss quadrature
    "quartic": ([0.1, 0.3, 0.3, 0.6, 0.85], [0.9, 0.4, 1.0, 1.2, 0.5]),
    "lwr": ([0.0, 0.25, 0.5, 0.5, 0.8], [0.2, 0.9, 0.6, 0.1, 0.7]),
}


@pytest.mark.parametrize("name", CONVEX_OR_CONCAVE)
@pytest.mark.parametrize("t", [0.3, 1.7])
def test_periodic_piecewise_linear_conserves_the_integral_and_shocks_obey_rankine_hugoniot(name, t):
    """Periodic: int_0^1 u(x, t) dx = int_0^1 u0 (no boundary), to round-off, with the
    solution integrated by Gauss quadrature split at all its waves (shocks, fan edges,
    kinks: smooth in between). The potential grows by the same amount over the period.
    A shock path x_s(t) is C^1 with x_s' = [f]/[u]; the central difference errs by at most
    h/2 max|x_s''| (plus round-off of the positions over 2h)."""
    points, values = PERIODIC_PL[name]
    lo = LaxOleinik(name, points, values, PERIODIC)
    p = np.array(points)
    v = np.array(values)
    ends = (p[0] - 0.0) * v[0] + (1.0 - p[-1]) * v[-1]
    mean = ends + sum(0.5 * (p[i + 1] - p[i]) * (v[i] + v[i + 1]) for i in range(p.size - 1))
    edges = np.linspace(0, 1, 201)
    total = cell_integrals(u_integrand(lo, t), edges, lo.breakpoints(t), 10)["mass"].sum()
    assert abs(total - mean) <= 1e-12 * (1 + abs(mean))
    U = lo.potential(np.array([0.0, 1.0]), t)
    assert abs((U[1] - U[0]) - mean) <= 1e-12 * (1 + abs(mean))
    h = 1e-4
    assert len(lo.shocks(t)) >= 1
    for sh, speed, accel in shock_speed_by_differences(lo, t, h):
        assert abs(speed - sh.speed) <= h * max(accel, 1e-3) + 1e-8
        convex = name != "lwr"
        assert (sh.u_left > sh.u_right) == convex  # Lax/Oleinik for a convex (concave) flux


def test_quartic_bump_after_breaking():
    """Farjoun-Seibold's quartic case, u0 = 0.5 + 0.2 exp(-x^2) cos(pi x), at t = 10, as PL data
    on [-10, 10] (u0 = 0.5 there to 4e-44, so the data are 0.5 beyond). f' = u^3 in [0.027, 0.343],
    so on [A, B] = [-11, 15] no wave reaches the ends: int_A^B u(t) = int_A^B u0 + t (f(u(A)) - f(u(B)))
    with u(A) = u(B) = 0.5: the integral is conserved. Shocks: RH via central differences, u- > u+."""
    u0 = lambda x: 0.5 + 0.2 * np.exp(-x * x) * np.cos(np.pi * x)  # noqa: E731
    lo = LaxOleinik.from_smooth("quartic", u0, -10.0, 10.0, pieces=4000, kinks=True)
    t = 10.0
    A, B = -11.0, 15.0
    p, v = lo.points, lo.values
    initial = (p[0] - A) * v[0] + (B - p[-1]) * v[-1] + float(np.sum(0.5 * np.diff(p) * (v[1:] + v[:-1])))
    initial += t * (lo.flux.f(v[0]) - lo.flux.f(v[-1]))
    edges = np.linspace(A, B, 521)
    total = cell_integrals(u_integrand(lo, t), edges, lo.breakpoints(t), 10)["mass"].sum()
    assert abs(total - initial) <= 1e-12 * abs(initial)
    shocks = lo.shocks(t)
    assert len(shocks) >= 1
    h = 1e-3
    for sh, speed, accel in shock_speed_by_differences(lo, t, h):
        assert abs(speed - sh.speed) <= h * max(accel, 1e-3) + 1e-8
        assert sh.u_left > sh.u_right


def test_lax_oleinik_refuses_a_nonconvex_flux():
    with pytest.raises(ExactNotAvailable, match="not convex or concave"):
        LaxOleinik(Flux("buckley_leverett", 0.5), [0.0, 1.0], [0.2, 0.8])


def test_lax_oleinik_at_time_zero_is_the_data():
    lo = LaxOleinik("burgers", [0.0, 0.5, 0.5, 1.0], [1.0, 0.0, 2.0, 1.0])
    x = np.array([-1.0, 0.25, 0.5, 0.75, 2.0])
    assert lo.sample(x, 0.0)["u"].tolist() == [1.0, 0.5, 2.0, 1.5, 1.0]


@st.composite
def periodic_pl_data(draw, name):
    lo, hi = RANGES[name]
    n = draw(st.integers(1, 6))
    pts = sorted(draw(st.lists(floats(0.0, 1.0), min_size=n, max_size=n)))
    if draw(st.booleans()):
        k = draw(st.integers(0, n - 1))
        pts.insert(k, pts[k])
    pts = np.array(pts)
    assume(pts.size < 3 or not np.any(pts[2:] == pts[:-2]))
    vals = np.array(draw(st.lists(floats(lo, hi), min_size=pts.size, max_size=pts.size)))
    return pts, vals


def periodic_mean(points, values):
    p, v = np.asarray(points), np.asarray(values)
    return p[0] * v[0] + (1.0 - p[-1]) * v[-1] + float(np.sum(0.5 * np.diff(p) * (v[1:] + v[:-1])))


@settings(max_examples=40, deadline=None)
@given(st.sampled_from(("burgers", "lwr")).flatmap(
    lambda n: st.tuples(st.just(n), periodic_pl_data(n), floats(0.05, 3.0))))
def test_random_periodic_data_conserve_the_mean_with_every_shock_found(case):
    """Burgers/lwr solutions are linear in x between their waves, so Gauss quadrature split at
    ``waves(t)`` integrates them exactly -- unless a shock is missed or misplaced, which leaves
    an O([u] dx) error: int_0^1 u(t) = int_0^1 u0 to round-off checks every shock found."""
    name, (points, values), t = case
    lo = LaxOleinik(name, points, values, PERIODIC)
    mean = periodic_mean(points, values)
    edges = np.linspace(0, 1, 101)
    total = cell_integrals(u_integrand(lo, t), edges, lo.breakpoints(t), 10)["mass"].sum()
    assert abs(total - mean) <= 1e-12
    U = lo.potential(np.array([0.0, 1.0]), t)
    assert abs((U[1] - U[0]) - mean) <= 1e-12
