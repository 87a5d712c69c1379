"""``mls-shallow-water`` over a bottom b(x): lakes at rest, Thacker's moving shorelines, dam breaks onto dry slopes.

Every bound is derived from the scheme (the discrete argument is in
``plugins/mls_shallow_water/bottom.py``) or from an exact solution, with its
margin stated; none is a value copied from a run.
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

import pmbench
from pmbench.exact_solutions.thacker import ThackerPlanar
from pmbench_plugins.mls_shallow_water import kernels as K
from pmbench_plugins.mls_shallow_water.bottom import bottom_points, cell_source
from pmbench_plugins.mls_shallow_water.solver import RK_ARGUMENTS, MLSShallowWater, start, step_arguments

SOLVER = "mls-shallow-water"
EPS = np.finfo(float).eps
G = 9.81
RNG_SEED = 20240611
# Round-off over N steps. Each force is a sum of a few terms of size g h^2, each
# rounded to a few eps of it (C = 10 covers the flops of a pair and a source),
# so a step changes u by at most C eps c (dt g h / s = cfl c) with a random
# sign: over N steps sqrt(N) C eps c (the lake is a stable, damped
# equilibrium, so the round-off does not grow coherently; a coherent drift
# would be N C eps c = 2e-12 c at N = 1000). Bound 1e-12: sqrt(1000) 10 eps = 7e-14,
# a margin of 14.
ROUND_OFF = 1e-12


def beach(slope, t_end, n_res=100):
    """A dam break onto a dry beach of slope ``slope`` (uphill > 0): still water
    ``eta = 1`` behind the dam at x = 0 (h = 1 - slope x), dry for x > 0."""
    return {"name": "beach", "title": "dam break onto a dry beach", "equations": "shallow_water",
            "parameters": {"g": G, "bottom": f"{slope}*x"},
            "domain": {"x": [-10.0, 25.0], "boundary": "reflective"},
            "initial": {"kind": "expression", "h": f"where(x < 0, 1 - {slope}*x, 0)", "u": "0"},
            "run": {"t_end": t_end, "resolutions": [n_res]}}


def longer(name, t_end):
    case = pmbench.load_case(name)
    return replace(case, run=replace(case.run, t_end=t_end))


def mass_round_off(res):
    """The mass form's round-off (as in test_mls_shallow_water): each step rounds every
    mass update (<= 8 eps of the total per step over the stages) and a sum carries <= n eps."""
    return (8 * res.steps + 2 * len(res.x)) * EPS


def test_supports_the_sloping_bottoms():
    solver = pmbench.solvers()[SOLVER]
    for name in ("lake-at-rest-immersed", "lake-at-rest-emerged", "thacker-planar"):
        case = pmbench.load_case(name)
        assert not case.system.flat(case.parameters) and solver.supports(case)


# --- the discrete argument, at the kernel ------------------------------------------

def test_cell_source_is_the_integral_of_the_profile_times_the_slope():
    """S = -g int H b' dx for the profile H = h_j + sigma (x - x_j) - (b - b_j):
    with the bottom's integral by the parabola through its three values it is
    exact for a quadratic bottom (the integrand is then a cubic, which
    Gauss-Legendre with 3 points integrates exactly); the difference is
    round-off of the terms, a few eps of g (|h| + |b|) |[b]|. The bound of four
    weights along the bed does not act here (m_j is the profile's water)."""
    b = lambda x: 0.3 * x * x - 0.2 * x + 0.1  # noqa: E731
    db = lambda x: 0.6 * x - 0.2  # noqa: E731
    x_j, el, er, h_j, sigma = 0.4, 0.31, 0.52, 0.7, -0.35
    prof = lambda x: h_j + sigma * (x - x_j) - (b(x) - b(x_j))  # noqa: E731
    nodes, weights = np.polynomial.legendre.leggauss(3)
    xs = 0.5 * (er - el) * nodes + 0.5 * (er + el)
    exact = -G * 0.5 * (er - el) * np.sum(weights * prof(xs) * db(xs))
    water = 0.5 * (er - el) * np.sum(weights * prof(xs))
    got = cell_source(h_j, x_j, b(x_j), sigma, el, b(el), er, b(er), water, G)
    assert abs(got - exact) <= 32 * EPS * G * (h_j + 1.0) * abs(b(er) - b(el))
    assert cell_source(h_j, x_j, 0.5, sigma, el, 0.5, er, 0.5, water, G) == 0.0  # flat: exactly nothing


def test_lake_at_rest_forces_vanish_on_random_particles():
    """The argument of bottom.py, steps 1-5, on jittered particles over a wavy
    bottom with a dry hump (two lakes): with eta level every slope, residual jump
    and exchange vanishes and the pressures cancel the sources to round-off,
    wherever the particles are. The rates: |dm/dt| <= C eps c m / s and
    |du/dt| <= C eps g h / s (a force of C eps g h^2 over a mass h s), C = 16
    for the handful of rounded terms of size g h^2 in a cell (two interface
    pressures, the source's four) and the roundings of eta = h + b. Without
    the bottom's force the same particles feel |du/dt| ~ 8 (g times the bed's
    slope): the cancellation is real."""
    rng = np.random.default_rng(RNG_SEED)
    case = pmbench.load_case({
        "name": "wavy", "title": "wavy lake", "equations": "shallow_water",
        "parameters": {"g": G, "bottom": "0.3*sin(x) + 0.05*x + 1.0*exp(-(x - 5)**2)"},
        "domain": {"x": [0.0, 10.0], "boundary": "reflective"},
        "initial": {"kind": "expression", "h": "maximum(0, 0.8 - (0.3*sin(x) + 0.05*x + 1.0*exp(-(x - 5)**2)))",
                    "u": "0"},
        "run": {"t_end": 1.0, "resolutions": [200]}})
    p = {k: v.default for k, v in MLSShallowWater.parameters.items()}
    x, h, u, m, s0, bottom = start(case, 200, p)
    wet = m > 0
    assert 0 < np.count_nonzero(~wet) <= 4  # the island's two shores (and no more)
    # move the wet particles at random (keeping their order), then give them the lake's depths
    jitter = np.where(wet, rng.uniform(-0.3, 0.3, len(x)) * s0, 0.0)
    x = np.ascontiguousarray(x + jitter)
    bp, bm = np.empty(len(x)), np.empty(len(x) - 1)
    bottom_points(bottom, x, bp, bm)
    q = step_arguments(case, p)
    h = np.where(wet, 0.8 - bp, 0.0)
    from pmbench_plugins.mls_shallow_water.massform import mass_cells
    m = np.where(wet, h * mass_cells(x, m, 0.0, 10.0), 0.0)
    K.place_all_fronts(x, h, u, m, True, bottom, G)  # moves the nodes to the shores
    m = np.where(wet, h * mass_cells(x, m, 0.0, 10.0), 0.0)  # the masses of the cells to the moved nodes
    K.place_all_fronts(x, h, u, m, True, bottom, G)
    assert np.abs(h[wet] + bp[wet] - 0.8).max() <= 8 * EPS
    dx, dq, du = np.zeros(len(x)), np.zeros(len(x)), np.zeros(len(x))
    args = tuple(q[k] for k in RK_ARGUMENTS)[:-1]
    _, _, source = K.rhs(x, h, u, m, *args, bottom, 0.0, dx, dq, du)
    s = np.diff(x).min()
    assert np.abs(dq[wet]).max() <= 16 * EPS * math.sqrt(G) * m.max() / s
    assert np.abs(du[wet]).max() <= 16 * EPS * G * h.max() / s
    assert np.all(dx[wet] == u[wet])


# --- lakes at rest ---------------------------------------------------------------------

@pytest.mark.parametrize("name,eta0,t_end", [("lake-at-rest-immersed", 0.5, 12.0), ("lake-at-rest-emerged", 0.1, 26.0)])
def test_lake_at_rest_stays_at_rest_for_a_thousand_steps(name, eta0, t_end):
    """n = 800, t_end chosen for >= 1000 steps (dt = cfl s / c: 0.011 and 0.025).
    Over the wet particles u = 0 and eta = eta0 to round-off (ROUND_OFF relative
    to c0 = sqrt(g eta0) and eta0); the shown field is the exact h = max(0, eta0 - b)
    to the same round-off (L1 over the 25 m domain); mass is exact (the mass
    form) and momentum stays zero. On the emerged bump the island stays dry:
    no wet particle between the shores, the shown depth there exactly 0, and the
    front nodes where eta0 meets the tabulated bottom: the table is linear
    between nodes <= 25/(4 n) apart, so its error is <= max|b''| dx^2/8 = 7.6e-7
    and the shore's <= that / |b'(shore)| = 5.4e-6 (b' = 0.1 sqrt(2) there;
    bound 1e-5)."""
    case = longer(name, t_end)
    res = pmbench.solve(case, SOLVER, 800)
    assert res.ok and res.steps >= 1000
    x, h, u = res.x, res.fields["h"], res.fields["u"]
    wet = h > 0
    eta = h + case.system.bottom_at(case.parameters, x)
    c0 = math.sqrt(G * eta0)
    assert np.abs(u[wet]).max() <= ROUND_OFF * c0
    assert np.abs(eta[wet] - eta0).max() <= ROUND_OFF * eta0
    err = pmbench.errors(case, res)
    assert err["l1_h"] <= ROUND_OFF * eta0 * 25.0
    assert abs(err["drift_mass"]) <= mass_round_off(res)
    assert abs(err["drift_momentum"]) <= ROUND_OFF
    if name.endswith("emerged"):
        shores = (10 - math.sqrt(2), 10 + math.sqrt(2))
        assert not np.any(wet & (x > shores[0]) & (x < shores[1]))
        nodes = x[~wet]
        assert len(nodes) == 2 and np.abs(nodes - np.array(shores)).max() <= 1e-5
        island = np.linspace(shores[0] + 1e-4, shores[1] - 1e-4, 2001)
        assert np.all(res.reconstruct(island)["h"] == 0.0)


@pytest.mark.parametrize("params", [{"fit": "radius"}, {"integrator": "ssp-rk3"},
                                    {"depth": "lecture", "momentum": "lecture"}])
def test_lake_at_rest_in_every_form(params):
    """The argument does not depend on the fit (every fit of a constant is
    zero), the integrator (zero rates keep the state to the last bit) or the
    form (the lecture form's -g eta_x of a level surface is zero, its
    -h u_x too): the emerged lake at n = 200 for 200+ steps stays at rest to
    ROUND_OFF."""
    case = longer("lake-at-rest-emerged", 26.0)
    res = pmbench.solve(case, SOLVER, 200, **params)
    assert res.ok and res.steps >= 200
    h, u = res.fields["h"], res.fields["u"]
    wet = h > 0
    eta = h + case.system.bottom_at(case.parameters, res.x)
    assert np.abs(u[wet]).max() <= ROUND_OFF * math.sqrt(G * 0.1)
    assert np.abs(eta[wet] - 0.1).max() <= ROUND_OFF * 0.1


# --- Thacker's planar surface: moving shorelines --------------------------------------

def test_thacker_shorelines_move_with_the_water():
    """After one period the shorelines are back at 0.5 and 2.5. The issue's
    bound: within 2% of the distance a shoreline travels each way, 2 |xi| = 1,
    at n = 800. What the scheme gives (bottom.py): a linear surface is
    reproduced exactly and the shore is where it meets the bed, so the error
    is the lens's small deformation, O(s^2) (s = 4/800); 2% is far above it.
    Mass is exact (the history's mass is sum m over a bottom; round-off).
    (The harness's front_rel_error divides by |u| t, which is 0 after a whole
    period, so it is not used here.)"""
    case = pmbench.load_case("thacker-planar")
    exact = ThackerPlanar.swashes(G)
    res = pmbench.solve(case, SOLVER, 800)
    assert res.ok and "source_momentum" in res.history
    lo, hi = exact.shorelines(res.t)
    travel = 2 * abs(exact.xi)
    assert res.fields["h"][0] == 0.0 and res.fields["h"][-1] == 0.0
    assert abs(res.x[0] - lo) <= 0.02 * travel and abs(res.x[-1] - hi) <= 0.02 * travel
    err = pmbench.errors(case, res)
    assert abs(err["drift_mass"]) <= mass_round_off(res)
    assert abs(err["diag_drift_mass_particles"]) <= mass_round_off(res)


def test_source_momentum_is_what_the_scheme_applied():
    """The history's source_momentum is the bottom's force sum_j S_j integrated
    with the Runge-Kutta weights. With fixed masses (depth = "lecture") and
    pair forces (momentum = "pairwise") sum m u changes only by the pair
    forces, which cancel in pairs, by the ends (dry here) and by the sources:
    so sum m u(t) - sum m u(0) - source is round-off (diag
    drift_momentum_particles, relative to sum m (|u| + c); bound as for the
    mass: a few eps per particle and step). And with no other force on the
    lens the source is its momentum M X'(t), at most M |xi| omega (= 1.044):
    the largest value the history holds (its rows at least every 1/400 of
    the period, so within 1 - cos(pi/400) = 3e-5 of the peak) must match to
    the scheme's accuracy, O(s^2) at n = 400, within 1%."""
    case = pmbench.load_case("thacker-planar")
    res = pmbench.solve(case, SOLVER, 400, depth="lecture")
    assert res.ok
    err = pmbench.errors(case, res)
    assert abs(err["diag_drift_momentum_particles"]) <= mass_round_off(res)
    source = res.history["source_momentum"].to_numpy()
    lens = ThackerPlanar.swashes(G)
    amplitude = lens.mass * abs(lens.xi) * lens.omega
    assert abs(np.abs(source).max() - amplitude) <= 0.01 * amplitude
    assert math.isfinite(err["drift_momentum"])


def test_thacker_converges():
    """L1(h) after one period decreases with n, at second order from n = 200
    (the linear surface is exact; what is left is O(s^2): the cells' water
    against the particles' point depths over the curved bowl, b'' s^2/(24 h),
    and SSP-RK2's O(dt^2)); margin 0.5: least-squares order over 200..800 >= 1.5.
    (n = 100 has its shores on particles, whose last wet cell is then a
    whole gap from the shore: a larger, first-order start.)"""
    frame = pmbench.convergence("thacker-planar", SOLVER, [100, 200, 400, 800])
    assert (frame["status"] == "ok").all()
    l1 = frame.set_index("n")["l1_h"]
    assert l1[800] < l1[400] < l1[200] < l1[100]
    order = -np.polyfit(np.log([200, 400, 800]), np.log([l1[200], l1[400], l1[800]]), 1)[0]
    assert order >= 1.5


# --- dam breaks onto dry slopes ----------------------------------------------------------

@pytest.mark.parametrize("slope", [0.1, -0.1])
def test_dam_break_onto_a_dry_slope(slope):
    """Still water (eta = 1) behind a dam at x = 0 released onto a dry beach,
    uphill or downhill. Every ok row: finite, no negative depth, a front node
    with h = 0 and m = 0, dry beyond it, mass exact. The tip: along the C+
    characteristic from the dam u + 2c changes only by -g b' t, and c = 0 at the
    front, so x_f = 2 c0 t - g b' t^2/2 (c0 = sqrt(g), the depth at the dam 1).
    The scheme's tip lags by a first-order error in the spacing there (splits
    keep it below split s0): from n = 400 to 1600 it must at least halve
    (first order: a quarter) and be within 5% of the front's travel at n = 1600
    (the flat dam-break-dry test's bound)."""
    t_end = 1.5
    case = pmbench.load_case(beach(slope, t_end))
    x_exact = 2 * math.sqrt(G) * t_end - 0.5 * G * slope * t_end ** 2
    lag = {}
    for n in (100, 400, 1600):
        res = pmbench.solve(case, SOLVER, n)
        assert res.ok, res.reason
        h, u = res.fields["h"], res.fields["u"]
        assert np.all(np.isfinite(h)) and np.all(np.isfinite(u)) and np.all(np.isfinite(res.x))
        assert h.min() >= 0.0 and res.mass.min() >= 0.0
        assert h[-1] == 0.0 and res.mass[-1] == 0.0
        assert np.all(res.reconstruct(np.linspace(res.x[-1] + 1e-6, 25.0, 101))["h"] == 0.0)
        assert abs(pmbench.errors(case, res)["drift_mass"]) <= mass_round_off(res)
        lag[n] = abs(res.x[-1] - x_exact) / x_exact
    assert lag[1600] <= 0.05 and lag[1600] <= 0.5 * lag[400]
