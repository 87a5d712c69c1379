"""Verdicts, the gate, baselines and comparisons, and the pytest plugin.

Every verdict kind comes from a test solver built for it (tests/fixtures/solvers):
``exact-plus-bump`` returns the exact solution plus a hat whose L1 error is
``height * width`` exactly (and ``height (100/n)^power * width`` with a known
order ``power``), ``raiser`` raises, ``nan-maker`` returns NaN, ``sleeper``
returns the exact solution interpolated at its points.
"""

from __future__ import annotations

import os
import textwrap

import pandas as pd
import pytest

import pmbench
from conftest import TEST_SOLVERS, run_cli
from pmbench import commands, verdicts
from pmbench.case import CaseError, case_from_dict

SOD = pmbench.load_case("sod")


def _case(expect: dict, solver_tables: dict | None = None, name="verdict-gas") -> dict:
    """Gas at rest (the exact solution is constant, so a test solver's only
    error is the one it is built to make) at three small resolutions."""
    return {
        "name": name, "title": "Gas at rest for verdicts", "equations": "euler", "parameters": {"gamma": 1.4},
        "domain": {"x": [0.0, 1.0], "boundary": "outflow"},
        "initial": {"kind": "riemann", "x0": 0.5, "left": {"rho": 1.0, "u": 0.0, "p": 1.0},
                    "right": {"rho": 1.0, "u": 0.0, "p": 1.0}},
        "run": {"t_end": 0.2, "resolutions": [50, 100, 200]},
        "solver": solver_tables or {}, "expect": expect,
    }


BUMP = {"centre": 0.3, "width": 0.05}  # a hat on the constant state: L1 = height * width


@pytest.fixture(scope="module")
def judged(tmp_path_factory):
    """One run of every verdict kind; returns (rows, verdict groups, exit code)."""
    solver = {"exact-plus-bump": {**BUMP, "height": 0.01, "variants": {
        "too-big": {"height": 0.5},            # L1 = 0.025 against a bound of 1e-3
        "exact": {"height": 0.0},              # L1 = 0: round-off
        "not-exact": {"height": 1e-6},         # L1 = 5e-8: not round-off
        "ordered": {"power": 1.0},             # L1 ~ n^-1
        "unordered": {"power": 1.0},           # ... judged against order 1.5
        "unjudged": {"height": 0.3},           # no expectation: anything goes
    }}, "sleeper": {"seconds": 0.0}}
    expect = {
        "exact-plus-bump": {"l1": {"rho": 1e-3}, "variants": {
            "too-big": {"l1": {"rho": 1e-3}},
            "exact": {"exact": True},
            "not-exact": {"exact": True},
            "ordered": {"order": {"rho": 0.99}},
            "unordered": {"order": {"rho": 1.5}},
        }},
        "raiser": {"fails": "ZeroDivisionError"},
        "nan-maker": {"l1": {"rho": 1.0}},
        "sleeper": {"fails": "crossed"},
    }
    case = case_from_dict(_case(expect, solver), source="<verdicts>")
    out = tmp_path_factory.mktemp("verdicts")
    registry = pmbench.load_registry([str(TEST_SOLVERS)])
    summary = commands.run([case], solvers=["exact-plus-bump", "raiser", "nan-maker", "sleeper"], out=out,
                           registry=registry, report=False, say=lambda line: None)
    return summary.frame, summary.groups.set_index(["solver", "variant"]), summary.exit_code


@pytest.mark.parametrize("solver,variant,verdict,words", [
    ("exact-plus-bump", "", "pass", ""),
    ("exact-plus-bump", "too-big", "fails expectation", "l1_rho 0.025 > 0.001 at n = 200"),
    ("exact-plus-bump", "exact", "pass", ""),
    ("exact-plus-bump", "not-exact", "fails expectation", "is not round-off"),
    ("exact-plus-bump", "ordered", "pass", ""),
    ("exact-plus-bump", "unordered", "fails expectation", "order of l1_rho 1.00 < 1.5"),
    ("exact-plus-bump", "unjudged", "no expectation", ""),
    ("raiser", "", "expected failure", ""),
    ("nan-maker", "", "unexpected failure", "non-finite values in rho"),
    ("sleeper", "", "unexpected pass", "expected a failure"),
])
def test_each_verdict_kind(judged, solver, variant, verdict, words):
    rows, groups, _ = judged
    g = groups.loc[(solver, variant)]
    assert g["verdict"] == verdict, g["verdict_detail"]
    assert words in g["verdict_detail"]
    mine = rows[(rows["solver"] == solver) & (rows["variant"] == variant)]
    assert len(mine) == 3 and set(mine["verdict"]) <= set(verdicts.VERDICTS)


def test_row_verdicts_apply_each_bound_where_it_belongs(judged):
    rows = judged[0]
    big = rows[(rows["solver"] == "exact-plus-bump") & (rows["variant"] == "too-big")].set_index("n")
    # the L1 bound is for the finest default n; coarser rows only have to run
    assert big.loc[200, "verdict"] == "fails expectation" and big.loc[50, "verdict"] == "pass"
    ordered = rows[(rows["solver"] == "exact-plus-bump") & (rows["variant"] == "unordered")]
    assert set(ordered["verdict"]) == {"pass"}  # the order is a verdict of the group only


def test_the_gate_fails_the_run_and_no_gate_does_not(judged, tmp_path):
    assert judged[2] == 1
    case = tmp_path / "c.toml"
    case.write_text(textwrap.dedent('''
        name = "gate-sod"
        title = "gate"
        equations = "euler"
        [domain]
        x = [0.0, 1.0]
        boundary = "outflow"
        [initial]
        kind = "riemann"
        x0 = 0.5
        left = { rho = 1.0, u = 0.0, p = 1.0 }
        right = { rho = 0.125, u = 0.0, p = 0.1 }
        [run]
        t_end = 0.2
        resolutions = [40]
        [expect.raiser]
        fails = "no such reason"
    '''))
    args = ["run", case, "--solver", "raiser", "--plugins", TEST_SOLVERS, "--out", tmp_path / "o", "--no-report", "--quiet"]
    gated = run_cli(*args)
    assert gated.returncode == 1, gated.stderr
    assert "1 unexpected failure" in gated.stderr and "failed for another reason" in gated.stderr
    assert run_cli(*args, "--no-gate").returncode == 0


@pytest.mark.parametrize("expect,words", [
    ({"sph": {"ordr": {"rho": 1}}}, ["[expect.sph].ordr is not a known key"]),
    ({"sph": {"order": {"h": 1}}}, ["[expect.sph].order.h is not a field"]),
    ({"sph": {"l1": {"rho": -1}}}, ["[expect.sph].l1.rho must be a positive number"]),
    ({"sph": {"exact": "yes"}}, ["[expect.sph].exact must be true or false"]),
    ({"sph": {"fails": "x", "l1": {"rho": 1}}}, ["expects a failure (fails) and bounds"]),
    ({"sph": {"variants": {"nope": {"l1": {"rho": 1}}}}}, ["[expect.sph.variants.nope] names no variant of sph"]),
    ({"sph": {"drift": {"volume": 1e-12}}}, ["[expect.sph].drift.volume is not a conserved total"]),
])
def test_a_bad_expectation_is_one_sentence(expect, words):
    with pytest.raises(CaseError) as info:
        case_from_dict(_case(expect), source="cases/x.toml")
    msg = str(info.value)
    assert msg.startswith("cases/x.toml: ") and "\n" not in msg
    for w in words:
        assert w in msg, msg


# --- baselines and comparisons ---------------------------------------------------

COPY = '''
import pmbench
from pmbench_plugins.fv_reference.solver import FVReference


class Copy(FVReference):
    """fv-reference {what}."""

    name = "fv-copy"

    def solve(self, case, n, **params):
        {body}
        return super().solve(case, n, **params)


@pmbench.hookimpl
def pmbench_register_solvers(register):
    register(Copy())
'''


def _plugin(folder, what, body):
    folder.mkdir()
    (folder / "fv_copy.py").write_text(COPY.format(what=what, body=body))
    return folder


def test_a_degraded_solver_fails_the_comparison_and_an_identical_rerun_does_not(tmp_path):
    good = _plugin(tmp_path / "good", "as it is", "pass")
    bad = _plugin(tmp_path / "bad", "forced to first order", "params = {**params, 'order': 1}")
    run = ["run", "sod", "burgers-sine-nwave", "dam-break-wet", "--solver", "fv-copy", "--n", "100", "200",
           "--no-report", "--quiet", "--fresh"]
    base, new = tmp_path / "base", tmp_path / "new"
    assert run_cli(*run, "--plugins", good, "--out", base).returncode == 0
    saved = run_cli("baseline", "save", tmp_path / "baseline", "--from", base)
    assert saved.returncode == 0, saved.stderr
    worse = run_cli(*run, "--plugins", bad, "--out", new)
    assert worse.returncode == 0, worse.stderr
    cmp = run_cli("compare", tmp_path / "baseline", new)
    assert cmp.returncode == 1, cmp.stdout + cmp.stderr
    for name in ("sod", "burgers-sine-nwave", "dam-break-wet", "l1_rho", "l1_u", "l1_h"):
        assert name in cmp.stdout, name
    regressions = [line for line in cmp.stdout.splitlines() if line.startswith("regression")]
    assert regressions and all("accuracy" in line or "order" in line for line in regressions)
    # the same code again, five times on this noisy machine: no false alarm (errors are
    # deterministic; timings are reported, and gate only with --gate-time)
    for i in range(5):
        again = tmp_path / f"again{i}"
        assert run_cli(*run, "--plugins", good, "--out", again).returncode == 0
        same = run_cli("compare", tmp_path / "baseline", again)
        assert same.returncode == 0, same.stdout


def test_baseline_save_refuses_rows_that_fail_their_expectations(judged, tmp_path):
    rows = judged[0]
    src = tmp_path / "src"
    src.mkdir()
    rows.to_csv(src / "results.csv", index=False)
    refused = run_cli("baseline", "save", tmp_path / "b", "--from", src)
    assert refused.returncode == 2 and "fail their expectations" in refused.stderr and "--force" in refused.stderr
    assert run_cli("baseline", "save", tmp_path / "b", "--from", src, "--force").returncode == 0
    assert len(pd.read_csv(tmp_path / "b" / "results.csv")) == len(rows)


# --- the pytest plugin -----------------------------------------------------------

def test_pmbench_check_passes_a_correct_solver_and_names_what_a_broken_one_misses(pytester):
    pytester.makepyfile(test_mine=f'''
        PLUGINS = [{str(TEST_SOLVERS)!r}]

        def test_correct(pmbench_check):
            # the exact solution plus a hat of L1 1e-4 whose height falls like 1/n: order 1
            pmbench_check("exact-plus-bump", cases=["sod"], plugins=PLUGINS, order={{"rho": 0.95}},
                          l1={{"rho": 1e-3}}, params={{"height": 0.002, "width": 0.05, "centre": 0.1, "power": 1.0}})

        def test_broken(pmbench_check):
            pmbench_check("nan-maker", cases=["sod", "toro-1"], plugins=PLUGINS, order={{"rho": 0.8}})
    ''')
    result = pytester.runpytest_subprocess("-q", "-p", "no:cacheprovider")
    result.assert_outcomes(passed=1, failed=1)
    out = result.stdout.str()
    assert "pmbench_check('nan-maker'): 2 miss(es)" in out
    assert "sod: unexpected failure: failed at n = 100, 200, 400, 800: non-finite values in rho" in out
    assert "toro-1: unexpected failure" in out


MY_SOLVER = '''
import os

import numpy as np
import pmbench
from pmbench.exact_solutions import exact_solution


class Mine(pmbench.Solver):
    """The exact solution plus a hat of height BUMP (an environment variable: a code change)."""

    name = "my-solver"
    family = "test"
    equations = ("euler",)
    parameters = {}

    def solve(self, case, n):
        a, b = case.domain.x
        kinks = [w.x for w in exact_solution(case).waves(case.run.t_end)]
        x = np.unique(np.concatenate([np.linspace(a, b, 40 * n), [0.05, 0.1, 0.15], kinks]))
        fields = pmbench.exact(case, x)
        fields["rho"] = fields["rho"] + float(os.environ.get("BUMP", "0.002")) * np.maximum(0, 1 - np.abs(x - 0.1) / 0.05)
        return pmbench.Result(t=case.run.t_end, x=x, fields=fields, steps=1)


@pmbench.hookimpl
def pmbench_register_solvers(register):
    register(Mine())
'''


def test_pmbench_check_against_a_baseline_and_bless(pytester):
    """A solver author's repository: their plugin, a test against a saved baseline."""
    pytester.mkdir("myplugin")
    (pytester.path / "myplugin" / "mine.py").write_text(MY_SOLVER)
    pytester.makepyfile(test_base='''
        def test_against_baseline(pmbench_check):
            pmbench_check("my-solver", cases=["sod"], plugins=["myplugin"], baseline="tests/baseline")
    ''')
    missing = pytester.runpytest_subprocess("-q", "-p", "no:cacheprovider")
    missing.assert_outcomes(failed=1)
    assert "no baseline in" in missing.stdout.str() and "--pmbench-bless" in missing.stdout.str()
    blessed = pytester.runpytest_subprocess("-q", "-p", "no:cacheprovider", "--pmbench-bless")
    blessed.assert_outcomes(passed=1)
    assert (pytester.path / "tests" / "baseline" / "results.csv").exists()
    pytester.runpytest_subprocess("-q", "-p", "no:cacheprovider").assert_outcomes(passed=1)
    os.environ["BUMP"] = "0.004"  # the code changed: twice the hat's error
    try:
        worse = pytester.runpytest_subprocess("-q", "-p", "no:cacheprovider")
    finally:
        del os.environ["BUMP"]
    worse.assert_outcomes(failed=1)
    assert "accuracy regression against the baseline: l1_rho" in worse.stdout.str()
