"""The exact solution of every standard case, through the dispatcher.

Exact cell averages conserve every total: their sum times dx equals the
initial total plus the boundary inflow integrated in time, to 1e-12 relative
(1e-12 is the round-off of Gauss quadrature over ~10^3 cells); for smooth
data the exact solver is that of the piecewise-linear sampling of u0, whose
integral differs from the true one by at most its stated L1 bound.
"""

import numpy as np
import pytest

import pmbench
from pmbench.exact_solutions import ExactNotAvailable, exact_solution
from pmbench.metrics import exact_inflow, initial_totals, total_scales

# the cases whose exact solution follows from their own initial data: not those compared with a
# stored reference run (tests/test_references.py), nor the point blast that their data only
# approximate with an energy deposit (tests/test_exact_sedov.py)
CASES = sorted(n for n, c in pmbench.cases().items()
               if c.reference is None and (c.exact is None or c.exact["kind"] != "sedov-planar"))


@pytest.mark.parametrize("name", CASES)
def test_exact_cell_averages_conserve_every_total(name):
    case = pmbench.load_case(name)
    sol = exact_solution(case)
    a, b = case.domain.x
    edges = np.linspace(a, b, 1001)
    t = case.run.t_end
    avg = sol.cell_averages(edges, t)
    q0 = initial_totals(case)
    inflow = exact_inflow(case, sol, [t])
    scale = total_scales(case)
    bound = getattr(sol, "l1_error_bound", 0.0) or 0.0
    for k in case.system.conserved:
        total = float(np.sum(avg[k] * np.diff(edges)))
        expected = q0[k] + float(inflow[k].iloc[0])
        assert abs(total - expected) <= 1e-12 * scale[k] + bound, (k, total, expected)


@pytest.mark.parametrize("name", CASES)
def test_exact_solution_is_finite_and_admissible(name):
    case = pmbench.load_case(name)
    x = np.linspace(*case.domain.x, 2001)
    q = pmbench.exact(case, x)
    for f in case.fields:
        assert np.all(np.isfinite(q[f])), f
    if case.equations == "euler":
        assert np.all(q["rho"] >= 0) and np.all(q["p"] >= 0)
    if case.equations == "shallow_water":
        assert np.all(q["h"] >= 0)
    # at t = 0 the exact solution is the initial data
    q0 = pmbench.exact(case, x, t=0.0)
    init = case.initial.evaluate(x, case.domain)
    for f in case.fields:
        np.testing.assert_allclose(q0[f], init[f], atol=1e-12 + (getattr(exact_solution(case), "l1_error_bound", 0) or 0) ** 0.5)


def test_noh_plateau_and_wall():
    case = pmbench.load_case("noh")
    sol = exact_solution(case)
    shock = [w for w in sol.waves(case.run.t_end) if w.kind == "shock"]
    # strong-shock limit: plateau density (gamma+1)/(gamma-1) = 4, shock speed (gamma-1)/2 |u| = 1/3;
    # with p0 = 1e-6 the corrections are O(c0^2 / u^2) ~ 1e-6
    assert len(shock) == 1 and shock[0].x == pytest.approx(0.6 / 3, rel=1e-5)
    q = pmbench.exact(case, np.array([0.0, 0.1, 0.19, 0.21, 0.9]))
    np.testing.assert_allclose(q["rho"], [4, 4, 4, 1, 1], rtol=1e-5)
    np.testing.assert_allclose(q["u"], [0, 0, 0, -1, -1], atol=1e-12)


def test_sod_periodic_is_two_mirror_image_sods_with_zero_momentum():
    case = pmbench.load_case("sod-periodic")
    sod = pmbench.load_case("sod")
    # the box's jump at 1.5 is Sod's diaphragm at 0.5, shifted by 1; the jump at 0.5 its mirror image
    xr = np.linspace(1.0, 2.0, 401)
    qp = pmbench.exact(case, xr)
    qs = pmbench.exact(sod, xr - 1.0)
    for f in ("rho", "p"):
        np.testing.assert_allclose(qp[f], qs[f], atol=1e-13)
    np.testing.assert_allclose(qp["u"], qs["u"], atol=1e-13)
    qm = pmbench.exact(case, 2.0 - xr)
    np.testing.assert_allclose(qm["rho"], qp["rho"], atol=1e-13)
    np.testing.assert_allclose(qm["u"], -qp["u"], atol=1e-13)
    edges = np.linspace(0, 2, 2001)
    avg = exact_solution(case).cell_averages(edges, case.run.t_end)
    assert abs(np.sum(avg["momentum"]) * 1e-3) < 1e-13


def test_interaction_beyond_validity_is_refused():
    case = pmbench.load_case("sod-periodic").with_t_end(2.0)  # shocks meet long before t = 2
    with pytest.raises(ExactNotAvailable):
        pmbench.exact(case, np.array([0.5]))


def test_entropy_wave_is_advected():
    case = pmbench.load_case("euler-entropy-wave")
    x = np.linspace(0, 1, 101)
    q = pmbench.exact(case, x, t=0.25)
    np.testing.assert_allclose(q["rho"], 1 + 0.2 * np.sin(2 * np.pi * (x - 0.25)), atol=1e-14)
    np.testing.assert_allclose(pmbench.exact(case, x)["rho"], 1 + 0.2 * np.sin(2 * np.pi * x), atol=1e-13)


def test_wave_structure_is_exposed():
    kinds = {name: [w.kind for w in exact_solution(pmbench.load_case(name)).waves(pmbench.load_case(name).run.t_end)]
             for name in ("sod", "dam-break-dry", "burgers-shock", "buckley-leverett")}
    assert kinds["sod"] == ["rarefaction_head", "rarefaction_tail", "contact", "shock"]
    assert kinds["dam-break-dry"] == ["rarefaction_head", "dry_front"]
    assert "shock" in kinds["burgers-shock"]
    assert "shock" in kinds["buckley-leverett"] and any(k.startswith("rarefaction") for k in kinds["buckley-leverett"])
