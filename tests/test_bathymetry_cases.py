"""The shallow-water system over a bottom b(x): the case format, the exact
solutions the harness knows (lake at rest, Thacker's bowl) and conservation
net of the bottom's force."""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
import pytest

import pmbench
from pmbench.case import CaseError, case_from_dict
from pmbench.exact_solutions import ExactNotAvailable, exact_solution
from pmbench.metrics import conservation_drift


def _lake(h="0.5 - maximum(0, 0.2 - 0.05*(x - 10)**2)", u="0", bottom="maximum(0, 0.2 - 0.05*(x - 10)**2)"):
    return case_from_dict({
        "name": "lake", "title": "lake", "equations": "shallow_water",
        "parameters": {"g": 9.81, "bottom": bottom},
        "domain": {"x": [0.0, 25.0], "boundary": "reflective"},
        "initial": {"kind": "expression", "h": h, "u": u},
        "run": {"t_end": 1.0, "resolutions": [50]},
    }, source="<lake>")


def test_the_bottom_is_an_expression_with_its_derivative():
    case = _lake()
    b, db = case.parameters["bottom"], case.parameters["bottom_dx"]
    x = np.array([9.0, 10.0, 11.0, 13.0])
    np.testing.assert_allclose(b(x), [0.15, 0.2, 0.15, 0.0])
    np.testing.assert_allclose(db(x), [0.1, 0.0, -0.1, 0.0])
    assert not case.system.flat(case.parameters)
    assert pmbench.load_case("dam-break-wet").system.flat(pmbench.load_case("dam-break-wet").parameters)


@pytest.mark.parametrize("bottom,words", [("sqrt(x - 30)", "finite on the domain"), ("import os", "expression"),
                                          ("1/(x - 5)", "finite on the domain")])
def test_a_bad_bottom_is_one_sentence(bottom, words):
    with pytest.raises(CaseError) as info:
        _lake(bottom=bottom)
    assert "[parameters].bottom" in str(info.value) and words in str(info.value)


def test_still_water_over_the_emerged_bump_is_the_lake_at_rest_with_a_dry_island():
    case = _lake(h="maximum(0, 0.1 - maximum(0, 0.2 - 0.05*(x - 10)**2))")
    sol = exact_solution(case)
    fronts = [w.x for w in sol.waves(5.0) if w.kind == "dry_front"]
    # 0.2 - 0.05 (x - 10)^2 = 0.1  <=>  x = 10 -/+ sqrt(2)
    assert fronts == pytest.approx([10 - math.sqrt(2), 10 + math.sqrt(2)], abs=1e-12)
    kinks = [w.x for w in sol.waves(5.0) if w.kind == "kink"]
    assert kinks == pytest.approx([8.0, 12.0], abs=1e-9)  # where the bump meets the flat bed
    x = np.linspace(0, 25, 251)
    q = sol.sample(x, 5.0)
    assert np.all(q["u"] == 0) and np.all(q["h"][np.abs(x - 10) < 1.4] == 0)


def test_water_that_moves_or_is_not_level_has_no_exact_solution_over_a_bump():
    with pytest.raises(ExactNotAvailable):
        exact_solution(_lake(u="0.1"))
    with pytest.raises(ExactNotAvailable):
        exact_solution(_lake(h="0.5"))  # h constant over a bump: the surface is not level


def test_thacker_checks_that_the_case_bottom_is_its_bowl():
    case = pmbench.load_case("thacker-planar")
    sol = exact_solution(case)
    # at t_end = one period the lens is back at its start: shorelines 1.5 -/+ 1
    assert [w.x for w in sol.waves(case.run.t_end)] == pytest.approx([0.5, 2.5], abs=1e-9)
    from dataclasses import replace

    from pmbench.expressions import Expression

    other = replace(case, parameters={**case.parameters, "bottom": Expression("0.6*((x - 2)**2 - 1)")})
    with pytest.raises(ExactNotAvailable):
        exact_solution(other)


def test_momentum_over_a_slope_is_judged_net_of_the_source_or_not_at_all():
    case = _lake()
    x = np.linspace(0, 25, 101)
    fields = pmbench.exact(case, x)
    hist = pd.DataFrame({"t": [0.0, 1.0], "mass": [12.0, 12.0], "momentum": [0.0, 0.3], "inflow_mass": [0.0, 0.0],
                         "inflow_momentum": [0.0, 0.0]})
    res = pmbench.Result(t=1.0, x=x, fields=fields, history=hist)
    d = conservation_drift(case, res)
    assert d["drift_mass"] == 0.0 and "drift_momentum" not in d  # no source column: not judged
    hist["source_momentum"] = [0.0, 0.3]  # the solver's own integral of -g h b'
    d = conservation_drift(case, pmbench.Result(t=1.0, x=x, fields=fields, history=hist))
    assert d["drift_momentum"] == 0.0


def test_the_report_draws_the_free_surface_over_the_bottom():
    """A profile over a bottom carries b at the plotting grid, the zoom and the
    particles, so the report draws eta = h + b (exactly level for a lake at
    rest); a flat bed carries none and is drawn as h."""
    from pmbench.runner.rows import profile_of
    case = pmbench.load_case("lake-at-rest-emerged")
    res = pmbench.solve(case, "fv-reference", 200)
    prof = profile_of(case, res)
    b = lambda x: np.maximum(0, 0.2 - 0.05 * (x - 10) ** 2)  # the case's bottom, by hand
    for key in ("grid", "zoom", "particle"):
        np.testing.assert_allclose(prof[f"bottom_{key}"], b(prof[f"{key}_x"]), atol=1e-15)
    wet = prof["exact_h"] > 0
    np.testing.assert_allclose((prof["exact_h"] + prof["bottom_grid"])[wet], 0.1, atol=1e-15)
    assert prof["zoom_what"] == "the shoreline"
    flat = pmbench.load_case("dam-break-wet")
    assert not any(k.startswith("bottom_") for k in profile_of(flat, pmbench.solve(flat, "fv-reference", 100)))
