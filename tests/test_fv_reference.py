"""The finite-volume baseline ``fv-reference`` (plugins/fv_reference).

Every assertion compares with an exact solution, an exact total or an exact
flux, against a bound derived next to it: from the order of the method, from
round-off (a few ulps per cell and step), or a requirement of issue 8 (stated
as such). Errors of this grid method are measured by the harness against
exact cell averages (``result.cell_edges`` is set), see pmbench.metrics.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import pmbench
from pmbench.models.fluxes import Flux
from pmbench_plugins.fv_reference.grid import cell_edges, initial_state
from pmbench.exact_solutions.shallow_water import ShallowWaterRiemann, WaterState, star_depth
from pmbench_plugins.fv_reference import (kernels_bathymetry, kernels_continuity, kernels_euler, kernels_scalar,
                                         kernels_shallow_water)
from pmbench_plugins.fv_reference import solver as fv_solver
from pmbench_plugins.fv_reference import stepper
from pmbench_plugins.fv_reference.history import History
from pmbench_plugins.fv_reference.limiters import LIMITERS, limited_slope
from pmbench_plugins.fv_reference.riemann import godunov_concave, godunov_convex, godunov_scalar
from pmbench_plugins.fv_reference.riemann_shallow_water import exact_flux, hll_flux
from pmbench_plugins.fv_reference.scalar_points import critical_points, speed_extremum_points

SOLVER = "fv-reference"
EPS = np.finfo(float).eps


def run(case, n, **params):
    res = pmbench.solve(case, SOLVER, n, **params)
    assert res.ok, res.reason
    return res, pmbench.errors(case, res)


def roundoff(res) -> float:
    """Bound on the relative conservation drift from rounding: each step adds at
    most a few ulps of every cell's value (one subtraction, one product, one
    sum), so |drift| <= c eps steps with c = 10 as margin, plus the n-term sums."""
    return 10 * EPS * (res.steps + len(res.x))


# --- the plugin ------------------------------------------------------------------

def test_registered_with_its_parameters():
    solver = pmbench.solvers()[SOLVER]
    assert solver.family == "finite-volume"
    assert set(solver.equations) == {"continuity", "scalar", "shallow_water", "euler"}
    assert solver.parameters["limiter"].default == "mc"
    assert set(solver.parameters["limiter"].choices) == {"mc", "minmod", "vanleer"}
    assert solver.parameters["cfl"].default == 0.9
    assert solver.parameters["dt"].default == 0.0
    assert solver.parameters["flux"].default == "exact"
    assert set(solver.parameters["flux"].choices) == {"exact", "hll"}


def test_one_step_driver_serves_the_four_systems():
    # Each system is a physics type registered with all five roles of the
    # shared driver (shallow water twice: flat, and over a bottom); a
    # registration missing a role is refused.
    physics = {kernels_euler.EulerPhysics, kernels_shallow_water.ShallowWaterPhysics,
               kernels_bathymetry.ShallowWaterBottomPhysics,
               kernels_scalar.ScalarPhysics, kernels_continuity.ContinuityPhysics}
    assert physics <= set(stepper._SYSTEMS)
    for roles in stepper._SYSTEMS.values():
        assert set(roles) == set(stepper.ROLES)
    with pytest.raises(TypeError):
        stepper.register(tuple, primitives=None)


def test_cached_steps_are_keyed_by_every_source_they_inline():
    # numba keys a cached function by its own file only; the entry points close
    # over a hash of every module of the package and of the flux models, so an
    # edit anywhere reaches the cache key (a stale step would survive otherwise).
    package = {p.name for p in stepper.SOURCE_FILES[0].parent.glob("*.py")}
    assert package <= {p.name for p in stepper.SOURCE_FILES}
    assert "fluxes.py" in {p.name for p in stepper.SOURCE_FILES}
    for entry in (stepper.march, stepper.step, stepper.speed):
        assert stepper.SOURCE_STAMP in [c.cell_contents for c in entry.py_func.__closure__]
    assert stepper.source_stamp(stepper.SOURCE_FILES[:-1]) != stepper.SOURCE_STAMP


# --- building blocks -------------------------------------------------------------

def test_initial_cell_averages_are_exact():
    # Sod with 7 cells: x0 = 1/2 lies inside cell 3 ([3/7, 4/7]), which must hold
    # the exact mix theta*1 + (1-theta)*0.125 with theta = (1/2 - 3/7)*7 = 1/2.
    case = pmbench.load_case("sod")
    U = initial_state(case, cell_edges(case.domain, 7))[:, 2:9]
    expect = np.array([1, 1, 1, 0.5 * (1 + 0.125), 0.125, 0.125, 0.125])
    np.testing.assert_allclose(U[0], expect, rtol=4 * EPS)
    # total energy: int p/(gamma-1) dx = (0.5*1 + 0.5*0.1)/0.4, exactly
    assert abs(U[2].sum() / 7 - 0.55 / 0.4) <= 8 * EPS


@pytest.mark.parametrize("name", ["minmod", "mc", "vanleer"])
def test_limiters_follow_their_formulas_and_stay_tvd(name):
    rng = np.random.default_rng(1)
    for a, b in rng.normal(size=(500, 2)):
        s = limited_slope(LIMITERS[name], a, b)
        if a * b <= 0:
            assert s == 0.0
            continue
        expect = {"minmod": math.copysign(min(abs(a), abs(b)), a),
                  "mc": math.copysign(min(2 * abs(a), 2 * abs(b), abs(a + b) / 2), a),
                  "vanleer": 2 * a * b / (a + b)}[name]
        assert abs(s - expect) <= 4 * EPS * abs(expect)
        # TVD: the face values w +- s/2 stay between the neighbours
        assert abs(s) <= 2 * min(abs(a), abs(b)) * (1 + 4 * EPS)


@pytest.mark.parametrize("name,a,lo,hi", [("burgers", 0.0, -2.0, 2.0), ("lwr", 0.0, 0.0, 1.0),
                                          ("quartic", 0.0, -1.5, 1.5), ("buckley_leverett", 0.5, 0.0, 1.0)])
def test_godunov_flux_is_the_extremum_of_f_between_the_states(name, a, lo, hi):
    # F = min over [uL, uR] of f if uL <= uR, else max over [uR, uL]. Against a
    # brute-force extremum on 20001 points: the sampled extremum misses the true
    # one by at most max|f'| * h at an end point and 0.5 max|f''| h^2 inside
    # (f' = 0 there), h = interval / 20000; we allow 2 max|f'| h.
    flux = Flux(name, a)
    crit = critical_points(flux, lo, hi)
    rng = np.random.default_rng(2)
    grid = np.linspace(lo, hi, 4001)
    fmax = float(np.max(np.abs(flux.df(grid))))
    for ul, ur in rng.uniform(lo, hi, size=(300, 2)):
        s = np.linspace(min(ul, ur), max(ul, ur), 20001)
        fs = flux.f(s)
        brute = fs.min() if ul <= ur else fs.max()
        got = godunov_scalar(flux.kind, flux.a, ul, ur, crit)
        tol = 2 * fmax * (abs(ur - ul) / 20000) + 8 * EPS
        assert abs(got - brute) <= tol
        # and it is attained exactly: at an end point or at a root of f' inside
        inside = [c for c in crit if min(ul, ur) < c < max(ul, ur)]
        assert got in [float(flux.f(v)) for v in (ul, ur, *inside)]


@pytest.mark.parametrize("name,lo,hi", [("burgers", -2.0, 2.0), ("quartic", -1.5, 1.5), ("lwr", -0.5, 1.5)])
def test_closed_form_godunov_flux_is_the_general_extremum(name, lo, hi):
    # A convex flux with its one critical point c: min over [uL, uR] is f at the
    # point of the interval nearest to c, max at an end point (concave: the
    # other way round). Both forms pick the same f value; the floats agree
    # unless f is not monotone to the last ulp near c (4 eps |F|).
    flux = Flux(name)
    crit = critical_points(flux, lo, hi)
    closed = godunov_convex if flux.shape == "convex" else godunov_concave
    rng = np.random.default_rng(7)
    for ul, ur in rng.uniform(lo, hi, size=(2000, 2)):
        general = godunov_scalar(flux.kind, flux.a, ul, ur, crit)
        assert abs(closed(flux.kind, flux.a, ul, ur, crit[0]) - general) <= 4 * EPS * max(abs(general), 1e-300)


def test_a_non_finite_scalar_cell_fails_the_step_and_is_located():
    # The scalar update looks for bad cells only when the total or the speed is
    # not finite, which any non-finite cell makes them (inf + x = inf, nan
    # propagates): the step must still fail with the first bad cell's index.
    flux = Flux("burgers")
    p = kernels_scalar.ScalarPhysics(flux.kind, flux.a, kernels_scalar.CONVEX, np.zeros(1), np.empty(0))
    n = 12
    U = np.ones((1, n + 4))
    U[0, 2 + 7] = np.nan
    work = [np.zeros_like(U) for _ in range(5)]
    low, sign, out = np.zeros(n + 4, dtype=np.int64), np.ones(1), np.zeros(5)
    code = stepper.step(p, U, *work, low, 0.01, 0.1, LIMITERS["mc"], 2, 0, 0, sign, out[4:], out)
    # NON_FINITE at the NaN cell or its left neighbour (whose slope and right
    # face see it; whether min/max pass the NaN on decides which is first)
    assert code == 1 and out[2] in (6.0, 7.0)


def test_nonconvex_time_step_sees_the_speed_between_the_states():
    # Buckley-Leverett 1 | 0: f'(0) = f'(1) = 0, yet the waves between move at up
    # to max f' (at the inflection point). The kernel's speed must be that
    # maximum (sampled on 20001 points: the sample misses it by O(h^2)).
    flux = Flux("buckley_leverett", 0.5)
    U = np.zeros((1, 8))
    U[0, 2:4] = 1.0
    p = kernels_scalar.ScalarPhysics(flux.kind, flux.a, kernels_scalar.GENERAL, critical_points(flux, 0.0, 1.0),
                                     speed_extremum_points(flux, 0.0, 1.0))
    s = stepper.speed(p, U, 0)
    true = float(flux.df(np.linspace(0, 1, 20001)).max())
    assert abs(s - true) <= 1e-6 * true


# --- Euler ---------------------------------------------------------------------------

def test_sod_meets_the_accuracy_of_the_established_code():
    # Requirements of issue 8 (PyClaw with the MC limiter: 5.0e-4 and 1.6e-4):
    # density L1 <= 5.5e-4 at 800 cells and <= 1.8e-4 at 3200; fitted order
    # >= 0.8, which lies between the contact's 2/3 (a second-order scheme smears
    # a contact over ~dx^(2/3)) and the shock's and fan's 1.
    frame = pmbench.convergence("sod", SOLVER, [100, 200, 400, 800, 1600, 3200])
    assert (frame["status"] == "ok").all()
    l1 = dict(zip(frame["n"], frame["l1_rho"]))
    assert l1[800] <= 5.5e-4
    assert l1[3200] <= 1.8e-4
    assert frame.attrs["order"]["rho"] >= 0.8
    # conservation with the boundary fluxes accounted: round-off (see roundoff())
    for k in ("mass", "momentum", "energy"):
        assert frame[f"drift_{k}"].abs().max() <= 10 * EPS * (2000 + 3200)


def test_sod_boundary_inflow_is_the_exact_boundary_flux():
    # Until t = 0.2 no wave reaches x = 0 or 1, so the ends carry the fluxes of
    # the initial states: mass 0, energy 0, momentum p_L - p_R = 0.9; the
    # cumulative inflow must be 0.9 * 0.2 = 0.18 to round-off (steps ulps).
    res, _ = run("sod", 400)
    last = res.history.iloc[-1]
    assert last["t"] == 0.2
    assert abs(last["inflow_momentum"] - 0.18) <= 4 * EPS * res.steps
    assert last["inflow_mass"] == 0.0 and last["inflow_energy"] == 0.0
    # and the momentum total followed it: Q(t) - Q(0) = inflow
    assert abs(last["momentum"] - 0.18) <= roundoff(res)


def test_periodic_doubled_sod_is_symmetric_and_conserves_exactly():
    # sod-periodic is symmetric about x = 1: rho(x) = rho(2 - x), u(x) = -u(2 - x).
    # The scheme is mirror-symmetric in exact arithmetic, so the computed fields
    # agree with their mirror image to round-off (a wrong periodic ghost would
    # break this at O(1)). A periodic box has no inflow: totals are constant.
    res, err = run("sod-periodic", 400)
    rho, u = res.fields["rho"], res.fields["u"]
    assert np.max(np.abs(rho - rho[::-1])) <= 1e3 * EPS
    assert np.max(np.abs(u + u[::-1])) <= 1e3 * EPS
    h = res.history
    assert (h["inflow_mass"] == 0).all() and (h["inflow_energy"] == 0).all()
    for k in ("mass", "energy"):
        assert abs(h[k].iloc[-1] - h[k].iloc[0]) <= roundoff(res) * h[k].iloc[0]
    assert abs(h["momentum"].iloc[-1]) <= roundoff(res)


def test_noh_wall_is_impermeable():
    # Noh: gas at u = -1 enters at x = 1 (supersonic inflow: the zero-gradient
    # ghost copies a cell that keeps the initial state until the shock, at
    # speed 1/3, arrives) and hits the wall at x = 0. Mass then grows by exactly
    # rho |u| t = 0.6 by t = 0.6, all of it through the right end: any mass
    # through the wall would show as a difference.
    res, _ = run("noh", 200)
    h = res.history
    assert abs(h["inflow_mass"].iloc[-1] - 0.6) <= 4 * EPS * res.steps
    assert abs(h["mass"].iloc[-1] - 1.6) <= roundoff(res) * 1.6


def test_closed_box_conserves_mass_and_energy_without_inflow():
    # Sod between two reflective walls until t = 1 (waves bounce several times):
    # the mirror ghost states make the wall mass and energy fluxes zero to
    # round-off, so the totals themselves are constant.
    box = {"name": "sod-box", "title": "Sod in a closed box", "equations": "euler",
           "parameters": {"gamma": 1.4}, "domain": {"x": [0.0, 1.0], "boundary": "reflective"},
           "initial": {"kind": "riemann", "x0": 0.5, "left": {"rho": 1.0, "u": 0.0, "p": 1.0},
                       "right": {"rho": 0.125, "u": 0.0, "p": 0.1}},
           "run": {"t_end": 1.0, "resolutions": [100]}}
    case = pmbench.load_case(box)
    res = pmbench.solve(case, SOLVER, 100)
    assert res.ok, res.reason
    h = res.history
    for k in ("mass", "energy"):
        assert abs(h[k].iloc[-1] - h[k].iloc[0]) <= roundoff(res) * h[k].iloc[0]


def test_near_vacuum_stays_positive_and_symmetric():
    # Toro's 123 problem (p* = 0.00189): the positivity fallback must keep rho
    # and p > 0 (a failed step would be a failed result). The data are
    # symmetric about x = 1/2 and so is the scheme: rho even, u odd, to
    # round-off. The density converges at order >= 0.4: the start-up entropy
    # error at the centre sits on the contact at rest (u* = 0), where it is
    # smeared like a contact, over a width ~ (dx t)^(1/2): order 1/2, margin 0.1.
    coarse, e1 = run("toro-2", 200)
    fine, e2 = run("toro-2", 800)
    for res in (coarse, fine):
        assert res.fields["p"].min() > 0 and res.fields["rho"].min() > 0
        rho, u = res.fields["rho"], res.fields["u"]
        assert np.max(np.abs(rho - rho[::-1])) <= 1e3 * EPS
        assert np.max(np.abs(u + u[::-1])) <= 1e3 * EPS * 2.0
    assert e1["l1_rho"] / e2["l1_rho"] >= 4 ** 0.4


def test_smooth_entropy_wave_converges_at_second_order():
    # A density wave advected at constant u and p: the solution is smooth, so
    # MUSCL-Hancock is second order; limiter clipping at the extrema costs
    # O(dx^2) in L1 too (O(dx) deviations on O(dx) intervals). Bound 1.8.
    frame = pmbench.convergence("euler-entropy-wave", SOLVER, [50, 100, 200])
    assert frame.attrs["order"]["rho"] >= 1.8


def test_time_step_over_the_stability_limit_fails_with_a_reason():
    # MUSCL-Hancock is linearly stable for CFL <= 1 only; at 1.5 the highest
    # modes grow every step and the run must end as a failed result with the
    # time, not as an exception or NaN.
    res = pmbench.solve("sod", SOLVER, 200, cfl=1.5)
    assert res.status == "failed"
    assert "at t = " in res.reason and res.t < 0.2


def test_fixed_dt_lands_on_t_end():
    # dt = 0.0015 does not divide t_end = 0.2: ceil(0.2 / 0.0015) = 134 steps,
    # the last one shortened. CFL = 0.0015 * 2.3 / 0.005 < 0.7: the same
    # accuracy as the adaptive run within the MUSCL-Hancock dependence on the
    # CFL number (error ~ dx (1 - CFL) for the smeared waves: at most 1.5x).
    res, err = run("sod", 200, dt=0.0015)
    ref, err_ref = run("sod", 200)
    assert res.steps == math.ceil(0.2 / 0.0015) and res.t == 0.2
    assert err["l1_rho"] <= 1.5 * err_ref["l1_rho"]


# --- shallow water -----------------------------------------------------------------

def _flux_of_state(h, u, g):
    return np.array([h * u, h * u * u + 0.5 * g * h * h])


def test_exact_shallow_water_flux_is_the_flux_of_the_exact_riemann_solution():
    # Against pmbench's exact Riemann solver (safeguarded Newton to 1e-14,
    # written independently) sampled at x/t = 0: wet | wet of every wave
    # pattern (transonic fans included), dry sides and dry middles. Both roots
    # are converged to ~1e-14 relative, so the fluxes agree to 1e-12 of their
    # scale (margin 100); weak jumps (below 1e-5) take the two-rarefaction depth,
    # exact to 1e-16 (see riemann_shallow_water).
    g = 9.81
    rng = np.random.default_rng(11)
    cases = []
    for _ in range(3000):
        hl, hr = 10 ** rng.uniform(-2, 1, 2)
        ul, ur = rng.normal(0.0, 3.0, 2)
        kind = rng.integers(6)
        if kind == 1:
            hr, ur = hl * (1 + 1e-6 * rng.normal()), ul + 1e-6 * rng.normal()  # weak waves
        elif kind == 2:
            hr = 0.0  # dry right
        elif kind == 3:
            hl = 0.0  # dry left
        elif kind == 4:
            ul, ur = -abs(ul) - 2 * math.sqrt(g * hl), abs(ur) + 2 * math.sqrt(g * hr)  # dry middle
        cases.append((hl, ul, hr, ur))
    for hl, ul, hr, ur in cases:
        exact = ShallowWaterRiemann({"h": hl, "u": ul}, {"h": hr, "u": ur}, g).sample(np.array([0.0]), 1.0)
        want = _flux_of_state(float(exact["h"][0]), float(exact["u"][0]), g)
        got = np.array(exact_flux(hl, ul, hr, ur, g, 0.0))
        scale = 1.0 + np.abs(_flux_of_state(hl, ul, g)).max() + np.abs(_flux_of_state(hr, ur, g)).max()
        assert np.abs(got - want).max() <= 1e-12 * scale, (hl, ul, hr, ur, got, want)


def test_weak_shocks_take_the_two_rarefaction_depth_to_third_order():
    # With h = h_K (1 + d) the shock branch c_K (d - d^2/4 + 7 d^3/32) and the
    # rarefaction branch c_K (d - d^2/4 + 4 d^3/32) differ by (3/32) c_K d^3, so
    # the two-rarefaction depth h_0 misses h* by <= (3/32) s^3 (1 + O(s)) with
    # s = h_0 / min(h_L, h_R) - 1 (two shocks): at s <= 1e-5, below 1e-16. Here
    # at s in [1e-3, 1e-2], where the error is far above the reference's
    # 1e-14 tolerance; 1.2 allows the O(s) term.
    g = 1.0
    rng = np.random.default_rng(5)
    for _ in range(300):
        hl = 1.0 + rng.random()
        s_target = 10 ** rng.uniform(-3, -2)
        hr = hl * (1 + s_target * rng.normal())
        ul = rng.normal()
        ur = ul - 2 * s_target * math.sqrt(g * hl) * abs(rng.normal())  # compressive: shocks
        cl, cr = math.sqrt(g * hl), math.sqrt(g * hr)
        h0 = (0.5 * (cl + cr) - 0.25 * (ur - ul)) ** 2 / g
        s = h0 / min(hl, hr) - 1
        if s <= 0:
            continue
        hs = star_depth(WaterState(hl, ul, cl), WaterState(hr, ur, cr), g)
        assert abs(h0 - hs) / hs <= 1.2 * (3 / 32) * s ** 3 + 1e-14


def test_shallow_water_fluxes_are_consistent_and_walls_impermeable():
    # F(U, U) is the physical flux (consistency, exactly: no wave), and between
    # a state and its mirror image (a wall) the mass flux is zero exactly: the
    # solution is symmetric, u* = 0 in floating point too.
    g = 9.81
    rng = np.random.default_rng(3)
    for h, u in zip(10 ** rng.uniform(-3, 1, 500), rng.normal(0, 3, 500)):
        np.testing.assert_array_equal(exact_flux(h, u, h, u, g, 0.0), _flux_of_state(h, u, g))
        assert exact_flux(h, u, h, -u, g, 0.0)[0] == 0.0
        assert exact_flux(h, -u, h, u, g, 0.0)[0] == 0.0
        assert hll_flux(h, u, h, -u, g, 0.0)[0] == 0.0

def test_wet_dam_break_accuracy():
    # Requirements: no less accurate than PyClaw 5.14 (Roe, MC limiter) at 800
    # cells, depth L1 3.64e-3 (measured on this machine); issue 8's 4e-3 with
    # the HLL flux. Conservation: round-off with the boundary inflow accounted.
    res, err = run("dam-break-wet", 800)
    assert err["l1_h"] <= 3.64e-3
    assert abs(err["drift_mass"]) <= roundoff(res) and abs(err["drift_momentum"]) <= roundoff(res)
    res, err = run("dam-break-wet", 800, flux="hll")
    assert err["l1_h"] <= 4e-3


def test_wet_dam_break_converges_at_first_order():
    # A bore and the kinks of a fan: a TVD scheme is first order in L1 there
    # (the captured bore spans a fixed number of cells). The bore's position
    # within its cell makes single errors scatter by up to ~1.5x, which over a
    # factor 32 in n moves the fitted slope by <= log(1.5)/log(32) ~ 0.12: >= 0.85.
    frame = pmbench.convergence("dam-break-wet", SOLVER, [100, 200, 400, 800, 1600, 3200])
    assert (frame["status"] == "ok").all()
    assert frame.attrs["order"]["h"] >= 0.85


def test_closed_basin_keeps_its_water():
    # The wet dam break between two walls until t = 10 (bores reflect several
    # times): the ghost is the mirror image of the edge cell, the reconstruction
    # is mirror-symmetric in floating point, so the wall's Riemann problem is
    # symmetric and its mass flux zero exactly (no inflow); the mass is then
    # constant to round-off. The momentum changes only by the wall pressure
    # impulse, which the inflow history accounts.
    basin = {"name": "basin", "title": "dam break in a closed basin", "equations": "shallow_water",
             "parameters": {"g": 1.0}, "domain": {"x": [-5.0, 5.0], "boundary": "reflective"},
             "initial": {"kind": "riemann", "x0": 0.0, "left": {"h": 2.0, "u": 0.0}, "right": {"h": 1.0, "u": 0.0}},
             "run": {"t_end": 10.0, "resolutions": [200]}}
    res = pmbench.solve(pmbench.load_case(basin), SOLVER, 200)
    assert res.ok, res.reason
    h = res.history
    assert (h["inflow_mass"] == 0).all()
    assert abs(h["mass"].iloc[-1] - h["mass"].iloc[0]) <= roundoff(res) * h["mass"].iloc[0]
    assert abs(h["momentum"].iloc[-1] - h["inflow_momentum"].iloc[-1]) <= roundoff(res) * h["mass"].iloc[0]


def test_dry_dam_break_keeps_depth_non_negative():
    # Requirement of issue 8: completes (no NaN), depth L1 <= 6e-3 at 3200
    # cells, no negative depth. The kernel fails a step whose new depth is
    # negative, so 'ok' means h >= 0 at every step; the final state is checked
    # as well, and the fan converges at first order (kinks of the Ritter fan
    # and the front): 800 -> 3200 divides L1 by >= 4^0.9.
    res, err = run("dam-break-dry", 3200)
    coarse, err_c = run("dam-break-dry", 800)
    assert err["l1_h"] <= 6e-3
    assert res.fields["h"].min() >= 0.0
    assert np.all(np.isfinite(res.fields["u"]))
    assert err_c["l1_h"] / err["l1_h"] >= 4 ** 0.9
    assert abs(err["drift_mass"]) <= roundoff(res)
    hll, _ = run("dam-break-dry", 800, flux="hll")  # positive as well
    assert hll.fields["h"].min() >= 0.0


# --- scalar laws -------------------------------------------------------------------

@pytest.mark.parametrize("n", [200, 400])
def test_burgers_shock_is_captured_within_a_few_cells(n):
    # Shock 1 | 0 at speed 1/2 reaches x = 1/4, a cell face for n = 200, 400, so
    # the exact cell averages are a sharp step and the error is the mass of the
    # captured profile's intermediate cells. A conservative scheme puts the
    # jump 1 into one or two intermediate cells around the face, L1 ~ dx/4
    # (issue 8: assert 0.05 dx <= L1 <= 0.5 dx); below 0.05 dx the shock would
    # be (nearly) a step, above 0.5 dx smeared over more than two cells.
    res, err = run("burgers-shock", n)
    dx = 2.0 / n
    assert 0.05 * dx <= err["l1_u"] <= 0.5 * dx


def test_burgers_shock_error_is_first_order():
    # At every n divisible by 8 the shock ends on a cell face, so the captured
    # profile is the same in cell units and L1 = (constant) dx: order 1, up to
    # the small change of the profile with the shock's sub-cell path (0.1).
    frame = pmbench.convergence("burgers-shock", SOLVER, [200, 400, 800, 1600])
    assert abs(frame.attrs["order"]["u"] - 1.0) <= 0.1


@pytest.mark.parametrize("n", [100, 200])
def test_concave_traffic_shock_moving_left(n):
    # LWR u(1-u), 0.5 | 1: a queue whose shock moves at -1/2 to x = -1/2 (a cell
    # face): the same bound as for Burgers, scaled by the jump 1/2.
    res, err = run("lwr-red-light", n)
    dx = 2.0 / n
    assert 0.05 * dx * 0.5 <= err["l1_u"] <= 0.5 * dx * 0.5


def test_burgers_rarefaction_converges_at_first_order():
    # Requirement of issue 8: order >= 0.95. The fan's kinks (and its start
    # from a jump) limit a TVD scheme to first order in L1; inside it is second.
    frame = pmbench.convergence("burgers-rarefaction", SOLVER, [100, 200, 400])
    assert frame.attrs["order"]["u"] >= 0.95


def test_smooth_burgers_converges_at_second_order():
    # Before breaking the solution is smooth: second order (bound 1.8 as above).
    frame = pmbench.convergence("burgers-sine-smooth", SOLVER, [100, 200, 400])
    assert frame.attrs["order"]["u"] >= 1.8


def test_buckley_leverett_converges_to_the_entropy_solution():
    # Nonconvex flux: the entropy solution is a fan joined to a shock whose
    # left side moves with the characteristics (f'(u*) = s), so that side is
    # not compressive and spreads like a contact: L1 order >= 1/2 (a contact
    # smeared by a first-order mechanism has width ~ (dx t)^(1/2)). A wrong weak
    # solution (one shock 1 | 0) would be O(0.1) off and not converge at all.
    frame = pmbench.convergence("buckley-leverett", SOLVER, [100, 200, 400])
    assert frame.attrs["order"]["u"] >= 0.5
    assert frame["drift_mass"].abs().max() <= 10 * EPS * (1000 + 400)


# --- continuity ----------------------------------------------------------------------

def test_continuity_is_second_order_and_first_order_when_asked():
    # rho_t + (v rho)_x = 0 with smooth periodic data: MUSCL-Hancock with v at
    # the faces is second order (bound 1.8); order = 1 (piecewise constant,
    # upwind) has first-order truncation error (|order - 1| <= 0.1).
    second = pmbench.convergence("continuity-sine-velocity", SOLVER, [50, 100, 200])
    first = pmbench.convergence("continuity-sine-velocity", SOLVER, [100, 200, 400], order=1)
    assert second.attrs["order"]["rho"] >= 1.8
    assert abs(first.attrs["order"]["rho"] - 1.0) <= 0.1
    assert second["drift_mass"].abs().max() <= 10 * EPS * (200 + 200)


# --- the time loop ---------------------------------------------------------------------

def test_hostile_time_steps_fail_at_once_as_results():
    # A fixed dt that needs more than MAX_STEPS steps, an adaptive one that would
    # at its speed, and one below the collapse threshold: each a failed result
    # at t = 0 with the reason, no step taken, one history row (bounded memory).
    # (Values outside the parameters' ranges, dt = 1e-300 or cfl = 1e-300, are refused before
    # anything runs: one sentence, the CLI's exit 2.)
    for params, words in [({"dt": 1e-8}, "more than 1e+07"), ({"cfl": 1e-6}, "would need more than 1e+07 steps")]:
        res = pmbench.solve("sod", SOLVER, 200, **params)
        assert res.status == "failed" and words in res.reason and res.reason.endswith("at t = 0")
        assert res.steps == 0 and len(res.history) == 1
    for params in ({"dt": 1e-300}, {"cfl": 1e-300}, {"cfl": 0.0}, {"dt": -1.0}):
        with pytest.raises(pmbench.ParameterError):
            pmbench.solve("sod", SOLVER, 200, **params)


def test_history_stays_bounded_and_evenly_spaced():
    # Capacity 8: every step until full, then every 2nd, 4th, ... step; always
    # step 0 and the last step offered; never more than 8 rows.
    hist = History(1, capacity=8)
    offered = 0
    rng = np.random.default_rng(0)
    while offered < 1000:
        k = int(rng.integers(1, 40))
        steps = np.arange(offered, offered + k, dtype=float)
        hist.extend(np.column_stack([steps, -steps]))
        offered += k
    rows = hist.rows()
    kept = rows[:, 0].astype(int)
    assert len(rows) <= 8 and kept[0] == 0 and kept[-1] == offered - 1
    assert np.all(rows[:, 1] == -rows[:, 0])
    stride = kept[1] - kept[0]
    assert np.all(np.diff(kept[:-1]) == stride) and stride >= offered / 8


def test_blocks_and_a_thinned_history_leave_the_result_unchanged(monkeypatch):
    # The steps run in blocks per kernel call: blocks of 1 or 3 steps must give
    # the same state and totals to the bit. A history thinned to 16 rows keeps
    # t = 0 and the last step, so the drift is the same to the bit too.
    ref, err_ref = run("sod", 200)
    for cells_per_block in (200, 600):
        monkeypatch.setattr(fv_solver, "BLOCK_CELL_STEPS", cells_per_block)
        res, _ = run("sod", 200)
        assert res.steps == ref.steps
        for f in ref.fields:
            np.testing.assert_array_equal(res.fields[f], ref.fields[f])
        np.testing.assert_array_equal(res.history.to_numpy(), ref.history.to_numpy())
    monkeypatch.setattr(fv_solver, "BLOCK_CELL_STEPS", 1 << 20)
    monkeypatch.setattr(fv_solver, "History", lambda width: History(width, capacity=16))
    res, err = run("sod", 200)
    assert len(res.history) <= 16 and res.history["t"].iloc[0] == 0.0 and res.history["t"].iloc[-1] == 0.2
    for k in ("mass", "momentum", "energy"):
        assert err[f"drift_{k}"] == err_ref[f"drift_{k}"]


def test_result_is_a_grid_result_with_cell_averages():
    # The harness compares grid results with exact cell averages: cell_edges
    # must be the n + 1 faces and x the cell centres; the cost per cell and
    # step is reported.
    res, _ = run("burgers-shock", 100)
    edges = np.asarray(res.cell_edges)
    assert len(edges) == 101 and edges[0] == -1.0 and edges[-1] == 1.0
    np.testing.assert_allclose(res.x, 0.5 * (edges[1:] + edges[:-1]), rtol=0, atol=4 * EPS)
    assert res.diagnostics["ns_per_cell_step"] > 0
