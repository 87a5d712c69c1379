"""pmbench's pytest plugin (entry point ``pytest11``): the ``pmbench_check``
fixture for solver authors.

In the author's own repository::

    def test_my_solver(pmbench_check):
        pmbench_check("my-solver", cases=["sod", "toro-1"], order={"rho": 0.8})

runs the solver on the cases at their default resolutions (the same runs as
``pmbench run``: warmed up, timed, failures captured), judges every run
(with ``params`` as the case's own settings of the solver) against the case
files' expectations for that solver merged with the bounds
given here (``order``, ``order_last``, ``l1``, ``linf``, per field; ``drift``;
``exact``; ``fails``), and fails the test with one line per miss (case, n,
measured against wanted). ``baseline="tests/baseline"`` also compares with a
saved baseline and fails on a status, accuracy or order regression;
``pytest --pmbench-bless`` writes that baseline from the run instead (the
explicit bless; rows that fail their expectations are refused).
Plugins: ``plugins=[path, ...]``, ``PMBENCH_PLUGINS``, or installed entry points.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from pathlib import Path

import pytest

FIELD_BOUNDS = ("order", "order_last", "l1", "linf")


def pytest_addoption(parser):
    group = parser.getgroup("pmbench")
    group.addoption("--pmbench-bless", action="store_true", default=False,
                    help="pmbench_check(..., baseline=DIR): write DIR from this run instead of comparing")


@dataclass
class CheckResult:
    """The rows (``results.csv``) and verdicts of one check, and the comparison with a baseline."""

    rows: object
    verdicts: object
    comparison: object = None
    out: Path | None = None


def _with_bounds(case, solver: str, bounds: dict, params: dict | None = None):
    """The case with ``params`` as its own settings of ``solver`` and the given
    bounds merged over its own expectations of it (every variant)."""
    from .case.expect import Expectation

    if params:
        case = replace(case, solver={**case.solver, solver: {**case.solver.get(solver, {}), **params}})
    if not any(v is not None for v in bounds.values()):
        return case
    fields, totals = set(case.fields), set(case.system.conserved)
    table = dict(case.expect.get(solver, {}))
    labels = [lab for lab, _ in case.settings(solver)]
    for label in labels:
        base = table.get(label) or Expectation()
        kw = {}
        for key in FIELD_BOUNDS:
            if bounds.get(key):
                kw[key] = {**getattr(base, key), **{f: float(v) for f, v in bounds[key].items() if f in fields}}
        if bounds.get("drift") is not None:
            d = bounds["drift"]
            kw["drift"] = {"*": float(d)} if not isinstance(d, dict) else {k: float(v) for k, v in d.items() if k in totals}
        if bounds.get("exact") is not None:
            kw["exact"] = bool(bounds["exact"])
        if bounds.get("fails") is not None:
            f = bounds["fails"]
            kw["fails"] = (f,) if isinstance(f, str) else tuple(f)
        table[label] = replace(base, **kw)
    return replace(case, expect={**case.expect, solver: table})


def run_check(solver, cases=("sod",), *, out, order=None, order_last=None, l1=None, linf=None, drift=None,
              exact=None, fails=None, ns=None, params=None, baseline=None, bless=False, plugins=None,
              timeout=120.0, jobs=None) -> tuple[CheckResult, list[str]]:
    """Run and judge; returns the result and the lines that describe each miss (empty: the check passes)."""
    from . import commands, verdicts
    from .registry import load_registry

    registry = load_registry(plugins)
    name = registry.solver(solver).name
    bounds = dict(order=order, order_last=order_last, l1=l1, linf=linf, drift=drift, exact=exact, fails=fails)
    for key in FIELD_BOUNDS:
        wanted = set((bounds[key] or {}))
        present = set().union(*(set(registry.case(c).fields) for c in cases)) if cases else set()
        if wanted - present:
            raise pytest.UsageError(f"pmbench_check: {key} names {', '.join(sorted(wanted - present))}, "
                                    f"not a field of {', '.join(map(str, cases))}")
    chosen = [_with_bounds(registry.case(c), name, bounds, params) for c in cases]
    said = []
    summary = commands.run(chosen, solvers=[name], ns=ns, out=out, fresh=True, jobs=jobs,
                           timeout=timeout, stability=False, report=False, gate=False, registry=registry,
                           say=said.append, command=f"pmbench_check({name!r})")
    groups = summary.groups
    mine = groups[groups["solver"] == name]
    lines = []
    for _, g in mine[mine["verdict"].isin(verdicts.GATING)].iterrows():
        label = g["case"] + (f" [{g['variant']}]" if g["variant"] else "")
        lines.append(f"{label}: {g['verdict']}: {g['verdict_detail']}")
    result = CheckResult(summary.frame, mine, out=Path(out))
    if baseline is not None:
        base = Path(baseline)
        if bless:
            commands.save_baseline(base, out, say=said.append)
        elif not (base / "results.csv").exists():
            lines.append(f"no baseline in {base}: write one with pytest --pmbench-bless "
                         f"(or pmbench baseline save {base} --from RESULTS)")
        else:
            cmp, text, code = commands.compare(base, out)
            result.comparison = cmp
            reg = cmp.regressions
            for r in reg.itertuples():
                values = f"{r.base:.3e} -> {r.new:.3e}" if r.what != "status" else f"{r.base} -> {r.new}"
                lines.append(f"{r.case} n = {r.n}: {r.what} regression against the baseline: {r.column} {values}"
                             + (f" ({r.detail})" if r.detail else ""))
    return result, lines


@pytest.fixture
def pmbench_check(request, tmp_path_factory):
    """``pmbench_check(solver, cases=[...], order={...}, ..., baseline=DIR)``: fails with a readable message on a miss."""
    bless = request.config.getoption("--pmbench-bless")

    def check(solver, cases=("sod",), **kw):
        baseline = kw.get("baseline")
        if baseline is not None and not Path(baseline).is_absolute():
            kw["baseline"] = Path(request.config.rootpath) / baseline
        out = tmp_path_factory.mktemp("pmbench")
        result, lines = run_check(solver, list(cases), out=out, bless=bless, **kw)
        if lines:
            pytest.fail(f"pmbench_check({solver!r}): {len(lines)} miss(es)\n  " + "\n  ".join(lines), pytrace=False)
        return result

    return check
