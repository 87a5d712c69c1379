"""The built-in families judged by the same helper a solver author uses
(pmbench_check): every run of each family on its standard cases meets the
expectations written in the case files (derived bounds, see the comments there)."""

import pytest

FAMILIES = [
    ("fv-reference", ["sod", "burgers-shock", "dam-break-wet", "continuity-sine-velocity"]),
    ("sph", ["sod", "noh"]),
    ("conservative-particles", ["burgers-sine-nwave", "buckley-leverett", "lwr-red-light"]),
    ("characteristics", ["continuity-sine-velocity", "burgers-sine-nwave"]),
    ("mls-shallow-water", ["dam-break-wet", "dam-break-dry"]),
]


@pytest.mark.parametrize("solver,cases", FAMILIES, ids=[s for s, _ in FAMILIES])
def test_a_builtin_family_meets_its_case_expectations(pmbench_check, solver, cases):
    result = pmbench_check(solver, cases=cases)
    judged = set(result.verdicts["case"])
    assert judged == set(cases)  # every case ran and was judged
    assert set(result.verdicts["verdict"]) <= {"pass", "expected failure"}
