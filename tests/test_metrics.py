"""Metrics against hand-computable cases.

The ``exact-plus-bump`` test solver returns the exact solution plus a hat of
height h and half-width w, on a particle set containing the hat's vertices
and the exact solution's kinks, so its reconstruction error is exactly the
hat: L1 = h w, L2 = h sqrt(2 w / 3), Linf = h. The fine-grid midpoint rule
integrates |hat| with an error of at most (sum of slope jumps) dx^2 / 8 =
(4 h / w) dx^2 / 8 (a cell straddling each kink), which for the sizes below
is < 1e-9 relative to L1.
"""

import math

import numpy as np
import pytest

import pmbench
import pmbench.exact_solutions
from pmbench.metrics import convergence_order, fine_grid


@pytest.mark.parametrize("case_name", ["burgers-rarefaction", "lwr-green-light"])
def test_bump_of_known_area_gives_its_norms(test_solvers_path, case_name):
    # both exact solutions are piecewise linear in x (f' is linear), so the
    # particle set holding their kinks interpolates them exactly
    h, w, c = 0.01, 0.1, -0.7
    case = pmbench.load_case(case_name)
    res = pmbench.solve(case, "exact-plus-bump", 100, centre=c, width=w, height=h, plugin_paths=[test_solvers_path])
    err = pmbench.errors(case, res)
    _, dx = fine_grid(case.domain, 100)
    quad = (4 * h / w) * dx**2 / 8
    assert abs(err["l1_u"] - h * w) <= quad + 1e-15
    # midpoint rule on hat^2 (second derivative 2 h^2 / w^2 over 2 w): relative error of
    # L2^2 <= dx^2 / (4 w^2), so of L2 about half that; allow dx^2 / w^2
    assert err["l2_u"] == pytest.approx(h * math.sqrt(2 * w / 3), rel=dx**2 / w**2)
    # the grid midpoint nearest the peak is within dx/2 of it: Linf >= h (1 - dx / (2 w))
    assert h * (1 - dx / (2 * w)) - 1e-15 <= err["linf_u"] <= h + 1e-15
    assert err["particle_linf_u"] == pytest.approx(h, rel=1e-12)  # the peak is a particle


def test_order_of_a_known_power_law():
    ns = np.array([100, 200, 400, 800])
    fit, last = convergence_order(ns, 3.0 * ns**-2.0)
    assert fit == pytest.approx(2.0, abs=1e-12) and last == pytest.approx(2.0, abs=1e-12)
    fit, last = convergence_order(ns, np.array([1e-2, 5e-3, 1.25e-3, 6.25e-4]))
    assert last == pytest.approx(1.0, abs=1e-12)
    assert math.isnan(convergence_order([100], [1e-3])[0])


def test_convergence_recovers_the_order_of_the_bump(test_solvers_path):
    frame = pmbench.convergence("burgers-rarefaction", "exact-plus-bump", [50, 100, 200, 400],
                                plugin_paths=[test_solvers_path], centre=-0.7, power=1.5)
    assert list(frame["status"]) == ["ok"] * 4
    # L1 = h (100/n)^1.5 w exactly, up to the quadrature bound above
    assert frame.attrs["order"]["u"] == pytest.approx(1.5, abs=1e-6)
    assert frame.attrs["order_last"]["u"] == pytest.approx(1.5, abs=1e-6)


def test_drift_of_an_exact_answer_is_zero_and_of_a_bump_is_its_area(test_solvers_path):
    case = pmbench.load_case("burgers-rarefaction")
    solver = pmbench.solvers([test_solvers_path])["exact-plus-bump"]
    res = pmbench.solve(case, solver, 100, height=0.0, plugin_paths=[test_solvers_path])
    err = pmbench.errors(case, res)
    # no history: Q(t) from the reconstruction (exact), Q(0) exact, inflow from the
    # exact boundary fluxes f(0) - f(1) = -1/2 per unit time; scale = int |u0| = 1
    assert abs(err["drift_mass"]) < 1e-9
    res = pmbench.solve(case, solver, 100, height=0.01, width=0.1, centre=-0.7, plugin_paths=[test_solvers_path])
    assert pmbench.errors(case, res)["drift_mass"] == pytest.approx(0.01 * 0.1, rel=1e-6)


def test_grid_results_are_measured_against_exact_cell_averages():
    case = pmbench.load_case("sod")
    edges = np.linspace(0, 1, 101)
    sol = pmbench.exact_solutions.exact_solution(case)
    prim = sol.cell_average_primitive(edges, case.run.t_end)
    res = pmbench.Result(t=case.run.t_end, x=0.5 * (edges[1:] + edges[:-1]), fields=prim, cell_edges=edges)
    res.n = 100
    err = pmbench.errors(case, res)
    assert err["l1_rho"] < 1e-14 and err["l1_p"] < 1e-14
    # the exact point values in the cells are NOT the averages: a shock cell alone differs
    pts = pmbench.exact(case, res.x)
    res2 = pmbench.Result(t=case.run.t_end, x=res.x, fields=pts, cell_edges=edges)
    res2.n = 100
    assert pmbench.errors(case, res2)["l1_rho"] > 1e-5


def test_pressure_blip_is_measured_on_the_contact_plateau(test_solvers_path):
    case = pmbench.load_case("sod")
    solver = pmbench.solvers([test_solvers_path])["exact-plus-bump"]
    sol = pmbench.exact_solutions.exact_solution(case)
    contact = [w for w in sol.waves(case.run.t_end) if w.kind == "contact"][0]
    # a pressure bump of 3% of p* at the contact (the pressure field is the third field)
    class PressureBump:
        name, family, equations, parameters = "pbump", "test", ("euler",), {}

        def solve(self, case, n):
            r = solver.solve(case, n, centre=contact.x, width=0.01, height=0.0, power=0.0, points_per_n=40)
            r.fields["p"] = r.fields["p"] + 0.03 * sol.sample(np.array([contact.x]), case.run.t_end)["p"][0] * np.maximum(0, 1 - np.abs(r.x - contact.x) / 0.01)
            return r

    res = pmbench.solve(case, PressureBump(), 100)
    assert pmbench.errors(case, res)["blip_p"] == pytest.approx(0.03, rel=1e-9)
