"""Shallow water over a bottom: Thacker's planar oscillation in a parabolic bowl
(pmbench.exact_solutions.thacker) and the lake at rest (pmbench.exact_solutions.lake).

Every asserted number comes from the shallow-water equations with the bottom
source, ``h_t + (hu)_x = 0``, ``(hu)_t + (hu^2 + g h^2/2)_x = -g h b'``
(checked by central differences with the truncation bound derived next to
each check), from a closed-form property (shorelines, mass, period, planar
surface) or from SWASHES (Delestre et al. 2013: §4.2.1 Thacker, L = 4, a = 1,
h0 = 0.5, g = 9.81, B = omega/2, final time 5 periods; §3.1.1/§3.1.2 lake at rest
over the bump max(0, 0.2 - 0.05 (x-10)^2) on [0, 25], eta0 = 0.5 / 0.1).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from pmbench.case import Domain
from pmbench.exact_solutions import ExactNotAvailable
from pmbench.exact_solutions.lake import LakeAtRest, LakeAtRestExact, swashes_bump, swashes_bump_slope
from pmbench.exact_solutions.thacker import ThackerPlanar, ThackerPlanarExact
from pmbench.models.shallow_water import ShallowWater
from pmbench.quadrature import cell_integrals

EPS = np.finfo(float).eps
G = 9.81


def central(f, z, d):
    return (f(z + d) - f(z - d)) / (2.0 * d)


# --- Thacker ------------------------------------------------------------------------

def test_swashes_parameters_and_period():
    """omega = sqrt(2 g h0)/a = sqrt(9.81) = 3.13209, period 2 pi/omega = 2.0060667; codes
    running SWASHES quote the period as 2.00606 (cut, not rounded, to 6 digits: within one
    unit 1e-5) and SWASHES' final time, 5 periods, as 10.0303 (rounded: half a unit 5e-5)."""
    sol = ThackerPlanar.swashes()
    assert sol.omega == pytest.approx(math.sqrt(2 * G * 0.5), rel=1e-15)
    assert sol.period == pytest.approx(2 * math.pi / math.sqrt(G), rel=1e-15)
    assert 0 <= sol.period - 2.00606 < 1e-5
    assert abs(5 * sol.period - 10.0303) <= 5e-5
    assert (sol.x_c, sol.xi, sol.a, sol.h0) == (2.0, -0.5, 1.0, 0.5)
    # SWASHES: u = B sin(omega t) with B = omega/2, shorelines -B cos(omega t)/omega -/+ a + L/2
    for t in (0.0, 0.3, 1.7, 9.9):
        B = sol.omega / 2
        assert sol.velocity(t) == pytest.approx(B * math.sin(sol.omega * t), abs=1e-14)
        lo, hi = sol.shorelines(t)
        assert lo == pytest.approx(-B * math.cos(sol.omega * t) / sol.omega - 1 + 2, abs=1e-14)
        assert hi == pytest.approx(-B * math.cos(sol.omega * t) / sol.omega + 1 + 2, abs=1e-14)
    q = sol.sample(np.array([0.5, 1.5, 2.5]), 0.0)
    assert q["h"][0] == 0 and q["h"][1] == pytest.approx(0.5, rel=1e-15) and q["h"][2] <= 1e-15
    assert np.all(q["u"] == 0.0)


@pytest.mark.parametrize("t", [0.0, 0.21, 0.77, 1.3, 4.1])
def test_shorelines_move_with_the_water(t):
    """Shorelines at x_c + xi cos(wt) -/+ a, both with speed u = -xi w sin(wt) (also the time
    derivative of their position: central difference, error (d^2/6) |X'''| <= 1e-6 * 0.5 w^3);
    h = 0 there (to the round-off of (x - X)/a: a few eps h0), > 0 inside, 0 outside."""
    sol = ThackerPlanar.swashes()
    w = sol.waves(t)
    X = sol.x_c + sol.xi * math.cos(sol.omega * t)
    assert [v.kind for v in w] == ["dry_front", "dry_front"]
    assert w[0].x == pytest.approx(X - sol.a, abs=1e-15) and w[1].x == pytest.approx(X + sol.a, abs=1e-15)
    u = -sol.xi * sol.omega * math.sin(sol.omega * t)
    assert w[0].speed == w[1].speed == pytest.approx(u, abs=1e-15)
    d = 1e-3
    if t > d:
        dX = (sol.shorelines(t + d)[0] - sol.shorelines(t - d)[0]) / (2 * d)
        assert abs(dX - u) <= d * d / 6 * abs(sol.xi) * sol.omega**3 + 1e3 * EPS / d
    q = sol.sample(np.array([w[0].x, w[1].x]), t)
    assert np.all(q["h"] <= 8 * EPS * sol.h0)
    inside = sol.sample(np.array([w[0].x + 1e-6, w[1].x - 1e-6]), t)
    assert np.all(inside["h"] > 0) and np.all(inside["u"] == u)
    outside = sol.sample(np.array([w[0].x - 1e-6, w[1].x + 1e-6, 0.0, 4.0]), t)
    assert np.all(outside["h"] == 0) and np.all(outside["u"] == 0)


@pytest.mark.parametrize("t", [0.05, 0.4, 0.9, 1.6, 3.3])
def test_shallow_water_equations_hold_in_the_wet_region(t):
    """Central differences (step d = 1e-3 in x and t) of the exact h, q = h u at wet points
    (|x - X| <= 0.9 a, so every stencil point is wet). With s = x - X(t), |X^(k)| <= |xi| w^k:

    mass: q = h X' is quadratic in x, so q_x is exact; h_ttt = 2 h0/a^2 (s X''' - 3 X' X''),
      so |residual| <= d^2/6 H3, H3 = 2 h0 |xi| w^3 (3|xi| + a)/a^2;
    momentum: h u^2 is quadratic in x (exact); (g h^2/2)_xxx = 12 g h0^2 s/a^4, at most
      12 g h0^2/a^3; q_ttt = h_ttt X' + 3 h_tt X'' + 3 h_t X''' + h X'''' with |h| <= h0,
      |h_t| <= 2 h0 |xi| w/a, |h_tt| <= 2 h0 |xi| w^2 (|xi| + a)/a^2;

    plus round-off, 100 eps (size of the values)/d."""
    sol = ThackerPlanar.swashes()
    h0, a, xi, w, g = sol.h0, sol.a, abs(sol.xi), sol.omega, sol.g
    d = 1e-3
    X = sol.centre(t)
    x = X + np.linspace(-0.9 * a, 0.9 * a, 37)

    def h_at(xx, tt):
        return sol.sample(xx, tt)["h"]

    def q_at(xx, tt):
        s = sol.sample(xx, tt)
        return s["h"] * s["u"]

    def F_at(xx, tt):
        s = sol.sample(xx, tt)
        return s["h"] * s["u"] ** 2 + 0.5 * g * s["h"] ** 2

    mass = central(lambda tt: h_at(x, tt), t, d) + central(lambda xx: q_at(xx, t), x, d)
    momentum = (central(lambda tt: q_at(x, tt), t, d) + central(lambda xx: F_at(xx, t), x, d)
                + g * h_at(x, t) * sol.bottom_slope(x))
    H3 = 2 * h0 * xi * w**3 * (3 * xi + a) / a**2
    H2 = 2 * h0 * xi * w**2 * (xi + a) / a**2
    H1 = 2 * h0 * xi * w / a
    Q3 = H3 * xi * w + 3 * H2 * xi * w**2 + 3 * H1 * xi * w**3 + h0 * xi * w**4
    round_mass = 100 * EPS * (h0 + h0 * xi * w) / d
    round_mom = 100 * EPS * (h0 * xi * w + h0 * (xi * w) ** 2 + g * h0**2) / d
    assert np.max(np.abs(mass)) <= d * d / 6 * H3 + round_mass
    assert np.max(np.abs(momentum)) <= d * d / 6 * (Q3 + 12 * g * h0**2 / a**3) + round_mom


@pytest.mark.parametrize("t", [0.0, 0.37, 1.0, 2.5, 10.0303])
def test_mass_is_conserved_exactly(t):
    """int h dx = (4/3) a h0 at every time (h is a parabola between the shorelines: the
    10-point Gauss rule split at the shorelines is exact to round-off)."""
    sol = ThackerPlanar.swashes()
    edges = np.linspace(0.0, 4.0, 41)
    sums = cell_integrals(lambda x: {"h": sol.sample(x, t)["h"]}, edges, [v.x for v in sol.waves(t)])
    assert sums["h"].sum() == pytest.approx(4.0 / 3.0 * sol.a * sol.h0, rel=1e-13)


def test_solution_is_periodic_with_period_2pi_over_omega():
    """h(x, t + T) = h(x, t), u too (cos and sin of w t + 2 pi: round-off of w t ~ 1e-15)."""
    sol = ThackerPlanar.swashes()
    x = np.linspace(0, 4, 201)
    for t in (0.1, 0.8, 1.9):
        a, b = sol.sample(x, t), sol.sample(x, t + sol.period)
        assert np.allclose(a["h"], b["h"], rtol=0, atol=1e-13) and np.allclose(a["u"], b["u"], rtol=0, atol=1e-13)
    half = sol.sample(x, 0.5 * sol.period)  # half a period: mirrored about x_c
    start = sol.sample(2 * sol.x_c - x, 0.0)
    assert np.allclose(half["h"], start["h"], atol=1e-13)


@pytest.mark.parametrize("t", [0.0, 0.3, 1.2])
def test_free_surface_is_planar_between_the_shorelines(t):
    """eta = h + b = (h0/a^2)((x - x_c)^2 - (x - X)^2): linear with slope 2 h0 (X - x_c)/a^2
    (second differences vanish to round-off); outside, eta = b."""
    sol = ThackerPlanar.swashes()
    lo, hi = sol.shorelines(t)
    x = np.linspace(lo + 1e-3, hi - 1e-3, 101)
    eta = sol.free_surface(x, t)
    assert np.max(np.abs(np.diff(eta, 2))) <= 1e-14
    slope = np.diff(eta) / np.diff(x)
    assert np.allclose(slope, 2 * sol.h0 * (sol.centre(t) - sol.x_c) / sol.a**2, atol=1e-11)
    dry = np.array([lo - 0.1, hi + 0.1])
    assert np.array_equal(sol.free_surface(dry, t), sol.bottom(dry))


def test_thacker_wrapper_checks_the_domain():
    system, params = ShallowWater(), {"g": G}
    sol = ThackerPlanarExact(system, params, Domain((0.0, 4.0), "reflective", "reflective"))
    assert [w.kind for w in sol.waves(0.4)] == ["dry_front", "dry_front"]
    avg = sol.cell_averages(np.linspace(0, 4, 81), 0.4)
    assert avg["mass"].sum() * 0.05 == pytest.approx(2.0 / 3.0, rel=1e-13)
    with pytest.raises(ExactNotAvailable, match="leaves the domain"):
        ThackerPlanarExact(system, params, Domain((0.0, 3.0), "reflective", "reflective"))


# --- lake at rest -------------------------------------------------------------------

def test_lake_at_rest_with_an_immersed_bump():
    """SWASHES §3.1.1: eta0 = 0.5; h + b = 0.5 everywhere, h from 0.3 (top of the bump) to
    0.5, u = 0; no shoreline, the bump's kinks at 8 and 12; volume 0.5 * 25 - 8/15
    (int of the bump = 0.8 - 0.05 * 16/3)."""
    lake = LakeAtRest.swashes_immersed()
    x = np.linspace(0, 25, 2001)
    q = lake.sample(x, 3.0)
    assert np.allclose(q["h"] + swashes_bump(x), 0.5, rtol=0, atol=1e-15)
    assert np.all(q["u"] == 0) and q["h"].min() == pytest.approx(0.3, rel=1e-14)
    assert lake.shorelines == () and [(w.kind, w.x) for w in lake.waves(0.0)] == [("kink", 8.0), ("kink", 12.0)]
    sums = cell_integrals(lambda xx: {"h": lake.sample(xx, 0.0)["h"]}, np.linspace(0, 25, 26), [w.x for w in lake.waves(0)])
    assert sums["h"].sum() == pytest.approx(12.5 - 8.0 / 15.0, rel=1e-14)


def test_lake_at_rest_with_an_emerged_bump():
    """SWASHES §3.1.2: eta0 = 0.1; shorelines where 0.2 - 0.05 s^2 = 0.1, s = x - 10 = -/+ sqrt 2;
    dry between them; volume 0.1 * 21 + 2 int_sqrt2^2 (0.05 s^2 - 0.1) ds = 2.1 + 0.4 (sqrt2 - 1)/3."""
    lake = LakeAtRest.swashes_emerged()
    r2 = math.sqrt(2.0)
    assert lake.shorelines == pytest.approx((10 - r2, 10 + r2), abs=1e-13)
    kinds = [(w.kind, w.x, w.speed) for w in lake.waves(5.0)]
    assert [k for k, _, _ in kinds] == ["kink", "dry_front", "dry_front", "kink"]
    assert all(s == 0.0 for _, _, s in kinds)
    x = np.linspace(0, 25, 2501)
    q = lake.sample(x, 0.0)
    dry = np.abs(x - 10) < r2
    assert np.all(q["h"][dry] == 0) and np.all(q["h"][~dry] >= 0) and np.all(q["u"] == 0)
    assert np.allclose((q["h"] + swashes_bump(x))[~dry], 0.1, rtol=0, atol=1e-15)
    assert np.array_equal(lake.free_surface(x), np.maximum(0.1, swashes_bump(x)))
    sums = cell_integrals(lambda xx: {"h": lake.sample(xx, 0.0)["h"]}, np.linspace(0, 25, 26), [w.x for w in lake.waves(0)])
    assert sums["h"].sum() == pytest.approx(2.1 + 0.4 * (r2 - 1) / 3, rel=1e-13)


@pytest.mark.parametrize("eta0", [0.5, 0.1])
def test_lake_at_rest_is_a_steady_solution(eta0):
    """u = 0, h independent of t, so the residual is (g h^2/2)_x + g h b' (central difference
    with step d = 1e-3, at wet points at least 2d from kinks and shorelines). On the bump
    h = c + 0.05 s^2 and (h^2)_xxx = 0.06 s, |s| <= 2: truncation <= (d^2/6) (g/2) 0.12;
    elsewhere h is constant (exact); plus round-off 100 eps g h^2/d."""
    lake = LakeAtRest(eta0, swashes_bump, (0.0, 25.0), (8.0, 12.0))
    d = 1e-3
    x = np.linspace(0.5, 24.5, 4801)
    avoid = np.array([8.0, 12.0, *lake.shorelines])
    x = x[np.min(np.abs(x[:, None] - avoid[None, :]), axis=1) > 2 * d]
    x = x[lake.sample(x, 0.0)["h"] > 0]
    h = lambda xx: lake.sample(xx, 1.0)["h"]  # noqa: E731
    residual = central(lambda xx: 0.5 * G * h(xx) ** 2, x, d) + G * h(x) * swashes_bump_slope(x)
    assert np.max(np.abs(residual)) <= d * d / 6 * 0.5 * G * 0.12 + 100 * EPS * G * eta0**2 / d
    assert np.array_equal(lake.sample(x, 0.0)["h"], lake.sample(x, 123.0)["h"])


def test_lake_wrapper_finds_shorelines_in_the_domain():
    sol = LakeAtRestExact(ShallowWater(), {"g": G}, Domain((0.0, 25.0), "reflective", "reflective"), 0.1, swashes_bump, (8.0, 12.0))
    assert [w.kind for w in sol.waves(1.0)] == ["kink", "dry_front", "dry_front", "kink"]
    avg = sol.cell_averages(np.linspace(0, 25, 101), 1.0)
    assert np.all(avg["momentum"] == 0)
    assert avg["mass"].sum() * 0.25 == pytest.approx(2.1 + 0.4 * (math.sqrt(2) - 1) / 3, rel=1e-13)
