"""The meshfree moving-least-squares particle method for shallow water (``mls-shallow-water``).

Every bound is derived from the method's theory (stated next to it) or from
a conserved total; none is a value copied from a run.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import pmbench
from pmbench.exact_solutions import exact_solution
from pmbench_plugins.mls_shallow_water import kernels as K
from pmbench_plugins.mls_shallow_water.front import front_distance, place_fronts
from pmbench_plugins.mls_shallow_water.initial import cell_centres
from pmbench_plugins.mls_shallow_water.management import split_long
from pmbench_plugins.mls_shallow_water.massform import depth_from_mass, mass_cells
from pmbench_plugins.mls_shallow_water.mls import GAUSSIAN, WEIGHTS, mls_derivative
from pmbench_plugins.mls_shallow_water.reconstruct import bore_windows, jump_positions
from pmbench_plugins.mls_shallow_water.slopes import NO_LIMITER, RADIUS, THREE_POINT, slopes

SOLVER = "mls-shallow-water"
# the lecture's form of the method with the dissipation it had before the conservative form
LECTURE = {"depth": "lecture", "momentum": "lecture", "viscosity": 2.0, "depth_diffusion": 0.1,
           "limiter": "none", "grading": 1.0, "split": 4.0}
EPS = np.finfo(float).eps
RNG_SEED = 20240611


def jittered(n, rng, jitter=0.4):
    """n sorted points on [0, 1]: cell centres moved by up to ``jitter`` cells."""
    s = 1.0 / n
    return (np.arange(n) + 0.5 + rng.uniform(-jitter, jitter, n)) * s


def water(name, x, boundary, initial, t_end):
    return {"name": name, "title": name, "equations": "shallow_water", "parameters": {"g": 1.0},
            "domain": {"x": list(x), "boundary": boundary}, "initial": initial,
            "run": {"t_end": t_end, "resolutions": [100]}}


# --- registration ------------------------------------------------------------------

def test_registered_with_documented_parameters():
    solver = pmbench.solvers()[SOLVER]
    assert solver.family == "mls" and solver.equations == ("shallow_water",)
    assert all(p.description for p in solver.parameters.values())
    assert solver.supports(pmbench.load_case("dam-break-wet"))
    periodic = water("p", (0.0, 1.0), "periodic", {"kind": "expression", "h": "1", "u": "0"}, 1.0)
    assert not solver.supports(pmbench.load_case(periodic))


# --- the least-squares derivative --------------------------------------------------

@pytest.mark.parametrize("weight", sorted(WEIGHTS))
@pytest.mark.parametrize("radius", [1.6, 2.5])
def test_lsq_derivative_exact_for_quadratics(weight, radius):
    """A quadratic fit reproduces a quadratic exactly, so the slope error is
    round-off: the centred values carry absolute errors ~eps max|f|, the
    scaled 3x3 system amplifies them by its condition (< 1e3 for point sets
    whose pivots pass the fallback test) and the slope divides by R >= the
    smallest gap. Bound: 1e3 eps max|f| / min gap."""
    rng = np.random.default_rng(RNG_SEED)
    for x in (jittered(300, rng), np.sort(rng.uniform(0.0, 1.0, 300))):
        f = 3.0 * x**2 - 2.0 * x + 0.5
        fx, fallbacks = mls_derivative(x, f, radius=radius, weight=weight)
        assert fallbacks == 0
        bound = 1e3 * EPS * np.abs(f).max() / np.diff(x).min()
        assert np.abs(fx - (6.0 * x - 2.0)).max() <= bound


@pytest.mark.parametrize("radius", [1.6, 2.5])
def test_lsq_derivative_second_order_on_random_sets(radius):
    """Exact for quadratics, so the error is the cubic Taylor term: O(R^2) =
    O(spacing^2), order 2. Each refinement draws a new random set, which makes
    the constant fluctuate; the least-squares order over five doublings must
    stay >= 1.9."""
    rng = np.random.default_rng(RNG_SEED)
    ns = [100, 200, 400, 800, 1600]
    errs = []
    for n in ns:
        x = jittered(n, rng)
        fx, _ = mls_derivative(x, np.sin(2 * np.pi * x) + np.exp(x), radius=radius)
        exact = 2 * np.pi * np.cos(2 * np.pi * x) + np.exp(x)
        errs.append(np.sqrt(np.mean((fx - exact) ** 2)))
    order = -np.polyfit(np.log(ns), np.log(errs), 1)[0]
    assert order >= 1.9


def test_lsq_falls_back_to_a_line_with_two_points():
    """Two points determine no parabola: the fit is the line through them."""
    fx, fallbacks = mls_derivative(np.array([0.0, 0.3]), np.array([1.0, 1.6]))
    assert fallbacks == 2 and np.allclose(fx, 2.0, rtol=0, atol=1e-14)


def fitted_slopes(x, f, fit):
    """Unlimited slopes of f (as depth and as velocity) at the points x by the solver's fit."""
    x = np.ascontiguousarray(x, dtype=float)
    f = np.ascontiguousarray(f, dtype=float)
    out = [np.empty_like(x) for _ in range(4)]
    fallbacks = slopes(x, f, f, fit, 1.6, GAUSSIAN, 4.0, NO_LIMITER, 0.0, *out)
    return out[0], out[1], fallbacks


def test_three_point_fit_is_the_radius_fit_on_graded_particles():
    """On the solver's graded particles neighbouring gaps differ by at most the
    factor e^rate, so the support 1.6 max(gaps) of an interior point never
    reaches the second neighbours (at >= 2 e^-rate gaps): the radius-1.6 MLS fit
    holds three points, where the quadratic least-squares fit interpolates
    whatever the weight, and it is the closed-form three-point slope. The two
    differ by round-off only: each is exact for quadratics with the error
    bound of test_lsq_derivative_exact_for_quadratics, 1e3 eps max|f| / min gap.
    And the closed form is itself exact for quadratics on any (here random)
    points: the bound is the same, the three-point formula being a
    combination of two difference quotients with weights in [0, 1]."""
    x, _ = cell_centres(-5.0, 5.0, 400, [0.0], 2.5, 0.0125)
    rng = np.random.default_rng(RNG_SEED)
    for points in (x, np.sort(rng.uniform(-5.0, 5.0, 400))):
        f = 0.3 * points**2 - points + 2.0
        bound = 1e3 * EPS * np.abs(f).max() / np.diff(points).min()
        hx, ux, fallbacks = fitted_slopes(points, f, THREE_POINT)
        assert fallbacks == 0 and np.array_equal(hx, ux)
        assert np.abs(hx - (0.6 * points - 1.0)).max() <= bound
    f = np.sin(x) + 0.1 * x**2
    three, _, _ = fitted_slopes(x, f, THREE_POINT)
    radius, _, _ = fitted_slopes(x, f, RADIUS)
    bound = 1e3 * EPS * np.abs(f).max() / np.diff(x).min()
    assert np.abs(three - radius)[1:-1].max() <= bound


def test_three_point_fit_of_the_velocity_skips_dry_points():
    """A front node (h = 0) carries no velocity data: next to it the slope of u
    is the one-sided difference over the wet neighbour (a linear fallback),
    while the depth's fit still takes the node's h = 0."""
    x = np.array([0.0, 0.1, 0.25, 0.3])
    h = np.array([1.0, 0.8, 0.5, 0.0])
    u = np.array([0.0, 0.2, 0.6, 5.0])
    out = [np.empty(4) for _ in range(4)]
    fallbacks = slopes(x, h, u, THREE_POINT, 1.6, GAUSSIAN, 4.0, NO_LIMITER, 0.0, *out)
    hx, ux = out[0], out[1]
    assert ux[2] == pytest.approx((0.6 - 0.2) / 0.15, rel=1e-14) and fallbacks >= 1
    a, b = 0.15, 0.05
    assert hx[2] == pytest.approx((b * (0.5 - 0.8) / a + a * (0.0 - 0.5) / b) / (a + b), rel=1e-14)


# --- smooth and continuous solutions -------------------------------------------------

def test_two_rarefactions_converge_and_plateau():
    """Continuous solution with four kinks: the O(s) smearing of the initial
    jump and of the kinks makes L1 first order (margin 0.1: >= 0.9). The
    plateau's particles all started next to x0; their start-up error is O(s)
    and must be within the issue's 1% on the inner 60% of the plateau (the
    same inner part the harness uses for plateau diagnostics) at n = 400."""
    frame = pmbench.convergence("sw-two-rarefactions", SOLVER, [100, 200, 400, 800])
    assert (frame["status"] == "ok").all()
    assert frame.attrs["order"]["h"] >= 0.9
    res = pmbench.solve("sw-two-rarefactions", SOLVER, 400)
    case = pmbench.load_case("sw-two-rarefactions")
    tail = 0.75 * case.run.t_end  # exact: |x| < (u* + c*) t = 0.75 t is the plateau, h* = 0.5625
    inner = np.abs(res.x) < 0.6 * tail
    h_star = float(pmbench.exact(case, np.array([0.0]))["h"][0])
    assert inner.sum() > 10
    assert np.abs(res.fields["h"][inner] - h_star).max() <= 0.01 * h_star


def test_smooth_wave_second_order_without_shocks():
    """For smooth data the residual-jump dissipation is O(s^3) where the data are
    monotone; the MC limiter zeroes the slopes only at the few particles at an
    extremum, where the residual jump is O(s^2) (so the local error O(s^2) on
    O(1) particles, O(s^3) in L1); the interface pressures are second-order
    consistent. The scheme is second order: self-convergence against a run
    at 8x the finest resolution, order >= 1.8 (2 with margin for the
    pre-asymptotic range)."""
    case = water("hump", (-10.0, 10.0), "outflow", {"kind": "expression", "h": "1 + 0.2*exp(-x*x)", "u": "0"}, 1.5)
    xg = np.linspace(-8.0, 8.0, 3201)
    ref = pmbench.solve(case, SOLVER, 3200).reconstruct(xg)["h"]
    ns = [200, 400]
    errs = [np.abs(pmbench.solve(case, SOLVER, n).reconstruct(xg)["h"] - ref).mean() for n in ns]
    assert math.log2(errs[0] / errs[1]) >= 1.8


# --- the wet dam break: with and without dissipation ---------------------------------

def test_dam_break_wet_with_viscosity():
    """The first issue's bound: L1(h) <= 1e-2 at n = 800 with the default
    parameters, decreasing with n at order >= 0.6; and the performance issue's
    goal, 1.5 x the L1 of PyClaw (Roe + MC, 3.64e-3) = 5.5e-3 at n = 800.
    What the theory expects: the scheme is conservative (mass and momentum
    exact, so the waves run at the right speeds) and first order at
    discontinuities. The bore, drawn linearly, would cost about |[h]| x 1.5
    spacings (0.455 x 1.5 x 0.0086, the spacing behind it, ~ 6e-3); shown as
    a jump placed by mass (postprocess) it costs its position error and the
    overshoot behind it, each O(|[h]| s / 4) ~ 1e-3 together. The L1 error of
    the fan is a start-up error (it is set while the fan is a few spacings
    wide: L1 does not change from t = 0.05 to t_end), first order in the
    spacing at the jump: with uniform particles, about one spacing of ramp
    of its 0.55 depth change on either side, 0.55 x 0.0125 ~ 7e-3; graded,
    the spacing at the jump is 1/R = 1/2.5 of that, ~ 3e-3 (the fan's edges,
    kinks smoothed over a few spacings, add a few 1e-4). Together ~4e-3, within
    5.5e-3 by a third."""
    frame = pmbench.convergence("dam-break-wet", SOLVER, [100, 200, 400, 800])
    assert (frame["status"] == "ok").all()
    assert frame.attrs["order"]["h"] >= 0.6
    errors = frame.set_index("n")
    assert errors.loc[800, "l1_h"] <= 5.5e-3
    assert errors.loc[800, "l1_h"] < errors.loc[400, "l1_h"] < errors.loc[200, "l1_h"]


def test_lecture_form_has_the_bore_and_start_up_errors_the_default_removes():
    """The lecture's form (depth carried, -g h_x) with its dissipation is
    reachable by parameters, and is first order too but with the larger
    constant the issue reported: its start-up fan error and non-conservative
    bore cost at least 1.5 times the default's L1 at the same n (the issue
    reported twice the conservative form on uniform particles, before the
    grading and the bore post-processing), and it does not conserve mass
    (its reconstruction's integral drifts by O(s))."""
    case = pmbench.load_case("dam-break-wet")
    lecture = pmbench.solve(case, SOLVER, 400, **LECTURE)
    default = pmbench.solve(case, SOLVER, 400)
    assert lecture.ok and default.ok
    e_lecture, e_default = pmbench.errors(case, lecture), pmbench.errors(case, default)
    assert e_lecture["l1_h"] >= 1.5 * e_default["l1_h"]
    assert abs(e_lecture["drift_mass"]) > 1e3 * abs(e_default["drift_mass"])


def test_dam_break_wet_inviscid_variant_is_a_result():
    """Without dissipation the bore has nothing to stop its oscillations: the run
    either completes with a larger total-variation excess than the viscous run
    or ends as a failed result with the reason and time (never an exception)."""
    case = pmbench.load_case("dam-break-wet")
    params = dict(case.settings(SOLVER))["inviscid"]
    assert params["viscosity"] == 0.0
    res = pmbench.solve(case, SOLVER, 200, **params)
    if res.ok:
        viscous = pmbench.errors(case, pmbench.solve(case, SOLVER, 200))
        assert pmbench.errors(case, res)["tv_excess_h"] > viscous["tv_excess_h"]
    else:
        assert "t = " in res.reason and res.t < case.run.t_end


def test_time_step_is_galilean_and_takes_the_larger_dissipation_rate():
    """Particles move with the fluid: a uniform velocity U added to all of them
    leaves the waves (c relative to the fluid) and the closing speeds |du|
    unchanged, so the step is the same wherever an interior particle limits it
    (here: the interior spacing s is a third of the end particles' gaps, which
    use |u| + c). On a lake with c = 1, nu = kappa = 1/2 damp u and h at equal
    rates 4 nu c / s = 2 c / s on the grid-scale mode, and the step is
    cfl s / max(c, 2 nu c, 2 kappa c) = cfl s: the two rates act on different
    variables, their sum (which would halve the step) is not an eigenvalue."""
    s = 0.01
    x = np.concatenate(([0.0], 0.03 + s * np.arange(50), [0.03 + 49 * s + 0.03]))
    h = np.ones_like(x)
    cfl = 0.9
    dt0, j0 = K.time_step(x, h, np.zeros_like(x), 1.0, cfl, 0.5, 2.0, 0.5)
    dt1, j1 = K.time_step(x, h, np.full_like(x, 0.5), 1.0, cfl, 0.5, 2.0, 0.5)
    assert dt0 == pytest.approx(cfl * s, rel=1e-12) and dt1 == dt0
    assert 0 < j0 < len(x) - 1 and 0 < j1 < len(x) - 1


def test_time_step_over_the_limit_fails_cleanly():
    """With no dissipation the step is cfl dx/(c + |du|). Linearised on uniform
    particles, the cells change with the centred velocity difference (symbol
    i sin(theta)/dx) and the interface pressures with the symbol
    i (3/2 sin(theta) - 1/4 sin(2 theta))/dx, so the acoustic eigenvalues are
    at most c sqrt(max sin^2(theta) (3/2 - cos(theta)/2))/dx = 1.24 c/dx; SSP-RK3
    is stable on the imaginary axis up to sqrt(3), so the limit is cfl ~ 1.4:
    cfl = 1 is inside, cfl = 3 outside; the unstable run must end as a failed
    result with the reason and time (not an exception, not NaN in an ok row).
    (SSP-RK2, the default, is not stable on the imaginary axis at all: it
    needs the dissipation, so this test is run with RK3.)"""
    case = water("hump", (-10.0, 10.0), "outflow", {"kind": "expression", "h": "1 + 0.2*exp(-x*x)", "u": "0"}, 8.0)
    lecture = {"viscosity": 0.0, "depth_diffusion": 0.0, "integrator": "ssp-rk3"}
    assert pmbench.solve(case, SOLVER, 200, cfl=1.0, **lecture).ok
    res = pmbench.solve(case, SOLVER, 200, cfl=3.0, **lecture)
    assert not res.ok and "t = " in res.reason


# --- dry bed ----------------------------------------------------------------------

def test_front_distance_is_exact_for_the_ritter_fan():
    """In the Ritter fan c = sqrt(g h) is linear in x and vanishes at the front:
    from two samples of h = (x_f - x)^2 (any scale) the front is recovered to
    round-off, as long as the last particle's mass allows it (cap m/h)."""
    xf, x_in, x_n = 1.0, 0.55, 0.8
    h = lambda x: (xf - x) ** 2
    mass = (xf - 0.5 * (x_in + x_n)) ** 3 / 3.0  # the water of the last cell
    sf = front_distance(x_n - x_in, h(x_in), h(x_n), mass)
    assert abs(sf - (xf - x_n)) <= 1e-12
    # a level (flat) dam: the line never reaches zero, the mass cap holds the front
    assert front_distance(0.1, 2.0, 2.0, 0.2) == pytest.approx(0.2 / 2.0, rel=1e-15)


@pytest.mark.parametrize("n", [100, 1600])
def test_dam_break_dry_never_nan(n):
    """Ok rows must hold finite, non-negative depths and a front node with h = 0,
    and the reconstruction is dry beyond it."""
    case = pmbench.load_case("dam-break-dry")
    res = pmbench.solve(case, SOLVER, n)
    if not res.ok:
        assert res.reason and "t = " in res.reason
        return
    h = res.fields["h"]
    assert np.all(np.isfinite(h)) and np.all(np.isfinite(res.fields["u"])) and h.min() >= 0.0
    assert h[-1] == 0.0 and res.mass[-1] == 0.0  # the front node
    rec = res.reconstruct(np.array([res.x[-1] + 0.01, 4.9]))
    assert np.all(rec["h"] == 0.0) and np.all(rec["u"] == 0.0)


def test_dam_break_dry_front_converges():
    """The harness's front is the last particle with h > 1e-6 max h; the exact
    solution itself trails the front by only 0.15% at that threshold, so what
    is measured is the scheme's lag of the tip. Splitting keeps the cells
    near the front below split * s0, and the tip's lag is a first-order error
    in that spacing: from n = 400 to 1600 it must fall by at least half (first
    order: a quarter) and be within the issue's 5% of 2 c_L t at n = 1600."""
    case = pmbench.load_case("dam-break-dry")
    front = {}
    for n in (400, 1600):
        res = pmbench.solve(case, SOLVER, n)
        assert res.ok
        front[n] = pmbench.errors(case, res)["front_rel_error"]
    assert front[1600] <= 0.05
    assert front[1600] <= 0.5 * front[400]


def test_two_fronts_meeting_is_a_failed_result():
    """Two dam breaks into a dry gap [-1, 1]: the fronts (speed 2 c = 2) meet at
    about t = 0.5. Merging wet regions is not implemented, so the run must end
    as a failed result that says so, at a time between 0.25 and 1 (the fronts
    lag the exact ones by O(s), never by half)."""
    case = water("wet-dry-wet", (-5.0, 5.0), "outflow",
                 {"kind": "piecewise_linear", "x": [-5.0, -1.0, -1.0, 1.0, 1.0, 5.0],
                  "h": [1.0, 1.0, 0.0, 0.0, 1.0, 1.0], "u": [0.0] * 6}, 1.0)
    res = pmbench.solve(case, SOLVER, 200)
    assert not res.ok and "fronts met" in res.reason and 0.25 < res.t < 1.0


def test_split_keeps_mass_momentum_and_the_front():
    """Splitting shares the parent's mass exactly and restores its momentum by
    a common velocity shift; at a front the children lie on the front profile
    (celerity linear in x), so the front they define is the old one
    (round-off), as long as the mass cap does not bind."""
    x = np.array([-0.3, -0.2, -0.1, 0.0, 0.25, 0.4])
    h = np.array([1.0, 0.9, 0.7, 0.45, 0.12, 0.0])
    u = np.array([0.0, 0.2, 0.5, 0.9, 1.4, 1.8])
    m = np.array([0.1, 0.09, 0.07, 0.05, 0.03, 0.0])
    place_fronts(x, h, u, m)
    xf = x[-1]
    xs, hs, us, ms, count = split_long(x, h, u, m, -0.35, 2.0, K.OUTFLOW, K.OUTFLOW, 0.12, 1.6, 1, 4.0, 3)
    assert count >= 1 and np.all(np.diff(xs) > 0) and hs.min() >= 0.0
    assert abs(ms.sum() - m.sum()) <= 4 * EPS * m.sum()
    assert abs((ms * us).sum() - (m * u).sum()) <= 1e-14
    place_fronts(xs, hs, us, ms)
    assert abs(xs[-1] - xf) <= 1e-12


# --- boundaries and conservation ----------------------------------------------------

def test_lake_at_rest_in_a_closed_box_stays_at_rest():
    """Constant depth, no velocity, walls at both ends: the mirror ghosts keep
    the data constant, every fit of a constant has zero slope, so nothing
    moves (exactly)."""
    case = water("lake", (0.0, 1.0), "reflective", {"kind": "expression", "h": "1", "u": "0"}, 1.0)
    res = pmbench.solve(case, SOLVER, 50)
    assert res.ok and np.abs(res.fields["u"]).max() == 0.0 and np.abs(res.fields["h"] - 1.0).max() == 0.0


def test_stream_reflected_at_a_wall():
    """u = 0.5 towards a wall at x = 0 is the mirror image of sw-two-shocks: a
    bore leaves the wall with h* = 1.5514 behind it. Checks: no particle goes
    through the wall, inflow particles are added at the open end with the
    inflowing mass (particle mass follows the boundary flux to within one
    particle; exactly in the mass form), and the depth at rest near the wall
    is within 1% of h* (3% of the jump: the conservative form holds the jump
    conditions, so what is left is the O(s) start-up noise at the wall)."""
    case = pmbench.load_case(water("wall", (-5.0, 0.0), ["outflow", "reflective"],
                                   {"kind": "riemann", "x0": -5.0, "left": {"h": 1.0, "u": 0.5},
                                    "right": {"h": 1.0, "u": 0.5}}, 2.0))
    res = pmbench.solve(case, SOLVER, 200)
    assert res.ok and res.x.max() < 0.0 and res.events["inserted"] > 0
    h_star = float(pmbench.exact(case, np.array([-0.1]))["h"][0])
    near_wall = res.x > -1.0
    assert np.abs(res.fields["h"][near_wall] - h_star).max() <= 0.01 * h_star
    assert abs(res.diagnostics["drift_mass_particles"]) <= res.mass.max() / res.mass.sum()


def test_lecture_form_mass_reported_two_ways():
    """Lecture form: history["mass"] is the integral of the reconstruction (the
    harness's drift_mass, repeated as diag_drift_mass_integral); the particle
    masses are fixed, so their total differs from the boundary-flux balance
    only by particles that left whole (<= one particle per open end). The
    lecture's depth equation does not conserve the integral exactly: its drift
    is nonzero and, the method being consistent, O(s) (halves when n doubles,
    margin: ratio >= 1.5). The data are mirror-symmetric, so total momentum
    stays zero to round-off."""
    case = pmbench.load_case("sw-two-rarefactions")
    drifts = []
    for n in (200, 400):
        res = pmbench.solve(case, SOLVER, n, **LECTURE)
        err = pmbench.errors(case, res)
        assert {"t", "mass", "momentum", "inflow_mass", "inflow_momentum"} <= set(res.history.columns)
        assert err["drift_mass"] == pytest.approx(err["diag_drift_mass_integral"], abs=1e-12)
        assert abs(err["diag_drift_mass_particles"]) <= 2 * res.mass.max() / res.history["particle_mass"].iloc[0]
        assert abs(err["drift_momentum"]) <= 1e-12
        assert res.events["dropped"] > 0 and res.events["particle_steps"] > res.steps
        drifts.append(abs(err["drift_mass"]))
    assert drifts[0] > 0.0 and drifts[0] / drifts[1] >= 1.5


@pytest.mark.parametrize("name", ["sw-two-shocks", "sw-two-rarefactions"])
def test_mass_form_conserves_mass_exactly(name):
    """Mass form: masses change only by pair exchanges (antisymmetric) and, for
    the end particles, by the boundary flux, which history["inflow_mass"]
    integrates with the same Runge-Kutta weights; merging particles that left
    and splitting grown end cells share masses exactly. So at every history
    row sum m = m(0) + inflow up to round-off: each step rounds every mass
    update (<= 8 eps of the total per step over the three stages and the
    final combination) and each sum carries <= n eps. The cells tile [a, b]
    (no dry front here), so the reconstruction's integral equals sum m to the
    same round-off. sw-two-shocks takes fluid in at both ends (insertions),
    sw-two-rarefactions lets it out at both (merges)."""
    case = pmbench.load_case(name)
    res = pmbench.solve(case, SOLVER, 200)
    assert res.ok and res.events["inserted" if name == "sw-two-shocks" else "dropped"] > 0
    hist = res.history
    m0 = hist["particle_mass"].iloc[0]
    bound = (8 * res.steps + 2 * len(res.x)) * EPS
    balance = hist["particle_mass"] - m0 - hist["inflow_mass"]
    assert np.abs(balance).max() <= bound * m0
    assert np.abs(hist["mass"] - hist["particle_mass"]).max() <= bound * m0
    err = pmbench.errors(case, res)
    assert abs(err["drift_mass"]) <= bound and abs(err["diag_drift_mass_particles"]) <= bound
    assert abs(err["drift_momentum"]) <= 1e-12  # mirror-symmetric data


def test_two_shocks_converge_with_the_conservative_form():
    """Two bores moving apart: with mass and momentum both conserved the bores
    satisfy their jump conditions, so the plateau depth and the bore speeds
    are right and L1 is first order (margin 0.1: >= 0.9). (The lecture form
    lost 0.27% of the mass here and its bores lagged by 1%, independently of n.)
    This is a statement on the scheme, so it is measured on the particles'
    linear field (postprocess off): the bore post-processing takes the
    bores' smearing, O(s) with a large constant, out of L1, leaving terms
    of the same order with a smaller constant that reach their asymptotic
    rate only beyond n = 400 (test_bore_postprocessing checks it)."""
    frame = pmbench.convergence("sw-two-shocks", SOLVER, [100, 200, 400], postprocess=False)
    assert (frame["status"] == "ok").all()
    assert frame.attrs["order"]["h"] >= 0.9


def test_bore_postprocessing_places_the_jump_by_mass():
    """The shown bore (postprocess) is a jump from (h_A, u_A) to (h_B, u_B) at the
    x_s where h_A (x_s - x_A) + h_B (x_B - x_s) is the linear field's mass over
    [x_A, x_B] (trapezoidal sum: round-off, a few eps of h_A (x_B - x_A)), with
    x_A <= x_s <= x_B. On sw-two-shocks both bores are found, and the scheme
    conserving mass and momentum, they run at the exact speed: what remains
    of their position error is O(s), the start-up offset and the mass of the
    overshoot just behind the bore, within one initial spacing s0 = 10/n. The
    jump replaces the linear ramp across the bore's 2-5 gaps, whose L1 error is
    at least |[h]| s/4 per gap of ramp, by the position error and the
    overshoot, so L1 drops. Smooth flow, the fans of the dam breaks and the dry
    front have no compressive pair steeper than STEEPNESS times its
    surroundings: there nothing is changed."""
    case = pmbench.load_case("sw-two-shocks")
    n = 400
    res = pmbench.solve(case, SOLVER, n)
    x, h, u = res.x, res.fields["h"], res.fields["u"]
    starts, ends = bore_windows(x, h, u)
    xs = jump_positions(x, h, starts, ends)
    assert len(xs) == 2
    for i, j, xj in zip(starts, ends, xs):
        area = np.sum(0.5 * np.diff(x[i:j + 1]) * (h[i:j] + h[i + 1:j + 1]))
        assert x[i] <= xj <= x[j]
        assert abs(h[i] * (xj - x[i]) + h[j] * (x[j] - xj) - area) <= 8 * EPS * h[i] * (x[j] - x[i])
    bores = [w.x for w in exact_solution(case).waves(case.run.t_end) if w.discontinuous]
    assert np.abs(np.sort(xs) - np.sort(bores)).max() <= 10.0 / n
    linear = pmbench.solve(case, SOLVER, n, postprocess=False)
    assert pmbench.errors(case, res)["l1_h"] < pmbench.errors(case, linear)["l1_h"]
    for name in ("sw-two-rarefactions", "dam-break-dry"):
        other = pmbench.solve(name, SOLVER, 400)
        assert len(bore_windows(other.x, other.fields["h"], other.fields["u"])[0]) == 0


def test_mass_form_depths_and_split_remap():
    """h_j = m_j / V_j with the cells tiling [a, b] (so sum h V = sum m). A split
    in the mass form re-shares the masses of the children and the parent's
    neighbours as lambda h_i V_i (h_i the intended depths) with lambda keeping
    the block's mass. For linear data the children's limited Taylor values
    are exact and sum_i h_i V_i over the block is the trapezoidal rule between
    its outer particles plus their unchanged outer half cells, exact for a
    linear h before and after the split: lambda = 1, so every depth m / V
    after the split is the linear profile, and the block's mass and momentum
    are kept, to round-off."""
    x = np.array([0.05, 0.15, 0.25, 0.35, 0.55, 0.75, 0.85, 0.95])  # the cell of 0.55 is 0.2 long
    h_target = 1.0 + 0.5 * x  # linear: the split's limited Taylor values are exact
    m = h_target * mass_cells(x, np.ones_like(x), 0.0, 1.0)
    h = np.empty_like(x)
    depth_from_mass(x, m, h, 0.0, 1.0)
    assert np.abs(h - h_target).max() <= 4 * EPS
    assert abs(np.sum(h * mass_cells(x, m, 0.0, 1.0)) - m.sum()) <= 8 * EPS * m.sum()
    u = 0.3 * x
    xs, hs, us, ms, count = split_long(x, h, u, m, 0.0, 1.0, K.REFLECTIVE, K.REFLECTIVE, 0.18, 1.6, 1, 4.0, 3, True)
    assert count == 1 and len(xs) == len(x) + 1
    assert abs(ms.sum() - m.sum()) <= 8 * EPS * m.sum()
    assert abs((ms * us).sum() - (m * u).sum()) <= 8 * EPS * abs((m * u).sum())
    hn = np.empty_like(xs)
    depth_from_mass(xs, ms, hn, 0.0, 1.0)
    assert np.abs(hn - (1.0 + 0.5 * xs)).max() <= 1e-12


def test_graded_initial_spacing():
    """s(d) = min(S, S/R + rate d) at distance d from the jump: n cells, the jump
    a cell edge, the cells at the jump S/R up to the growth across one cell
    (factor <= e^rate), neighbouring cells differing by at most the factor
    e^rate, and the far spacing S fixed by the count: the graded zone holds
    (ln R - 1 + 1/R)/rate extra cells per side, so S (n - extra) = b - a up to
    the rounding of the cell counts (one cell)."""
    n, ratio, rate = 800, 2.0, 0.025
    x, dx = cell_centres(-5.0, 5.0, n, [0.0], ratio, rate)
    assert len(x) == n and abs(dx.sum() - 10.0) <= 1e-12
    edges = np.concatenate(([-5.0], np.cumsum(dx) - 5.0))
    assert np.min(np.abs(edges)) <= 1e-12
    far = dx.max()
    at_jump = dx[np.argmin(np.abs(x))]
    assert far / ratio <= at_jump * (1 + 1e-12) <= far / ratio * math.exp(rate)
    assert np.all(dx[1:] / dx[:-1] <= math.exp(rate) + 1e-12) and np.all(dx[:-1] / dx[1:] <= math.exp(rate) + 1e-12)
    extra = 2 * (math.log(ratio) - 1 + 1 / ratio) / rate
    assert abs(far * (n - extra) - 10.0) <= far
    uniform, _ = cell_centres(-5.0, 5.0, n, [0.0])
    assert np.allclose(np.diff(uniform), 10.0 / n, rtol=1e-12)


def test_inflow_keeps_the_domain_covered():
    """sw-two-shocks draws fluid in at both ends: new particles must keep the
    first/last particle within 1.5 gaps (the insertion threshold) plus one
    step's motion of the boundary."""
    res = pmbench.solve("sw-two-shocks", SOLVER, 200)
    assert res.ok and res.events["inserted"] > 0
    gap_left, gap_right = res.x[1] - res.x[0], res.x[-1] - res.x[-2]
    assert res.x[0] - (-5.0) <= 1.6 * gap_left and 5.0 - res.x[-1] <= 1.6 * gap_right
