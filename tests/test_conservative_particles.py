"""The exactly conservative particle method ``conservative-particles``
(Farjoun & Seibold, J. Comput. Phys. 228 (2009) 5298-5315; issue 5).

Every assertion compares with an exact solution, an exact identity or a
conserved total, against a bound derived next to it: round-off (where the
method is exact), the order of the method (with a stated margin), the
sampling bound of the exact solution (``l1_error_bound``), or a number the
issue requires (said so).
"""

from __future__ import annotations

from fractions import Fraction

import numpy as np
import pytest

import pmbench
from pmbench.exact import exact_solution
from pmbench.models.fluxes import BUCKLEY_LEVERETT, BURGERS, QUARTIC, df
from pmbench_plugins.conservative_particles.area import area_coef, inv_df
from pmbench_plugins.conservative_particles.merge import merge_value

SOLVER = "conservative-particles"
EPS = np.finfo(float).eps
RIEMANN = ["burgers-shock", "burgers-rarefaction", "burgers-transonic", "lwr-red-light", "lwr-green-light"]


def run(case, n, **params):
    res = pmbench.solve(case, SOLVER, n, **params)
    assert res.ok, res.reason
    return res, pmbench.errors(case, res)


def orders(case, ns, **params):
    errs = [run(case, n, **params)[1]["l1_u"] for n in ns]
    slope = -np.polyfit(np.log(ns), np.log(errs), 1)[0]
    return np.array(errs), slope


# --- the plugin ------------------------------------------------------------------

def test_registered_with_its_parameters():
    solver = pmbench.solvers()[SOLVER]
    assert solver.family == "conservative-particles"
    assert solver.equations == ("scalar",)
    assert solver.parameters["shocks"].default == "merge"
    assert set(solver.parameters["shocks"].choices) == {"merge", "track"}
    assert solver.parameters["postprocess"].default is True
    assert solver.parameters["d_max"].default == pytest.approx(4.0 / 3.0)


def test_bad_d_max_is_a_failed_result():
    res = pmbench.solve("burgers-shock", SOLVER, 50, d_max=0.0)
    assert res.status == "failed" and "d_max" in res.reason


# --- what the method needs of the flux ---------------------------------------------

def _bl(u, M):
    return u * u / (u * u + M * (1 - u) ** 2)


def _bl_d(u, M):
    d = u * u + M * (1 - u) ** 2
    return 2 * M * u * (1 - u) / (d * d)


@pytest.mark.parametrize("kind,a,u1", [(QUARTIC, 0.0, 0.6), (BUCKLEY_LEVERETT, 0.5, 0.7), (BURGERS, 0.0, -0.3)])
def test_area_function_is_stable_as_the_values_meet(kind, a, u1):
    # a(u1, u2) = [u f' - f]/[f'] (14), reference in exact rational arithmetic
    # (f, f' of these fluxes are rational). The quotient of differences alone
    # would lose all digits as u2 -> u1; the weighted-mean form must keep the
    # relative error at a few ulps (bound 64 eps) over 12 decades of |u2 - u1|.
    M = Fraction(a)
    for k in range(1, 13):
        u2 = u1 + 10.0 ** -k
        p, q = Fraction(u1), Fraction(u2)
        if kind == QUARTIC:
            f, fp = (lambda v: v**4 / 4), (lambda v: v**3)
        elif kind == BURGERS:
            f, fp = (lambda v: v * v / 2), (lambda v: v)
        else:
            f, fp = (lambda v: _bl(v, M)), (lambda v: _bl_d(v, M))
        g = lambda v: v * fp(v) - f(v)  # noqa: E731
        exact = float((g(q) - g(p)) / (fp(q) - fp(p)))
        got = area_coef(kind, float(a), u1, u2)
        assert abs(got - exact) <= 64 * EPS * abs(exact), (k, got, exact)


@pytest.mark.parametrize("kind,a,u1,u2", [(QUARTIC, 0.0, 0.3, 0.7), (BUCKLEY_LEVERETT, 0.5, 0.5, 0.9),
                                          (BUCKLEY_LEVERETT, 0.5, 0.05, 0.3)])
def test_insertion_lies_on_the_interpolant_and_keeps_the_area(kind, a, u1, u2):
    # eq. (15): the particle at the gap's midpoint with f'(u_m) = (f'(u1) + f'(u2))/2
    # is on the similarity profile (f' linear in x); both halves are the old
    # profile, so (d/2) a(u1, u_m) + (d/2) a(u_m, u2) = d a(u1, u2) to round-off.
    sm = 0.5 * (df(kind, a, u1) + df(kind, a, u2))
    um = inv_df(kind, a, sm, u1, u2)
    assert abs(df(kind, a, um) - sm) <= 8 * EPS * (abs(sm) + 1)
    whole = area_coef(kind, a, u1, u2)
    halves = 0.5 * area_coef(kind, a, u1, um) + 0.5 * area_coef(kind, a, um, u2)
    assert abs(halves - whole) <= 16 * EPS * abs(whole)


def test_merge_value_solves_the_area_balance_and_is_between_the_merged_values():
    # eq. (16): F(w) = (xc - x1) a(u1, w) + (x4 - xc) a(w, u4) - A = 0, with A the
    # area before (the colliding pair has zero length). F is increasing and
    # F(u3) <= 0 <= F(u2), so the root is in [u3, u2] (TVD); residual to round-off.
    rng = np.random.default_rng(5)
    for _ in range(200):
        u1, u2, u3, u4 = np.sort(rng.uniform(0.1, 1.0, 4))[::-1]  # compressive: u1 >= u2 > u3 >= u4
        x1, xc, x4 = 0.0, rng.uniform(0.1, 1.0), rng.uniform(1.1, 2.0)
        A = (xc - x1) * area_coef(QUARTIC, 0.0, u1, u2) + (x4 - xc) * area_coef(QUARTIC, 0.0, u3, u4)
        w, ok = merge_value(QUARTIC, 0.0, x1, u1, xc, x4, u4, A, u3, u2)
        assert ok and u3 <= w <= u2
        res = (xc - x1) * area_coef(QUARTIC, 0.0, u1, w) + (x4 - xc) * area_coef(QUARTIC, 0.0, w, u4) - A
        assert abs(res) <= 32 * EPS * A


# --- exactness --------------------------------------------------------------------

@pytest.mark.parametrize("shocks", ["merge", "track"])
@pytest.mark.parametrize("case", RIEMANN)
def test_riemann_problems_are_exact_at_every_resolution(case, shocks):
    # A jump is two particles at one point: u_L < u_R opens a centred fan, which
    # the similarity interpolant (19/20) is exactly (insertion keeps it); u_L > u_R
    # is a shock whose position (post-processed or tracked) is fixed by the exactly
    # conserved area. So the only error is round-off in positions (~1e-16 * |x|)
    # times the jump, integrated over the domain: far below the 1e-12.
    for n in pmbench.load_case(case).run.resolutions:
        res, e = run(case, n, shocks=shocks)
        assert e["l1_u"] <= 1e-12, (n, e["l1_u"])


@pytest.mark.parametrize("shocks", ["merge", "track"])
def test_fans_refined_by_a_small_d_max_stay_exact(shocks):
    # d_max = 0.1 h inserts ~10x more particles than the initial count into the
    # fans (the arrays grow on the way); insertion is on the interpolant, so the
    # solution stays exact to round-off.
    for case in ("burgers-rarefaction", "lwr-green-light"):
        res, e = run(case, 100, d_max=0.1, shocks=shocks)
        assert res.diagnostics["particles_max"] > 2 * 100 + 64  # beyond the initial capacity
        assert e["l1_u"] <= 1e-12


def test_simultaneous_collisions_are_merged_together():
    # Burgers 1 | 0 on a uniform grid: the shock particle (speed 1/2) meets its
    # left (speed 1) and right (speed 0) neighbours at the same instant, every 2h.
    res, e = run("burgers-shock", 100)
    assert res.diagnostics["max_cluster"] >= 3 and res.events["cluster_merges"] > 0
    assert e["l1_u"] <= 1e-12


@pytest.mark.parametrize("shocks", ["merge", "track"])
def test_piecewise_linear_burgers_is_exact(shocks):
    # Piecewise-linear Burgers data: the particles at the breakpoints carry the
    # exact values, linear interpolants are exact solutions, and every shock sits
    # where the exactly conserved area puts it -- tracked (no ODE: the position
    # solves Phi(X, t) = Phi0 + [g] t, the integrated Rankine-Hugoniot relation,
    # to round-off) or post-processed between its neighbours' exact profiles.
    # Issue 5 asks track <= 1e-9 and a merge order >= 1.8; both modes are exact
    # to round-off here, which is stronger (bound 1e-12: 1e4 ulps of the domain).
    for n in (100, 200, 400, 800, 1600):
        res, e = run("burgers-piecewise-linear", n, shocks=shocks)
        assert e["l1_u"] <= 1e-12, (n, e["l1_u"])


def test_buckley_leverett_track_finds_the_welge_shock_exactly():
    # Track mode: the jump 1 | 0 with an inflection particle becomes a fan (an
    # exact similarity profile) and a shock at the area position; the area
    # relation makes the shock settle where the fan's characteristic speed equals
    # the shock speed (Welge's tangent) -- exactly, since the Riemann solution is
    # self-similar and conserves area.
    for n in (100, 400):
        res, e = run("buckley-leverett", n, shocks="track")
        assert e["l1_u"] <= 1e-12


# --- convergence --------------------------------------------------------------------

def test_sine_nwave_second_order_with_postprocessing_first_without():
    # Smooth parts: the interpolant of sampled smooth data is second order in h,
    # and characteristics carry it exactly. The shock: with post-processing it is
    # a discontinuity at the area position between second-order sides, O(h^2);
    # without, the shock particle's two compression interpolants smear the jump
    # over ~h, O(h). Fitted orders 2 and 1; asserted >= 1.8 and < 1.5 (issue 5),
    # the margin covering where the last merge fell before t_end.
    ns = [100, 200, 400, 800, 1600, 3200]
    errs, order = orders("burgers-sine-nwave", ns)
    assert order >= 1.8, (errs, order)
    bound = exact_solution(pmbench.load_case("burgers-sine-nwave")).l1_error_bound
    assert errs[-1] >= 20 * bound  # the exact solution's own sampling error is negligible
    errs_raw, order_raw = orders("burgers-sine-nwave", ns, postprocess=False)
    assert order_raw < 1.5 and np.all(errs_raw > errs)


def test_quartic_bump_after_the_shock():
    # The paper's Fig. (quartic flux, t = 10, h = 0.01): about 1.5e-5 with
    # post-processing, slope ~2; issue 5: L1 <= 3e-5 at 1000 particles, order >= 1.7.
    ns = [250, 500, 1000, 2000]
    errs, order = orders("quartic-bump", ns)
    assert errs[ns.index(1000)] <= 3e-5
    assert order >= 1.7
    assert errs[-1] >= 20 * exact_solution(pmbench.load_case("quartic-bump")).l1_error_bound


def test_buckley_leverett_merge_first_order():
    # Merge mode (the 2009 method): the shock across the inflection value is a
    # special-merged inflection particle, smeared over ~h: first order (the paper
    # shows slope 1.1); issue 5: order >= 0.9. The paper's value at h = 0.01
    # (n = 200 here) is 2.0e-3; a first-order method is within a factor 2 of it.
    errs, order = orders("buckley-leverett", [100, 200, 400, 800])
    assert order >= 0.9, (errs, order)
    assert errs[1] <= 4.0e-3


def test_buckley_leverett_merge_beats_the_finite_volume_baseline():
    if "fv-reference" not in pmbench.solvers():
        pytest.skip("the finite-volume baseline fv-reference is not registered")
    # Issue 5: below the baseline's L1 at the same n (the paper, at h = 0.01:
    # 2.0e-3 against CLAWPACK's 3.5e-3; n = 200 is h = 0.01 on this domain).
    for n in (100, 200, 400, 800):
        mine = run("buckley-leverett", n)[1]["l1_u"]
        base = pmbench.errors("buckley-leverett", pmbench.solve("buckley-leverett", "fv-reference", n))["l1_u"]
        assert mine < base, (n, mine, base)


def test_smooth_wave_through_open_boundaries():
    # Burgers, u0 = 0.5 + 0.25 sin(2 pi x) on [0, 1] with outflow ends, t = 0.5
    # (before breaking, t_b = 1/(0.5 pi) = 0.64): the wave leaves through x = 1
    # and the constant boundary state enters at x = 0. Before a shock the method
    # is the exact solution of its initial interpolant (linear for Burgers), so
    # by L1 contraction L1 <= (b - a) h^2 max|u0''| / 8 with h = 1/(n-1).
    case = {
        "name": "burgers-open-wave", "title": "smooth wave through outflow ends", "equations": "scalar",
        "parameters": {"flux": "burgers"}, "domain": {"x": [0.0, 1.0], "boundary": "outflow"},
        "initial": {"kind": "expression", "u": "0.5 + 0.25*sin(2*pi*x)"},
        "run": {"t_end": 0.5, "resolutions": [200]},
    }
    c = pmbench.load_case(case)
    n = 200
    res, e = run(c, n)
    h = 1.0 / (n - 1)
    assert e["l1_u"] <= h * h * 0.25 * (2 * np.pi) ** 2 / 8 + exact_solution(c).l1_error_bound
    assert res.events["dropped"] > 0 and res.events["inflow_insertions"] > 0
    assert abs(e["drift_mass"]) <= 1e-13


# --- conservation, entropy ----------------------------------------------------------

@pytest.mark.parametrize("shocks", ["merge", "track"])
def test_a_shock_leaving_through_an_open_boundary_is_accounted(shocks):
    # The wave of the previous test at t = 1.5: it breaks at t = 0.64 and its shock
    # leaves through x = 1 (particles dropped, a merge stencil across the boundary,
    # a tracked shock crossing it). The inflow is integrated exactly between events
    # (split where an element crosses) and area a merge moves across the boundary
    # is counted, so the drift is round-off (issue 5: <= 1e-13).
    case = {
        "name": "burgers-open-shock", "title": "a shock leaving through an outflow end", "equations": "scalar",
        "parameters": {"flux": "burgers"}, "domain": {"x": [0.0, 1.0], "boundary": "outflow"},
        "initial": {"kind": "expression", "u": "0.5 + 0.25*sin(2*pi*x)"},
        "run": {"t_end": 1.5, "resolutions": [200]},
    }
    for n in (50, 200):
        res, e = run(pmbench.load_case(case), n, shocks=shocks)
        assert abs(e["drift_mass"]) <= 1e-13, (n, e["drift_mass"])
        assert res.events["dropped"] > n // 2


@pytest.mark.parametrize("shocks", ["merge", "track"])
@pytest.mark.parametrize("case", RIEMANN + ["burgers-piecewise-linear", "burgers-sine-nwave", "quartic-bump", "buckley-leverett"])
def test_area_is_conserved_to_round_off(case, shocks):
    # Every event conserves the area exactly in exact arithmetic (merges solve
    # (16), insertions are on the interpolant, a tracked shock carries its area
    # relation over), and the boundary flux is integrated exactly; what remains is
    # round-off of sums of ~n terms of size ~1/n: relative drift <= 1e-13 (issue 5).
    res, e = run(case, 400, shocks=shocks)
    assert abs(e["drift_mass"]) <= 1e-13, e["drift_mass"]
    assert {"t", "mass", "inflow_mass"} <= set(res.history.columns)


@pytest.mark.parametrize("case", ["burgers-sine-nwave", "quartic-bump", "buckley-leverett", "burgers-piecewise-linear"])
def test_merges_are_tvd_and_do_not_create_entropy(case):
    # The merged value lies between the merged particles' values (TVD), and a merge
    # does not increase int u^2/2 dx (entropy check, Lemma 26): counted by the
    # kernel with a tolerance of 1e-12 relative; there must be none.
    res, _ = run(case, 400)
    assert res.events["merges"] > 0
    assert res.diagnostics["tvd_violations"] == 0
    assert res.diagnostics["entropy_violations"] == 0


def test_postprocessing_conserves_the_shown_area():
    # The post-processed field (discontinuities placed by area) has the same
    # integral as the particle solution it is drawn from.
    case = pmbench.load_case("burgers-sine-nwave")
    res, _ = run(case, 400)
    raw, _ = run(case, 400, postprocess=False)
    shown = res.reconstructor.total(0.0, 1.0)
    assert abs(shown - raw.reconstructor.total(0.0, 1.0)) <= 1e-13
    assert abs(shown - res.history["mass"].iloc[-1]) <= 1e-13
