"""Runs in this process, one after another (the Python API and the scaling
study): one run with its warm-up, and a convergence study over n."""

from __future__ import annotations

import time

from .plan import DEFAULT_TIMEOUT, case_parameters
from .rows import result_row
from .timed import execute, warm_up


def solve(registry, case, solver, n: int, *, warmup: bool = True, timeout: float | None = DEFAULT_TIMEOUT,
          variant: str = "", **params):
    """Run one solver on one case at resolution n (compilation excluded from ``wall_s``)."""
    case = registry.case(case)
    solver = registry.solver(solver)
    full = case_parameters(case, solver, variant, params)
    until = time.perf_counter() + timeout if timeout else None
    if warmup:
        failed = warm_up(case, solver, n, full, timeout, until)
        if failed is not None:
            failed.n, failed.params = int(n), full
            return failed
    return execute(case, solver, n, full, timeout, until)


def convergence(registry, case, solver, ns=None, *, timeout=DEFAULT_TIMEOUT, **params):
    """Errors against n for one solver on one case.

    One row per n (errors, ``wall_s``, ``steps``, status); ``attrs["order"]``
    and ``attrs["order_last"]`` map each field to its fitted and last pairwise
    order of the L1 error."""
    import pandas as pd

    from ..metrics import convergence_order

    case = registry.case(case)
    solver = registry.solver(solver)
    rows = [result_row(case, solver, solve(registry, case, solver, n, timeout=timeout, **params))
            for n in list(ns or case.run.resolutions)]
    frame = pd.DataFrame(rows)
    ok = frame[frame["status"] == "ok"]
    orders, last = {}, {}
    for f in case.fields:
        orders[f], last[f] = convergence_order(ok["n"], ok[f"l1_{f}"]) if len(ok) else (float("nan"),) * 2
    frame.attrs["order"] = orders
    frame.attrs["order_last"] = last
    return frame
