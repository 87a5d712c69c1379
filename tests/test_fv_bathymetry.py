"""``fv-reference`` over a sloping bottom (plugins/fv_reference/kernels_bathymetry.py):
well balanced, depth-preserving, with the bottom force it applies reported.

Every bound is derived beside its assertion: round-off (a few ulps per cell
and step), an order of the method, or a requirement of issue 19 (stated as
such).
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

import pmbench
from pmbench.exact_solutions.thacker import ThackerPlanar
from pmbench.metrics import convergence_order, total_scales
from pmbench.quadrature import cell_integrals
from pmbench_plugins.fv_reference import kernels_bathymetry, stepper
from pmbench_plugins.fv_reference.bathymetry import build_bed, level_of
from pmbench_plugins.fv_reference.boundaries import BOUNDARIES
from pmbench_plugins.fv_reference.grid import GHOSTS, cell_edges, initial_state

SOLVER = "fv-reference"
EPS = np.finfo(float).eps
G = 9.81


def roundoff(res) -> float:
    """The relative drift rounding allows: each step adds at most a few ulps of
    every cell's value and of its fluxes and source (the update's products and
    sums are each O(cfl) of the scale), c = 10 with margin, plus the n-term sums
    of the totals (as in test_fv_reference)."""
    return 10 * EPS * (res.steps + len(res.x))


def with_steps(case, n, steps):
    """``case`` run long enough for at least ``steps`` adaptive steps at n cells."""
    probe = pmbench.solve(case, SOLVER, n)
    assert probe.ok, probe.reason
    t_end = case.run.t_end * math.ceil(steps / probe.steps)
    return replace(case, run=replace(case.run, t_end=t_end))


def cell_bottoms(case, edges):
    """Per cell: the mean bottom (the quadrature the initial data used) and the highest bottom
    (sampled 41 times per cell: the bump's maximum lies inside a cell at most once)."""
    mean = cell_integrals(lambda x: {"b": case.system.bottom_at(case.parameters, x)}, edges)["b"] / np.diff(edges)
    top = np.array([case.system.bottom_at(case.parameters, np.linspace(a, b, 41)).max()
                    for a, b in zip(edges[:-1], edges[1:])])
    return mean, top


def test_sloping_bottoms_are_supported():
    solver = pmbench.solvers()[SOLVER]
    for name in ("lake-at-rest-immersed", "lake-at-rest-emerged", "thacker-planar"):
        assert solver.supports(pmbench.load_case(name))
    assert kernels_bathymetry.ShallowWaterBottomPhysics in stepper._SYSTEMS


# --- the bed ----------------------------------------------------------------------------------

def test_every_wet_cell_of_still_water_starts_at_its_level():
    # The emerged lake at n = 100: the initial averages are the initial rule's
    # sums h = sum_k w_k max(0, eta0 - beta_k) and the storage relation inverts
    # exactly that sum, so every cell holding water, the two the shorelines
    # cross included, has the level eta0. Rounding: the 10-term sums differ in
    # order by a few ulps of h, which the inversion divides by the wet weight
    # W_j <= 1 while h <= W_j (eta0 - min beta): |eta - eta0| <= 10 eps (eta0 -
    # min beta) + eps eta0, and eta0 - min beta <= 0.1 here: <= 2 eps; bound 20 eps.
    case = pmbench.load_case("lake-at-rest-emerged")
    n = 100
    edges = cell_edges(case.domain, n)
    h = initial_state(case, edges)[0]
    bed = build_bed(case, edges, BOUNDARIES["reflective"], BOUNDARIES["reflective"])
    mean, top = cell_bottoms(case, edges)
    cols = np.arange(GHOSTS, GHOSTS + n)
    wet = h[cols] > 0
    partly = wet & (top > 0.1)
    assert partly.sum() == 2  # the two shoreline cells 10 -/+ sqrt(2)
    for k in cols[wet]:
        assert abs(level_of(bed, k, h[k]) - 0.1) <= 20 * EPS
    # a single bottom value per cell would not do: max(0, eta0 - mean) misses the shoreline cells' depth
    assert np.all(np.abs(np.maximum(0, 0.1 - mean[partly]) - h[cols][partly]) > 1e-4)
    # dry cells: every node of the bed at or above eta0, so their level (the lowest node) is >= eta0
    for k in cols[~wet]:
        assert level_of(bed, k, 0.0) >= 0.1


def test_the_storage_relation_inverts_and_the_kernel_agrees():
    # V(eta) = sum_k w_k max(0, eta - beta_k) summed directly, then inverted by
    # the bed (Python) and by the kernel: eta back to a few ulps of the level
    # scale (the division by W_j >= the smallest Gauss weight / 2 = 0.033 turns
    # an ulp of V into <= 30 ulps of (eta - min beta), here <= 0.5: bound 64 eps).
    case = pmbench.load_case("thacker-planar")
    n = 40
    edges = cell_edges(case.domain, n)
    bed = build_bed(case, edges, BOUNDARIES["reflective"], BOUNDARIES["reflective"])
    physics = kernels_bathymetry.make_physics(G, 0.0, 0, bed)
    rng = np.random.default_rng(19)
    for k in range(len(bed.bbar)):
        s, e = bed.start[k], bed.start[k + 1]
        beta = bed.beta[s:e]
        w = np.diff(np.concatenate(([0.0], bed.wcum[s:e])))
        assert abs(w.sum() - 1.0) <= 16 * EPS and np.all(np.diff(beta) >= 0)
        assert abs(np.dot(w, beta) - bed.bbar[k]) <= 16 * EPS * (1 + abs(bed.bbar[k]))
        for eta in rng.uniform(beta[0], beta[-1] + 0.1, 20):
            v = float(np.dot(w, np.maximum(0.0, eta - beta)))
            assert abs(level_of(bed, k, v) - eta) <= 64 * EPS
            assert kernels_bathymetry.level(physics, k, v) == level_of(bed, k, v)


# --- lake at rest -------------------------------------------------------------------------------

@pytest.mark.parametrize("name,eta0", [("lake-at-rest-immersed", 0.5), ("lake-at-rest-emerged", 0.1)])
@pytest.mark.parametrize("flux", ["exact", "hll"])
def test_lake_at_rest_stays_at_rest_for_a_thousand_steps(name, eta0, flux):
    # Well balance (kernels_bathymetry's docstring): from a state whose cells are
    # at the level eta0 (previous tests) the step changes nothing but the last
    # bits of the levels, a few ulps of g h^2/2 per face and step, i.e. a few
    # eps of sqrt(g H) in u and of H in h per step. Requirement of issue 19:
    # <= 1e-12 relative after 1000 steps; 1000 steps x 4 eps = 8.9e-13 even if
    # every step's rounding added up. Dry island cells: their faces carry
    # h* = 0 on both sides, so no flux at all: h = 0 exactly.
    n = 200
    case = with_steps(pmbench.load_case(name), n, 1000)
    res = pmbench.solve(case, SOLVER, n, flux=flux)
    assert res.ok, res.reason
    assert res.steps >= 1000
    edges = np.asarray(res.cell_edges)
    h0 = initial_state(case, edges)[0, GHOSTS:GHOSTS + n]
    h, u = res.fields["h"], res.fields["u"]
    mean, top = cell_bottoms(case, edges)
    H = h0.max()
    assert np.abs(u).max() <= 1e-12 * math.sqrt(G * H)
    whole = top < eta0  # wholly wet cells: the level is h + mean bottom
    assert np.abs(h + mean - eta0)[whole].max() <= 1e-12 * eta0
    assert np.abs(h - h0).max() <= 1e-12 * H  # every cell, the shoreline cells included
    dry = h0 == 0
    assert dry.any() == (name == "lake-at-rest-emerged")
    assert np.all(h[dry] == 0.0)
    err = pmbench.errors(case, res)
    assert abs(err["drift_mass"]) <= roundoff(res)
    assert abs(err["drift_momentum"]) <= roundoff(res)


def test_a_flat_bed_written_as_an_expression_applies_no_force():
    # bottom = 0.3 + 0*x is flat but not a constant expression, so the bottom
    # kernel runs the wet dam break (2 | 1, g = 1, t = 2): every face bottom is
    # 0.3, h* = h, and the force it reports, the star-pressure differences less
    # g hbar deta with deta = dh, is zero up to rounding. Its depth error is that
    # of a second-order scheme: issue 8's 4e-3 at 800 cells, which the flat
    # kernel meets, applies.
    case = pmbench.load_case({
        "name": "dam-break-wet-bed", "title": "the wet dam break over a flat bed given as an expression",
        "equations": "shallow_water", "parameters": {"g": 1.0, "bottom": "0.3 + 0*x"},
        "domain": {"x": [-5.0, 5.0], "boundary": "outflow"},
        "initial": {"kind": "riemann", "x0": 0.0, "left": {"h": 2.0, "u": 0.0}, "right": {"h": 1.0, "u": 0.0}},
        "run": {"t_end": 2.0, "resolutions": [800]}})
    assert not case.system.flat(case.parameters)
    res = pmbench.solve(case, SOLVER, 800)
    assert res.ok, res.reason
    err = pmbench.errors(case, res)
    assert abs(res.history["source_momentum"]).max() <= roundoff(res) * total_scales(case)["momentum"]
    assert abs(err["drift_mass"]) <= roundoff(res) and abs(err["drift_momentum"]) <= roundoff(res)
    # the harness has no exact solution over a bed that is not constant; the depth does not
    # depend on a constant offset of the bed, so dam-break-wet's (Stoker's) is it
    assert pmbench.errors("dam-break-wet", res)["l1_h"] <= 4e-3


# --- Thacker's oscillation in a parabolic bowl ----------------------------------------------------

def test_thacker_converges_keeps_its_shorelines_and_accounts_its_force():
    # One period of SWASHES 4.2.1 at n = 100 .. 800.
    # Order of L1(h): the smooth part of the lens is second order; at each
    # shoreline the depth has a kink (slope 2 h0/a = 1 to 0) and the cells
    # there run first order (the limiter at the kink, the hydrostatic clipping
    # max(0, ...) where h < dx |b'|, the half-step drain check: ~5 per shoreline
    # per step). A first-order face errs by O(dx |h_x|) in depth, so those cells
    # err by O(dx) pointwise (O(dx^2) in L1 themselves), but each step they also
    # emit a flux error O(dx) that gravity waves carry into the lens: if it
    # filled the lens L1 would be O(dx) (order 1), if it stayed in O(1) cells
    # O(dx^2) (order 2). So the shoreline caps the order below 2 and no lower
    # than 1; issue 19 asks >= 0.8 (1 less the ~0.2 scatter of pairwise orders).
    # Shorelines: requirement of issue 19, within 1% of the distance a
    # shoreline travels in one period (4 |xi| = 2) at n = 800, i.e. 4 cells.
    # Conservation: mass to round-off; momentum net of the reported source to
    # round-off (the fluxes telescope, see kernels_bathymetry).
    # The source: the bowl's force -g int h b' = -(2 g h0/a^2) M (X_cm - x_c)
    # is linear in the centre of mass, and no wall acts (the ends stay dry), so
    # the exact impulse up to t is M u(t) = M X'(t). The scheme's force errs by
    # O(dx^2) in the smooth part and by g dz^2/2 = O(dx^2) at each of the O(1)
    # first-order faces: its impulse converges at order 2 (bound 1.8) even
    # though the depth does not.
    case = pmbench.load_case("thacker-planar")
    exact = ThackerPlanar.swashes(G)
    ns = [100, 200, 400, 800]
    l1, impulse = [], []
    for n in ns:
        res = pmbench.solve(case, SOLVER, n)
        assert res.ok, res.reason
        err = pmbench.errors(case, res)
        l1.append(err["l1_h"])
        assert abs(err["drift_mass"]) <= roundoff(res)
        assert abs(err["drift_momentum"]) <= roundoff(res)
        hist = res.history
        want = np.array([exact.mass * exact.velocity(t) for t in hist["t"]])
        impulse.append(np.abs(hist["source_momentum"].to_numpy() - want).max() / np.abs(want).max())
        assert np.all(hist["inflow_momentum"] == 0.0) and np.all(hist["inflow_mass"] == 0.0)
        h = res.fields["h"]
        assert h.min() >= 0.0 and np.all(np.isfinite(res.fields["u"]))
    order, _ = convergence_order(ns, l1)
    assert order >= 0.8
    assert convergence_order(ns, impulse)[0] >= 1.8
    # the shorelines at n = 800: the outer faces of the outermost cells holding
    # more than 1e-6 h0 (the harness's front threshold, pmbench.diagnostics)
    edges = np.asarray(res.cell_edges)
    wet = np.nonzero(h > 1e-6 * exact.h0)[0]
    lo, hi = exact.shorelines(res.t)
    travel = 4 * abs(exact.xi)
    assert abs(edges[wet[0]] - lo) <= 0.01 * travel
    assert abs(edges[wet[-1] + 1] - hi) <= 0.01 * travel


# --- a dry bed on a slope ---------------------------------------------------------------------------

def _beach(bottom, boundary, t_end):
    return pmbench.load_case({
        "name": "beach", "title": "dam break onto a dry sloping beach", "equations": "shallow_water",
        "parameters": {"g": G, "bottom": bottom}, "domain": {"x": [0.0, 10.0], "boundary": boundary},
        "initial": {"kind": "riemann", "x0": 2.0, "left": {"h": 1.0, "u": 0.0}, "right": {"h": 0.0, "u": 0.0}},
        "run": {"t_end": t_end, "resolutions": [400]}})


@pytest.mark.parametrize("beach", [
    ("maximum(0, 0.5*(x - 5))", "reflective", 4.0),  # runs up a 1:2 beach, falls back, runs up again (wetting, drying)
    ("1 - 0.2*x", "outflow", 0.6),                   # races down a dry 1:5 slope, a thin fast front
    ("0.1*(x - 6)**2", "reflective", 6.0),           # sloshes in a valley, shorelines on both sides
], ids=["uphill", "downhill", "valley"])
@pytest.mark.parametrize("params", [{"flux": "exact"}, {"flux": "hll"}, {"order": 1}, {"cfl": 0.45}],
                         ids=["exact", "hll", "first-order", "cfl-0.45"])
def test_dam_break_onto_a_dry_slope_keeps_depth_non_negative(beach, params):
    # Requirement of issue 19: a row marked ok has no negative depth and no
    # NaN. The kernel fails any step whose new depth is negative or not finite
    # (after the first-order fallback), so ok means h >= 0 at every step; the
    # final state is checked as well. The wet region must have moved onto the
    # slope (else nothing was tested), and mass and momentum net of the bottom
    # force and the outflow stay at round-off.
    case = _beach(*beach)
    res = pmbench.solve(case, SOLVER, 400, **params)
    assert res.ok, res.reason
    h, u = res.fields["h"], res.fields["u"]
    assert np.all(np.isfinite(h)) and np.all(np.isfinite(u)) and h.min() >= 0.0
    assert res.x[h > 1e-3].max() > 5.0
    err = pmbench.errors(case, res)
    assert abs(err["drift_mass"]) <= roundoff(res)
    assert abs(err["drift_momentum"]) <= roundoff(res)
