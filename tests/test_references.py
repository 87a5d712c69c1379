"""Cases without a closed-form solution: a stored reference run, its own
accuracy beside the errors, the "vs reference" label, and the
self-convergence order (Richardson) from three resolutions."""

from __future__ import annotations

import numpy as np
import pytest

import pmbench
from pmbench.case import case_from_dict
from pmbench.orders import self_convergence_order
from pmbench.exact_solutions.reference import path_of, reference_key
from pmbench.references import ensure


def _shock_entropy(n_ref=800, t_end=0.5, name="mini-shu-osher"):
    """A short Shu-Osher: a Mach 3 shock into a density wave (no closed-form solution)."""
    return case_from_dict({
        "name": name, "title": "mini Shu-Osher", "equations": "euler", "parameters": {"gamma": 1.4},
        "domain": {"x": [-5.0, 5.0], "boundary": "outflow"},
        "initial": {"kind": "expression", "rho": "where(x < -4, 3.857143, 1 + 0.2*sin(5*x))",
                    "u": "where(x < -4, 2.629369, 0)", "p": "where(x < -4, 10.33333, 1)"},
        "reference": {"solver": "fv-reference", "n": n_ref},
        "run": {"t_end": t_end, "resolutions": [50, 100, 200]},
    }, source="<mini>")


@pytest.fixture(scope="module")
def case(tmp_path_factory, ):
    import os

    os.environ["PMBENCH_CACHE_DIR"] = str(tmp_path_factory.mktemp("cache"))  # a fresh reference store
    try:
        c = _shock_entropy()
        ensure(c)
        yield c
    finally:
        del os.environ["PMBENCH_CACHE_DIR"]


def test_the_reference_is_stored_once_by_content(case):
    path = path_of(case)
    assert path.exists()
    stamp = path.stat().st_mtime_ns
    ensure(case)  # found, not recomputed
    assert path.stat().st_mtime_ns == stamp
    assert reference_key(_shock_entropy()) == reference_key(case)  # same content, same key
    assert reference_key(_shock_entropy(t_end=0.4)) != reference_key(case)
    assert reference_key(_shock_entropy(n_ref=400)) != reference_key(case)


def test_errors_are_labelled_vs_reference_with_its_own_accuracy(case):
    res = pmbench.solve(case, "fv-reference", 100)
    err = pmbench.errors(case, res)
    assert err["error_basis"] == "vs reference (fv-reference, n = 800)"
    # its own accuracy: the L1 distance of the n/2 = 400 run from it, positive and
    # smaller than the error of a run at n = 100 (a first-order-at-shocks scheme at 1/4 of 400 cells)
    assert 0 < err["ref_l1_rho"] < err["l1_rho"]
    # the reference compared with itself is exact to round-off (cell averages of its own cells)
    same = pmbench.errors(case, pmbench.solve(case, "fv-reference", 800))
    assert same["l1_rho"] <= 1e-12 * same["norm_l1_rho"]


def test_a_run_marks_rows_at_reference_accuracy(case, tmp_path):
    from pmbench import commands

    summary = commands.run([case], solvers=["fv-reference"], ns=[50, 400, 800], out=tmp_path, report=False,
                           say=lambda line: None)
    rows = summary.frame.set_index("n")
    assert set(rows["error_basis"]) == {"vs reference (fv-reference, n = 800)"}
    assert not rows.loc[50, "at_reference_accuracy"]
    assert rows.loc[800, "at_reference_accuracy"]  # itself: error 0 <= its own accuracy


def test_richardson_order_of_a_known_sequence():
    """u_n = f + C n^-p on a common grid: d12/d23 = 2^p exactly for n, 2n, 4n."""
    x = np.linspace(0.0, 1.0, 401)
    f = np.sin(2 * np.pi * x)
    for p in (1.0, 2.0, 0.5):
        profs = [(n, {"particle_x": x, "particle_u": f + 3.0 * n ** -p * np.cos(x)}) for n in (100, 200, 400)]
        assert self_convergence_order(profs, "u", (0.0, 1.0)) == pytest.approx(p, abs=1e-9)
    assert np.isnan(self_convergence_order(profs[:2], "u", (0.0, 1.0)))  # two resolutions are not enough


def test_named_exact_solution_of_the_sedov_case():
    from pmbench.exact_solutions import exact_solution

    sedov = pmbench.load_case("sedov-planar")
    sol = exact_solution(sedov)
    (shock,) = [w for w in sol.waves(1.0) if w.kind == "shock"]
    assert shock.x == pytest.approx(0.49994, abs=1e-5)  # tests/test_exact_sedov.py derives it
    behind = sol.sample(np.array([shock.x - 1e-9]), 1.0)["rho"][0]
    assert behind == pytest.approx((1.4 + 1) / (1.4 - 1), rel=1e-6)


def test_moving_contacts_are_advected_exactly_round_a_periodic_box():
    from pmbench.exact_solutions import exact_solution

    case = pmbench.load_case("moving-contact")
    sol = exact_solution(case)
    x = np.linspace(0.0, 1.0, 1001, endpoint=False)
    np.testing.assert_array_equal(sol.sample(x, 1.0)["rho"], case.initial.evaluate(x, case.domain)["rho"])
    assert [w.x for w in sol.waves(0.25)] == pytest.approx([0.25, 0.75])
